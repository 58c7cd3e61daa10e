// The pairwise registration residuals of pairwise_residual.h with
// hand-derived Jacobians (residuals/analytic_models.h), for the fast path
// when a robust loss needs one residual block per pair (without a loss the
// fast path aggregates every pair into batch/reduced/pairwise_normal_equations.h).
//
//   d = X_as + T_a x_a(β_a) - X_bs - T_b x_b(β_b),   e = W d
//   ∂e/∂β_a = W T_a ∂x_a/∂β_a,   ∂e/∂β_b = -W T_b ∂x_b/∂β_b
//
// (T_a = T(L, λ) of radar a's plot.) For N >= 3 radars the N-1
// differences against the first radar, d_k = X_k - X_0, are whitened
// jointly: ∂e/∂β_k = W_k T_k ∂x_k/∂β_k (W_k: columns 3(k-1)..3k-1 of W),
// ∂e/∂β_0 = -(Σ_k W_k) T_0 ∂x_0/∂β_0.
//
// The plots are held by pointer (the CalibrationData outlives the
// functors); `cached` rotations as in ml_residual_analytic.h. Checked
// against the auto-differentiated functors in
// tests/residuals/analytic_models_test.cc.
#ifndef RADREG_RESIDUALS_PAIRWISE_RESIDUAL_ANALYTIC_H_
#define RADREG_RESIDUALS_PAIRWISE_RESIDUAL_ANALYTIC_H_

#include <vector>

#include <ceres/cost_function.h>
#include <ceres/sized_cost_function.h>
#include <Eigen/Core>

#include "data/plot_geometry.h"
#include "residuals/analytic_models.h"
#include "residuals/attitude_rotation.h"

namespace radreg {

// X_s - origin + T(L, λ) x_enu (eq. 7; plot_models.h's PlotEcefRelative
// for a given x_enu).
inline Eigen::Vector3d EcefRelativeFromEnu(const PlotGeometry& g, const Eigen::Vector3d& x_enu,
                                           const Eigen::Vector3d& origin_ecef) {
  return (g.radar_ecef - origin_ecef) + g.ecef_from_enu * x_enu;
}

template <class Model>
class PairwiseAnalyticResidual final : public ceres::SizedCostFunction<3, kNumBiases, kNumBiases> {
 public:
  PairwiseAnalyticResidual(const PlotGeometry& a, const PlotGeometry& b, const Eigen::Matrix3d& whitening,
                           const AttitudeRotation* cached_a, const AttitudeRotation* cached_b)
      : a_(&a), b_(&b), cached_a_(cached_a), cached_b_(cached_b), whitening_(whitening) {}

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const bool derivatives = jacobians != nullptr && (jacobians[0] != nullptr || jacobians[1] != nullptr);
    BiasJacobian ja, jb;
    const Eigen::Vector3d xa = Model::EnuFromPlot(*a_, parameters[0], cached_a_, derivatives ? &ja : nullptr);
    const Eigen::Vector3d xb = Model::EnuFromPlot(*b_, parameters[1], cached_b_, derivatives ? &jb : nullptr);
    const Eigen::Vector3d& origin = b_->radar_ecef;
    const Eigen::Vector3d d = EcefRelativeFromEnu(*a_, xa, origin) - EcefRelativeFromEnu(*b_, xb, origin);
    Eigen::Map<Eigen::Vector3d> e(residuals);
    e = whitening_ * d;
    if (!derivatives) return true;
    using Out = Eigen::Map<Eigen::Matrix<double, 3, kNumBiases, Eigen::RowMajor>>;
    if (jacobians[0] != nullptr) {
      Out out(jacobians[0]);
      out = whitening_ * (a_->ecef_from_enu * ja);
    }
    if (jacobians[1] != nullptr) {
      Out out(jacobians[1]);
      out = -(whitening_ * (b_->ecef_from_enu * jb));
    }
    return true;
  }

 private:
  const PlotGeometry* a_;
  const PlotGeometry* b_;
  const AttitudeRotation* cached_a_;
  const AttitudeRotation* cached_b_;
  const Eigen::Matrix3d whitening_;
};

template <class Model>
class PairwiseGroupAnalyticResidual final : public ceres::CostFunction {
 public:
  // members[0] is the reference radar's plot; whitening is 3(N-1) square;
  // cached[k] is members[k]'s radar rotation (or null).
  PairwiseGroupAnalyticResidual(std::vector<const PlotGeometry*> members, Eigen::MatrixXd whitening,
                                std::vector<const AttitudeRotation*> cached)
      : members_(std::move(members)), cached_(std::move(cached)), whitening_(std::move(whitening)) {
    const int n = static_cast<int>(members_.size());
    set_num_residuals(3 * (n - 1));
    for (int k = 0; k < n; ++k) mutable_parameter_block_sizes()->push_back(kNumBiases);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int n = static_cast<int>(members_.size());
    const int m = 3 * (n - 1);
    const Eigen::Vector3d& origin = members_[0]->radar_ecef;
    bool derivatives = false;
    if (jacobians != nullptr)
      for (int k = 0; k < n; ++k) derivatives |= jacobians[k] != nullptr;
    std::vector<BiasJacobian> j(n);
    std::vector<Eigen::Vector3d> x(n);
    for (int k = 0; k < n; ++k)
      x[k] = Model::EnuFromPlot(*members_[k], parameters[k], cached_[k], derivatives ? &j[k] : nullptr);
    const Eigen::Vector3d ref = EcefRelativeFromEnu(*members_[0], x[0], origin);
    Eigen::VectorXd d(m);
    for (int k = 1; k < n; ++k) d.segment<3>(3 * (k - 1)) = EcefRelativeFromEnu(*members_[k], x[k], origin) - ref;
    Eigen::Map<Eigen::VectorXd> e(residuals, m);
    e = whitening_ * d;
    if (!derivatives) return true;
    using Out = Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, kNumBiases, Eigen::RowMajor>>;
    Eigen::MatrixXd w_sum = Eigen::MatrixXd::Zero(m, 3);
    for (int k = 1; k < n; ++k) {
      const Eigen::MatrixXd wk = whitening_.middleCols(3 * (k - 1), 3);
      w_sum += wk;
      if (jacobians[k] != nullptr) {
        Out out(jacobians[k], m, kNumBiases);
        out = wk * (members_[k]->ecef_from_enu * j[k]);
      }
    }
    if (jacobians[0] != nullptr) {
      Out out(jacobians[0], m, kNumBiases);
      out = -(w_sum * (members_[0]->ecef_from_enu * j[0]));
    }
    return true;
  }

 private:
  const std::vector<const PlotGeometry*> members_;
  const std::vector<const AttitudeRotation*> cached_;
  const Eigen::MatrixXd whitening_;
};

}  // namespace radreg

#endif  // RADREG_RESIDUALS_PAIRWISE_RESIDUAL_ANALYTIC_H_
