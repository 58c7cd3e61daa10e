// The maximum-likelihood residual of one plot (ml_residual.h) with a
// hand-derived Jacobian: the fast path's functor.
//
//   e = [ (r_m - r̂) / σr,  wrap(θ_m - θ̂) / σθ,  (ε_m - ε̂) / σε ]
//   (r̂, θ̂, ε̂) = Model::Predict(T(L, λ)ᵀ (X_anchor - X_s + t), β)
//
// Model is RotationAnalytic or AbcmAnalytic (residuals/analytic_models.h).
// Parameters: β (7, model/bias.h) and the target block t (3, ECEF offset
// from the anchor, m), as MlResidual. Per-plot constants are read from the
// plot's PlotGeometry, which the caller's CalibrationData holds for the
// functor's lifetime (no copy), plus X_anchor - X_s; T_p2ENU and its
// derivatives come from `cached` (the radar's rotation, refreshed once per
// evaluation point by BatchProblem's EvaluationCallback) when current.
//
//   ∂e/∂β = -diag(1/σ) ∂(r̂, θ̂, ε̂)/∂β,   ∂e/∂t = -diag(1/σ) ∂(r̂, θ̂, ε̂)/∂x_enu T(L, λ)ᵀ
//
// Checked against MlResidual's automatic derivatives in
// tests/residuals/analytic_models_test.cc.
#ifndef RADREG_RESIDUALS_ML_RESIDUAL_ANALYTIC_H_
#define RADREG_RESIDUALS_ML_RESIDUAL_ANALYTIC_H_

#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

#include "data/plot_geometry.h"
#include "residuals/analytic_models.h"
#include "residuals/attitude_rotation.h"
#include "residuals/ml_residual.h"
#include "residuals/target_position.h"

namespace radreg {

template <class Model>
class MlAnalyticResidual final
    : public ceres::SizedCostFunction<3, kNumBiases, InstantPosition::kBlockSize> {
 public:
  // g must outlive the functor; cached may be null.
  MlAnalyticResidual(const PlotGeometry& g, const InstantPosition& position, const AttitudeRotation* cached)
      : g_(&g), cached_(cached), anchor_from_radar_(position.anchor_ecef - g.radar_ecef) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const PlotGeometry& g = *g_;
    const double* bias = parameters[0];
    const double* target = parameters[1];
    const Eigen::Vector3d d_ecef = anchor_from_radar_ + Eigen::Vector3d(target[0], target[1], target[2]);
    const Eigen::Vector3d x_enu = g.ecef_from_enu.transpose() * d_ecef;
    const bool derivatives = jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr);
    Eigen::Matrix3d dx;
    BiasJacobian db;
    const Polar<double> predicted =
        Model::Predict(g, x_enu, bias, cached_, derivatives ? &dx : nullptr, derivatives ? &db : nullptr);
    MlWhitenedResidual(g, predicted, residuals);
    if (!derivatives) return true;
    if (jacobians[0] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 3, kNumBiases, Eigen::RowMajor>> j(jacobians[0]);
      for (int r = 0; r < 3; ++r) j.row(r) = -db.row(r) / g.sigma[r];
    }
    if (jacobians[1] != nullptr) {
      Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> j(jacobians[1]);
      const Eigen::Matrix3d dt = dx * g.ecef_from_enu.transpose();
      for (int r = 0; r < 3; ++r) j.row(r) = -dt.row(r) / g.sigma[r];
    }
    return true;
  }

 private:
  const PlotGeometry* g_;
  const AttitudeRotation* cached_;
  const Eigen::Vector3d anchor_from_radar_;  // X_anchor - X_s (m, ECEF)
};

}  // namespace radreg

#endif  // RADREG_RESIDUALS_ML_RESIDUAL_ANALYTIC_H_
