// The two measurement models of plot_models.h (RotationModel, AbcmModel)
// with hand-derived Jacobians, for the fast path of the batch calibrator
// (BatchOptions::reference_autodiff = false).
//
// Values come from the model's own templates (model/measurement.h), called
// with doubles; only the derivatives are written here, by the chain rule
// through the model's pieces:
//  - T_p2ENU and its attitude-bias derivatives from AttitudeRotation
//    (residuals/attitude_rotation.h: EnuFromPlatformBiased with a Jet),
//    cached per radar and iteration for a stabilised platform;
//  - the polar <-> Cartesian partials of eq. 6a at the point itself;
//  - the ABCM's equivalent errors (eqs. 4-5, AbcmEquivalentErrorsAt)
//    differentiated by hand (AbcmEquivalentErrorGradients), linear in the
//    conversion's small rotation w.
// tests/residuals/analytic_models_test.cc checks every Jacobian against
// Ceres' automatic differentiation of the templated model (plot_models.h)
// on stabilised and swaying platforms.
//
//   Model::EnuFromPlot(g, β, cached, d)      plot -> x_enu (m, radar ENU);
//                                            d = ∂x_enu/∂β (3x7) if non-null
//   Model::Predict(g, x_enu, β, cached, dx, db)
//                                            x_enu -> predicted (r, θ, ε);
//                                            dx = ∂/∂x_enu (3x3) if non-null,
//                                            db = ∂/∂β if dx and db non-null
//
// Plot is PlotGeometry or any type with its members measured, attitude
// and abcm (the aggregated cost functions keep compact copies of the plots
// in the order they visit them). Bias columns follow model/bias.h.
// `cached` is the radar's AttitudeRotation
// at β (or null); it is used only when current, so a stale cache costs time,
// never correctness.
//
// Polar partials at a point p = (x, y, z) of the platform frame, h² = x² + y²,
// r² = h² + z² (θ = atan2(x, y) from North, ε = atan2(z, h)):
//   ∂r/∂p = p / r,   ∂θ/∂p = (y, -x, 0) / h²,   ∂ε/∂p = (-x z / h, -y z / h, h) / r²
// and of eq. 6a, p(r, θ, ε):
//   ∂p/∂r = p / r,   ∂p/∂θ = (y, -x, 0),   ∂p/∂ε = (-x z / h, -y z / h, h).
// At h = 0 (straight overhead) θ is undefined: its row (and ε's) is zero,
// as PolarFromCartesian's guard makes it for automatic differentiation.
#ifndef RADREG_RESIDUALS_ANALYTIC_MODELS_H_
#define RADREG_RESIDUALS_ANALYTIC_MODELS_H_

#include <cmath>

#include <ceres/jet.h>
#include <Eigen/Core>

#include "data/plot_geometry.h"
#include "model/measurement.h"
#include "residuals/attitude_rotation.h"
#include "residuals/plot_models.h"

namespace radreg {

using BiasJacobian = Eigen::Matrix<double, 3, kNumBiases>;

namespace analytic_internal {

// ∂p/∂θ and ∂p/∂ε of eq. 6a at p (see the file comment).
inline void PolarTangents(const Eigen::Vector3d& p, Eigen::Vector3d* d_azimuth, Eigen::Vector3d* d_elevation) {
  const double h = std::sqrt(p.x() * p.x() + p.y() * p.y());
  *d_azimuth = Eigen::Vector3d(p.y(), -p.x(), 0.0);
  if (h > 0.0) {
    *d_elevation = Eigen::Vector3d(-p.x() * p.z() / h, -p.y() * p.z() / h, h);
  } else {
    *d_elevation = Eigen::Vector3d(0.0, 0.0, 0.0);
  }
}

// ∂(r, θ, ε)/∂p of PolarFromCartesian at p (see the file comment); the
// range of p through *range.
inline Eigen::Matrix3d PolarGradient(const Eigen::Vector3d& p, double* range) {
  const double h2 = p.x() * p.x() + p.y() * p.y();
  const double r2 = h2 + p.z() * p.z();
  const double r = std::sqrt(r2);
  *range = r;
  Eigen::Matrix3d d;
  d.row(0) = p.transpose() / r;
  if (h2 > 0.0) {
    const double h = std::sqrt(h2);
    d.row(1) << p.y() / h2, -p.x() / h2, 0.0;
    d.row(2) << -p.x() * p.z() / (h * r2), -p.y() * p.z() / (h * r2), h / r2;
  } else {
    d.row(1).setZero();
    d.row(2).setZero();
  }
  return d;
}

// ∂²(r, θ, ε)/∂p² of PolarFromCartesian at p, one symmetric matrix per
// coordinate (h² = x² + y², r² = h² + z², i, j over x and y):
//   ∂²r/∂p² = (I - p pᵀ / r²) / r,
//   ∂²θ/∂x² = -2 x y / h⁴,   ∂²θ/∂y² = 2 x y / h⁴,   ∂²θ/∂x∂y = (x² - y²) / h⁴,   θ's z terms 0,
//   ∂²ε/∂i∂j = -z δ_ij / (h r²) + z i j (r² + 2 h²) / (h³ r⁴),
//   ∂²ε/∂i∂z = -i (r² - 2 z²) / (h r⁴),   ∂²ε/∂z² = -2 h z / r⁴.
// At h = 0 θ's and ε's are zero, as their gradients are (PolarGradient).
// Checked against nested automatic differentiation (HessianJet) in
// tests/residuals/analytic_models_test.cc.
inline void PolarHessians(const Eigen::Vector3d& p, Eigen::Matrix3d* h) {
  const double x = p.x(), y = p.y(), z = p.z();
  const double h2 = x * x + y * y;
  const double r2 = h2 + z * z;
  const double r = std::sqrt(r2);
  h[0] = (Eigen::Matrix3d::Identity() - p * p.transpose() / r2) / r;
  h[1].setZero();
  h[2].setZero();
  if (!(h2 > 0.0)) return;
  const double hh = std::sqrt(h2);
  const double h4 = h2 * h2, r4 = r2 * r2;
  h[1](0, 0) = -2.0 * x * y / h4;
  h[1](1, 1) = 2.0 * x * y / h4;
  h[1](0, 1) = h[1](1, 0) = (x * x - y * y) / h4;
  const double diagonal = -z / (hh * r2);
  const double product = z * (r2 + 2.0 * h2) / (hh * h2 * r4);
  const double xy[2] = {x, y};
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) h[2](i, j) = (i == j ? diagonal : 0.0) + product * xy[i] * xy[j];
    h[2](i, 2) = h[2](2, i) = -xy[i] * (r2 - 2.0 * z * z) / (hh * r4);
  }
  h[2](2, 2) = -2.0 * hh * z / r4;
}

// The derivatives of the ABCM's equivalent errors (Δθ_c, Δε_c) of
// AbcmEquivalentErrorsAt with respect to the point (columns 0-2) and the
// small rotation w (3-5), by hand (the Jet<6> evaluation they replace was a
// fifth of a Monte Carlo's time). With ρ² = max(x² + y², f² r²),
// f = kAbcmSingularHorizontalFraction, n = y z w2 − x z w1, m = x w2 + y w1:
//   Δθ_c = −w0 + n / ρ²,   Δε_c = −m / ρ,
//   ∂Δθ_c/∂p = ∂n/∂p / ρ² − n ∂ρ²/∂p / ρ⁴,   ∂Δε_c/∂p = −∂m/∂p / ρ + m ∂ρ²/∂p / (2 ρ³),
//   ∂n/∂p = (−z w1, z w2, y w2 − x w1),   ∂m/∂p = (w2, w1, 0),
//   ∂ρ²/∂p = 2 (x, y, 0), or 2 f² (x, y, z) where the floor holds;
//   ∂(Δθ_c, Δε_c)/∂w = [−1, −x z / ρ², y z / ρ²; 0, −y / ρ, −x / ρ]
// (times ∂w/∂β_att, AbcmAnalyticOf::Conversion, for the biases). Checked
// against automatic differentiation of the model in
// tests/residuals/analytic_models_test.cc.
inline void AbcmEquivalentErrorGradients(const Eigen::Vector3d& point, const double* w,
                                         Eigen::Matrix<double, 2, 6>* d) {
  const double w1 = w[1], w2 = w[2];  // w0 enters Δθ_c linearly
  const double x = point.x(), y = point.y(), z = point.z();
  const double k2 = kAbcmSingularHorizontalFraction * kAbcmSingularHorizontalFraction;
  const double h2 = x * x + y * y;
  const double floor = k2 * (h2 + z * z);
  const bool floored = h2 < floor;  // std::max(h2, floor) takes the floor only then
  const double rho2 = floored ? floor : h2;
  const double rho = std::sqrt(rho2);
  const Eigen::Vector3d d_rho2 = floored ? Eigen::Vector3d(2 * k2 * x, 2 * k2 * y, 2 * k2 * z)
                                         : Eigen::Vector3d(2 * x, 2 * y, 0.0);
  const double n = y * z * w2 - x * z * w1;
  const double m = x * w2 + y * w1;
  const Eigen::Vector3d dn(-z * w1, z * w2, y * w2 - x * w1);
  const Eigen::Vector3d dm(w2, w1, 0.0);
  d->block<1, 3>(0, 0) = (dn / rho2 - n * d_rho2 / (rho2 * rho2)).transpose();
  d->block<1, 3>(1, 0) = (-dm / rho + m * d_rho2 / (2.0 * rho2 * rho)).transpose();
  d->rightCols<3>() << -1.0, -x * z / rho2, y * z / rho2, 0.0, -y / rho, -x / rho;
}

// ∂(measurement)/∂(biases) of MeasureFromPlatform's offset biases (range,
// gain, azimuth, elevation) at a platform-frame range `range`; the
// attitude columns are left zero for the model to fill.
template <class Matrix>
void OffsetBiasJacobian(double range, Matrix* db) {
  db->setZero();
  (*db)(0, kRange) = 1.0;
  (*db)(0, kRangeGain) = range;
  (*db)(1, kAzimuth) = 1.0;
  (*db)(2, kElevation) = 1.0;
}

}  // namespace analytic_internal

struct RotationAnalytic {
  using Reference = RotationModel;
  static constexpr const char* kName = "rotation";

  // The rotation model's inverse (EnuFromMeasurementRotation):
  //   x_enu = T(a + β_att) p,  p = PlatformFromMeasurement(m, β)
  //         = eq. 6a at ((r_m - Δr)/(1 + kr), θ_m - Δθ, ε_m - Δε).
  template <class Plot>
  static Eigen::Vector3d EnuFromPlot(const Plot& g, const double* bias, const AttitudeRotation* cached,
                                     BiasJacobian* d) {
    return EnuFromPlatformPoint(PlatformFromMeasurement(g.measured, bias), g.attitude, bias, cached, d);
  }

  // The same from the platform-frame point p = PlatformFromMeasurement(m, β)
  // (the pairwise fast path computes it from kept direction cosines).
  static Eigen::Vector3d EnuFromPlatformPoint(const Eigen::Vector3d& p, const ReportedAttitude& attitude,
                                              const double* bias, const AttitudeRotation* cached, BiasJacobian* d) {
    AttitudeRotation scratch;
    return EnuFromPlatformPoint(p, PlotRotation(attitude, bias, cached, &scratch), bias, d);
  }

  // The same with the plot's platform rotation T(a + β) at β given
  // (PlotRotation), for a caller that needs it more than once per plot.
  // attitude_columns = false leaves d's attitude columns (yaw, pitch,
  // roll) unset: for a caller that reads only the offset columns (the
  // noise's propagation, EcefCovarianceFromRotationJacobian).
  static Eigen::Vector3d EnuFromPlatformPoint(const Eigen::Vector3d& p, const AttitudeRotation& rot,
                                              const double* bias, BiasJacobian* d, bool attitude_columns = true) {
    if (d != nullptr) {
      const double gain = 1.0 + bias[kRangeGain];
      const double range = p.norm();
      Eigen::Vector3d d_az, d_el;
      analytic_internal::PolarTangents(p, &d_az, &d_el);
      Eigen::Matrix<double, 3, 4> dp;
      dp.col(kRange) = -p / (range * gain);  // ∂r/∂Δr = -1/(1 + kr)
      dp.col(kRangeGain) = -p / gain;        // ∂r/∂kr = -r/(1 + kr)
      dp.col(kAzimuth) = -d_az;
      dp.col(kElevation) = -d_el;
      d->leftCols<4>().noalias() = rot.t * dp;
      if (attitude_columns)
        for (int k = 0; k < 3; ++k) d->col(kYaw + k).noalias() = rot.dt[k] * p;
    }
    return rot.t * p;
  }

  // The forward model (MeasureFromEnu): p = T(a + β_att)ᵀ x_enu,
  //   (r, θ, ε) = MeasureFromPlatform(p, β) = ((1 + kr) |p| + Δr, θ(p) + Δθ, ε(p) + Δε).
  template <class Plot>
  static Polar<double> Predict(const Plot& g, const Eigen::Vector3d& x_enu, const double* bias,
                               const AttitudeRotation* cached, Eigen::Matrix3d* dx, BiasJacobian* db) {
    AttitudeRotation scratch;
    const AttitudeRotation& rot = PlotRotation(g.attitude, bias, cached, &scratch);
    const Eigen::Vector3d p = rot.t.transpose() * x_enu;
    const Polar<double> predicted = MeasureFromPlatform(p, bias);
    if (dx != nullptr) {
      double range;
      Eigen::Matrix3d dp = analytic_internal::PolarGradient(p, &range);
      dp.row(0) *= 1.0 + bias[kRangeGain];
      dx->noalias() = dp * rot.t.transpose();
      if (db != nullptr) {
        analytic_internal::OffsetBiasJacobian(range, db);
        for (int k = 0; k < 3; ++k) db->col(kYaw + k).noalias() = dp * (rot.dt[k].transpose() * x_enu);
      }
    }
    return predicted;
  }

  // ∂²(r, θ, ε)/∂x_enu² of Predict, one matrix per coordinate: with
  // p = Tᵀ x_enu linear in x_enu, T H_c(p) Tᵀ (PolarHessians), the range's
  // times (1 + kr). The ML bias correction's curvature
  // (MlNormalEquations::ProfileScoreBias).
  template <class Plot>
  static void PredictionHessians(const Plot& g, const Eigen::Vector3d& x_enu, const double* bias,
                                 const AttitudeRotation* cached, Eigen::Matrix3d* h) {
    AttitudeRotation scratch;
    const AttitudeRotation& rot = PlotRotation(g.attitude, bias, cached, &scratch);
    analytic_internal::PolarHessians(rot.t.transpose() * x_enu, h);
    for (int c = 0; c < 3; ++c) h[c] = rot.t * h[c] * rot.t.transpose();
    h[0] *= 1.0 + bias[kRangeGain];
  }
};

// The ABCM (AbcmModelOf, plot_models.h) with the conversion linearised
// about the current estimate (AbcmAnalytic) or about zero
// (AbcmAboutZeroAnalytic). About the estimate the conversion's frame is
// F = T(a + β_att) and its Jacobian J(a + β_att) (from `cached`, the radar's
// rotation at β, for a stabilised platform) and w = 0 at β itself.
template <AbcmLinearization kKind>
struct AbcmAnalyticOf {
  using Reference = AbcmModelOf<kKind>;
  static constexpr const char* kName = "abcm";

  // The conversion at β and ∂w/∂β_att.
  static AbcmConversion<double> Conversion(const ReportedAttitude& attitude, const AbcmFrame& f, const double* bias,
                                           const AttitudeRotation* cached, Eigen::Matrix3d* dw) {
    if constexpr (kKind == AbcmLinearization::kAboutZero) {
      *dw = f.stabilized ? Eigen::Matrix3d::Identity() : f.attitude_jacobian;
      return AbcmAboutZero(f, bias);
    } else {
      AttitudeRotation scratch;
      const AttitudeRotation& rot = PlotRotation(attitude, bias, cached, &scratch);
      *dw = AttitudeBiasJacobianFrom(rot.t, rot.dt);
      return AbcmAboutEstimate(bias, rot.t, *dw);
    }
  }

  // The inverse ABCM (EnuFromMeasurementAbcmWith, eq. 6): x_enu = F p,
  //   p = eq. 6a at (r, θ_m - Δθ - Δθ_c, ε_m - Δε - Δε_c),
  // r = r_m - Δr - kr r_m about zero, (r_m - Δr) / (1 + kr) about the
  // estimate; the equivalent errors linear in w at the measured point
  // (about zero) or at p itself (about the estimate, where w = 0).
  template <class Plot>
  static Eigen::Vector3d EnuFromPlot(const Plot& g, const double* bias, const AttitudeRotation* cached,
                                     BiasJacobian* d) {
    const AbcmFrame& f = g.abcm;
    Eigen::Matrix3d dw;
    const AbcmConversion<double> c = Conversion(g.attitude, f, bias, cached, &dw);
    const Eigen::Vector3d x_enu = EnuFromMeasurementAbcmWith(g.measured, bias, f, c, kKind);
    if (d != nullptr) {
      const Eigen::Vector3d p = c.identity ? x_enu : Eigen::Vector3d(c.enu_from_frame.transpose() * x_enu);
      constexpr bool kZero = kKind == AbcmLinearization::kAboutZero;
      Eigen::Matrix<double, 2, 6> de;
      analytic_internal::AbcmEquivalentErrorGradients(kZero ? f.x_measured : p, c.w, &de);
      const Eigen::Matrix<double, 2, 3> dc = de.rightCols<3>() * dw;
      Eigen::Vector3d d_az, d_el;
      analytic_internal::PolarTangents(p, &d_az, &d_el);
      const Eigen::Vector3d unit = p / p.norm();
      const double gain = 1.0 + bias[kRangeGain];
      BiasJacobian dp;
      dp.col(kRange) = kZero ? Eigen::Vector3d(-unit) : Eigen::Vector3d(-unit / gain);
      dp.col(kRangeGain) = kZero ? Eigen::Vector3d(-f.range_measured * unit) : Eigen::Vector3d(-p / gain);
      dp.col(kAzimuth) = -d_az;
      dp.col(kElevation) = -d_el;
      for (int k = 0; k < 3; ++k) dp.col(kYaw + k) = -d_az * dc(0, k) - d_el * dc(1, k);
      if (c.identity) {
        *d = dp;
      } else {
        d->noalias() = c.enu_from_frame * dp;
      }
    }
    return x_enu;
  }

  // The forward ABCM at the target (MeasureFromEnuAbcmAtTargetWith, eqs.
  // 3-5): p = Fᵀ x_enu, (r, θ, ε) = ((1 + kr) |p| + Δr, θ(p) + Δθ + Δθ_c(p),
  // ε(p) + Δε + Δε_c(p)).
  template <class Plot>
  static Polar<double> Predict(const Plot& g, const Eigen::Vector3d& x_enu, const double* bias,
                               const AttitudeRotation* cached, Eigen::Matrix3d* dx, BiasJacobian* db) {
    const AbcmFrame& f = g.abcm;
    Eigen::Matrix3d dw;
    const AbcmConversion<double> c = Conversion(g.attitude, f, bias, cached, &dw);
    const Polar<double> predicted = MeasureFromEnuAbcmAtTargetWith(x_enu, bias, c);
    if (dx != nullptr) {
      const Eigen::Vector3d p = c.identity ? x_enu : Eigen::Vector3d(c.enu_from_frame.transpose() * x_enu);
      double range;
      Eigen::Matrix3d dp = analytic_internal::PolarGradient(p, &range);
      Eigen::Matrix<double, 2, 6> de;
      analytic_internal::AbcmEquivalentErrorGradients(p, c.w, &de);
      dp.row(0) *= 1.0 + bias[kRangeGain];
      dp.bottomRows<2>() += de.leftCols<3>();
      if (c.identity) {
        *dx = dp;
      } else {
        dx->noalias() = dp * c.enu_from_frame.transpose();
      }
      if (db != nullptr) {
        analytic_internal::OffsetBiasJacobian(range, db);
        db->block<2, 3>(1, kYaw) = de.rightCols<3>() * dw;
      }
    }
    return predicted;
  }
};

using AbcmAnalytic = AbcmAnalyticOf<AbcmLinearization::kAboutEstimate>;
using AbcmAboutZeroAnalytic = AbcmAnalyticOf<AbcmLinearization::kAboutZero>;

// PlotEcefCovariance (residuals/pairwise_residual.h: the plot's noise
// through the rotation model's inverse) with the analytic Jacobian: the
// inverse depends on the measurement only through r_m - Δr, θ_m - Δθ,
// ε_m - Δε, so ∂x/∂(r_m, θ_m, ε_m) = -(∂x/∂Δr, ∂x/∂Δθ, ∂x/∂Δε), columns of
// RotationAnalytic's bias Jacobian (with `cached` T_p2ENU as there). Equal
// to the automatic differentiation to rounding
// (tests/residuals/analytic_models_test.cc); the fast path's set-up weights
// 10^6 pairs with it (the Jet version was 80% of that set-up).
//
// EcefCovarianceFromRotationJacobian: the same from d = RotationAnalytic's
// bias Jacobian at the plot (when the caller has it already).
// With the plot's T(L, λ) and sigmas (σr, σθ, σε) given (the pairwise fast
// path keeps them in its own records).
inline Eigen::Matrix3d EcefCovarianceFromRotationJacobian(const Eigen::Matrix3d& ecef_from_enu, const double* sigma,
                                                          const BiasJacobian& d) {
  Eigen::Matrix3d jac;
  jac.col(0) = -d.col(kRange);
  jac.col(1) = -d.col(kAzimuth);
  jac.col(2) = -d.col(kElevation);
  const Eigen::Matrix3d j_ecef = ecef_from_enu * jac;
  const Eigen::Vector3d var(sigma[0] * sigma[0], sigma[1] * sigma[1], sigma[2] * sigma[2]);
  return j_ecef * var.asDiagonal() * j_ecef.transpose();
}

inline Eigen::Matrix3d EcefCovarianceFromRotationJacobian(const PlotGeometry& g, const BiasJacobian& d) {
  return EcefCovarianceFromRotationJacobian(g.ecef_from_enu, g.sigma, d);
}

inline Eigen::Matrix3d PlotEcefCovarianceAnalytic(const PlotGeometry& g, const double* bias,
                                                  const AttitudeRotation* cached) {
  BiasJacobian d;
  RotationAnalytic::EnuFromPlot(g, bias, cached, &d);
  return EcefCovarianceFromRotationJacobian(g, d);
}

}  // namespace radreg

#endif  // RADREG_RESIDUALS_ANALYTIC_MODELS_H_
