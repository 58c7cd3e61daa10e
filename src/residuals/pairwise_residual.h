// Pairwise registration residual (the paper's registration equation,
// SPEC §3, eqs. 9-10 and 15): two simultaneous plots of one target by
// radars a and b must imply the same ECEF position,
//
//   d = X_as + T_a x_a(β_a) - X_bs - T_b x_b(β_b),     e = W d,
//
// with x(β) the Model's inverse (measured -> radar ENU) and W = L^-1 for
// the Cholesky factor L Lᵀ = C_a + C_b of the covariance of d, propagated
// from both radars' (σr, σθ, σε) at the measured geometry (PlotEcefCovariance,
// computed once at set-up: the weights do not move with the biases).
// Parameters: β_a, β_b (7 each, model/bias.h).
//
// PairwiseGroupResidual generalises it to N >= 3 radars seeing the target
// at the same instant: the N-1 differences of every radar against the first
// are stacked and whitened jointly (they share the first radar's noise).
#ifndef RADREG_RESIDUALS_PAIRWISE_RESIDUAL_H_
#define RADREG_RESIDUALS_PAIRWISE_RESIDUAL_H_

#include <vector>

#include <ceres/autodiff_cost_function.h>
#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/jet.h>
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "data/plot_geometry.h"
#include "residuals/plot_models.h"

namespace radreg {

// Covariance (m², ECEF) of the position a plot implies, from its
// measurement noise, by automatic differentiation of the rotation model's
// inverse with respect to the measurement at biases `bias`.
inline Eigen::Matrix3d PlotEcefCovariance(const PlotGeometry& g, const double* bias) {
  using J = ceres::Jet<double, 3>;
  const Polar<J> m{J(g.measured.range, 0), J(g.measured.azimuth, 1), J(g.measured.elevation, 2)};
  J b[kNumBiases];
  for (int i = 0; i < kNumBiases; ++i) b[i] = J(bias[i]);
  const Vec3<J> x = EnuFromMeasurementRotation(m, b, g.attitude);
  Eigen::Matrix3d jac;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) jac(r, c) = x[r].v[c];
  const Eigen::Vector3d var(g.sigma[0] * g.sigma[0], g.sigma[1] * g.sigma[1], g.sigma[2] * g.sigma[2]);
  const Eigen::Matrix3d j_ecef = g.ecef_from_enu * jac;
  return j_ecef * var.asDiagonal() * j_ecef.transpose();
}

// W = L^-1 with L Lᵀ = covariance.
inline Eigen::MatrixXd WhiteningFromCovariance(const Eigen::MatrixXd& covariance) {
  const Eigen::LLT<Eigen::MatrixXd> llt(covariance);
  return llt.matrixL().solve(Eigen::MatrixXd::Identity(covariance.rows(), covariance.cols()));
}

template <class Model>
class PairwiseResidual {
 public:
  PairwiseResidual(const PlotGeometry& a, const PlotGeometry& b, const Eigen::Matrix3d& whitening)
      : a_(a), b_(b), whitening_(whitening) {}

  template <typename T>
  bool operator()(const T* bias_a, const T* bias_b, T* residual) const {
    const Vec3<T> d = PlotEcefRelative<Model>(a_, bias_a, b_.radar_ecef) -
                      PlotEcefRelative<Model>(b_, bias_b, b_.radar_ecef);
    Eigen::Map<Vec3<T>> out(residual);
    out = whitening_.cast<T>() * d;
    return true;
  }

  static ceres::CostFunction* Create(const PlotGeometry& a, const PlotGeometry& b,
                                     const Eigen::Matrix3d& whitening) {
    return new ceres::AutoDiffCostFunction<PairwiseResidual, 3, kNumBiases, kNumBiases>(
        new PairwiseResidual(a, b, whitening));
  }

 private:
  const PlotGeometry a_, b_;
  const Eigen::Matrix3d whitening_;
};

template <class Model>
class PairwiseGroupResidual {
 public:
  // members[0] is the reference radar's plot; whitening is 3(N-1) square.
  PairwiseGroupResidual(std::vector<PlotGeometry> members, Eigen::MatrixXd whitening)
      : members_(std::move(members)), whitening_(std::move(whitening)) {}

  template <typename T>
  bool operator()(T const* const* bias, T* residual) const {
    const int n = static_cast<int>(members_.size());
    const Eigen::Vector3d& origin = members_[0].radar_ecef;
    const Vec3<T> ref = PlotEcefRelative<Model>(members_[0], bias[0], origin);
    Eigen::Matrix<T, Eigen::Dynamic, 1> d(3 * (n - 1));
    for (int k = 1; k < n; ++k) {
      d.template segment<3>(3 * (k - 1)) = PlotEcefRelative<Model>(members_[k], bias[k], origin) - ref;
    }
    Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, 1>> out(residual, 3 * (n - 1));
    out = whitening_.cast<T>() * d;
    return true;
  }

  static ceres::CostFunction* Create(std::vector<PlotGeometry> members, Eigen::MatrixXd whitening) {
    const int n = static_cast<int>(members.size());
    auto* f = new ceres::DynamicAutoDiffCostFunction<PairwiseGroupResidual, 8>(
        new PairwiseGroupResidual(std::move(members), std::move(whitening)));
    for (int k = 0; k < n; ++k) f->AddParameterBlock(kNumBiases);
    f->SetNumResiduals(3 * (n - 1));
    return f;
  }

 private:
  const std::vector<PlotGeometry> members_;
  const Eigen::MatrixXd whitening_;
};

}  // namespace radreg

#endif  // RADREG_RESIDUALS_PAIRWISE_RESIDUAL_H_
