// The trajectory formulation of the ML calibrator (SPEC §6): radars that do
// not scan together, clock offsets, reference targets.
//
// Parameters: per radar its bias block (7) and its clock offset Δt (1 s,
// held unless the sensors file frees it); per target one trajectory block
// (residuals/trajectory.h: [p0, v0, w_0 .. w_{N-1}], fusion-centre ENU,
// white acceleration constant on the intervals of one grid of period T).
// Residuals:
//   - every plot of a target that has plots at two or more distinct times:
//     TrajectoryPlotCost (its radar's pose at τ = time_s - Δt from the
//     radar's own track in the log, the target at τ from its trajectory);
//   - per target its motion prior w_k / σ (σ from the sensors file's
//     "targets", per target id, else "default", else
//     kDefaultTrajectoryAccelNoiseMps2 on each axis; an axis with σ = 0 is
//     held at w = 0 by a SubsetManifold);
//   - every reference report of such a target: ReferenceResidual;
//   - the bias priors (ceres::NormalPrior, as in BatchProblem) and a
//     NormalPrior on each estimated Δt that has a prior std.
// The trajectory blocks are an independent set (no residual touches two),
// eliminated by DENSE_SCHUR; or, the fast path (fast_path()), every plot,
// motion-prior and reference residual is one TrajectoryNormalEquations
// over the bias and clock-offset blocks, which solves the trajectories
// inside each evaluation. Either way Gauss-Newton polish steps
// (PolishMinimum) follow Levenberg-Marquardt on the fast path.
//
// Grid: T = TrajectoryOptions::interval_s (0: the smallest radar scan
// interval of the log); intervals [kT, (k+1)T) of the log's time axis,
// k from floor((t_min - m)/T) to ceil((t_max + m)/T) - 1, where t_min, t_max
// are the first and last stamps and m covers the clock offsets (the largest
// |prior mean| plus 3 prior std, or 1 s without a std, when Δt is estimated).
// With T the simulator's scan interval this is the simulator's own grid and
// the model is exact.
//
// The common clock offset: with no reference report and every radar's Δt
// free, shifting every Δt by the same δ only moves the targets along their
// trajectories in time — exactly so for targets at constant velocity.
// With manoeuvring targets the exact model still "sees" δ, through the
// phase of the acceleration grid (its information is a product of δ with
// the targets' unknown acceleration jumps: the Cramér-Rao bound at the
// true trajectories, 0.39 s on chen2012_async, is not attainable; the
// profile likelihood's curvature gives ~0.6 s and estimates scatter by the
// prior's 0.7 s), and through the radars' platform-velocity differences.
// Neither is information about real targets, so unless
// TrajectoryOptions::estimate_common_offset the solve holds the offsets'
// mean at c0 (the mean of their prior means, or of their starts where one
// has no prior) by a stiff gauge residual (mean - c0) / 1 ms, and
// Information() takes the data's information off that direction:
// data := Pᵀ data P, P = I - u wᵀ (u the common shift of every Δt, w the
// mean of the Δt), so along it the posterior is the prior alone (or
// undetermined, without priors) and the observability report names it.
//
// Information (Information()): the Gauss-Newton information of the biases
// and clock offsets with every trajectory eliminated by its Schur
// complement. The motion prior and the reference residuals belong to the
// target model and are in both the data and the posterior information;
// `prior` holds the bias and clock-offset priors only. Rows/columns: bias b
// of radar r at 7r + b, Δt of radar r at 7R + r (parameter_space.h).
#ifndef RADREG_BATCH_TRAJECTORY_PROBLEM_H_
#define RADREG_BATCH_TRAJECTORY_PROBLEM_H_

#include <array>
#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>

#include "batch/batch_problem.h"
#include "batch/information.h"
#include "data/plot_geometry.h"
#include "batch/problem_blocks.h"
#include "batch/reduced/trajectory_normal_equations.h"
#include "data/sensors.h"
#include "residuals/trajectory.h"
#include "residuals/trajectory_residual.h"

namespace radreg {

// The default T for a log: per radar the median spacing of its distinct
// stamps (spacings above 1 ms), the smallest over the radars; 0 if no radar
// has two stamps.
double DefaultTrajectoryInterval(const CalibrationData& data);

class TrajectoryProblem {
 public:
  // start: biases per radar (internal units); start_time_offsets: Δt per
  // radar (s; empty: the prior means). Fixed biases and held Δt are set to
  // their prior means regardless. InputError for --loss (not supported),
  // a non-positive interval, or a reference report of an unknown target.
  TrajectoryProblem(const CalibrationData& data, const Sensors& sensors, const BatchOptions& options,
                    const std::vector<BiasVector>& start, const std::vector<double>& start_time_offsets);

  ceres::Solver::Summary Solve();
  BiasInformation Information() const;

  const std::vector<BiasVector>& biases() const { return biases_; }
  const std::vector<double>& time_offsets() const { return time_offsets_; }
  const std::vector<std::array<bool, kNumBiases>>& fixed() const { return fixed_; }
  const std::vector<bool>& time_offset_free() const { return time_offset_free_; }
  const WhiteAccelerationGrid& grid() const { return grid_; }
  const TrajectoryFrame& frame() const { return frame_; }
  const Geodetic& frame_origin() const { return frame_origin_; }

  int plots_used() const { return plots_used_; }
  int targets_used() const { return static_cast<int>(targets_.size()); }
  int targets_multi_radar() const { return targets_multi_radar_; }
  int targets_skipped() const { return targets_skipped_; }
  int references_used() const { return references_used_; }
  // Reference reports (SPEC §6) farther in time from every plot of their
  // target than the clock-offset margin plus one grid interval: there the
  // trajectory is the motion model's extrapolation alone, and a report
  // says more of the reference file's clock than of the target. Excluded
  // and counted; with none left, the file is refused (InputError).
  int references_excluded() const { return references_excluded_; }
  int plots_excluded_abcm() const { return plots_excluded_abcm_; }

  // Target `target` (index into data().target_ids) at true time t (ECEF, m);
  // false if it has no trajectory.
  bool TargetEcef(int target, double t, Eigen::Vector3d* ecef) const;

  ceres::Problem& problem() { return *problem_; }
  // True when the trajectories are eliminated inside one cost function
  // (batch/reduced/trajectory_normal_equations.h: the default); false for the joint
  // problem Ceres' Schur solver eliminates (BatchOptions::reference_autodiff).
  // Both have the same minimum and information.
  bool fast_path() const { return fast_ != nullptr; }
  // True when the offsets' mean is held (see above).
  bool common_offset_held() const { return common_offset_held_; }
  const PolishSummary& polish() const { return polish_; }

  // Sets the trajectory of targets()[i]: position and velocity at the
  // grid's origin (fusion-centre ENU, m and m/s) and w_k for k = 0 ..
  // grid().intervals() - 1 (m/s², missing entries 0). For the bound at the
  // true trajectories (EvaluateTrajectoryModel, batch/calibrate.h).
  void SetTrajectory(int i, const Eigen::Vector3d& position_at_origin_enu, const Eigen::Vector3d& velocity_enu,
                     const std::vector<Eigen::Vector3d>& accelerations);

  struct TargetModel {
    int target = -1;
    Eigen::Vector3d anchor_enu = Eigen::Vector3d::Zero();
    Eigen::Vector3d sigma = Eigen::Vector3d::Zero();
    double* block = nullptr;  // grid().block_size() entries, in trajectory_storage_
    std::vector<int> free_columns;                 // tangent columns of the block
    std::vector<ceres::ResidualBlockId> residuals;  // every block touching it
  };
  const std::vector<TargetModel>& targets() const { return targets_; }
  const RadarTrack& track(int radar) const { return tracks_[radar]; }

 private:
  // The fast path's parameter blocks: per radar with plots its biases, then
  // its clock offset (TrajectoryNormalEquations' slots).
  std::vector<double*> FastPathBlocks() const;
  // Fills references_ and references_excluded_ (see references_excluded()).
  void SelectReferences(const CalibrationData& data, const std::vector<ReferencePoint>& given, double reach_s);

  const CalibrationData& data_;
  const BatchOptions options_;
  std::unique_ptr<ceres::Problem> problem_;
  WhiteAccelerationGrid grid_;
  TrajectoryFrame frame_;
  Geodetic frame_origin_;
  std::vector<RadarTrack> tracks_;
  std::vector<BiasVector> biases_;
  std::vector<double> time_offsets_;
  std::vector<std::array<bool, kNumBiases>> fixed_;
  std::vector<bool> time_offset_free_;
  std::vector<TargetModel> targets_;  // reserved up front: Ceres holds pointers
  std::vector<double> trajectory_storage_;  // every target's block, in target order
  std::vector<ceres::ResidualBlockId> prior_blocks_;
  TrajectoryNormalEquations* fast_ = nullptr;  // owned by problem_
  bool common_offset_held_ = false;
  PolishSummary polish_;
  std::unordered_map<const double*, int> column_of_block_;  // bias / Δt block -> first column

  int plots_used_ = 0;
  int targets_multi_radar_ = 0;
  int targets_skipped_ = 0;
  int references_used_ = 0;
  int references_excluded_ = 0;
  std::vector<ReferencePoint> references_;  // the reports used (SelectReferences)
  int plots_excluded_abcm_ = 0;
};

}  // namespace radreg

#endif  // RADREG_BATCH_TRAJECTORY_PROBLEM_H_
