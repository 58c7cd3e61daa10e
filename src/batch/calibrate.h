// The batch calibrator's one entry point: builds the Ceres problem
// (batch/batch_problem.h), optionally solves it, and evaluates at the
// result the information (batch/information.h), the posterior covariance
// (analysis/covariance.h), the data-only observability (analysis/observability.h)
// and the data coverage of each radar. Writing reports is report/'s job.
#ifndef RADREG_BATCH_CALIBRATE_H_
#define RADREG_BATCH_CALIBRATE_H_

#include <array>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "batch/batch_problem.h"
#include "analysis/covariance.h"
#include "analysis/goodness_of_fit.h"
#include "batch/model_error.h"
#include "analysis/observability.h"
#include "analysis/parameter_space.h"
#include "data/plot_geometry.h"
#include "data/sensors.h"

namespace radreg {

// What each radar's plots span: the reasons behind the observability.
struct RadarCoverage {
  int plots = 0;
  double azimuth_span_deg = 0.0;  // smallest arc holding every azimuth
  double elevation_min_deg = 0.0, elevation_max_deg = 0.0;
  double range_min_m = 0.0, range_max_m = 0.0, range_mean_m = 0.0;
};

// Coverage below which a warning names the bias it starves.
inline constexpr double kMinAzimuthSpanDeg = 30.0;   // pitch/roll vs elevation offset
inline constexpr double kMinElevationDeg = 2.0;      // pitch/roll vs azimuth offset

// How a parameter is known (posterior std against prior std).
enum class DeterminedBy { kData, kDataAndPrior, kPrior, kNothing, kFixed };
const char* DeterminedByName(DeterminedBy d);

// A (target, instant) group the robust loss down-weighted: its plots, and
// the smallest weight ρ'(s) of its residual blocks, below
// kDownWeightedBelow. A robust loss weighs every block a little below 1
// (Cauchy: 1/(1 + s/c²)), clean ones too; only a weight below one half (Cauchy: a
// whitened residual norm beyond the loss scale; Huber: beyond twice it) is listed.
inline constexpr double kDownWeightedBelow = 0.5;

// An estimate farther than this many prior stds from its prior mean is
// warned about (5σ: 6e-7 of a Gaussian prior's mass lies beyond).
inline constexpr double kPriorConflictSigmas = 5.0;

struct DownWeighted {
  std::vector<long> lines;          // of its plots in the plot log
  std::vector<std::string> radars;  // of its plots
  std::string target;
  double time_s = 0.0;
  double weight = 1.0;    // ρ'(s)
  double residual = 0.0;  // largest sqrt(s) of its blocks, whitened
};

// The ML cross-check (BatchOptions::ml_cross_check). The per-instant ML
// estimates every target position at every instant along with the biases:
// the incidental-parameter problem. Its estimate carries an O(σ²) bias per
// group that does not average out, so in units of its std (∝ 1/√N) it
// grows as √N: on chen2012's ships at 10⁵ plots, measured over 20 runs
// (BM_AgainstTruth), the range gains' mean errors are +1.0σ and +1.3σ
// where the pairwise formulation, whose conversion bias is removed, has
// -0.05σ and +0.14σ (±0.22σ sampling). BatchOptions::ml_bias_correction
// (the default) removes that bias to first order (docs/ml_bias.md: -0.19σ
// and -0.10σ); the pairwise solution, which never had it, is the check of
// the estimate that is reported, corrected or plain: a difference beyond
// kMlCrossCheckSigmas of ML's std is warned about (on chen2012's 400 plots
// the two agree to ~0.01σ; at 10⁶ plots, corrected, to 0.21σ).
inline constexpr double kMlCrossCheckSigmas = 0.5;
// The cross-check's pairwise solve stops at a fixed-point step below this
// (σ; BatchOptions::pairwise_tolerance_sigma) instead of 1e-8 σ: it is
// compared at kMlCrossCheckSigmas and is where ML starts (its own polish
// then takes ML to its minimum), so a finer one gains nothing (at 10⁶
// plots 4 passes over the pairs instead of 7).
inline constexpr double kMlCrossCheckPairwiseTolerance = 1e-3;

struct MlCrossCheck {
  bool computed = false;
  std::string note;            // why not computed, or empty
  double max_sigma = 0.0;      // max |pairwise - ML| / ML std over data-determined quantities
  std::string max_quantity;    // its name (a parameter, or radar.azimuth-yaw)
};

// BatchOptions::ml_bias_correction (docs/ml_bias.md): the one-step
// removal of the ML estimate's incidental-parameter bias.
struct MlBiasCorrection {
  bool applied = false;
  std::string note;                 // why not applied, or empty
  std::vector<double> shift_sigma;  // per free parameter: β̃ - β̂ in posterior std
  long groups_left_out = 0;         // ill-conditioned groups, no term
};

struct CalibrationResult {
  BatchOptions options;
  bool solved = false;  // false: observe (evaluated at the given biases)
  bool converged = false;
  std::string termination;
  double cost = 0.0;
  int iterations = 0;
  double seconds = 0.0;
  int plots_total = 0, plots_used = 0, multi_radar_groups = 0, single_radar_groups = 0;
  int plots_excluded_abcm = 0;            // near the zenith, ABCM only
  int zenith_undecidable_groups = 0;      // pairwise: left out at the zenith (residuals/zenith_branch.h)
  std::vector<DownWeighted> down_weighted;  // robust loss only, worst first
  std::vector<std::string> sensors_without_plots;

  std::vector<std::string> radar_ids;
  std::vector<RadarSensor> sensors;  // per radar (prior, noise, fixed)
  std::vector<BiasVector> biases;    // estimate (or the evaluation point)
  std::vector<double> time_offsets_s;  // Δt per radar (SPEC §6), s; 0 outside the trajectory formulation
  std::vector<double> mean_range_m;  // r̄ per radar (SPEC §2)
  ParameterSpace space;              // free parameters
  PosteriorCovariance posterior;     // data + prior
  PosteriorCovariance data_only;     // data alone
  Observability observability;       // data alone
  std::vector<DeterminedBy> determined_by;  // per free parameter
  std::vector<RadarCoverage> coverage;
  std::vector<std::string> warnings;
  // SPEC §5.4 goodness_of_fit (analysis/goodness_of_fit.h: the counts). The
  // formulation's residuals and eliminated target parameters, filled with
  // the problem; prior residuals and free parameters added by the result.
  long fit_data_residuals = 0, fit_eliminated = 0;
  GoodnessOfFit fit;
  // ABCM calibrations (solved): the model error at the solution
  // (batch/model_error.h); the trajectory formulation has only its note.
  std::optional<ModelError> model_error;
  // BatchOptions::ml_cross_check only.
  std::optional<MlCrossCheck> ml_cross_check;
  // Formulation::kMl, solved, BatchOptions::ml_bias_correction only: the
  // biases above are then the corrected estimate.
  std::optional<MlBiasCorrection> ml_bias_correction;

  // Formulation::kTrajectory only (batch/trajectory_problem.h).
  struct TrajectorySummary {
    double interval_s = 0.0, origin_s = 0.0;
    int intervals = 0;
    Geodetic frame_origin;
    int targets = 0, targets_multi_radar = 0, targets_skipped = 0, references_used = 0;
    int references_excluded = 0;  // outside their target's plots' time span (TrajectoryProblem)
  };
  std::optional<TrajectorySummary> trajectory;

  // Std (internal units) of free parameter i, or nothing if undetermined.
  std::optional<double> Std(int i) const { return posterior.Std(i); }
};

// solve = false evaluates everything at `start` without solving (observe).
// `start` holds one block per radar of `data` (internal units);
// start_time_offsets the clock offsets Δt per radar (s, trajectory
// formulation only; empty: the prior means).
CalibrationResult RunBatch(const CalibrationData& data, const Sensors& sensors,
                           const BatchOptions& options, bool solve,
                           const std::vector<BiasVector>& start,
                           const std::vector<double>& start_time_offsets = {});

class TrajectoryProblem;

// The trajectory formulation (options.formulation must be kTrajectory)
// evaluated, not solved, at the given biases and clock offsets (per radar
// of `data`) with every target's trajectory set by `set_trajectories`
// (TrajectoryProblem::SetTrajectory): the information, covariance and
// observability at that point. With the true biases, offsets and
// trajectories this is the Cramér-Rao bound of the same model
// (montecarlo/montecarlo.h).
CalibrationResult EvaluateTrajectoryModel(const CalibrationData& data, const Sensors& sensors,
                                          const BatchOptions& options, const std::vector<BiasVector>& biases,
                                          const std::vector<double>& time_offsets,
                                          const std::function<void(TrajectoryProblem*)>& set_trajectories);

// The prior means of the radars of `data` (the default start).
std::vector<BiasVector> PriorMeans(const CalibrationData& data, const Sensors& sensors);

}  // namespace radreg

#endif  // RADREG_BATCH_CALIBRATE_H_
