// One Ceres problem holding every scan: the bias block of each radar, the
// target position blocks (ML formulation), the data residuals of
// residuals/ and a Gaussian prior residual per radar.
//
//   ML:        one MlResidual per plot of every (target, instant) group seen
//              by at least two radars; a group seen by one radar only adds
//              no information about the biases (its 3 residuals fit its 3
//              position unknowns exactly) and is counted, not added.
//   pairwise:  fused geometry (the default, batch/reduced/pairwise_linearisation.h):
//              one linear model per group (LinearisedPairwiseResidual, or all
//              of them inside PairwiseNormalEquations), re-linearised at
//              each outer iteration of Solve() to the fixed point; measured
//              geometry (the paper's): one PairwiseResidual per group of two
//              plots, one PairwiseGroupResidual per group of three or more.
//   prior:     ceres::NormalPrior per radar, A = diag(1/σ) over the biases
//              that have a prior std (0 elsewhere), b = the prior mean.
//   fixed:     biases held at the prior mean (0 without one) through
//              ceres::SubsetManifold (the whole block constant if all are).
//
// Solver: Levenberg-Marquardt, BatchOptions::threads threads. The
// rank-deficient case (no prior: azimuth against yaw) converges under
// LM's damping; what it leaves undetermined is reported, not hidden.
//
// Two implementations of the same problem (BatchOptions::reference_autodiff):
//  - the fast path (default): analytic Jacobians (residuals/analytic_models.h,
//    checked against automatic differentiation of the model), the plots read
//    from the CalibrationData (no per-functor copies), what depends only on
//    the biases (T_p2ENU and its derivatives per stabilised radar) computed
//    once per evaluation point. Without a robust loss every data residual
//    goes into ONE cost function over the bias blocks that accumulates
//    JᵀJ, Jᵀr and |r|² in parallel and hands Ceres the compressed
//    equivalent (batch/reduced/normal_equations.h; DENSE_NORMAL_CHOLESKY on 7 N_radar
//    parameters):
//      pairwise  batch/reduced/pairwise_normal_equations.h: the same LM iterations
//                as one block per pair, without the 3 N_pairs x 7 N_radar
//                Jacobian;
//      ML        batch/reduced/ml_normal_equations.h: the target positions solved for
//                inside each evaluation (variable projection), LM started
//                near Gauss-Newton; the same minimum in far fewer iterations
//                than the joint problem, and no Schur solver.
//    With a robust loss (which does not compress): one MlAnalyticResidual
//    per plot (DENSE_SCHUR, target blocks eliminated, as the reference) or
//    PairwiseAnalyticResidual per pair, sharing T_p2ENU through an
//    EvaluationCallback (batch/reduced/attitude_cache.h).
//  - the reference: one auto-differentiated functor per plot (ML) or pair
//    (residuals/ml_residual.h, pairwise_residual.h), each holding copies
//    of its plots, everything recomputed per plot, DENSE_SCHUR (ML) or
//    DENSE_NORMAL_CHOLESKY (pairwise): radreg before the fast path, kept to
//    check it (tests/batch/fast_path_test.cc) and to benchmark against
//    (tools/bench).
// At the same biases both give the same information, covariance and
// observability to 1e-9 relative. Solve() ends with a Gauss-Newton polish
// from gradients (PolishMinimum, batch/problem_blocks.h), so both locate
// the minimum to ~1e-8 σ, not just to where Levenberg-Marquardt's cost
// comparisons stop (~1e-6 σ): their solutions agree to 1e-7 σ
// (tests/batch/fast_path_test.cc).
#ifndef RADREG_BATCH_BATCH_PROBLEM_H_
#define RADREG_BATCH_BATCH_PROBLEM_H_

#include <memory>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include <ceres/ceres.h>
#include <ceres/normal_prior.h>
#include <Eigen/Core>

#include "data/plot_geometry.h"
#include "batch/problem_blocks.h"
#include "batch/trajectory_options.h"
#include "data/sensors.h"
#include "model/bias.h"
#include "model/model_kind.h"
#include "residuals/target_position.h"

namespace radreg {

// kTrajectory: ML with each target's trajectory in time (batch/trajectory_problem.h).
enum class Formulation { kMl, kPairwise, kTrajectory };
enum class LossKind { kNone, kHuber, kCauchy };

const char* FormulationName(Formulation f);
const char* ModelName(ModelKind m);
Formulation ParseFormulation(const std::string& s);  // throws UsageError-free InputError
ModelKind ParseModel(const std::string& s);
// "estimate" or "zero": where the ABCM's conversion is linearised; with
// model "abcm" they give kAbcm and kAbcmAboutZero.
ModelKind ParseAbcmLinearization(ModelKind model, const std::string& s);
const char* AbcmLinearizationName(ModelKind m);  // "estimate", "zero" or "" (rotation)
const char* LossName(LossKind l);
LossKind ParseLoss(const std::string& s);

// Where the pairwise formulation evaluates each pair's (group's) weights
// W and Jacobian ∂d/∂β (batch/reduced/pairwise_linearisation.h, docs/pairwise.md):
//   kFused     at the noise-free measurement of the minimum-variance fused
//              target under the current biases, re-evaluated at every outer
//              iteration to the fixed point (consistent; the default);
//   kMeasured  the paper's variant: W once at the measured plots and the
//              start biases, ∂d/∂β at the measured plots (biased toward the
//              start, and overconfident in pitch and roll).
enum class PairwiseGeometry { kFused, kMeasured };
const char* PairwiseGeometryName(PairwiseGeometry g);
PairwiseGeometry ParsePairwiseGeometry(const std::string& s);  // throws InputError

// Outer iterations of the fused pairwise geometry: stop when the last step,
// in the information metric of the linear model it solved (ΔβᵀHΔβ, H with
// the prior), is below kPairwiseFixedPointTolerance² (a step of 1e-8 σ);
// a problem that does not get there in kMaxPairwiseOuterIterations is
// reported as not converged.
// The iteration is Anderson-accelerated (batch/reduced/fixed_point_acceleration.h:
// the same fixed point in about half the re-linearisations) with the last
// kPairwiseAccelerationMemory differences, unless
// BatchOptions::pairwise_accelerate is false (the plain iteration).
inline constexpr double kPairwiseFixedPointTolerance = 1e-8;
// The sample's outer iterations (BatchOptions::pairwise_sample_pairs) stop
// at a step below this (σ of the whole): the sample's own fixed point is
// some √stride σ from the whole's, so a finer one gains nothing.
inline constexpr double kPairwiseSampleTolerance = 1.0;
inline constexpr int kMaxPairwiseOuterIterations = 100;
inline constexpr int kPairwiseAccelerationMemory = 5;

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
  PairwiseGeometry pairwise_geometry = PairwiseGeometry::kFused;  // Formulation::kPairwise only
  // Fused geometry: accelerate the outer iteration (same fixed point; false:
  // the plain iteration, which the tests compare against).
  bool pairwise_accelerate = true;
  // Fused geometry without a loss: a problem of at least 4 times this many
  // pairs starts its outer iteration on every k-th chunk of them (about
  // this many, scaled to the whole) until within ~1 σ (same fixed point;
  // 0: never; batch_problem.cc SolveFusedPairwise).
  long pairwise_sample_pairs = 65536;
  // The fused pairwise fixed point's stopping step (σ): a caller that
  // needs the pairwise estimate to less (the ML cross-check,
  // batch/calibrate.h kMlCrossCheckPairwiseTolerance) saves passes.
  double pairwise_tolerance_sigma = kPairwiseFixedPointTolerance;
  TrajectoryOptions trajectory;  // Formulation::kTrajectory only
  // Per-solve log lines (Ceres' brief report, the result's warnings) at
  // INFO / WARNING (true) or VLOG(1) (false: inside a study,
  // util/solve_log.h).
  bool log_per_solve = true;
  // true: the auto-differentiated reference implementation (see above);
  // false: the fast path. Same results to rounding. (ML and pairwise.)
  bool reference_autodiff = false;
  // Formulation::kMl, solved, without a robust loss: also solve the pairwise
  // formulation (same model, plots and start) and warn where the two differ
  // by more than kMlCrossCheckSigmas of ML's std (batch/calibrate.h,
  // docs/pairwise.md). `radreg calibrate` sets it for its main solve.
  bool ml_cross_check = false;
  // Formulation::kMl, solved, without a robust loss: remove the
  // incidental-parameter bias of the per-instant ML estimate by one step,
  // β̃ = β̂ + H⁻¹ b(β̂), b the first-order expectation of the profile score
  // (MlNormalEquations::ProfileScoreBias, docs/ml_bias.md). false: the
  // plain maximum-likelihood estimate (the minimiser of the cost).
  bool ml_bias_correction = true;
};

class AttitudeCache;
class LinearisedPairwiseResidual;
class MlNormalEquations;
class PairwiseNormalEquations;

class BatchProblem {
 public:
  // start: the biases to start from, one block per radar of `data`
  // (internal units); fixed biases are set to the prior mean regardless.
  BatchProblem(const CalibrationData& data, const Sensors& sensors, const BatchOptions& options,
               const std::vector<BiasVector>& start);
  ~BatchProblem();

  ceres::Solver::Summary Solve();
  // Whether Solve() has run (the target positions are then the solution's;
  // before, the ML target blocks are at their anchors).
  bool solved() const { return solved_; }

  const CalibrationData& data() const { return data_; }
  const BatchOptions& options() const { return options_; }
  ceres::Problem& problem() { return *problem_; }
  const ceres::Problem& problem() const { return *problem_; }

  const std::vector<BiasVector>& biases() const { return biases_; }
  // Moves the problem to other biases (internal units, one block per radar;
  // fixed biases stay at the prior mean), e.g. to evaluate the information
  // there. What depends on the biases alone (the attitude cache, the fused
  // pairwise linearisation) is brought to them here; the set-up that the
  // constructor derived from `start` (the ML anchors, the measured-geometry
  // pairwise whitening) is not.
  void SetBiases(const std::vector<BiasVector>& biases);
  const std::vector<std::array<bool, kNumBiases>>& fixed() const { return fixed_; }

  // A data residual block and, for ML, the index of its target block.
  // Empty for the fast pairwise path without a loss, whose pairs are all in
  // pairwise_normal_equations().
  struct DataBlock {
    ceres::ResidualBlockId id;
    int target_block;          // -1 for pairwise residuals
    std::vector<int> plots;    // indices into data().plots
  };
  const std::vector<DataBlock>& data_blocks() const { return data_blocks_; }
  const std::vector<ceres::ResidualBlockId>& prior_blocks() const { return prior_blocks_; }
  int num_target_blocks() const { return options_.formulation == Formulation::kMl ? multi_radar_groups_ : 0; }

  // Radar index of a bias block pointer, or -1 (a target block).
  int RadarOfBlock(const double* block) const;

  // The robust loss of the data residuals, or nullptr.
  const ceres::LossFunction* loss() const { return loss_.get(); }
  // Robust weight ρ'(s) of a data block at the current values (1 without a
  // loss) and its squared whitened residual norm s.
  double BlockWeight(const DataBlock& block, double* squared_norm) const;

  // The fast path's single data cost function without a robust loss
  // (owned by problem()), or nullptr.
  const PairwiseNormalEquations* pairwise_normal_equations() const { return pairwise_normal_; }
  const MlNormalEquations* ml_normal_equations() const { return ml_normal_; }

  // The Gauss-Newton polish after the last Solve() (batch/problem_blocks.h).
  const PolishSummary& polish() const { return polish_; }

  int plots_used() const { return plots_used_; }
  int plots_excluded_abcm() const { return plots_excluded_abcm_; }
  // Pairwise: the groups (pairs included) left out at the last
  // linearisation or evaluation because the zenith branch of a plot could
  // not be decided (residuals/zenith_branch.h). 0 for the other formulations
  // (the ML residual compares directions: nothing to decide).
  int zenith_undecidable_groups() const;
  int single_radar_groups() const { return single_radar_groups_; }
  // Fused pairwise geometry: the outer iterations of the last Solve().
  int pairwise_outer_iterations() const { return pairwise_outer_iterations_; }
  // Those on a sample first (BatchOptions::pairwise_sample_pairs).
  int pairwise_sample_iterations() const { return pairwise_sample_iterations_; }
  int multi_radar_groups() const { return multi_radar_groups_; }

  // Target positions (ECEF, m) of the ML target blocks, in block order.
  Eigen::Vector3d TargetEcef(int block) const;

 private:
  void AddMl();
  void AddPairwise();
  void AddPairwiseFast();
  void AddPriorsAndManifolds(const Sensors& sensors);
  bool FusedPairwise() const {
    return options_.formulation == Formulation::kPairwise && options_.pairwise_geometry == PairwiseGeometry::kFused;
  }
  // Fused pairwise: every pair's and group's linear model brought to the
  // current biases (the aggregated cost function's, or each block's).
  void Relinearise();
  ceres::Solver::Summary SolveFusedPairwise(const ceres::Solver::Options& o);

  const CalibrationData& data_;
  const BatchOptions options_;
  std::unique_ptr<ceres::LossFunction> loss_;  // shared, outlives problem_
  std::unique_ptr<AttitudeCache> attitude_cache_;  // fast path; outlives problem_
  std::unique_ptr<ceres::Problem> problem_;
  PairwiseNormalEquations* pairwise_normal_ = nullptr;  // owned by problem_
  MlNormalEquations* ml_normal_ = nullptr;              // owned by problem_
  std::vector<BiasVector> biases_;                       // storage of the bias blocks
  std::vector<std::array<bool, kNumBiases>> fixed_;
  std::vector<std::array<double, 3>> target_blocks_;     // storage of the target blocks
  std::vector<InstantPosition> positions_;
  std::vector<DataBlock> data_blocks_;
  std::vector<LinearisedPairwiseResidual*> linearised_;  // fused per-block paths, as data_blocks_
  std::vector<ceres::ResidualBlockId> prior_blocks_;
  std::unordered_map<const double*, int> radar_of_block_;
  // The plots of a group the chosen model can use (counting the others).
  std::vector<int> UsableMembers(const PlotGroup& group);
  // The usable plots of every group seen by two or more radars, flat, in
  // group order, with the (first, count) span of each group; counts the
  // single-radar groups, the multi-radar groups and (UsableMembers) the
  // plots the ABCM excludes.
  struct FlatGroups {
    std::vector<int> members;
    std::vector<std::pair<int, int>> spans;
  };
  FlatGroups FlatUsableGroups();
  bool Usable(const PlotGeometry& g) const;
  // The bias blocks of these radars, in order (an aggregated cost function's slots).
  std::vector<double*> BiasBlocks(const std::vector<int>& radars);

  bool solved_ = false;
  PolishSummary polish_;
  int plots_used_ = 0;
  int plots_excluded_abcm_ = 0;
  int zenith_undecidable_ = 0;  // fused per-block paths (Relinearise)
  int single_radar_groups_ = 0;
  int multi_radar_groups_ = 0;
  int pairwise_outer_iterations_ = 0;
  int pairwise_sample_iterations_ = 0;
};

}  // namespace radreg

#endif  // RADREG_BATCH_BATCH_PROBLEM_H_
