// The measurement model of SPEC §3, once, for every part of radreg.
//
// The simulator (double), the batch residual functors (ceres::Jet), the
// filters' sigma points (double) and their linearisations (Jet) all call
// these templates; nothing else in radreg writes these formulas.
//
// Frames: x_enu is the target minus the radar in the radar's local ENU frame
// (x East, y North, z Up), metres. The platform frame is where the radar
// measures; x_enu = T_p2ENU(a) x_platform (model/attitude.h) with
// a = biases (stabilised platform) or reported attitude + biases
// (unstabilised). Measurements are Polar<T> (range m, azimuth rad clockwise
// from North, elevation rad). Bias blocks follow model/bias.h.
//
// Models:
//  - MeasureFromEnu: truth -> noise-free measurement (SPEC §3 steps 1-3);
//    MeasureFromPlatform / PlatformFromMeasurement are its steps 2-3 and
//    their inverse, in the platform frame (used alone by the batch
//    calibrator's analytic Jacobians, residuals/analytic_models.h).
//  - EnuFromMeasurementRotation: its exact inverse, the rotation model (the
//    paper's AAM, eqs. 12-13) with the exact range inversion
//    r_p = (r_m - Δr) / (1 + kr).
//  - EnuFromMeasurementAbcm / MeasureFromEnuAbcm: the Attitude Bias
//    Conversion Model (eqs. 3-6), inverse and forward, exact inverses of each
//    other; they agree with the rotation model to first order in the biases
//    (Appendix A).
//
// ABCM on an unstabilised platform (radreg's extension; the paper has only
// stabilised ones): T(a + Δa) = T(a) (I + Ω(w)) to first order, where Ω(w)
// is skew-symmetric with the layout of eq. A16 and w = J(a) Δa; J(a) is
// AbcmFrame::attitude_jacobian (AttitudeBiasJacobian below). The ABCM is
// then applied in the frame of the reported attitude with w in place of
// (Δϕ, Δη, Δψ), and the result rotated by T(a). For a stabilised platform
// a = 0, J = I, and this is exactly the paper's eq. 6.
#ifndef RADREG_MODEL_MEASUREMENT_H_
#define RADREG_MODEL_MEASUREMENT_H_

#include <algorithm>
#include <cmath>

#include <ceres/jet.h>
#include <Eigen/Core>

#include "model/attitude.h"
#include "model/bias.h"
#include "model/polar.h"

namespace radreg {

// The attitude an unstabilised platform's INS reports at a plot (radians);
// all zero with stabilized = true.
struct ReportedAttitude {
  bool stabilized = true;
  double heading = 0.0;
  double pitch = 0.0;
  double roll = 0.0;
};

// T_p2ENU at the true attitude: EnuFromPlatform(reported + bias).
template <typename T>
Mat3<T> EnuFromPlatformBiased(const T* bias, const ReportedAttitude& att) {
  return EnuFromPlatform(T(att.heading) + bias[kYaw], T(att.pitch) + bias[kPitch],
                         T(att.roll) + bias[kRoll]);
}

// SPEC §3, steps 2-3 without the noise δ: the measurement of a point of the
// platform frame, the offset biases (range, gain, azimuth, elevation)
// applied; the attitude biases are not used.
template <typename T>
Polar<T> MeasureFromPlatform(const Vec3<T>& x_platform, const T* bias) {
  const Polar<T> p = PolarFromCartesian(x_platform);
  return {(T(1.0) + bias[kRangeGain]) * p.range + bias[kRange], p.azimuth + bias[kAzimuth],
          p.elevation + bias[kElevation]};
}

// SPEC §3, steps 1-3 without the noise δ: the measurement a radar with these
// biases makes of a target at x_enu.
template <typename T>
Polar<T> MeasureFromEnu(const Vec3<T>& x_enu, const T* bias, const ReportedAttitude& att) {
  const Vec3<T> x_platform = EnuFromPlatformBiased(bias, att).transpose() * x_enu;
  return MeasureFromPlatform(x_platform, bias);
}

// The exact inverse of MeasureFromPlatform: the point of the platform frame
// a measurement implies, r_p = (r_m - Δr) / (1 + kr) and eq. 6a.
template <typename T>
T PlatformRange(const T& measured_range, const T* bias) {
  return (measured_range - bias[kRange]) / (T(1.0) + bias[kRangeGain]);
}

template <typename T>
Vec3<T> PlatformFromMeasurement(const Polar<T>& measured, const T* bias) {
  return CartesianFromPolar(PlatformRange(measured.range, bias), measured.azimuth - bias[kAzimuth],
                            measured.elevation - bias[kElevation]);
}

// The same from the direction cosines of the measured angles and of the
// angle biases (Δθ, Δε): DirectionCosines (model/polar.h).
inline Vec3<double> PlatformFromMeasurement(double measured_range, const DirectionCosines& measured,
                                            const DirectionCosines& angle_biases, const double* bias) {
  return CartesianFromDirection(PlatformRange(measured_range, bias), Shifted(measured, angle_biases));
}

// MeasureFromEnu with the reported attitude as a scalar of its own (heading,
// pitch, roll in radians; all zero for a stabilised platform): for a pose
// interpolated at a time that is itself a parameter (clock offsets, SPEC §6).
template <typename T>
Polar<T> MeasureFromEnuAtAttitude(const Vec3<T>& x_enu, const T* bias, const T& heading,
                                  const T& pitch, const T& roll) {
  const Vec3<T> x_platform =
      EnuFromPlatform(heading + bias[kYaw], pitch + bias[kPitch], roll + bias[kRoll]).transpose() * x_enu;
  return MeasureFromPlatform(x_platform, bias);
}

// The rotation model: the exact inverse of MeasureFromEnu. `measured` may
// carry noise samples already subtracted (sigma points).
template <typename T>
Vec3<T> EnuFromMeasurementRotation(const Polar<T>& measured, const T* bias,
                                   const ReportedAttitude& att) {
  return EnuFromPlatformBiased(bias, att) * PlatformFromMeasurement(measured, bias);
}

// What the ABCM needs of a plot besides the biases: the Cartesian point of
// the measurement itself (eq. 6a at the measured r, θ, ε, platform frame)
// and, for an unstabilised platform, the reported rotation T(a) and J(a).
struct AbcmFrame {
  Vec3<double> x_measured = Vec3<double>::Zero();
  double range_measured = 0.0;
  bool stabilized = true;
  Mat3<double> enu_from_reported = Mat3<double>::Identity();
  Mat3<double> attitude_jacobian = Mat3<double>::Identity();
};

// J(a): w = J(a) Δa, where Ω(w) = T(a)^T dT(a)[Δa] in the layout of eq. A16
// (w0 = Ω(0,1) yaw-like, w1 = Ω(2,1) pitch-like, w2 = Ω(2,0) roll-like).
// Computed by automatic differentiation of EnuFromPlatform; J(0) = I.
inline Mat3<double> AttitudeBiasJacobian(const ReportedAttitude& att) {
  using J3 = ceres::Jet<double, 3>;
  const Mat3<J3> t = EnuFromPlatform(J3(att.heading, 0), J3(att.pitch, 1), J3(att.roll, 2));
  Mat3<double> t0;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t0(r, c) = t(r, c).a;
  Mat3<double> jac;
  for (int k = 0; k < 3; ++k) {
    Mat3<double> dt;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) dt(r, c) = t(r, c).v[k];
    const Mat3<double> omega = t0.transpose() * dt;
    jac(0, k) = omega(0, 1);
    jac(1, k) = omega(2, 1);
    jac(2, k) = omega(2, 0);
  }
  return jac;
}

inline AbcmFrame MakeAbcmFrame(const Polar<double>& measured, const ReportedAttitude& att) {
  AbcmFrame f;
  f.x_measured = CartesianFromPolar(measured);
  f.range_measured = measured.range;
  f.stabilized = att.stabilized;
  if (!att.stabilized) {
    f.enu_from_reported = EnuFromPlatform(att.heading, att.pitch, att.roll);
    f.attitude_jacobian = AttitudeBiasJacobian(att);
  }
  return f;
}

// Horizontal distance below which the ABCM's 1/(x^2 + y^2) is singular
// (a target straight overhead), as a fraction of the range.
inline constexpr double kAbcmSingularHorizontalFraction = 1e-6;

inline bool AbcmIsSingular(const AbcmFrame& f) {
  const double rho = std::hypot(f.x_measured.x(), f.x_measured.y());
  return !(rho > kAbcmSingularHorizontalFraction * f.x_measured.norm());
}

// Whether the ABCM may be used for a plot: its measured point is not
// singular and its elevation in the ABCM's frame is at most
// max_elevation_rad. The equivalent errors grow as tan ε (1/(x² + y²)) and
// the neglected second-order terms as tan² ε, so near the zenith the
// first-order model fails; callers exclude such plots and count them.
inline bool AbcmUsable(const AbcmFrame& f, double max_elevation_rad) {
  const double rho = std::hypot(f.x_measured.x(), f.x_measured.y());
  return !AbcmIsSingular(f) && std::atan2(std::abs(f.x_measured.z()), rho) <= max_elevation_rad;
}

// Eqs. 4-5: the measurement errors equivalent to the attitude biases,
//   Δθ_c = -w0 + (y z w2 - x z w1) / (x^2 + y^2)
//   Δε_c = -(x w2 + y w1) / sqrt(x^2 + y^2)
// at the point (x, y, z) of the platform frame (of the reported attitude for
// an unstabilised platform), with w the attitude biases (stabilised) or
// J(a) times them (unstabilised). x^2 + y^2 is floored at
// (kAbcmSingularHorizontalFraction r)^2 (see AbcmIsSingular).
template <typename T, typename P>
void AbcmEquivalentErrorsAt(const Vec3<P>& point, const AbcmFrame& f, const T* bias, T* d_azimuth,
                            T* d_elevation) {
  using std::max;
  using std::sqrt;
  T w0 = bias[kYaw], w1 = bias[kPitch], w2 = bias[kRoll];
  if (!f.stabilized) {
    const Mat3<double>& j = f.attitude_jacobian;
    const T a = bias[kYaw], b = bias[kPitch], c = bias[kRoll];
    w0 = j(0, 0) * a + j(0, 1) * b + j(0, 2) * c;
    w1 = j(1, 0) * a + j(1, 1) * b + j(1, 2) * c;
    w2 = j(2, 0) * a + j(2, 1) * b + j(2, 2) * c;
  }
  const P x = point.x(), y = point.y(), z = point.z();
  const P floor = P(kAbcmSingularHorizontalFraction * kAbcmSingularHorizontalFraction) *
                  (x * x + y * y + z * z);
  const P rho2 = max(P(x * x + y * y), floor);
  const P rho = sqrt(rho2);
  *d_azimuth = -w0 + (y * z * w2 - x * z * w1) / rho2;
  *d_elevation = -(x * w2 + y * w1) / rho;
}

// The equivalent errors at the measured point (eq. 6's approximation of
// the true target coordinates by the measurement).
template <typename T>
void AbcmEquivalentErrors(const AbcmFrame& f, const T* bias, T* d_azimuth, T* d_elevation) {
  AbcmEquivalentErrorsAt(f.x_measured, f, bias, d_azimuth, d_elevation);
}

// Eq. 6, the inverse ABCM: the target's position in radar ENU from a
// measurement. `corrected` is the measurement minus any noise sample
// (r_m - δr, θ_m - δθ, ε_m - δε); pass the measurement itself in the batch.
// The gain multiplies the measured range r_m (eq. 6 approximates r_t by r_m).
template <typename T>
Vec3<T> EnuFromMeasurementAbcm(const Polar<T>& corrected, const T* bias, const AbcmFrame& f) {
  T d_az, d_el;
  AbcmEquivalentErrors(f, bias, &d_az, &d_el);
  const T range = corrected.range - bias[kRange] - bias[kRangeGain] * f.range_measured;
  const T rho = corrected.azimuth - bias[kAzimuth] - d_az;
  const T mu = corrected.elevation - bias[kElevation] - d_el;
  const Vec3<T> x = CartesianFromPolar(range, rho, mu);
  if (f.stabilized) return x;
  return f.enu_from_reported.cast<T>() * x;
}

// The forward ABCM, the exact inverse of EnuFromMeasurementAbcm: the
// measurement predicted for a target at x_enu, the equivalent errors taken
// at the measured point f.
template <typename T>
Polar<T> MeasureFromEnuAbcm(const Vec3<T>& x_enu, const T* bias, const AbcmFrame& f) {
  T d_az, d_el;
  AbcmEquivalentErrors(f, bias, &d_az, &d_el);
  const Polar<T> p = f.stabilized
                         ? PolarFromCartesian(x_enu)
                         : PolarFromCartesian(Vec3<T>(f.enu_from_reported.transpose().cast<T>() * x_enu));
  return {p.range + bias[kRange] + bias[kRangeGain] * f.range_measured,
          p.azimuth + bias[kAzimuth] + d_az, p.elevation + bias[kElevation] + d_el};
}

// The forward ABCM as eqs. 3-5 state it, with the equivalent errors taken at
// the target's own position x_enu (the true coordinates the paper derives
// them at, which a maximum-likelihood fit has as parameters) and the gain on
// the true range: r = (1 + kr) r_t + Δr, θ = θ_t + Δθ + Δθ_c(x_t),
// ε = ε_t + Δε + Δε_c(x_t). It differs from MeasureFromEnu by O(bias²).
template <typename T>
Polar<T> MeasureFromEnuAbcmAtTarget(const Vec3<T>& x_enu, const T* bias, const AbcmFrame& f) {
  const Vec3<T> x = f.stabilized ? x_enu : Vec3<T>(f.enu_from_reported.transpose().cast<T>() * x_enu);
  T d_az, d_el;
  AbcmEquivalentErrorsAt(x, f, bias, &d_az, &d_el);
  const Polar<T> p = PolarFromCartesian(x);
  return {(T(1.0) + bias[kRangeGain]) * p.range + bias[kRange], p.azimuth + bias[kAzimuth] + d_az,
          p.elevation + bias[kElevation] + d_el};
}

// SPEC eq. 7: X_ecef = X_s + T(L, λ) x_enu, with the radar's ECEF position
// and its ENU->ECEF rotation precomputed in double (geodesy/geodesy.h).
template <typename T>
Vec3<T> EcefFromEnu(const Vec3<double>& radar_ecef, const Mat3<double>& ecef_from_enu,
                    const Vec3<T>& x_enu) {
  return radar_ecef.cast<T>() + ecef_from_enu.cast<T>() * x_enu;
}

template <typename T>
Vec3<T> EnuFromEcef(const Vec3<double>& radar_ecef, const Mat3<double>& ecef_from_enu,
                    const Vec3<T>& x_ecef) {
  return ecef_from_enu.transpose().cast<T>() * (x_ecef - radar_ecef.cast<T>());
}

}  // namespace radreg

#endif  // RADREG_MODEL_MEASUREMENT_H_
