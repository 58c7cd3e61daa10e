// Maximum-likelihood residual of one plot (any number of radars/targets).
//
//   e = [ (r_m - r̂) / σr,  wrap(θ_m - θ̂) / σθ,  (ε_m - ε̂) / σε ]
//   (r̂, θ̂, ε̂) = Model::Predict(T(L, λ)^T (X_target - X_s), β)
//
// Parameters: the radar's bias block β (7, model/bias.h) and the target
// position block (InstantPosition, 3: ECEF offset from an anchor, m).
// The azimuth difference is wrapped to (-π, π]. Whitening by the radar's
// σ happens inside (as Ceres' robot_pose_mle does). The target blocks go in
// Ceres' first elimination group so a Schur solver eliminates them.
#ifndef RADREG_RESIDUALS_ML_RESIDUAL_H_
#define RADREG_RESIDUALS_ML_RESIDUAL_H_

#include <ceres/autodiff_cost_function.h>

#include "batch/plot_geometry.h"
#include "model/angles.h"
#include "residuals/plot_models.h"
#include "residuals/target_position.h"

namespace radreg {

// e from the prediction (shared with the analytic functor,
// ml_residual_analytic.h, and batch/ml_normal_equations.h); Plot has
// PlotGeometry's measured and sigma.
template <typename T, class Plot>
void MlWhitenedResidual(const Plot& g, const Polar<T>& predicted, T* residual) {
  residual[0] = (T(g.measured.range) - predicted.range) / g.sigma[0];
  residual[1] = WrapPi(T(g.measured.azimuth) - predicted.azimuth) / g.sigma[1];
  residual[2] = (T(g.measured.elevation) - predicted.elevation) / g.sigma[2];
}

template <class Model, class Position = InstantPosition>
class MlResidual {
 public:
  MlResidual(const PlotGeometry& g, const Position& position) : g_(g), position_(position) {}

  template <typename T>
  bool operator()(const T* bias, const T* target, T* residual) const {
    // Target minus radar in ECEF, then into the radar's ENU frame.
    const Vec3<T> d_ecef = position_.EcefRelative(target, g_.radar_ecef);
    const Vec3<T> x_enu = g_.ecef_from_enu.transpose().template cast<T>() * d_ecef;
    MlWhitenedResidual(g_, Model::Predict(g_, x_enu, bias), residual);
    return true;
  }

  static ceres::CostFunction* Create(const PlotGeometry& g, const Position& position) {
    return new ceres::AutoDiffCostFunction<MlResidual, 3, kNumBiases, Position::kBlockSize>(
        new MlResidual(g, position));
  }

 private:
  const PlotGeometry g_;
  const Position position_;
};

}  // namespace radreg

#endif  // RADREG_RESIDUALS_ML_RESIDUAL_H_
