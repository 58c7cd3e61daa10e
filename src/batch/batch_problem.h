// One Ceres problem holding every scan: the bias block of each radar, the
// target position blocks (ML formulation), the data residuals of
// residuals/ and a Gaussian prior residual per radar.
//
//   ML:        one MlResidual per plot of every (target, instant) group seen
//              by at least two radars; a group seen by one radar only adds
//              no information about the biases (its 3 residuals fit its 3
//              position unknowns exactly) and is counted, not added.
//   pairwise:  one PairwiseResidual per group of two plots, one
//              PairwiseGroupResidual per group of three or more.
//   prior:     ceres::NormalPrior per radar, A = diag(1/σ) over the biases
//              that have a prior std (0 elsewhere), b = the prior mean.
//   fixed:     biases held at the prior mean (0 without one) through
//              ceres::SubsetManifold (the whole block constant if all are).
//
// Solver: Levenberg-Marquardt; DENSE_SCHUR with the target blocks in the
// first elimination group (ML), DENSE_NORMAL_CHOLESKY (pairwise). The
// rank-deficient case (no prior: azimuth against yaw) converges under
// LM's damping; what it leaves undetermined is reported, not hidden.
#ifndef RADREG_BATCH_BATCH_PROBLEM_H_
#define RADREG_BATCH_BATCH_PROBLEM_H_

#include <memory>
#include <string>
#include <unordered_map>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>
#include <Eigen/Core>

#include "batch/plot_geometry.h"
#include "batch/trajectory_options.h"
#include "data/sensors.h"
#include "model/bias.h"
#include "residuals/target_position.h"

namespace radreg {

// kTrajectory: ML with each target's trajectory in time (batch/trajectory_problem.h).
enum class Formulation { kMl, kPairwise, kTrajectory };
enum class ModelKind { kRotation, kAbcm };
enum class LossKind { kNone, kHuber, kCauchy };

const char* FormulationName(Formulation f);
const char* ModelName(ModelKind m);
Formulation ParseFormulation(const std::string& s);  // throws UsageError-free InputError
ModelKind ParseModel(const std::string& s);
const char* LossName(LossKind l);
LossKind ParseLoss(const std::string& s);

// Elevation above which the ABCM is not used: its equivalent errors grow as
// tan ε (eqs. 4-5, 1/(x² + y²)) and its neglected second-order terms as
// tan² ε, so near the zenith the first-order model fails. Such plots are
// excluded from an ABCM calibration and counted (the rotation model, exact,
// keeps them).
inline constexpr double kDefaultAbcmMaxElevationDeg = 80.0;

struct BatchOptions {
  Formulation formulation = Formulation::kMl;
  ModelKind model = ModelKind::kRotation;
  int max_iterations = 500;
  int threads = 2;
  // Relative tolerances of Ceres' stopping rules (function, gradient,
  // parameter); tight so that noise-free data are recovered to ~1e-9.
  double tolerance = 1e-14;
  // Robust loss on each data residual block (a plot in ML, a pair or group
  // in pairwise), in whitened units: ceres::HuberLoss / CauchyLoss with
  // this scale; the prior residuals are never robustified.
  LossKind loss = LossKind::kNone;
  double loss_scale = 3.0;
  double abcm_max_elevation_deg = kDefaultAbcmMaxElevationDeg;
  TrajectoryOptions trajectory;  // Formulation::kTrajectory only
};

class BatchProblem {
 public:
  // start: the biases to start from, one block per radar of `data`
  // (internal units); fixed biases are set to the prior mean regardless.
  BatchProblem(const CalibrationData& data, const Sensors& sensors, const BatchOptions& options,
               const std::vector<BiasVector>& start);

  ceres::Solver::Summary Solve();

  const CalibrationData& data() const { return data_; }
  const BatchOptions& options() const { return options_; }
  ceres::Problem& problem() { return *problem_; }
  const ceres::Problem& problem() const { return *problem_; }

  const std::vector<BiasVector>& biases() const { return biases_; }
  const std::vector<std::array<bool, kNumBiases>>& fixed() const { return fixed_; }

  // A data residual block and, for ML, the index of its target block.
  struct DataBlock {
    ceres::ResidualBlockId id;
    int target_block;          // -1 for pairwise residuals
    std::vector<int> plots;    // indices into data().plots
  };
  const std::vector<DataBlock>& data_blocks() const { return data_blocks_; }
  const std::vector<ceres::ResidualBlockId>& prior_blocks() const { return prior_blocks_; }
  int num_target_blocks() const { return static_cast<int>(target_blocks_.size()); }

  // Radar index of a bias block pointer, or -1 (a target block).
  int RadarOfBlock(const double* block) const;

  // The robust loss of the data residuals, or nullptr.
  const ceres::LossFunction* loss() const { return loss_.get(); }
  // Robust weight ρ'(s) of a data block at the current values (1 without a
  // loss) and its squared whitened residual norm s.
  double BlockWeight(const DataBlock& block, double* squared_norm) const;

  int plots_used() const { return plots_used_; }
  int plots_excluded_abcm() const { return plots_excluded_abcm_; }
  int single_radar_groups() const { return single_radar_groups_; }
  int multi_radar_groups() const { return multi_radar_groups_; }

  // Target positions (ECEF, m) of the ML target blocks, in block order.
  Eigen::Vector3d TargetEcef(int block) const;

 private:
  void AddMl();
  void AddPairwise();
  void AddPriorsAndManifolds(const Sensors& sensors);

  const CalibrationData& data_;
  const BatchOptions options_;
  std::unique_ptr<ceres::LossFunction> loss_;  // shared, outlives problem_
  std::unique_ptr<ceres::Problem> problem_;
  std::vector<BiasVector> biases_;                       // storage of the bias blocks
  std::vector<std::array<bool, kNumBiases>> fixed_;
  std::vector<std::array<double, 3>> target_blocks_;     // storage of the target blocks
  std::vector<InstantPosition> positions_;
  std::vector<DataBlock> data_blocks_;
  std::vector<ceres::ResidualBlockId> prior_blocks_;
  std::unordered_map<const double*, int> radar_of_block_;
  // The plots of a group the chosen model can use.
  std::vector<int> UsableMembers(const PlotGroup& group);

  int plots_used_ = 0;
  int plots_excluded_abcm_ = 0;
  int single_radar_groups_ = 0;
  int multi_radar_groups_ = 0;
};

}  // namespace radreg

#endif  // RADREG_BATCH_BATCH_PROBLEM_H_
