// A radar reports a direction (SPEC §3): the zenith fold and the residual
// between a measured and a predicted direction, for every estimator.
//
// The measurement model adds the angle biases and the noise to the
// platform's azimuth and elevation: θ_m = θ_p + Δθ + δθ, ε_m = ε_p + Δε + δε.
// Near the zenith ε_m passes 90° (or -90° at the nadir); the radar then
// reports the same line of sight with ε in [-90°, 90°]: elevation ±180° - ε,
// azimuth θ + 180° (FoldDirection). The prediction of an estimator is not
// folded (ε̂ = ε_p + Δε may exceed 90°): a predicted (θ̂, ε̂) and a measured
// (θ_m, ε_m) are compared through the representation of the measured line
// of sight nearest the prediction (DirectionResidual), so neither the fold
// nor the wrap of θ at 0/360° is a jump in the residual.
//
// Templated on the scalar type (double or ceres::Jet).
#ifndef RADREG_MODEL_DIRECTION_H_
#define RADREG_MODEL_DIRECTION_H_

#include <cmath>

#include <ceres/jet.h>

#include "model/angles.h"

namespace radreg {

// The double value of a scalar (the value part of a Jet, of a Jet of Jets).
inline double ScalarPart(double x) { return x; }
template <typename T, int N>
double ScalarPart(const ceres::Jet<T, N>& x) {
  return ScalarPart(x.a);
}

// The line of sight (azimuth, elevation) with the elevation brought into
// [-π/2, π/2]: an elevation beyond ±π/2 becomes ±π - ε with the azimuth
// turned by π (the same unit vector [sinθ cosε, cosθ cosε, sinε]). The
// azimuth is not wrapped (the caller wraps it to its own range).
template <typename T>
void FoldDirection(T* azimuth, T* elevation) {
  *elevation = WrapPi(*elevation);  // the same line of sight; now in (-π, π]
  if (ScalarPart(*elevation) > kPi / 2) {
    *elevation = T(kPi) - *elevation;
    *azimuth = *azimuth + T(kPi);
  } else if (ScalarPart(*elevation) < -kPi / 2) {
    *elevation = T(-kPi) - *elevation;
    *azimuth = *azimuth + T(kPi);
  }
}

// The residual measured - predicted of a direction, in the chart of the
// prediction: of the two representations of the measured line of sight,
// (θ_m, ε_m) and (θ_m + π, π - ε_m), the one nearest the prediction
// (Euclidean in (Δθ, Δε), both differences wrapped to (-π, π]). Away from
// the zenith, the nadir and the azimuth wrap it is the plain difference
// (θ_m - θ̂, ε_m - ε̂); its derivative with respect to the prediction is
// -1 on both branches, so analytic Jacobians written for the plain
// difference stay exact. The branch changes only where the two are equally
// far, |Δ| ≳ π/2 from the prediction: never for a plot near its prediction.
template <typename T>
void DirectionResidual(const T& measured_azimuth, const T& measured_elevation, const T& predicted_azimuth,
                       const T& predicted_elevation, T* d_azimuth, T* d_elevation) {
  const T plain_az = WrapPi(measured_azimuth - predicted_azimuth);
  const T plain_el = WrapPi(measured_elevation - predicted_elevation);
  const T folded_az = WrapPi(measured_azimuth + T(kPi) - predicted_azimuth);
  const T folded_el = WrapPi(T(kPi) - measured_elevation - predicted_elevation);
  const double a0 = ScalarPart(plain_az), e0 = ScalarPart(plain_el);
  const double a1 = ScalarPart(folded_az), e1 = ScalarPart(folded_el);
  if (a1 * a1 + e1 * e1 < a0 * a0 + e0 * e0) {
    *d_azimuth = folded_az;
    *d_elevation = folded_el;
  } else {
    *d_azimuth = plain_az;
    *d_elevation = plain_el;
  }
}

// The other reading of a reported direction: the raw measurement that
// FoldDirection brings to (θ, ε), (θ + π, π − ε) above the horizon and
// (θ + π, −π − ε) below it. The same line of sight (eq. 6a gives the same
// unit vector); a different chart, so an inversion that subtracts the
// angle biases from it, (θ + π − Δθ, π − ε − Δε), gives the point at
// elevation ε + Δε instead of ε − Δε on the great circle through the
// zenith: 2 Δε r apart.
template <typename T>
void UnfoldedReading(const T& azimuth, const T& elevation, T* raw_azimuth, T* raw_elevation) {
  *raw_azimuth = azimuth + T(kPi);
  *raw_elevation = (ScalarPart(elevation) >= 0.0 ? T(kPi) : T(-kPi)) - elevation;
}

// Which raw measurements a reported direction can be, for a radar with
// elevation bias Δε: a raw elevation e_raw is a possible measurement when
// the platform elevation it implies, e_raw − Δε, is within the noise
// allowance `margin` of [−π/2, π/2]. Within |Δε| + margin of the zenith
// (or the nadir) both readings are possible: a target and its mirror image
// across the zenith give the same report, and an inversion of that one
// plot cannot tell which (the caller decides with other information).
enum class DirectionReadings { kPlain, kUnfolded, kBoth };

inline DirectionReadings AdmissibleReadings(double elevation, double elevation_bias, double margin) {
  auto admissible = [&](double raw) {
    const double platform = raw - elevation_bias;
    return platform <= kPi / 2 + margin && platform >= -kPi / 2 - margin;
  };
  double raw_azimuth, raw_elevation;
  UnfoldedReading(0.0, elevation, &raw_azimuth, &raw_elevation);
  const bool plain = admissible(elevation), unfolded = admissible(raw_elevation);
  if (plain && unfolded) return DirectionReadings::kBoth;
  return unfolded ? DirectionReadings::kUnfolded : DirectionReadings::kPlain;
}

}  // namespace radreg

#endif  // RADREG_MODEL_DIRECTION_H_
