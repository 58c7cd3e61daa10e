// Maximum-likelihood residual of one plot (any number of radars/targets).
//
//   e = [ (r_m - r̂) / σr,  Δθ / σθ,  Δε / σε ],
//   (Δθ, Δε) = DirectionResidual((θ_m, ε_m), (θ̂, ε̂)) (model/direction.h)
//   (r̂, θ̂, ε̂) = Model::Predict(T(L, λ)^T (X_target - X_s), β)
//
// Parameters: the radar's bias block β (7, model/bias.h) and the target
// position block (InstantPosition, 3: ECEF offset from an anchor, m).
// (Δθ, Δε) is (wrap(θ_m - θ̂), ε_m - ε̂) except across the zenith fold,
// where it compares the same line of sight. Whitening by the radar's
// σ happens inside (as Ceres' robot_pose_mle does). The target blocks go in
// Ceres' first elimination group so a Schur solver eliminates them.
#ifndef RADREG_RESIDUALS_ML_RESIDUAL_H_
#define RADREG_RESIDUALS_ML_RESIDUAL_H_

#include <ceres/autodiff_cost_function.h>

#include "data/plot_geometry.h"
#include "model/angles.h"
#include "model/direction.h"
#include "residuals/plot_models.h"
#include "residuals/target_position.h"

namespace radreg {

// e from the prediction (shared with the analytic functor,
// ml_residual_analytic.h, and batch/reduced/ml_normal_equations.h); Plot has
// PlotGeometry's measured and sigma.
template <typename T, class Plot>
void MlWhitenedResidual(const Plot& g, const Polar<T>& predicted, T* residual) {
  residual[0] = (T(g.measured.range) - predicted.range) / g.sigma[0];
  T d_azimuth, d_elevation;
  DirectionResidual(T(g.measured.azimuth), T(g.measured.elevation), predicted.azimuth, predicted.elevation,
                    &d_azimuth, &d_elevation);
  residual[1] = d_azimuth / g.sigma[1];
  residual[2] = d_elevation / g.sigma[2];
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
