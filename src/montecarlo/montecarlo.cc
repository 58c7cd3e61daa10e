#include "montecarlo/montecarlo.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <limits>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <mutex>
#include <set>
#include <sstream>
#include <thread>

#include <glog/logging.h>
#include <nlohmann/json.hpp>
#include <openssl/evp.h>

#include "batch/batch_problem.h"
#include "batch/calibrate.h"
#include "analysis/covariance.h"
#include "batch/information.h"
#include "analysis/parameter_space.h"
#include "data/plot_geometry.h"
#include "batch/trajectory_problem.h"
#include "data/reference_geometry.h"
#include "io/output_paths.h"
#include "filters/filter_runner.h"
#include "filters/registration_models.h"
#include "geodesy/geodesy.h"
#include "io/atomic_file.h"
#include "io/csv_util.h"
#include "util/input_error.h"
#include "io/json_util.h"
#include "model/angles.h"
#include "residuals/plot_models.h"
#include "sim/random.h"
#include "sim/simulator.h"
#include "util/parallel_for.h"
#include "util/usage_error.h"

namespace radreg {
namespace {

// Run-file rows of the ABCM's model error (not quantities; see BatchRows).
constexpr const char* kModelErrorShiftRow = "model_error.max_shift_sigma";
constexpr const char* kModelErrorWarnedRow = "model_error.warned";
constexpr const char* kModelErrorPlotRow = "model_error.plot_max_sigma";

}  // namespace

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr char kTrajectoryEstimator[] = "batch-ml-trajectory";
// <radar>.time_offset_difference_s: Δt of the radar minus Δt of the first radar.
constexpr char kTimeOffsetDifferenceSuffix[] = "time_offset_difference_s";

// The paper's quantities of one radar, in the order the summary lists them.
enum class Quantity { kGrossRange, kAzimuthMinusYaw, kElevation, kPitch, kRoll };
constexpr Quantity kQuantities[] = {Quantity::kGrossRange, Quantity::kAzimuthMinusYaw,
                                    Quantity::kElevation, Quantity::kPitch, Quantity::kRoll};

const char* QuantitySuffix(Quantity q) {
  switch (q) {
    case Quantity::kGrossRange: return "gross_range_m";
    case Quantity::kAzimuthMinusYaw: return "azimuth_minus_yaw_deg";
    case Quantity::kElevation: return "elevation_deg";
    case Quantity::kPitch: return "pitch_deg";
    case Quantity::kRoll: return "roll_deg";
  }
  return "?";
}

// The quantity's coefficients over one radar's bias block (file units per
// internal unit): value = Σ c_b β_b.
BiasVector QuantityCoefficients(Quantity q, double mean_range_m) {
  BiasVector c{};
  switch (q) {
    case Quantity::kGrossRange: c[kRange] = 1.0, c[kRangeGain] = mean_range_m; break;
    case Quantity::kAzimuthMinusYaw: c[kAzimuth] = kRadToDeg, c[kYaw] = -kRadToDeg; break;
    case Quantity::kElevation: c[kElevation] = kRadToDeg; break;
    case Quantity::kPitch: c[kPitch] = kRadToDeg; break;
    case Quantity::kRoll: c[kRoll] = kRadToDeg; break;
  }
  return c;
}

double QuantityValue(Quantity q, const BiasVector& b, double mean_range_m) {
  const BiasVector c = QuantityCoefficients(q, mean_range_m);
  double v = 0;
  for (int i = 0; i < kNumBiases; ++i) v += c[i] * b[i];
  return v;
}

// Std of a quantity from a covariance over free parameters; none if not
// determined, 0 if it involves only fixed biases (held exactly).
std::optional<double> QuantityStd(Quantity q, int radar, double mean_range_m, const ParameterSpace& space,
                   const PosteriorCovariance& cov) {
  const BiasVector c = QuantityCoefficients(q, mean_range_m);
  Eigen::VectorXd v = Eigen::VectorXd::Zero(space.size());
  bool any = false;
  for (int b = 0; b < kNumBiases; ++b) {
    const int i = space.Find(radar, b);
    if (i >= 0 && c[b] != 0.0) v[i] = c[b], any = true;
  }
  if (!any) return 0.0;
  return cov.Std(v);
}

// Plots of scans 1..k (scan index round(t / T) < k).
PlotLog FirstScans(const PlotLog& log, int k, double interval_s) {
  PlotLog out = log;
  out.plots.clear();
  for (const Plot& p : log.plots)
    if (std::lround(p.time_s / interval_s) < k) out.plots.push_back(p);
  return out;
}

// A problem whose radars' true biases are drawn from their priors (biases
// without a prior std keep the problem's truth; fixed ones the prior mean).
Problem DrawTruthFromPrior(const Problem& problem, int run) {
  Problem p = problem;
  const std::uint64_t seed = RunSeed(problem.seed, run);
  for (size_t r = 0; r < p.radars.size(); ++r) {
    GaussianGenerator g(StreamSeed(seed, NoisePurpose::kTruthFromPrior, static_cast<int>(r)));
    RadarSensor& s = p.radars[r].sensor;
    for (int b = 0; b < kNumBiases; ++b) {
      const double z = g.Gaussian();  // drawn for every bias: the stream does not depend on the prior
      if (s.fixed[b]) {
        p.radars[r].bias[b] = s.prior_mean[b];
      } else if (s.prior_std[b]) {
        p.radars[r].bias[b] = s.prior_mean[b] + *s.prior_std[b] * z;
      }
    }
    // The clock offset (SPEC §6), drawn after the seven biases so that a
    // problem without one keeps its stream.
    if (s.time_offset_estimated && s.time_offset_prior_std_s)
      p.radars[r].time_offset_s = s.time_offset_prior_mean_s + *s.time_offset_prior_std_s * g.Gaussian();
  }
  return p;
}

struct RunContext {
  const Problem& problem;  // with this run's truth
  const SimulatedRun& run;
  const CalibrationData& full;  // all scans, noisy
  LocalEnuFrame fusion;
  // Truth target ECEF by (scan index, target id).
  std::map<std::pair<long, std::string>, Eigen::Vector3d> truth_targets;
  std::vector<int> checkpoints;  // scans (1-based)
};

// Mean over targets, at scan k, of the fused position error (fusion ENU).
template <class Model>
Eigen::Vector3d FusedError(const RunContext& c, int k, const std::vector<BiasVector>& biases) {
  std::map<int, std::pair<Eigen::Vector3d, int>> by_target;
  for (const PlotGeometry& g : c.full.plots) {
    if (std::lround(g.time_s / c.problem.scan_interval_s) != k - 1) continue;
    const Eigen::Vector3d x = g.radar_ecef + g.ecef_from_enu * Model::EnuFromPlot(g, biases[g.radar].data());
    auto& acc = by_target[g.target];
    if (acc.second == 0) acc.first.setZero();
    acc.first += c.fusion.EnuFromEcef(x);
    ++acc.second;
  }
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  int n = 0;
  for (const auto& [target, acc] : by_target) {
    const auto it = c.truth_targets.find({k - 1, c.full.target_ids[target]});
    if (it == c.truth_targets.end()) continue;
    sum += acc.first / acc.second - c.fusion.EnuFromEcef(it->second);
    ++n;
  }
  return n ? Eigen::Vector3d(sum / n) : Eigen::Vector3d::Zero();
}

void AddFused(const std::string& estimator, int k, const Eigen::Vector3d& e, const char* prefix,
              std::vector<RunRow>* rows) {
  const char* axes[3] = {"x_m", "y_m", "z_m"};
  for (int a = 0; a < 3; ++a) rows->push_back({estimator, k, std::string(prefix) + "." + axes[a], e[a], std::nullopt});
}

std::vector<BiasVector> TrueBiases(const RunContext& c) {
  std::vector<BiasVector> t;
  for (const std::string& id : c.full.radar_ids) {
    for (const ProblemRadar& r : c.problem.radars)
      if (r.sensor.id == id) t.push_back(r.bias);
  }
  return t;
}

std::vector<double> TrueTimeOffsets(const RunContext& c) {
  std::vector<double> t;
  for (const std::string& id : c.full.radar_ids) {
    for (const ProblemRadar& r : c.problem.radars)
      if (r.sensor.id == id) t.push_back(r.time_offset_s);
  }
  return t;
}

void QuantityRows(const std::string& estimator, int k, const RunContext& c,
                  const std::vector<BiasVector>& estimate, const std::function<std::optional<double>(Quantity, int)>& std_of,
                  std::vector<RunRow>* rows) {
  const std::vector<BiasVector> truth = TrueBiases(c);
  for (size_t r = 0; r < c.full.radar_ids.size(); ++r) {
    for (Quantity q : kQuantities) {
      const double rbar = c.full.mean_range_m[r];
      const double e = QuantityValue(q, estimate[r], rbar) - QuantityValue(q, truth[r], rbar);
      rows->push_back({estimator, k, c.full.radar_ids[r] + "." + QuantitySuffix(q), e, std_of(q, static_cast<int>(r))});
    }
  }
}

void BatchRows(const std::string& estimator, Formulation f, ModelKind m, const RunContext& c,
               std::vector<RunRow>* rows) {
  BatchOptions o;
  o.formulation = f;
  o.model = m;
  o.threads = 1;
  o.log_per_solve = false;  // thousands of solves: their lines at VLOG(1)
  std::vector<BiasVector> start;
  for (int k : c.checkpoints) {
    const PlotLog log = FirstScans(c.run.plots, k, c.problem.scan_interval_s);
    const CalibrationData data = PrepareCalibrationData(log, c.run.sensors);
    if (start.empty()) start = PriorMeans(data, c.run.sensors);
    const CalibrationResult res = RunBatch(data, c.run.sensors, o, true, start);
    if (!res.converged) LOG(WARNING) << estimator << " did not converge at scan " << k << ": " << res.termination;
    start = res.biases;
    QuantityRows(estimator, k, c, res.biases,
                 [&](Quantity q, int r) { return QuantityStd(q, r, c.full.mean_range_m[r], res.space, res.posterior); },
                 rows);
    const Eigen::Vector3d e = m == ModelKind::kRotation        ? FusedError<RotationModel>(c, k, res.biases)
                              : m == ModelKind::kAbcmAboutZero ? FusedError<AbcmAboutZeroModel>(c, k, res.biases)
                                                               : FusedError<AbcmModel>(c, k, res.biases);
    AddFused(estimator, k, e, "fused", rows);
    if (k == c.checkpoints.back() && res.model_error && res.model_error->shift_computed) {
      // The ABCM's model error at the final solution (batch/model_error.h):
      // not quantities, summarised apart in summary.md.
      const ModelError& me = *res.model_error;
      rows->push_back({estimator, k, kModelErrorShiftRow, me.max_shift_sigma, std::nullopt});
      rows->push_back({estimator, k, kModelErrorWarnedRow, me.max_shift_sigma > kModelErrorWarningSigma ? 1.0 : 0.0,
                       std::nullopt});
      rows->push_back({estimator, k, kModelErrorPlotRow, me.max_sigma, std::nullopt});
    }
  }
}

void FilterRows(FilterMethod method, const std::string& geometry, const RunContext& c,
                std::vector<RunRow>* rows) {
  FilterOptions o;
  o.method = method;
  o.geometry = *GeometryFromName(geometry);
  o.log_per_solve = false;
  const std::string name = FilterMethodName(method);
  const FilterResult res = RunFilter(c.full, c.run.sensors, o);
  // History rows by scan (0-based) and parameter.
  std::map<long, std::map<std::string, std::pair<double, std::optional<double>>>> by_scan;
  for (const HistoryRow& h : res.history) by_scan[h.scan][h.parameter] = {h.value, h.std};
  const bool abcm = method == FilterMethod::kAbcmSrukf || method == FilterMethod::kAbcmKf;
  for (const auto& [scan, params] : by_scan) {
    const int k = static_cast<int>(scan) + 1;
    // The biases the filter holds at this scan (file -> internal units);
    // a state without Δθ and Δϕ apart holds Δθ − Δϕ in Δθ, Δϕ = 0.
    std::vector<BiasVector> est(c.full.radar_ids.size(), BiasVector{});
    for (size_t r = 0; r < c.full.radar_ids.size(); ++r) {
      for (int b = 0; b < kNumBiases; ++b) {
        const auto it = params.find(BiasFullName(c.full.radar_ids[r], b));
        if (it != params.end()) est[r][b] = it->second.first / BiasFileScale(b);
      }
      const auto amy = params.find(c.full.radar_ids[r] + ".azimuth_minus_yaw_deg");
      if (!params.count(BiasFullName(c.full.radar_ids[r], kAzimuth)) && amy != params.end()) {
        est[r][kAzimuth] = DegToRad(amy->second.first);
        est[r][kYaw] = 0.0;
      }
    }
    const std::vector<BiasVector> truth = TrueBiases(c);
    for (size_t r = 0; r < c.full.radar_ids.size(); ++r) {
      for (Quantity q : kQuantities) {
        const std::string pname = c.full.radar_ids[r] + "." + QuantitySuffix(q);
        const double rbar = c.full.mean_range_m[r];
        const auto it = params.find(pname);
        // A quantity the state lacks (OBEM's pitch and roll) is held at 0:
        // its error is reported, its std is none.
        const double value = it != params.end() ? it->second.first : QuantityValue(q, est[r], rbar);
        const std::optional<double> s = it != params.end() ? it->second.second : std::nullopt;
        rows->push_back({name, k, pname, value - QuantityValue(q, truth[r], rbar), s});
      }
    }
    // The filters' ABCM is the paper's, about zero.
    const Eigen::Vector3d e = abcm ? FusedError<AbcmAboutZeroModel>(c, k, est) : FusedError<RotationModel>(c, k, est);
    AddFused(name, k, e, "fused", rows);
  }
}

// The trajectory formulation as the Monte Carlo runs it: rotation model,
// the simulator's own grid (T = the problem's scan interval) and frame (the
// fusion centre), tied to the run's reference reports if it has any.
BatchOptions TrajectoryBatchOptions(const RunContext& c) {
  BatchOptions o;
  o.formulation = Formulation::kTrajectory;
  o.model = ModelKind::kRotation;
  o.threads = 1;
  o.log_per_solve = false;
  o.trajectory.interval_s = c.problem.scan_interval_s;
  o.trajectory.frame_origin = c.problem.fusion_center;
  if (!c.run.reference.reports.empty()) o.trajectory.reference = ReferencePoints(c.run.reference, c.full);
  return o;
}

// Rows of the trajectory estimator (or, with the truth as estimate, of the
// bound): the paper's five quantities per radar, its clock offset, and for
// every radar but the first the difference of its offset and the first
// radar's (the part of the offsets that relative registration determines).
void TrajectoryQuantityRows(const std::string& estimator, int k, const RunContext& c,
                            const std::vector<BiasVector>& biases, const std::vector<double>& offsets,
                            const ParameterSpace& space, const PosteriorCovariance& cov,
                            std::vector<RunRow>* rows) {
  QuantityRows(estimator, k, c, biases,
               [&](Quantity q, int r) { return QuantityStd(q, r, c.full.mean_range_m[r], space, cov); }, rows);
  const std::vector<double> truth = TrueTimeOffsets(c);
  // Std of Σ coefficient·Δt (0: only held offsets; none: undetermined).
  auto offset_std = [&](const std::vector<std::pair<int, double>>& terms) -> std::optional<double> {
    Eigen::VectorXd v = Eigen::VectorXd::Zero(space.size());
    bool any = false;
    for (const auto& [r, w] : terms)
      if (const int i = space.Find(r, kTimeOffset); i >= 0) v[i] = w, any = true;
    if (!any) return 0.0;
    return cov.Std(v);
  };
  const std::vector<std::string>& ids = c.full.radar_ids;
  for (size_t r = 0; r < ids.size(); ++r) {
    const int ri = static_cast<int>(r);
    rows->push_back({estimator, k, ids[r] + "." + kTimeOffsetFileName, offsets[r] - truth[r],
                     offset_std({{ri, 1.0}})});
    if (r == 0) continue;
    rows->push_back({estimator, k, ids[r] + "." + kTimeOffsetDifferenceSuffix,
                     (offsets[r] - offsets[0]) - (truth[r] - truth[0]), offset_std({{ri, 1.0}, {0, -1.0}})});
  }
}

void TrajectoryRows(const RunContext& c, std::vector<RunRow>* rows) {
  const BatchOptions o = TrajectoryBatchOptions(c);
  const CalibrationResult res = RunBatch(c.full, c.run.sensors, o, true, PriorMeans(c.full, c.run.sensors));
  if (!res.converged) LOG(WARNING) << kTrajectoryEstimator << " did not converge: " << res.termination;
  TrajectoryQuantityRows(kTrajectoryEstimator, c.problem.scans, c, res.biases, res.time_offsets_s, res.space,
                         res.posterior, rows);
}

}  // namespace

void SetTrueTrajectories(const Problem& problem, int run, const CalibrationData& data, TrajectoryProblem* tp) {
  const WhiteAccelerationGrid& grid = tp->grid();
  const double interval = problem.scan_interval_s;
  const long k0 = std::lround(grid.origin_s() / interval);
  CHECK(std::abs(grid.interval_s() - interval) <= 1e-12 * interval &&
        std::abs(grid.origin_s() - k0 * interval) <= 1e-9 * interval)
      << "the trajectory grid is not the simulator's: T " << grid.interval_s() << ", origin " << grid.origin_s();
  const std::vector<WhiteAccelerationTrack> tracks = TargetTracks(problem, run, SimulationOptions{});
  for (size_t i = 0; i < tp->targets().size(); ++i) {
    const std::string& id = data.target_ids[tp->targets()[i].target];
    size_t j = 0;
    while (j < problem.targets.size() && problem.targets[j].id != id) ++j;
    CHECK_LT(j, problem.targets.size()) << "target " << id << " is not in the problem";
    const WhiteAccelerationTrack& track = tracks[j];
    // Before t = 0 the simulator's targets have never been observed; the
    // model's intervals there get w = 0 (constant velocity into t = 0).
    const double t0 = grid.origin_s();
    CHECK_LE(t0, track.end_time_s());
    const Eigen::Vector3d v = track.VelocityAt(std::max(t0, 0.0));
    const Eigen::Vector3d p = t0 < 0.0 ? Eigen::Vector3d(track.PositionAt(0.0) + t0 * v) : track.PositionAt(t0);
    std::vector<Eigen::Vector3d> w(grid.intervals(), Eigen::Vector3d::Zero());
    for (int k = 0; k < grid.intervals(); ++k) {
      const long s = k0 + k;
      if (s >= 0 && s < track.intervals()) w[k] = track.accelerations()[s];
    }
    tp->SetTrajectory(static_cast<int>(i), p, v, w);
  }
}

namespace {

// The bound of the trajectory model: its posterior covariance at the run's
// true biases, clock offsets and target trajectories (the trajectories
// eliminated as nuisance parameters), from the plots the run has (a plot
// beyond max_range_m is dropped on its measured range: the bound is that
// of the observed plot set).
void TrajectoryBoundRows(const RunContext& c, int run, std::vector<RunRow>* rows) {
  const BatchOptions o = TrajectoryBatchOptions(c);
  const std::vector<BiasVector> biases = TrueBiases(c);
  const std::vector<double> offsets = TrueTimeOffsets(c);
  const CalibrationResult b =
      EvaluateTrajectoryModel(c.full, c.run.sensors, o, biases, offsets,
                              [&](TrajectoryProblem* tp) { SetTrueTrajectories(c.problem, run, c.full, tp); });
  TrajectoryQuantityRows("crb", c.problem.scans, c, biases, offsets, b.space, b.posterior, rows);
}

void BoundRows(const RunContext& c, const SimulatedRun& exact, std::vector<RunRow>* rows) {
  const std::vector<BiasVector> truth = TrueBiases(c);
  for (int k : c.checkpoints) {
    const PlotLog log = FirstScans(exact.plots, k, c.problem.scan_interval_s);
    const CalibrationData data = PrepareCalibrationData(log, c.run.sensors);
    BatchOptions o;
    o.threads = 1;
    // Noise-free plots at the true biases: the anchors are the true target
    // positions, so the information is evaluated at the truth.
    const BatchProblem bp(data, c.run.sensors, o, truth);
    const BiasInformation info = ComputeBiasInformation(bp);
    const ParameterSpace space = ParameterSpace::Free(data.radar_ids, bp.fixed());
    const PosteriorCovariance cov(space.Restrict(info.data) + space.Restrict(info.prior));
    for (size_t r = 0; r < data.radar_ids.size(); ++r)
      for (Quantity q : kQuantities)
        rows->push_back({"crb", k, data.radar_ids[r] + "." + QuantitySuffix(q), 0.0,
                         QuantityStd(q, static_cast<int>(r), c.full.mean_range_m[r], space, cov)});
  }
}

std::string Fmt4(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string RunFileName(int run) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "run_%06d.csv", run);
  return buf;
}

json StudyJson(const Problem& problem, const MonteCarloOptions& o, const std::vector<std::string>& radars) {
  json j = {{"problem", problem.name},
          {"seed", std::to_string(problem.seed)},
          {"scans", problem.scans},
          {"scan_interval_s", problem.scan_interval_s},
          {"checkpoint_every", o.checkpoint_every},
          {"truth_from_prior", o.truth_from_prior},
          {"filter_geometry", o.filter_geometry},
          {"estimators", o.estimators.empty() ? AllEstimators() : o.estimators},
          {"radars", radars}};
  if (!o.problem_sha256.empty()) j["problem_sha256"] = o.problem_sha256;
  // Only when not the default, so that default studies keep their study.json.
  if (o.abcm_linearization != "estimate") j["abcm_linearization"] = o.abcm_linearization;
  return j;
}

// The keys whose values differ between two study.json objects, for messages.
std::string DifferingKeys(const json& a, const json& b) {
  std::string keys;
  std::set<std::string> all;
  if (a.is_object())
    for (auto it = a.begin(); it != a.end(); ++it) all.insert(it.key());
  if (b.is_object())
    for (auto it = b.begin(); it != b.end(); ++it) all.insert(it.key());
  for (const std::string& k : all) {
    const bool in_a = a.is_object() && a.contains(k), in_b = b.is_object() && b.contains(k);
    if (in_a && in_b && a[k] == b[k]) continue;
    keys += (keys.empty() ? "" : ", ") + k + (in_a && in_b ? "" : " (in one only)");
  }
  std::string s = "they differ in " + keys;
  if (keys.find("problem_sha256") != std::string::npos) s += ": the problem files' contents differ";
  return s;
}

// The number of run files (run_<k>.csv) in `runs_dir`, 0 if it is missing.
int CountRunFiles(const std::string& runs_dir) {
  std::error_code ec;
  if (!fs::is_directory(runs_dir, ec)) return 0;
  int n = 0;
  for (const auto& e : fs::directory_iterator(runs_dir, ec)) {
    const std::string name = e.path().filename().string();
    int run = -1;
    if (std::sscanf(name.c_str(), "run_%d.csv", &run) == 1 && name.find(".tmp.") == std::string::npos) ++n;
  }
  return n;
}

// SPEC §6 problems: the estimators run, those skipped, the checkpoints.
json Section6StudyJson(const Problem& problem, const MonteCarloOptions& o, const std::vector<std::string>& radars) {
  json j = StudyJson(problem, o, radars);
  j["estimators"] = o.estimators.empty() ? DefaultEstimators(problem) : o.estimators;
  j["section6"] = true;
  j["checkpoints"] = "last scan";
  if (o.estimators.empty()) j["skipped_estimators"] = AllEstimators();
  return j;
}

std::string Progress(int done, int total, double seconds) {
  const int width = 30;
  const int filled = total ? static_cast<int>(static_cast<long long>(width) * done / total) : width;
  std::string bar(filled, '=');
  if (filled < width) bar += '>' + std::string(width - filled - 1, ' ');
  char buf[128];
  std::snprintf(buf, sizeof buf, "\r[%s] %d/%d runs, %.1f s", bar.c_str(), done, total, seconds);
  return buf;
}

}  // namespace

const std::vector<std::string>& AllEstimators() {
  static const std::vector<std::string> names = {
      "batch-ml-rotation", "batch-ml-abcm", "batch-pairwise-rotation", "batch-pairwise-abcm",
      "abcm-srukf",        "aam-srukf",     "aam-kf",                  "abcm-kf",
      "obem-kf"};
  return names;
}

const std::vector<std::string>& DefaultEstimators(const Problem& problem) {
  static const std::vector<std::string> section6 = {kTrajectoryEstimator};
  return problem.HasSection6Features() ? section6 : AllEstimators();
}

void CheckEstimatorsFor(const Problem& problem, const std::vector<std::string>& estimators) {
  const bool section6 = problem.HasSection6Features();
  for (const std::string& e : estimators) {
    if (section6 && e != kTrajectoryEstimator) {
      throw UsageError("--estimators: " + e + " cannot run on " + problem.name +
                       ": its radars scan asynchronously or have clock offsets (SPEC §6), which the "
                       "paper's filters and the per-instant batch estimators do not model; use " +
                       kTrajectoryEstimator);
    }
    if (!section6 && e == kTrajectoryEstimator) {
      throw UsageError(std::string("--estimators: ") + kTrajectoryEstimator + " runs on problems with SPEC §6 "
                       "features (asynchronous scans, clock offsets, reference targets) only; " + problem.name +
                       " has none: its bound is the per-instant model's (use batch-ml-rotation)");
    }
  }
}

std::string ProblemSha256(const json& problem_file) {
  // Comments do not change the runs: leave them out of the identity.
  std::function<json(const json&)> strip = [&](const json& v) -> json {
    if (v.is_object()) {
      json o = json::object();
      for (auto it = v.begin(); it != v.end(); ++it)
        if (!IsCommentKey(it.key())) o[it.key()] = strip(it.value());
      return o;
    }
    if (v.is_array()) {
      json a = json::array();
      for (const json& e : v) a.push_back(strip(e));
      return a;
    }
    return v;
  };
  const std::string text = strip(problem_file).dump();
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  CHECK_EQ(EVP_Digest(text.data(), text.size(), digest, &length, EVP_sha256(), nullptr), 1) << "OpenSSL SHA-256";
  static const char* const kHex = "0123456789abcdef";
  std::string hex;
  for (unsigned int i = 0; i < length; ++i) {
    hex += kHex[digest[i] >> 4];
    hex += kHex[digest[i] & 15];
  }
  return hex;
}

void MonteCarloOptions::Check() const {
  RequireFlag("problem", problem_path);
  RequireFlag("out", out_dir);
  std::vector<NamedPath> outputs = SummaryOutputs(out_dir);
  outputs.push_back({"--out " + out_dir + " (its runs/)", out_dir + "/runs", /*folder=*/true});
  CheckOutputPaths({{"--problem", problem_path}}, outputs);
  if (first_run < 0) throw UsageError("--first_run must be >= 0");
  if (runs < 1) throw UsageError("--runs must be >= 1");
  // Run indices first_run .. first_run + runs - 1 must be ints.
  if (first_run > std::numeric_limits<int>::max() - (runs - 1))
    throw UsageError("--first_run " + std::to_string(first_run) + " with --runs " + std::to_string(runs) +
                     ": the last run index exceeds " + std::to_string(std::numeric_limits<int>::max()));
  if (checkpoint_every < 1) throw UsageError("--checkpoint_every must be >= 1");
  if (threads < 1 || threads > kMaxThreads)
    throw UsageError("--threads must be in [1, " + std::to_string(kMaxThreads) + "], got " + std::to_string(threads));
  if (!GeometryFromName(filter_geometry))
    throw UsageError("--filter_geometry must be measured or fused, got \"" + filter_geometry + "\"");
  if (abcm_linearization != "estimate" && abcm_linearization != "zero")
    throw UsageError("--abcm_linearization must be estimate or zero, got \"" + abcm_linearization + "\"");
  for (const std::string& e : estimators)
    if (e != kTrajectoryEstimator && std::find(AllEstimators().begin(), AllEstimators().end(), e) == AllEstimators().end())
      throw UsageError("--estimators: unknown estimator \"" + e + "\"");
}

std::vector<RunRow> MonteCarloRun(const Problem& problem_in, int run, const MonteCarloOptions& options) {
  const Problem problem = options.truth_from_prior ? DrawTruthFromPrior(problem_in, run) : problem_in;
  const SimulatedRun noisy = Simulate(problem, run, SimulationOptions{});
  if (problem.HasSection6Features()) {
    // SPEC §6: the trajectory estimator and its bound, at the last scan
    // only (one full solve per run; the per-scan curves would need one per
    // checkpoint). No fused/raw rows: see montecarlo.h.
    const CalibrationData full = PrepareCalibrationData(noisy.plots, noisy.sensors);
    RunContext c{problem, noisy, full, LocalEnuFrame(problem.fusion_center), {}, {problem.scans}};
    std::vector<RunRow> rows;
    TrajectoryBoundRows(c, run, &rows);
    const std::vector<std::string>& wanted = options.estimators.empty() ? DefaultEstimators(problem) : options.estimators;
    if (std::find(wanted.begin(), wanted.end(), kTrajectoryEstimator) != wanted.end()) TrajectoryRows(c, &rows);
    return rows;
  }
  SimulationOptions quiet;
  quiet.measurement_noise = false;
  const SimulatedRun exact = Simulate(problem, run, quiet);
  const CalibrationData full = PrepareCalibrationData(noisy.plots, noisy.sensors);
  RunContext c{problem, noisy, full, LocalEnuFrame(problem.fusion_center), {}, {}};
  for (const TruthTarget& t : noisy.truth_targets)
    c.truth_targets[{std::lround(t.time_s / problem.scan_interval_s), t.target}] = t.x_ecef;
  for (int k = options.checkpoint_every; k < problem.scans; k += options.checkpoint_every) c.checkpoints.push_back(k);
  c.checkpoints.push_back(problem.scans);

  const std::vector<std::string>& wanted = options.estimators.empty() ? AllEstimators() : options.estimators;
  auto want = [&](const std::string& e) { return std::find(wanted.begin(), wanted.end(), e) != wanted.end(); };
  std::vector<RunRow> rows;
  BoundRows(c, exact, &rows);
  const Formulation forms[2] = {Formulation::kMl, Formulation::kPairwise};
  const ModelKind models[2] = {ModelKind::kRotation,
                               ParseAbcmLinearization(ModelKind::kAbcm, options.abcm_linearization)};
  for (Formulation f : forms)
    for (ModelKind m : models) {
      const std::string name = std::string("batch-") + FormulationName(f) + "-" + ModelName(m);
      if (want(name)) BatchRows(name, f, m, c, &rows);
    }
  for (FilterMethod m : kFilterMethods)
    if (want(FilterMethodName(m))) FilterRows(m, options.filter_geometry, c, &rows);
  // Raw plots, the same for every estimator (SPEC §5.7 lists raw.* beside
  // each estimator's fused.*).
  const std::vector<BiasVector> zero(full.radar_ids.size(), BiasVector{});
  for (int k = 1; k <= problem.scans; ++k) AddFused("raw", k, FusedError<RotationModel>(c, k, zero), "raw", &rows);
  return rows;
}

double ComputeMonteCarloRuns(const Problem& problem, const MonteCarloOptions& options, std::ostream& log) {
  options.Check();
  CheckEstimatorsFor(problem, options.estimators);
  const auto t0 = std::chrono::steady_clock::now();
  const std::string runs_dir = options.out_dir + "/runs";
  std::vector<std::string> radars;
  for (const auto& r : problem.radars) radars.push_back(r.sensor.id);
  const bool section6 = problem.HasSection6Features();
  const json study = section6 ? Section6StudyJson(problem, options, radars) : StudyJson(problem, options, radars);
  if (section6 && options.estimators.empty()) {
    log << problem.name << " has SPEC §6 features (asynchronous scans, clock offsets or reference targets): "
        << "running " << kTrajectoryEstimator << " and its bound; skipping the " << AllEstimators().size()
        << " estimators of SPEC §5.7 (the paper's filters and the per-instant batch estimators need "
           "simultaneous scans and synchronised clocks)\n";
  }
  const std::string study_path = options.out_dir + "/study.json";
  // A folder holding another study's runs is refused (the summary would mix
  // them); one of the same study is extended (montecarlo.h).
  const int existing_runs = CountRunFiles(runs_dir);
  if (fs::exists(study_path) || existing_runs > 0) {
    json old;
    bool readable = false;
    try {
      old = ParseJsonFile(study_path);
      readable = true;
    } catch (const std::exception&) {
    }
    if (existing_runs > 0 && !readable)
      throw InputError(runs_dir + ": holds " + std::to_string(existing_runs) +
                       " run files of a study that no readable study.json describes; use a new --out");
    if (existing_runs > 0 && old != study)
      throw InputError(study_path + ": this folder holds " + std::to_string(existing_runs) +
                       " run files of a different study (" + DifferingKeys(old, study) +
                       "); use a new --out, or delete " + runs_dir);
  }
  EnsureDirectory(runs_dir);
  WriteFileAtomically(study_path, [&](std::ostream& os) { os << study.dump(2) << "\n"; });

  std::atomic<int> next{0}, done{0};
  std::mutex error_mutex;
  std::string error;
  auto worker = [&]() {
    for (int i = next++; i < options.runs; i = next++) {
      const int run = options.first_run + i;
      try {
        const std::vector<RunRow> rows = MonteCarloRun(problem, run, options);
        WriteFileAtomically(runs_dir + "/" + RunFileName(run), [&](std::ostream& os) {
          os << "estimator,scan,parameter,error,std\n";
          for (const RunRow& r : rows)
            os << r.estimator << "," << r.scan << "," << r.parameter << "," << FormatDouble(r.error) << ","
               << (r.std ? FormatDouble(*r.std) : "") << "\n";
        });
      } catch (const std::exception& e) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (error.empty()) error = "run " + std::to_string(run) + ": " + e.what();
        next = options.runs;
      }
      ++done;
    }
  };
  std::vector<std::thread> pool;
  const int threads = std::min(options.threads, options.runs);
  for (int t = 0; t < threads; ++t) pool.emplace_back(worker);
  while (done < options.runs && error.empty()) {
    if (options.progress)
      log << Progress(done, options.runs,
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count())
          << std::flush;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  for (auto& t : pool) t.join();
  if (!error.empty()) throw InputError(error);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (options.progress) log << Progress(done, options.runs, seconds) << "\n";
  return seconds;
}

std::pair<double, double> NeesInterval(int n, int dof) {
  // Wilson-Hilferty: (χ²_k / k)^(1/3) is approximately normal with mean
  // 1 - 2/(9k) and variance 2/(9k); here k = n·dof, divided by n·dof.
  const double k = static_cast<double>(n) * dof;
  const double z = 1.959963984540054;
  const double m = 1.0 - 2.0 / (9.0 * k), s = std::sqrt(2.0 / (9.0 * k));
  return {std::pow(std::max(0.0, m - z * s), 3), std::pow(m + z * s, 3)};
}

namespace {

struct Accumulator {
  double sum_sq = 0, sum = 0, nees_sum = 0;
  int n = 0, nees_n = 0;
  bool undetermined = false;  // the bound: undetermined in some run
  double max = -std::numeric_limits<double>::infinity();
};

struct Study {
  json meta;
  std::map<int, std::string> run_files;  // run -> path
};

}  // namespace

void SummarizeMonteCarlo(const std::vector<std::string>& shard_dirs, const std::string& out_dir) {
  if (shard_dirs.empty()) throw InputError("montecarlo-merge: no shard directories given");
  Study study;
  for (const std::string& dir : shard_dirs) {
    const std::string meta_path = dir + "/study.json";
    std::error_code ec;
    if (!fs::is_regular_file(meta_path, ec))
      throw InputError(meta_path + ": cannot read (not a radreg montecarlo folder?)");
    const json meta = ParseJsonFile(meta_path);
    if (study.meta.is_null()) {
      study.meta = meta;
    } else if (meta != study.meta) {
      throw InputError(meta_path + ": a different study from " + shard_dirs[0] + "/study.json (" +
                       DifferingKeys(study.meta, meta) + "): shards merge only within one study");
    }
    if (!fs::is_directory(dir + "/runs")) throw InputError(dir + "/runs: missing");
    for (const auto& e : fs::directory_iterator(dir + "/runs")) {
      const std::string name = e.path().filename().string();
      int run = -1;
      if (std::sscanf(name.c_str(), "run_%d.csv", &run) != 1 || name.find(".tmp.") != std::string::npos) continue;
      if (study.run_files.count(run))
        throw InputError(e.path().string() + ": run " + std::to_string(run) + " is also in " + study.run_files[run]);
      study.run_files[run] = e.path().string();
    }
  }
  if (study.run_files.empty()) throw InputError(shard_dirs[0] + "/runs: no run files");

  // Accumulate in run order: the sums, and so the bytes, do not depend on
  // how the runs were sharded.
  std::map<std::tuple<std::string, int, std::string>, Accumulator> acc;
  for (const auto& [run, path] : study.run_files) {
    CsvReader reader(path);
    const int ie = reader.RequireColumn("estimator"), is = reader.RequireColumn("scan"),
              ip = reader.RequireColumn("parameter"), ierr = reader.RequireColumn("error"),
              istd = reader.RequireColumn("std");
    while (reader.NextRow()) {
      const double scan = reader.Number(is);
      const double err = reader.Number(ierr);
      const std::string estimator(reader.Field(ie));
      Accumulator& a = acc[{estimator, static_cast<int>(scan), std::string(reader.Field(ip))}];
      const std::optional<double> sd =
          reader.Field(istd).empty() ? std::nullopt : std::optional<double>(reader.Number(istd));
      if (sd && !(*sd >= 0.0)) reader.Fail(istd, "must be >= 0 (or empty: not determined)");
      if (estimator == "crb") {
        if (sd) a.sum_sq += *sd * *sd, ++a.n;  // the bound's variance
        else a.undetermined = true;
        continue;
      }
      a.sum_sq += err * err;
      a.sum += err;
      a.max = std::max(a.max, err);
      ++a.n;
      if (sd && *sd > 0) a.nees_sum += (err / *sd) * (err / *sd), ++a.nees_n;
    }
  }
  const int runs = static_cast<int>(study.run_files.size());
  const int last_scan = study.meta["scans"].get<int>();
  std::vector<std::string> params;
  for (const auto& r : study.meta["radars"]) {
    for (Quantity q : kQuantities) params.push_back(r.get<std::string>() + "." + QuantitySuffix(q));
    // SPEC §6 studies only (absent from other studies' run files).
    params.push_back(r.get<std::string>() + "." + kTimeOffsetFileName);
    params.push_back(r.get<std::string>() + "." + kTimeOffsetDifferenceSuffix);
  }
  for (const char* p : {"fused.x_m", "fused.y_m", "fused.z_m", "raw.x_m", "raw.y_m", "raw.z_m"}) params.push_back(p);
  const std::vector<std::string> estimators = study.meta["estimators"].get<std::vector<std::string>>();

  auto crb3 = [&](int scan, const std::string& p) -> std::string {
    const auto it = acc.find({"crb", scan, p});
    if (it == acc.end() || it->second.n == 0 || it->second.undetermined) return "undetermined";
    char b[32];
    std::snprintf(b, sizeof b, "%.3f", std::sqrt(it->second.sum_sq / it->second.n));
    return b;
  };
  auto crb = [&](int scan, const std::string& p) -> std::string {
    const auto it = acc.find({"crb", scan, p});
    if (it == acc.end() || it->second.n == 0 || it->second.undetermined) return "";
    return FormatDouble(std::sqrt(it->second.sum_sq / it->second.n));
  };
  auto stats = [&](const std::string& est, int scan, const std::string& p) -> const Accumulator* {
    const bool raw = p.rfind("raw.", 0) == 0;
    const auto it = acc.find({raw ? "raw" : est, scan, p});
    return it == acc.end() || it->second.n == 0 ? nullptr : &it->second;
  };

  EnsureDirectory(out_dir);
  // The merged folder describes its study too (the same bytes as each
  // shard's study.json: parsed and dumped as ComputeMonteCarloRuns dumps it).
  WriteFileAtomically(out_dir + "/study.json", [&](std::ostream& os) { os << study.meta.dump(2) << "\n"; });
  WriteFileAtomically(out_dir + "/curves.csv", [&](std::ostream& os) {
    os << "estimator,scan,parameter,rmse,crb_std\n";
    for (const std::string& e : estimators)
      for (int scan = 1; scan <= last_scan; ++scan)
        for (const std::string& p : params) {
          const Accumulator* a = stats(e, scan, p);
          if (!a) continue;
          os << e << "," << scan << "," << p << "," << FormatDouble(std::sqrt(a->sum_sq / a->n)) << ","
             << crb(scan, p) << "\n";
        }
  });
  WriteFileAtomically(out_dir + "/summary.csv", [&](std::ostream& os) {
    os << "estimator,parameter,runs,rmse,mean_error,crb_std,nees\n";
    for (const std::string& e : estimators)
      for (const std::string& p : params) {
        const Accumulator* a = stats(e, last_scan, p);
        if (!a) continue;
        os << e << "," << p << "," << a->n << "," << FormatDouble(std::sqrt(a->sum_sq / a->n)) << ","
           << FormatDouble(a->sum / a->n) << "," << crb(last_scan, p) << ","
           << (a->nees_n > 0 ? FormatDouble(a->nees_sum / a->nees_n) : "") << "\n";
      }
  });

  // summary.md: the final numbers against the bound and the paper.
  const auto interval = NeesInterval(runs);
  std::ostringstream md;
  char buf[512];
  md << "# Monte Carlo: " << study.meta["problem"].get<std::string>() << ", " << runs << " runs\n\n";
  const bool section6 = study.meta.value("section6", false);
  if (section6) {
    md << "SPEC §6 problem (asynchronous scans, clock offsets, reference targets): the estimator is "
       << kTrajectoryEstimator
       << " (ML, rotation model, each target's trajectory in the simulator's white-acceleration model on "
          "the problem's scan interval, fusion-centre frame, tied to the run's reference reports if any), and "
          "the bound is the posterior covariance of that model at the run's true biases, clock offsets and "
          "trajectories (the trajectories eliminated), prior included. Evaluated at the last scan only.\n\n";
    if (study.meta.contains("skipped_estimators")) {
      md << "Skipped: the " << study.meta["skipped_estimators"].size()
         << " estimators of SPEC §5.7 (the paper's five filters and the four per-instant batch estimators): "
            "they pair plots of one scan instant and assume synchronised clocks, which this problem does not "
            "have.\n\n";
    }
    md << "`<radar>.time_offset_difference_s` is that radar's clock offset minus the first radar's. No "
          "`fused.*`/`raw.*` rows: the paper's fused position averages the radars' plots of one scan instant, "
          "and here no two radars measure at the same instant.\n\n";
  } else {
  md << "Filters: " << (study.meta["filter_geometry"] == "measured"
                             ? "as the paper has them (sensitivities at the measured plots)."
                             : "radreg's corrected filters (sensitivities at the fused target position).")
     << "\n\n";
  }
  md << (study.meta["truth_from_prior"].get<bool>()
             ? "Each run's true biases are drawn from the prior: the bound is the Bayesian one, a strict "
               "bound, and a consistent estimator's NEES lies in its 95% interval.\n\n"
             : "The true biases are the problem's fixed truth. Where the data are weak the MAP estimate "
               "leans on the prior, whose mean is not the truth: there it is biased, and its RMSE may "
               "fall below the bound (which assumes an unbiased use of the prior) or its NEES rise "
               "above 1.\n\n");
  std::snprintf(buf, sizeof buf,
                "At the last scan (%d). RMSE over runs; CRB: the Cramér-Rao bound (same prior); NEES: "
                "mean (error/own std)², 1 when consistent, 95%% interval for %d runs [%.2f, %.2f].\n\n",
                last_scan, runs, interval.first, interval.second);
  md << buf;
  md << "| quantity | estimator | RMSE | CRB | RMSE/CRB | NEES |\n|---|---|---|---|---|---|\n";
  for (const std::string& p : params) {
    if (p.rfind("raw.", 0) == 0) continue;
    for (const std::string& e : estimators) {
      const Accumulator* a = stats(e, last_scan, p);
      if (!a) continue;
      const double rmse = std::sqrt(a->sum_sq / a->n);
      const std::string c = crb(last_scan, p);
      std::string ratio = "", nees = "";
      if (!c.empty() && std::stod(c) > 0) {
        std::snprintf(buf, sizeof buf, "%.2f", rmse / std::stod(c));
        ratio = buf;
      }
      if (a->nees_n > 0) {
        const double v = a->nees_sum / a->nees_n;
        std::snprintf(buf, sizeof buf, "%.2f%s", v, v < interval.first || v > interval.second ? " (outside)" : "");
        nees = buf;
      }
      std::snprintf(buf, sizeof buf, "| %s | %s | %.4g | %s | %s | %s |\n", p.c_str(), e.c_str(), rmse,
                    c.empty() ? "" : Fmt4(std::stod(c)).c_str(), ratio.c_str(), nees.c_str());
      md << buf;
    }
  }
  if (section6) {
    WriteFileAtomically(out_dir + "/summary.md", [&](std::ostream& os) { os << md.str(); });
    return;
  }
  {
    // The ABCM's model error at each run's final solution (batch/model_error.h).
    std::ostringstream me;
    for (const std::string& e : estimators) {
      const Accumulator* shift = stats(e, last_scan, kModelErrorShiftRow);
      const Accumulator* warned = stats(e, last_scan, kModelErrorWarnedRow);
      const Accumulator* plot = stats(e, last_scan, kModelErrorPlotRow);
      if (!shift || !warned || !plot) continue;
      std::snprintf(buf, sizeof buf, "| %s | %d of %d (%.0f%%) | %.3g | %.3g | %.3g |\n", e.c_str(),
                    static_cast<int>(std::lround(warned->sum)), warned->n, 100.0 * warned->sum / warned->n,
                    shift->sum / shift->n, shift->max, plot->max);
      me << buf;
    }
    if (!me.str().empty()) {
      std::snprintf(buf, sizeof buf,
                    "\n## The ABCM's model error\n\nAt each run's final solution: the shift one Gauss-Newton step of "
                    "the exact rotation model would make, in the ABCM's reported std (largest over the free "
                    "parameters; a run is warned above %.1fσ), and the largest per-plot gap between the exact "
                    "model and the ABCM, in noise σ.\n\n",
                    kModelErrorWarningSigma);
      md << buf << "| estimator | runs warned | mean max shift (σ) | max shift (σ) | max plot gap (σ) |\n"
         << "|---|---|---|---|---|\n" << me.str();
    }
  }
  md << "\n## The paper's statements\n\n";
  auto rmse_of = [&](const std::string& e, const std::string& p) {
    const Accumulator* a = stats(e, last_scan, p);
    return a ? std::sqrt(a->sum_sq / a->n) : std::nan("");
  };
  for (const auto& rj : study.meta["radars"]) {
    const std::string r = rj.get<std::string>();
    const double amy = rmse_of("abcm-srukf", r + ".azimuth_minus_yaw_deg");
    const double el = rmse_of("abcm-srukf", r + ".elevation_deg");
    const double batch_amy = rmse_of("batch-ml-rotation", r + ".azimuth_minus_yaw_deg");
    if (!std::isnan(amy)) {
      std::snprintf(buf, sizeof buf,
                    "- %s, Δθ − Δϕ: the paper has ABCM-SRUKF's RMSE below 0.3°; here %.3f° — %s. The batch "
                    "(ML, rotation) reaches %.3f°, the bound %s°.\n",
                    r.c_str(), amy, amy < 0.3 ? "it holds" : "it does NOT hold", batch_amy,
                    crb3(last_scan, r + ".azimuth_minus_yaw_deg").c_str());
      md << buf;
    }
    if (!std::isnan(el)) {
      std::snprintf(buf, sizeof buf,
                    "- %s, Δε: the paper has ABCM-SRUKF reach about 0.8°; here %.3f° (%s); batch %.3f°, bound %s°.\n",
                    r.c_str(), el, std::abs(el - 0.8) < 0.3 ? "close to it" : el < 0.8 ? "better" : "worse",
                    rmse_of("batch-ml-rotation", r + ".elevation_deg"), crb3(last_scan, r + ".elevation_deg").c_str());
      md << buf;
    }
    for (const char* att : {"pitch_deg", "roll_deg"}) {
      std::ostringstream line;
      line << "- " << r << ", " << att << ": the paper calls pitch and roll poor for all models; RMSE here:";
      for (const std::string& e : estimators) {
        const double v = rmse_of(e, r + "." + att);
        if (!std::isnan(v)) {
          std::snprintf(buf, sizeof buf, " %s %.2f°,", e.c_str(), v);
          line << buf;
        }
      }
      line << " bound " << crb3(last_scan, r + "." + att) << "° (prior std 2°: the data add little).\n";
      md << line.str();
    }
  }
  {
    std::vector<std::pair<double, std::string>> z;
    for (const std::string& e : estimators) {
      const double v = rmse_of(e, "fused.z_m");
      if (!std::isnan(v)) z.push_back({v, e});
    }
    std::sort(z.begin(), z.end());
    md << "- Fused z (Figure 9): the paper has ABCM-SRUKF and OBEM correct the z-coordinate best; here, best first:";
    for (const auto& [v, e] : z) {
      std::snprintf(buf, sizeof buf, " %s %.0f m,", e.c_str(), v);
      md << buf;
    }
    std::snprintf(buf, sizeof buf, " raw %.0f m.\n", rmse_of(estimators.empty() ? "" : estimators[0], "raw.z_m"));
    md << buf;
  }
  WriteFileAtomically(out_dir + "/summary.md", [&](std::ostream& os) { os << md.str(); });
}

}  // namespace radreg
