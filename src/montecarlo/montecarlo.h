// The paper's Section 3 experiment as a Monte Carlo study (SPEC §5.7):
// every estimator on the same simulated runs, the RMSE over runs of the
// paper's quantities at every scan, the Cramér-Rao bound from radreg's own
// information matrix, and each estimator's NEES.
//
// A study is split into runs, each a pure function of (problem file, run
// index): ComputeMonteCarloRuns writes one file per run, DIR/runs/run_<k>.csv, with
// every estimator's error and std of every quantity at every scan it
// reports, and the bound's variance at every checkpoint. The summary
// (summary.csv, curves.csv, summary.md) is then computed from the run files
// alone, in run order, so a study computed in shards (--first_run K
// --runs N) and merged (MergeMonteCarlo) gives exactly the bytes of one
// computed at once.
//
// Quantities, per radar R (file units): R.gross_range_m (Δr + kr r̄, r̄ the
// mean range of R's plots over the whole run), R.azimuth_minus_yaw_deg,
// R.elevation_deg, R.pitch_deg, R.roll_deg (the paper's Figures 7 and 8);
// and fused.{x,y,z}_m, raw.{x,y,z}_m (Figure 9): the error, in the fusion
// centre's ENU frame, of the target position at the scan, fused as the mean
// over the radars of the position each plot implies after removing the
// estimator's biases with its own model (raw: none removed), averaged over
// the targets of that scan.
//
// SPEC §6 problems (asynchronous scans, clock offsets, reference targets;
// Problem::HasSection6Features): the estimator is batch-ml-trajectory, the
// trajectory formulation (batch/trajectory_problem.h) with the rotation
// model on the simulator's grid (T = the problem's scan_interval_s) in the
// problem's fusion-centre frame, tied to the run's reference reports if it
// has any; its bound is that model's posterior covariance at the run's
// true biases, clock offsets and trajectories (trajectories eliminated),
// prior included, on the plots the run has. Both at the last scan only.
// Quantities: the five above per radar, R.time_offset_s, and for every
// radar but the first R.time_offset_difference_s = Δt_R − Δt_first. No
// fused/raw rows: the paper's fused position averages the plots of one
// scan instant, and asynchronous radars have none in common. With
// truth_from_prior the clock offsets are drawn from their prior too.
//
// Scans are counted from 1: "scan k" is the estimate from scans 1..k.
// The filters run as the paper has them (sensitivities at the measured
// plots) unless filter_geometry says "fused". Filters report every scan; the batch estimators and the bound are
// evaluated at checkpoints (every `checkpoint_every` scans, and the last),
// the batch starting each checkpoint from the previous one's solution.
//
// The bound: at each checkpoint, the posterior covariance (H + P)^-1 with H
// the Gauss-Newton information of the exact (rotation) ML model evaluated
// at the run's true biases and true target positions (target positions as
// nuisance parameters, eliminated) and P the prior's; per quantity its
// variance, RMS over runs. An estimator's NEES for a quantity is the mean
// over runs of (error / its own std)².
#ifndef RADREG_MONTECARLO_MONTECARLO_H_
#define RADREG_MONTECARLO_MONTECARLO_H_

#include <ostream>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "data/problem.h"

namespace radreg {

// SPEC §5.7 estimator names, in the order the summary lists them.
const std::vector<std::string>& AllEstimators();

// The estimators a study runs by default: AllEstimators(), or on a problem
// with SPEC §6 features (Problem::HasSection6Features) batch-ml-trajectory
// alone.
const std::vector<std::string>& DefaultEstimators(const Problem& problem);

// UsageError if `estimators` asks for one that cannot run on `problem`: on a
// SPEC §6 problem anything but batch-ml-trajectory (the paper's filters and
// the per-instant batch estimators need simultaneous scans and synchronised
// clocks); elsewhere batch-ml-trajectory (the study's bound is the
// per-instant model's there).
void CheckEstimatorsFor(const Problem& problem, const std::vector<std::string>& estimators);

class TrajectoryProblem;
struct CalibrationData;

// Sets every trajectory of *tp (built on run `run` of `problem`, on the
// simulator's grid: T = the problem's scan interval, origin a multiple of
// T, frame the fusion centre; CHECKed) to the target's true motion in that
// run (sim/simulator.h TargetTracks). For the bound; exposed for tests.
void SetTrueTrajectories(const Problem& problem, int run, const CalibrationData& data, TrajectoryProblem* tp);

// A study's identity: the SHA-256 (hex) of the problem file's canonical
// JSON (nlohmann's dump of the parsed file: keys sorted, no blanks, numbers
// in their shortest form), its comments ("description" and keys beginning
// with "_", SPEC §5.2) left out. Editing anything that changes the runs
// changes it; re-indenting or re-commenting the file does not.
std::string ProblemSha256(const nlohmann::json& problem_file);

struct MonteCarloOptions {
  std::string problem_path;
  // ProblemSha256 of the problem file, stored in study.json as
  // "problem_sha256" (empty: not stored, for problems built in code).
  std::string problem_sha256;
  int first_run = 0;
  int runs = 100;
  std::string out_dir;
  int checkpoint_every = 10;
  // Draw each run's true biases from the prior (SPEC §5.3 prior) instead of
  // the problem's fixed truth: the Bayesian case, where the bound is strict.
  bool truth_from_prior = false;
  int threads = 2;
  std::vector<std::string> estimators;  // empty: all nine
  // Where the filters evaluate their sensitivities: "measured" (the paper's
  // eqs. 6a/16, the faithful reproduction) or "fused" (radreg's corrected
  // filters, filters/filter_runner.h).
  std::string filter_geometry = "measured";
  // The batch ABCM estimators' conversion: "estimate" (the batch's default,
  // linearised about the current estimate) or "zero" (the paper's).
  std::string abcm_linearization = "estimate";
  bool progress = true;                 // a progress bar on stderr

  void Check() const;  // UsageError
};

// One row of a run file: an estimator's error and std of a quantity at a
// scan; estimator "crb" carries the bound's variance in `std` squared.
struct RunRow {
  std::string estimator;
  int scan = 0;
  std::string parameter;
  double error = 0.0;
  std::optional<double> std;  // none: undetermined or not reported (an empty field)
};

// Computes runs first_run .. first_run + runs - 1 into out_dir/runs/ (and
// out_dir/study.json describing the study). Returns the wall time (s).
// A folder whose runs/ holds run files of another study (a different
// study.json, or none) is refused (InputError) before anything is written;
// one of the same study is extended: its runs are kept (a run recomputed
// gives the same bytes) and the summary covers every run in the folder. A
// study.json of another study with no run files beside it is replaced.
double ComputeMonteCarloRuns(const Problem& problem, const MonteCarloOptions& options, std::ostream& log);

// One run, in memory (exposed for tests).
std::vector<RunRow> MonteCarloRun(const Problem& problem, int run, const MonteCarloOptions& options);

// Reads the run files of every shard directory (their study.json must
// agree, problem_sha256 included: InputError naming the keys that differ;
// their runs must not overlap) and writes summary.csv, curves.csv,
// summary.md and the shards' study.json into out_dir (montecarlo's own
// folder; `radreg montecarlo-merge` refuses an --out that is a shard).
void SummarizeMonteCarlo(const std::vector<std::string>& shard_dirs, const std::string& out_dir);

// The 95% interval of the average of n independent χ²(dof) variables divided
// by dof (Wilson-Hilferty), i.e. where a consistent estimator's NEES falls.
std::pair<double, double> NeesInterval(int n, int dof = 1);

}  // namespace radreg

#endif  // RADREG_MONTECARLO_MONTECARLO_H_
