// Geodesy through GeographicLib (WGS-84): geodetic <-> ECEF and the local
// ENU rotation T(L, λ) of SPEC §1 (eqs. 7-8). Doubles only: GeographicLib
// is not templated, so these are called outside the residual functors and
// their results stored as per-plot constants.
#ifndef RADREG_GEODESY_GEODESY_H_
#define RADREG_GEODESY_GEODESY_H_

#include <cstring>
#include <cmath>

#include <Eigen/Core>

namespace radreg {

// A geodetic position: latitude and longitude in degrees (WGS-84), height
// above the ellipsoid in metres.
struct Geodetic {
  double lat_deg = 0.0;
  double lon_deg = 0.0;
  double height_m = 0.0;
};

// The same three numbers bit for bit (-0 and 0 differ, NaN equals its own
// bits): what a cache of functions of a position may key on.
inline bool SameBits(const Geodetic& a, const Geodetic& b) {
  return std::memcmp(&a, &b, sizeof(Geodetic)) == 0;
}

// ECEF (metres) of a geodetic position.
Eigen::Vector3d EcefFromGeodetic(const Geodetic& g);

// Geodetic position of an ECEF point (metres).
Geodetic GeodeticFromEcef(const Eigen::Vector3d& ecef);

// WGS-84's semi-major axis (m) and first eccentricity squared, as
// GeographicLib has them.
double Wgs84SemiMajorAxis();
double Wgs84EccentricitySquared();

// Geodetic latitude and longitude (radians) of an ECEF point, for any
// scalar type (the one conversion a residual functor needs, so templated
// here rather than taken from GeographicLib): λ = atan2(y, x) and L the
// fixed point of L <- atan2(z + e² N(L) sin L, p), p = sqrt(x² + y²),
// N(L) = a / sqrt(1 - e² sin² L), which contracts by about e² (0.0067)
// per step and holds at the poles; started at lat_guess (radians). Four
// steps from a guess within 1e-6 rad agree with GeographicLib to 1e-14 rad
// (tests/geodesy/geodesy_test.cc). At p = 0 exactly the longitude is
// undefined and lon_at_pole is returned.
template <typename T>
void LatLonFromEcef(const Eigen::Matrix<T, 3, 1>& ecef, const T& lat_guess, const T& lon_at_pole, T* lat,
                    T* lon) {
  using std::atan2;
  using std::sin;
  using std::sqrt;
  static const double a = Wgs84SemiMajorAxis(), e2 = Wgs84EccentricitySquared();
  const T p2 = ecef.x() * ecef.x() + ecef.y() * ecef.y();
  if (!(p2 > T(0.0))) {
    *lon = lon_at_pole;
    *lat = ecef.z() >= T(0.0) ? T(1.5707963267948966) : T(-1.5707963267948966);
    return;
  }
  const T p = sqrt(p2);
  *lon = atan2(ecef.y(), ecef.x());
  T l = lat_guess;
  for (int k = 0; k < 4; ++k) {
    const T s = sin(l);
    const T n = T(a) / sqrt(T(1.0) - T(e2) * s * s);
    l = atan2(ecef.z() + T(e2) * n * s, p);
  }
  *lat = l;
}

// T(L, λ) of eq. 8: columns are the East, North and Up unit vectors at the
// point, so X_ecef = X_s + T x_enu (eq. 7). Taken from GeographicLib's
// Geocentric::Forward rotation matrix M (v_ecef = M v_enu).
Eigen::Matrix3d EcefFromEnuRotation(const Geodetic& g);

// The same T(L, λ) from geodetic latitude and longitude in radians, for any
// scalar type (a residual functor's Jets; GeographicLib is doubles only):
//   T = [ -sin λ   -sin L cos λ   cos L cos λ ]
//       [  cos λ   -sin L sin λ   cos L sin λ ]
//       [  0        cos L          sin L      ]
// Equal to the GeographicLib one at doubles to rounding
// (tests/geodesy/geodesy_test.cc).
template <typename T>
Eigen::Matrix<T, 3, 3> EcefFromEnuRotation(const T& lat_rad, const T& lon_rad) {
  using std::cos;
  using std::sin;
  const T sl = sin(lat_rad), cl = cos(lat_rad), so = sin(lon_rad), co = cos(lon_rad);
  Eigen::Matrix<T, 3, 3> m;
  m(0, 0) = -so;
  m(0, 1) = -sl * co;
  m(0, 2) = cl * co;
  m(1, 0) = co;
  m(1, 1) = -sl * so;
  m(1, 2) = cl * so;
  m(2, 0) = T(0.0);
  m(2, 1) = cl;
  m(2, 2) = sl;
  return m;
}

// A local ENU frame at an origin (e.g. the fusion centre, or a ship's
// initial position), wrapping GeographicLib::LocalCartesian.
class LocalEnuFrame {
 public:
  explicit LocalEnuFrame(const Geodetic& origin);
  const Geodetic& origin() const { return origin_; }
  const Eigen::Vector3d& origin_ecef() const { return origin_ecef_; }
  const Eigen::Matrix3d& ecef_from_enu() const { return ecef_from_enu_; }
  // ENU (metres, this frame) -> ECEF (metres) and back; exact rigid maps.
  Eigen::Vector3d EcefFromEnu(const Eigen::Vector3d& enu) const;
  Eigen::Vector3d EnuFromEcef(const Eigen::Vector3d& ecef) const;
  Geodetic GeodeticFromEnu(const Eigen::Vector3d& enu) const;

 private:
  Geodetic origin_;
  Eigen::Vector3d origin_ecef_;
  Eigen::Matrix3d ecef_from_enu_;
};

}  // namespace radreg

#endif  // RADREG_GEODESY_GEODESY_H_
