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
//    (Appendix A). Their conversion of the attitude biases into equivalent
//    angle errors (eqs. 4-5, AbcmEquivalentErrorsAt) is linearised about
//    zero as in the paper, or about the current estimate
//    (AbcmLinearization, the batch calibrator's default: docs/abcm.md).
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
// (w0 = Ω(0,1) yaw-like, w1 = Ω(2,1) pitch-like, w2 = Ω(2,0) roll-like),
// from T(a) and its derivatives dt[k] = ∂T/∂a_k.
inline Mat3<double> AttitudeBiasJacobianFrom(const Mat3<double>& t0, const Mat3<double>* dt) {
  Mat3<double> jac;
  for (int k = 0; k < 3; ++k) {
    const Mat3<double> omega = t0.transpose() * dt[k];
    jac(0, k) = omega(0, 1);
    jac(1, k) = omega(2, 1);
    jac(2, k) = omega(2, 0);
  }
  return jac;
}

// J(a) by automatic differentiation of EnuFromPlatform; J(0) = I. T(a)
// through *t if non-null.
inline Mat3<double> AttitudeBiasJacobian(const ReportedAttitude& att, Mat3<double>* t = nullptr) {
  using J3 = ceres::Jet<double, 3>;
  const Mat3<J3> tj = EnuFromPlatform(J3(att.heading, 0), J3(att.pitch, 1), J3(att.roll, 2));
  Mat3<double> t0;
  Mat3<double> dt[3];
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      t0(r, c) = tj(r, c).a;
      for (int k = 0; k < 3; ++k) dt[k](r, c) = tj(r, c).v[k];
    }
  if (t != nullptr) *t = t0;
  return AttitudeBiasJacobianFrom(t0, dt);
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

// The value of a scalar without its derivatives (a Jet's scalar part): the
// point an automatic differentiation holds fixed.
inline double ScalarValue(double x) { return x; }
template <typename S, int N>
double ScalarValue(const ceres::Jet<S, N>& x) {
  return ScalarValue(x.a);
}

// Where the ABCM's conversion is linearised. The equivalent errors stand
// for a small rotation w (layout of eq. A16) from a frame F to the
// platform, T(a + β_att) ≈ F (I + Ω(w)):
//  - about zero (the paper's eqs. 3-6, and radreg's filters): F = T(a)
//    (I for a stabilised platform), w = J(a) β_att; its error is second
//    order in the attitude biases themselves;
//  - about the current estimate â (the batch calibrator's default): F =
//    T(a + â), w = J(a + â) (β_att − â), so that its error is second order
//    in the remaining error β_att − â only. â is the value of β_att at the
//    evaluation point (ScalarValue: for a Jet its scalar part, held fixed by
//    the differentiation), so every Gauss-Newton step is taken with the
//    conversion linearised at the iterate it starts from, and the iteration
//    stops at the fixed point β_att = â, where w = 0 and the ABCM's
//    prediction is the exact model's (docs/abcm.md).
// a is the reported attitude (zero for a stabilised platform).
enum class AbcmLinearization { kAboutZero, kAboutEstimate };

template <typename T>
struct AbcmConversion {
  bool identity = true;  // F = I (then enu_from_frame is not read)
  Mat3<double> enu_from_frame = Mat3<double>::Identity();
  T w[3];
};

// w = J * (β_att − offset) in the layout of eq. A16.
template <typename T>
void AbcmSmallRotation(const Mat3<double>& j, bool identity, const T* bias, const double* offset, T* w) {
  const T a = bias[kYaw] - offset[0], b = bias[kPitch] - offset[1], c = bias[kRoll] - offset[2];
  if (identity) {
    w[0] = a;
    w[1] = b;
    w[2] = c;
    return;
  }
  for (int k = 0; k < 3; ++k) w[k] = j(k, 0) * a + j(k, 1) * b + j(k, 2) * c;
}

// The paper's conversion, about zero attitude bias.
template <typename T>
AbcmConversion<T> AbcmAboutZero(const AbcmFrame& f, const T* bias) {
  AbcmConversion<T> c;
  c.identity = f.stabilized;
  if (!f.stabilized) c.enu_from_frame = f.enu_from_reported;
  const double zero[3] = {0.0, 0.0, 0.0};
  AbcmSmallRotation(f.attitude_jacobian, f.stabilized, bias, zero, c.w);
  return c;
}

// The conversion about the current estimate â = ScalarValue(β_att), given
// F = T(a + â) and J(a + â) (callers that have them cached pass them; the
// templated models compute them with AbcmFrameAt).
template <typename T>
AbcmConversion<T> AbcmAboutEstimate(const T* bias, const Mat3<double>& enu_from_frame,
                                    const Mat3<double>& jacobian) {
  AbcmConversion<T> c;
  c.identity = false;
  c.enu_from_frame = enu_from_frame;
  const double at[3] = {ScalarValue(bias[kYaw]), ScalarValue(bias[kPitch]), ScalarValue(bias[kRoll])};
  AbcmSmallRotation(jacobian, false, bias, at, c.w);
  return c;
}

// The reported attitude plus the attitude biases' values: the attitude the
// conversion about the estimate is linearised at.
template <typename T>
ReportedAttitude AbcmEstimateAttitude(const T* bias, const ReportedAttitude& att) {
  ReportedAttitude lin;
  lin.stabilized = false;
  lin.heading = (att.stabilized ? 0.0 : att.heading) + ScalarValue(bias[kYaw]);
  lin.pitch = (att.stabilized ? 0.0 : att.pitch) + ScalarValue(bias[kPitch]);
  lin.roll = (att.stabilized ? 0.0 : att.roll) + ScalarValue(bias[kRoll]);
  return lin;
}

// The conversion of either kind, F and J computed here.
template <typename T>
AbcmConversion<T> MakeAbcmConversion(AbcmLinearization kind, const T* bias, const ReportedAttitude& att,
                                     const AbcmFrame& f) {
  if (kind == AbcmLinearization::kAboutZero) return AbcmAboutZero(f, bias);
  Mat3<double> enu_from_frame;
  const Mat3<double> jacobian = AttitudeBiasJacobian(AbcmEstimateAttitude(bias, att), &enu_from_frame);
  return AbcmAboutEstimate(bias, enu_from_frame, jacobian);
}

// Eqs. 4-5: the measurement errors equivalent to the small rotation w,
//   Δθ_c = -w0 + (y z w2 - x z w1) / (x^2 + y^2)
//   Δε_c = -(x w2 + y w1) / sqrt(x^2 + y^2)
// at the point (x, y, z) of the conversion's frame F. For the paper's
// conversion on a stabilised platform w is the attitude biases (Δϕ, Δη,
// Δψ) and this is eqs. 4-5 as printed. x^2 + y^2 is floored at
// (kAbcmSingularHorizontalFraction r)^2 (see AbcmIsSingular). This is the
// only place the conversion is written.
template <typename T, typename P>
void AbcmEquivalentErrorsAt(const Vec3<P>& point, const T* w, T* d_azimuth, T* d_elevation) {
  using std::max;
  using std::sqrt;
  const P x = point.x(), y = point.y(), z = point.z();
  const P floor = P(kAbcmSingularHorizontalFraction * kAbcmSingularHorizontalFraction) *
                  (x * x + y * y + z * z);
  const P rho2 = max(P(x * x + y * y), floor);
  const P rho = sqrt(rho2);
  *d_azimuth = -w[0] + (y * z * w[2] - x * z * w[1]) / rho2;
  *d_elevation = -(x * w[2] + y * w[1]) / rho;
}

// The paper's equivalent errors at the measured point (eq. 6's
// approximation of the true target coordinates by the measurement).
template <typename T>
void AbcmEquivalentErrors(const AbcmFrame& f, const T* bias, T* d_azimuth, T* d_elevation) {
  const AbcmConversion<T> c = AbcmAboutZero(f, bias);
  AbcmEquivalentErrorsAt(f.x_measured, c.w, d_azimuth, d_elevation);
}

// Eq. 6, the inverse ABCM with a given conversion: the target's position in
// radar ENU from a measurement. `corrected` is the measurement minus any
// noise sample (r_m - δr, θ_m - δθ, ε_m - δε); pass the measurement itself
// in the batch.
//  - About zero (the paper's): the equivalent errors at the measured point
//    f.x_measured, the gain on the measured range, r = r_m - Δr - kr r_m
//    (eq. 6 approximates r_t by r_m).
//  - About the estimate: the equivalent errors at the point the corrected
//    measurement implies in the frame F (its value: the errors vanish with
//    w there, so the point's own dependence on β does not enter the
//    derivatives), and the exact range (r_m - Δr) / (1 + kr); at w = 0
//    this is the rotation model's inverse exactly.
template <typename T>
Vec3<T> EnuFromMeasurementAbcmWith(const Polar<T>& corrected, const T* bias, const AbcmFrame& f,
                                   const AbcmConversion<T>& c, AbcmLinearization kind) {
  T d_az, d_el;
  T range;
  if (kind == AbcmLinearization::kAboutZero) {
    AbcmEquivalentErrorsAt(f.x_measured, c.w, &d_az, &d_el);
    range = corrected.range - bias[kRange] - bias[kRangeGain] * f.range_measured;
  } else {
    range = PlatformRange(corrected.range, bias);
    const Vec3<double> point = CartesianFromPolar(ScalarValue(range), ScalarValue(corrected.azimuth - bias[kAzimuth]),
                                                  ScalarValue(corrected.elevation - bias[kElevation]));
    AbcmEquivalentErrorsAt(point, c.w, &d_az, &d_el);
  }
  const T rho = corrected.azimuth - bias[kAzimuth] - d_az;
  const T mu = corrected.elevation - bias[kElevation] - d_el;
  const Vec3<T> x = CartesianFromPolar(range, rho, mu);
  if (c.identity) return x;
  return c.enu_from_frame.template cast<T>() * x;
}

// The paper's inverse ABCM (eq. 6), about zero attitude bias.
template <typename T>
Vec3<T> EnuFromMeasurementAbcm(const Polar<T>& corrected, const T* bias, const AbcmFrame& f) {
  return EnuFromMeasurementAbcmWith(corrected, bias, f, AbcmAboutZero(f, bias), AbcmLinearization::kAboutZero);
}

// The forward ABCM, the exact inverse of EnuFromMeasurementAbcm: the
// measurement predicted for a target at x_enu, the equivalent errors taken
// at the measured point f (the paper's conversion, about zero).
template <typename T>
Polar<T> MeasureFromEnuAbcm(const Vec3<T>& x_enu, const T* bias, const AbcmFrame& f) {
  const AbcmConversion<T> c = AbcmAboutZero(f, bias);
  T d_az, d_el;
  AbcmEquivalentErrorsAt(f.x_measured, c.w, &d_az, &d_el);
  const Polar<T> p = c.identity ? PolarFromCartesian(x_enu)
                                : PolarFromCartesian(Vec3<T>(c.enu_from_frame.transpose().template cast<T>() * x_enu));
  return {p.range + bias[kRange] + bias[kRangeGain] * f.range_measured,
          p.azimuth + bias[kAzimuth] + d_az, p.elevation + bias[kElevation] + d_el};
}

// The forward ABCM as eqs. 3-5 state it, with the equivalent errors taken at
// the target's own position x_enu (the true coordinates the paper derives
// them at, which a maximum-likelihood fit has as parameters) in the frame
// F of the conversion, and the gain on the true range: p = Fᵀ x_enu,
// r = (1 + kr) |p| + Δr, θ = θ(p) + Δθ + Δθ_c(p), ε = ε(p) + Δε + Δε_c(p).
// About zero it differs from MeasureFromEnu by O(bias²); about the
// estimate by O((β_att − â)²), nothing at the fixed point.
template <typename T>
Polar<T> MeasureFromEnuAbcmAtTargetWith(const Vec3<T>& x_enu, const T* bias, const AbcmConversion<T>& c) {
  const Vec3<T> x = c.identity ? x_enu : Vec3<T>(c.enu_from_frame.transpose().template cast<T>() * x_enu);
  T d_az, d_el;
  AbcmEquivalentErrorsAt(x, c.w, &d_az, &d_el);
  const Polar<T> p = PolarFromCartesian(x);
  return {(T(1.0) + bias[kRangeGain]) * p.range + bias[kRange], p.azimuth + bias[kAzimuth] + d_az,
          p.elevation + bias[kElevation] + d_el};
}

template <typename T>
Polar<T> MeasureFromEnuAbcmAtTarget(const Vec3<T>& x_enu, const T* bias, const AbcmFrame& f) {
  return MeasureFromEnuAbcmAtTargetWith(x_enu, bias, AbcmAboutZero(f, bias));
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
