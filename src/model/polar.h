// Radar polar coordinates <-> Cartesian (SPEC §1, the paper's eq. 6a).
//
// Frame: any right-handed x East, y North, z Up frame (radar ENU or the
// platform frame). Range r in metres, azimuth theta from North (y),
// clockwise toward East (x) positive, elevation epsilon above the x-y plane:
//
//   x = r sin(theta) cos(eps),  y = r cos(theta) cos(eps),  z = r sin(eps)
//
// Templated on the scalar type (double or ceres::Jet).
#ifndef RADREG_MODEL_POLAR_H_
#define RADREG_MODEL_POLAR_H_

#include <cmath>

#include <Eigen/Core>

namespace radreg {

template <typename T>
using Vec3 = Eigen::Matrix<T, 3, 1>;
template <typename T>
using Mat3 = Eigen::Matrix<T, 3, 3>;

// A polar measurement: range (m), azimuth (rad), elevation (rad).
template <typename T>
struct Polar {
  T range;
  T azimuth;
  T elevation;
};

// eq. 6a from the direction's sines and cosines.
template <typename T>
Vec3<T> CartesianFromDirection(const T& range, const T& sin_azimuth, const T& cos_azimuth, const T& sin_elevation,
                               const T& cos_elevation) {
  const T horizontal = range * cos_elevation;
  return Vec3<T>(horizontal * sin_azimuth, horizontal * cos_azimuth, range * sin_elevation);
}

// eq. 6a.
template <typename T>
Vec3<T> CartesianFromPolar(const T& range, const T& azimuth, const T& elevation) {
  using std::cos;
  using std::sin;
  return CartesianFromDirection(range, sin(azimuth), cos(azimuth), sin(elevation), cos(elevation));
}

// The sines and cosines of a direction (azimuth, elevation). The fast path
// evaluates eq. 6a at the measured angles less the angle biases many times
// per solve: with the measured angles' cosines kept per plot and the
// biases' computed per radar and evaluation, the difference identities
// (Shifted) give the direction without a sine or cosine per plot.
struct DirectionCosines {
  double sin_azimuth, cos_azimuth, sin_elevation, cos_elevation;
};

inline DirectionCosines DirectionCosinesOf(double azimuth, double elevation) {
  return {std::sin(azimuth), std::cos(azimuth), std::sin(elevation), std::cos(elevation)};
}

// The direction (θ - δθ, ε - δε) from those of (θ, ε) and (δθ, δε); equal to
// DirectionCosinesOf(θ - δθ, ε - δε) to rounding (tests/model/polar_test.cc).
inline DirectionCosines Shifted(const DirectionCosines& a, const DirectionCosines& by) {
  return {a.sin_azimuth * by.cos_azimuth - a.cos_azimuth * by.sin_azimuth,
          a.cos_azimuth * by.cos_azimuth + a.sin_azimuth * by.sin_azimuth,
          a.sin_elevation * by.cos_elevation - a.cos_elevation * by.sin_elevation,
          a.cos_elevation * by.cos_elevation + a.sin_elevation * by.sin_elevation};
}

inline Vec3<double> CartesianFromDirection(double range, const DirectionCosines& d) {
  return CartesianFromDirection(range, d.sin_azimuth, d.cos_azimuth, d.sin_elevation, d.cos_elevation);
}

template <typename T>
Vec3<T> CartesianFromPolar(const Polar<T>& p) {
  return CartesianFromPolar(p.range, p.azimuth, p.elevation);
}

// Inverse of eq. 6a. Azimuth in (-pi, pi] (atan2 of East over North),
// elevation in [-pi/2, pi/2]. The horizontal distance sqrt(x^2 + y^2) is
// guarded: at exactly 0 (a target straight overhead) azimuth is undefined
// and its derivative infinite; the result there is azimuth 0 with finite
// derivatives, and callers that care must exclude such plots.
template <typename T>
Polar<T> PolarFromCartesian(const Vec3<T>& v) {
  using std::atan2;
  using std::sqrt;
  const T rho2 = v.x() * v.x() + v.y() * v.y();
  const T range = sqrt(rho2 + v.z() * v.z());
  if (!(rho2 > T(0.0))) {
    return {range, T(0.0), v.z() >= T(0.0) ? T(M_PI_2) : T(-M_PI_2)};
  }
  const T horizontal = sqrt(rho2);
  return {range, atan2(v.x(), v.y()), atan2(v.z(), horizontal)};
}

}  // namespace radreg

#endif  // RADREG_MODEL_POLAR_H_
