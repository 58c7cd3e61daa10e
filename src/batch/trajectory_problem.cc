#include "batch/trajectory_problem.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <ceres/dynamic_autodiff_cost_function.h>
#include <ceres/normal_prior.h>
#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <glog/logging.h>

#include "batch/problem_blocks.h"
#include "util/solve_log.h"
#include "util/input_error.h"
#include "geodesy/geodesy.h"
#include "model/angles.h"
#include "residuals/plot_models.h"

namespace radreg {
namespace {

template <typename F>
auto WithModel(ModelKind kind, F&& f) {
  if (kind == ModelKind::kRotation) return f(RotationModel{});
  if (kind == ModelKind::kAbcmAboutZero) return f(AbcmAboutZeroModel{});
  return f(AbcmModel{});
}

// (mean of the clock offsets - held mean) / scale: kClockGaugeS where the
// common offset is estimated but would be an exact null direction,
// kHeldClockGaugeS where it is held (the header).
constexpr double kClockGaugeS = 1.0;
constexpr double kHeldClockGaugeS = 1e-3;
struct ClockGauge {
  double mean;
  int n;
  double scale;
  template <typename T>
  bool operator()(T const* const* dt, T* residual) const {
    T sum(0.0);
    for (int r = 0; r < n; ++r) sum += dt[r][0];
    residual[0] = (sum / double(n) - mean) / scale;
    return true;
  }
};

// Levenberg-Marquardt's first trust region. Ceres' default (1e4) damps the
// weakly determined directions (the clock offsets, the attitude biases the
// targets' kinematics barely see) for tens of iterations; as for the ML
// fast path (batch_problem.cc, kMlInitialTrustRegionRadius) a large one
// lets the first steps be Gauss-Newton steps, and LM still shrinks the
// region when a step fails. Measured on chen2012_adsb run 0 (README).
constexpr double kTrajectoryInitialTrustRegionRadius = 1e8;

// Ceres' relative function tolerance for this solve (at least). Near the
// optimum Gauss-Newton converges only linearly here (the cost's curvature
// along the weakly determined, nonlinear directions — attitude against
// elevation offset, the range-scale trade — is not in JᵀJ): on
// chen2012_adsb the cost is final to 1e-7 after 3 iterations, then falls by
// a factor ~0.3 per iteration for another ~25, ending in rounding-level
// rejected steps. Stopping when an iteration gains less than 1e-10 of the
// cost leaves ≲ 1e-10·cost·0.3/0.7 to gain, i.e. a distance from the optimum
// of ~sqrt(2·1e-10·cost) ≲ 1e-3 posterior σ (measured: 1e-5 σ on every
// bias of a 60-scan run), for a third of the iterations (README).
constexpr double kTrajectoryFunctionTolerance = 1e-10;

// Plots closer in time than this are one sample of a radar's track.
constexpr double kSameStampS = 1e-6;

// The acceleration grid's bounds (the constructor's check).
constexpr int kTrajectoryIntervalsPerStamp = 4;
constexpr long kMaxTrajectoryIntervals = 1000000;
constexpr double kMaxTrajectoryOriginLeadS = 1e6;

// After each accepted step (its Jacobian evaluation is at the new iterate)
// the fast path's solves start from that iterate's trajectories: a trial
// point started from the problem's start re-solved every trajectory from
// scratch and cost ~3 evaluations with Jacobians (docs/trajectory.md).
class WarmStart final : public ceres::IterationCallback {
 public:
  explicit WarmStart(TrajectoryNormalEquations* f) : f_(f) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
    if (s.step_is_successful) f_->StartFromLast();
    return ceres::SOLVER_CONTINUE;
  }

 private:
  TrajectoryNormalEquations* f_;
};

}  // namespace

double DefaultTrajectoryInterval(const CalibrationData& data) {
  std::vector<std::vector<double>> stamps(data.radar_ids.size());
  for (const PlotGeometry& g : data.plots) stamps[g.radar].push_back(g.time_s);
  double best = 0.0;
  for (auto& s : stamps) {
    std::sort(s.begin(), s.end());
    std::vector<double> d;
    for (size_t k = 1; k < s.size(); ++k)
      if (s[k] - s[k - 1] > kSimultaneousWindowS) d.push_back(s[k] - s[k - 1]);
    if (d.empty()) continue;
    std::nth_element(d.begin(), d.begin() + d.size() / 2, d.end());
    const double median = d[d.size() / 2];
    if (best == 0.0 || median < best) best = median;
  }
  return best;
}

void TrajectoryProblem::SelectReferences(const CalibrationData& data, const std::vector<ReferencePoint>& given,
                                         double reach_s) {
  const size_t num_targets = data.target_ids.size();
  std::vector<double> lo(num_targets, 1e300), hi(num_targets, -1e300);
  double plots_lo = 1e300, plots_hi = -1e300;
  for (const PlotGeometry& g : data.plots) {
    lo[g.target] = std::min(lo[g.target], g.time_s);
    hi[g.target] = std::max(hi[g.target], g.time_s);
    plots_lo = std::min(plots_lo, g.time_s);
    plots_hi = std::max(plots_hi, g.time_s);
  }
  double refs_lo = 1e300, refs_hi = -1e300;
  for (const ReferencePoint& ref : given) {
    if (ref.target < 0 || ref.target >= static_cast<int>(num_targets))
      throw InputError("reference report for a target that has no plots (line " + std::to_string(ref.line) + ")");
    refs_lo = std::min(refs_lo, ref.time_s);
    refs_hi = std::max(refs_hi, ref.time_s);
    if (ref.time_s >= lo[ref.target] - reach_s && ref.time_s <= hi[ref.target] + reach_s) {
      references_.push_back(ref);
    } else {
      ++references_excluded_;
    }
  }
  if (!given.empty() && references_.empty()) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "--reference: none of the %zu reference reports lies within %.3g s of its target's plots "
                  "(reports at %.6g .. %.6g s, plots at %.6g .. %.6g s): the reference file's clock does not "
                  "match the plot log's",
                  given.size(), reach_s, refs_lo, refs_hi, plots_lo, plots_hi);
    throw InputError(buf);
  }
}

TrajectoryProblem::TrajectoryProblem(const CalibrationData& data, const Sensors& sensors,
                                     const BatchOptions& options, const std::vector<BiasVector>& start,
                                     const std::vector<double>& start_time_offsets)
    : data_(data), options_(options), problem_(std::make_unique<ceres::Problem>()) {
  if (options.loss != LossKind::kNone)
    throw InputError("--loss: robust losses are not supported with --formulation trajectory yet");
  const int num_radars = static_cast<int>(data.radar_ids.size());
  CHECK_EQ(static_cast<int>(start.size()), num_radars);
  biases_ = start;
  fixed_.resize(num_radars);
  time_offsets_.assign(num_radars, 0.0);
  time_offset_free_.assign(num_radars, false);
  double margin = 0.0;
  for (int r = 0; r < num_radars; ++r) {
    const RadarSensor& s = sensors.radars[data.sensor_index[r]];
    fixed_[r] = s.fixed;
    for (int b = 0; b < kNumBiases; ++b)
      if (s.fixed[b]) biases_[r][b] = s.prior_mean[b];
    time_offset_free_[r] = s.time_offset_estimated;
    time_offsets_[r] = (s.time_offset_estimated && !start_time_offsets.empty())
                           ? start_time_offsets[r]
                           : s.time_offset_prior_mean_s;
    double m = std::abs(s.time_offset_prior_mean_s);
    if (s.time_offset_estimated)
      m += s.time_offset_prior_std_s ? 3.0 * *s.time_offset_prior_std_s : 1.0;
    margin = std::max({margin, m, std::abs(time_offsets_[r])});
  }

  // The frame: the fusion centre, by default the first radar at its first plot.
  if (options.trajectory.frame_origin) {
    frame_origin_ = *options.trajectory.frame_origin;
  } else {
    const PlotGeometry* first = nullptr;
    for (const PlotGeometry& g : data.plots)
      if (g.radar == 0 && (first == nullptr || g.time_s < first->time_s)) first = &g;
    if (first) frame_origin_ = GeodeticFromEcef(first->radar_ecef);
  }
  const LocalEnuFrame enu(frame_origin_);
  frame_.origin_ecef = enu.origin_ecef();
  frame_.ecef_from_enu = enu.ecef_from_enu();

  // The grid.
  const double interval = options.trajectory.interval_s > 0.0 ? options.trajectory.interval_s
                                                              : DefaultTrajectoryInterval(data);
  if (!(interval > 0.0)) {
    throw InputError(
        "--trajectory_interval_s: no radar has plots at two times, so the interval of the "
        "trajectory model cannot be derived from the log: give it");
  }
  SelectReferences(data, options.trajectory.reference, margin + interval);
  double t_min = 1e300, t_max = -1e300;
  for (const PlotGeometry& g : data.plots) t_min = std::min(t_min, g.time_s), t_max = std::max(t_max, g.time_s);
  for (const ReferencePoint& ref : references_)
    t_min = std::min(t_min, ref.time_s), t_max = std::max(t_max, ref.time_s);
  if (t_min > t_max) t_min = t_max = 0.0;
  const double k0 = std::floor((t_min - margin) / interval);
  const double k1 = std::ceil((t_max + margin) / interval);
  // Bound the grid before anything is allocated for it: every target holds
  // 3 accelerations per interval (and the solver a band matrix of them), and
  // an interval much shorter than the spacing of the plots' times only adds
  // accelerations that no plot sees (their prior alone fixes them).
  {
    std::vector<double> stamps;
    stamps.reserve(data.plots.size());
    for (const PlotGeometry& g : data.plots) stamps.push_back(g.time_s);
    std::sort(stamps.begin(), stamps.end());
    long distinct = 0;
    for (size_t k = 0; k < stamps.size(); ++k) distinct += (k == 0 || stamps[k] - stamps[k - 1] > kSameStampS);
    const double limit = std::min(double(kMaxTrajectoryIntervals), double(kTrajectoryIntervalsPerStamp * distinct + 16));
    const double intervals = k1 - k0;
    if (!(intervals <= limit)) {
      char buf[500];
      std::snprintf(buf, sizeof buf,
                    "--trajectory_interval_s: an interval of %.6g s makes %.3g acceleration intervals over the "
                    "%.6g s the model spans, more than %.0f (%d per distinct plot time, %ld of them, at most "
                    "%ld): the accelerations between the plots' times are seen by no plot; give a longer "
                    "interval (0: the radars' scan interval)",
                    interval, intervals, t_max - t_min + 2 * margin, limit, kTrajectoryIntervalsPerStamp,
                    distinct, kMaxTrajectoryIntervals);
      throw InputError(buf);
    }
    // The grid's origin k0·T (a multiple of T) must stay near the data, where
    // the trajectories' polynomials in the time since it keep their
    // precision.
    const double lead = (t_min - margin) - k0 * interval;
    if (!(lead <= kMaxTrajectoryOriginLeadS)) {
      char buf[400];
      std::snprintf(buf, sizeof buf,
                    "--trajectory_interval_s: an interval of %.6g s puts the acceleration grid's origin %.3g s "
                    "before the first plot, more than %.0g s; give a shorter interval",
                    interval, lead, kMaxTrajectoryOriginLeadS);
      throw InputError(buf);
    }
  }
  grid_ = WhiteAccelerationGrid(k0 * interval, interval, std::max(1, static_cast<int>(k1 - k0)));

  // Each radar's track from its own plots.
  {
    std::vector<std::vector<int>> by_radar(num_radars);
    for (size_t i = 0; i < data.plots.size(); ++i) by_radar[data.plots[i].radar].push_back(static_cast<int>(i));
    for (int r = 0; r < num_radars; ++r) {
      auto& v = by_radar[r];
      std::stable_sort(v.begin(), v.end(),
                       [&](int a, int b) { return data.plots[a].time_s < data.plots[b].time_s; });
      std::vector<RadarTrack::Sample> samples;
      for (int i : v) {
        const PlotGeometry& g = data.plots[i];
        if (!samples.empty() && g.time_s - samples.back().time_s <= kSameStampS) continue;
        RadarTrack::Sample s;
        s.time_s = g.time_s;
        s.ecef_relative = g.radar_ecef - frame_.origin_ecef;
        const Geodetic position = GeodeticFromEcef(g.radar_ecef);
        s.lat_rad = DegToRad(position.lat_deg);
        s.lon_rad = DegToRad(position.lon_deg);
        s.heading = g.attitude.heading;
        s.pitch = g.attitude.pitch;
        s.roll = g.attitude.roll;
        samples.push_back(s);
      }
      tracks_.emplace_back(samples, frame_.origin_ecef);
    }
  }

  for (int r = 0; r < num_radars; ++r) {
    problem_->AddParameterBlock(biases_[r].data(), kNumBiases);
    problem_->AddParameterBlock(&time_offsets_[r], 1);
    column_of_block_[biases_[r].data()] = kNumBiases * r;
    column_of_block_[&time_offsets_[r]] = kNumBiases * num_radars + r;
  }

  // Targets.
  std::vector<std::vector<int>> by_target(data.target_ids.size());
  const double abcm_limit = DegToRad(options.abcm_max_elevation_deg);
  for (size_t i = 0; i < data.plots.size(); ++i) {
    const PlotGeometry& g = data.plots[i];
    if (IsAbcm(options.model) && !AbcmUsable(g.abcm, abcm_limit)) {
      ++plots_excluded_abcm_;
      continue;
    }
    by_target[g.target].push_back(static_cast<int>(i));
  }
  std::vector<int> eligible;
  for (size_t t = 0; t < by_target.size(); ++t) {
    double lo = 1e300, hi = -1e300;
    for (int i : by_target[t]) lo = std::min(lo, data.plots[i].time_s), hi = std::max(hi, data.plots[i].time_s);
    if (!by_target[t].empty() && hi - lo > kSameStampS) {
      eligible.push_back(static_cast<int>(t));
    } else if (!by_target[t].empty()) {
      ++targets_skipped_;
    }
  }
  targets_.reserve(eligible.size());
  // Every trajectory block in one array, in target order: Ceres orders the
  // blocks of an ordering group by address, and that order is the Schur
  // complement's summation order, so separate allocations would make the
  // solution's last bits depend on the heap (runs must be pure functions
  // of their inputs: the Monte Carlo's shards merge byte-identically).
  trajectory_storage_.assign(eligible.size() * grid_.block_size(), 0.0);
  auto motion_sigma = [&](int t) {
    const std::string& id = data.target_ids[t];
    auto it = sensors.target_motion.find(id);
    if (it == sensors.target_motion.end()) it = sensors.target_motion.find("default");
    if (it == sensors.target_motion.end()) return Eigen::Vector3d::Constant(kDefaultTrajectoryAccelNoiseMps2).eval();
    return Eigen::Vector3d(it->second.accel_noise_mps2[0], it->second.accel_noise_mps2[1],
                           it->second.accel_noise_mps2[2]);
  };
  if (!options.reference_autodiff && !eligible.empty()) {
    fast_ = new TrajectoryNormalEquations(data, options.model, grid_, frame_, &tracks_, options.threads);
  }
  for (int t : eligible) {
    targets_.emplace_back();
    TargetModel& m = targets_.back();
    m.target = t;
    m.sigma = motion_sigma(t);
    // Start: a straight line fitted to the positions the plots imply at the
    // starting biases and clock offsets.
    const std::vector<int>& plots = by_target[t];
    double s0 = 0, s1 = 0, s2 = 0;
    Eigen::Vector3d y0 = Eigen::Vector3d::Zero(), y1 = Eigen::Vector3d::Zero();
    std::map<int, int> radars_seen;
    for (int i : plots) {
      const PlotGeometry& g = data.plots[i];
      ++radars_seen[g.radar];
      const Eigen::Vector3d rel = WithModel(options.model, [&](auto model) -> Eigen::Vector3d {
        return PlotEcefRelative<decltype(model)>(g, biases_[g.radar].data(), frame_.origin_ecef);
      });
      const Eigen::Vector3d x = frame_.ecef_from_enu.transpose() * rel;
      const double s = g.time_s - time_offsets_[g.radar] - grid_.origin_s();
      s0 += 1, s1 += s, s2 += s * s;
      y0 += x, y1 += s * x;
    }
    const double det = s0 * s2 - s1 * s1;
    const Eigen::Vector3d v = det > 0 ? Eigen::Vector3d((s0 * y1 - s1 * y0) / det) : Eigen::Vector3d::Zero();
    m.anchor_enu = (y0 - s1 * v) / s0;
    if (radars_seen.size() >= 2) ++targets_multi_radar_;
    m.block = trajectory_storage_.data() + (targets_.size() - 1) * grid_.block_size();
    for (int a = 0; a < 3; ++a) m.block[3 + a] = v[a];
    double* block = m.block;
    // The columns of the block the motion prior frees (an axis with σ = 0
    // holds its accelerations at 0).
    std::vector<int> held;
    for (int c = 0; c < grid_.block_size(); ++c)
      (c >= 6 && !(m.sigma[(c - 6) % 3] > 0.0) ? held : m.free_columns).push_back(c);
    if (fast_) {
      std::vector<const ReferencePoint*> refs;
      for (const ReferencePoint& ref : references_)
        if (ref.target == t) refs.push_back(&ref);
      references_used_ += static_cast<int>(refs.size());
      plots_used_ += static_cast<int>(plots.size());
      fast_->AddTarget(plots, m.anchor_enu, m.sigma, refs, block);
      continue;
    }
    problem_->AddParameterBlock(block, grid_.block_size());
    for (int i : plots) {
      const PlotGeometry& g = data.plots[i];
      ceres::CostFunction* cost = WithModel(options.model, [&](auto model) -> ceres::CostFunction* {
        return new TrajectoryPlotCost<decltype(model)>(g, &tracks_[g.radar], frame_, m.anchor_enu, grid_);
      });
      m.residuals.push_back(problem_->AddResidualBlock(cost, nullptr, biases_[g.radar].data(),
                                                       &time_offsets_[g.radar], block));
      ++plots_used_;
    }
    auto* prior = new TrajectoryMotionPrior(grid_, m.sigma);
    if (prior->empty()) {
      delete prior;
    } else {
      m.residuals.push_back(problem_->AddResidualBlock(prior, nullptr, block));
    }
    for (const ReferencePoint& ref : references_) {
      if (ref.target != t) continue;
      m.residuals.push_back(problem_->AddResidualBlock(
          new ReferenceResidual(ref, frame_, m.anchor_enu, grid_), nullptr, block));
      ++references_used_;
    }
    if (!held.empty()) problem_->SetManifold(block, new ceres::SubsetManifold(grid_.block_size(), held));
  }

  if (fast_) {
    fast_->Finish();
    problem_->AddResidualBlock(fast_, nullptr, FastPathBlocks());
  }

  // Priors and held parameters.
  for (int r = 0; r < num_radars; ++r) {
    const RadarSensor& s = sensors.radars[data.sensor_index[r]];
    if (const auto prior = AddBiasPriorAndHold(problem_.get(), s, fixed_[r], biases_[r].data()))
      prior_blocks_.push_back(*prior);
    if (!time_offset_free_[r]) {
      problem_->SetParameterBlockConstant(&time_offsets_[r]);
    } else if (s.time_offset_prior_std_s) {
      ceres::Matrix at(1, 1);
      at(0, 0) = 1.0 / *s.time_offset_prior_std_s;
      ceres::Vector mt(1);
      mt[0] = s.time_offset_prior_mean_s;
      prior_blocks_.push_back(
          problem_->AddResidualBlock(new ceres::NormalPrior(at, mt), nullptr, &time_offsets_[r]));
    }
  }
  // Gauge: with every clock offset free and no reference report the
  // common offset is held (the header); with estimate_common_offset and no
  // prior either, it is an exact null direction for targets at constant
  // velocity, on which the reduced system's Cholesky factorisation fails
  // once the damping vanishes: the solve then holds the offsets' mean near
  // its start by a residual (mean - start mean) / kClockGaugeS, which is
  // not information and is left out of Information().
  bool all_free = num_radars >= 1 && options.trajectory.reference.empty();
  bool all_priors = true;
  for (int r = 0; r < num_radars; ++r) {
    const RadarSensor& s = sensors.radars[data.sensor_index[r]];
    all_free &= static_cast<bool>(time_offset_free_[r]);
    all_priors &= s.time_offset_prior_std_s.has_value();
  }
  common_offset_held_ = all_free && !options.trajectory.estimate_common_offset;
  const bool soft_gauge = all_free && options.trajectory.estimate_common_offset && !all_priors && num_radars >= 2;
  if (common_offset_held_ || soft_gauge) {
    double mean = 0.0;
    for (int r = 0; r < num_radars; ++r) {
      const RadarSensor& s = sensors.radars[data.sensor_index[r]];
      mean += (common_offset_held_ && all_priors ? s.time_offset_prior_mean_s : time_offsets_[r]) / num_radars;
    }
    std::vector<double*> blocks;
    for (double& t : time_offsets_) blocks.push_back(&t);
    auto* cost = new ceres::DynamicAutoDiffCostFunction<ClockGauge>(
        new ClockGauge{mean, num_radars, common_offset_held_ ? kHeldClockGaugeS : kClockGaugeS});
    for (int r = 0; r < num_radars; ++r) cost->AddParameterBlock(1);
    cost->SetNumResiduals(1);
    problem_->AddResidualBlock(cost, nullptr, blocks);
  }
  std::ostringstream what;
  what << "trajectory model: " << targets_.size() << " targets, T = " << grid_.interval_s() << " s, "
       << grid_.intervals() << " intervals from " << grid_.origin_s() << " s, " << plots_used_ << " plots, "
       << references_used_ << " reference reports";
  SolveLog(options_.log_per_solve, SolveLogLevel::kInfo, what.str());
}

ceres::Solver::Summary TrajectoryProblem::Solve() {
  ceres::Solver::Options o = BaseSolverOptions(options_);
  if (fast_) {
    // A problem in the biases and clock offsets only (8 per radar).
    o.linear_solver_type = ceres::DENSE_QR;
    o.initial_trust_region_radius = kTrajectoryInitialTrustRegionRadius;
    WarmStart warm(fast_);
    o.callbacks.push_back(&warm);
    ceres::Solver::Summary summary;
    ceres::Solve(o, problem_.get(), &summary);
    VLOG(1) << summary.FullReport();
    if (summary.IsSolutionUsable()) polish_ = PolishMinimum(problem_.get(), options_.threads);
    // The trajectories at the final biases (the last evaluation may have
    // been of a rejected step).
    const std::vector<double*> params = FastPathBlocks();
    fast_->Accumulate(params.data(), false, true);
    for (size_t i = 0; i < targets_.size(); ++i) fast_->GetBlock(static_cast<int>(i), targets_[i].block);
    return summary;
  }
  if (!targets_.empty()) {
    o.linear_solver_type = ceres::DENSE_SCHUR;
    o.initial_trust_region_radius = kTrajectoryInitialTrustRegionRadius;
    o.function_tolerance = std::max(o.function_tolerance, kTrajectoryFunctionTolerance);
    auto* ordering = new ceres::ParameterBlockOrdering;
    for (auto& t : targets_) ordering->AddElementToGroup(t.block, 0);
    // One group per bias and clock-offset block, in radar order: within a
    // group Ceres orders by address, and biases_ and time_offsets_ are two
    // allocations (see trajectory_storage_).
    int group = 1;
    for (size_t r = 0; r < biases_.size(); ++r) {
      ordering->AddElementToGroup(biases_[r].data(), group++);
      ordering->AddElementToGroup(&time_offsets_[r], group++);
    }
    o.linear_solver_ordering.reset(ordering);
  } else {
    o.linear_solver_type = ceres::DENSE_QR;
  }
  ceres::Solver::Summary summary;
  ceres::Solve(o, problem_.get(), &summary);
  VLOG(1) << summary.FullReport();
  return summary;
}

BiasInformation TrajectoryProblem::Information() const {
  const int num_radars = static_cast<int>(biases_.size());
  const int n = (kNumBiases + 1) * num_radars;
  BiasInformation info;
  info.data = Eigen::MatrixXd::Zero(n, n);
  info.prior = Eigen::MatrixXd::Zero(n, n);
  std::vector<double*> blocks;
  std::vector<RowMajorMatrix> jac;
  if (fast_) {
    // At the trajectories as they are (solved, started or set).
    const std::vector<double*> params = FastPathBlocks();
    const NormalEquations ne = fast_->Accumulate(params.data(), true, false);
    const auto& slots = fast_->slot_radars();
    auto column = [&](int slot_column) {
      const int s = slot_column / TrajectoryNormalEquations::kSlotSize;
      const int b = slot_column % TrajectoryNormalEquations::kSlotSize;
      return b < kNumBiases ? kNumBiases * slots[s] + b : kNumBiases * num_radars + slots[s];
    };
    for (int i = 0; i < ne.jtj.rows(); ++i)
      for (int j = 0; j < ne.jtj.cols(); ++j) info.data(column(i), column(j)) = ne.jtj(i, j);
  }
  // The joint problem: each trajectory's Schur complement from its blocks.
  const std::vector<TargetModel> none;
  for (const TargetModel& m : fast_ ? none : targets_) {
    const int nf = static_cast<int>(m.free_columns.size());
    Eigen::MatrixXd hxx = Eigen::MatrixXd::Zero(nf, nf);
    Eigen::MatrixXd hxb = Eigen::MatrixXd::Zero(nf, n);
    for (ceres::ResidualBlockId id : m.residuals) {
      EvaluateResidualBlock(*problem_, id, &blocks, &jac);
      const int rows = static_cast<int>(jac[0].rows());
      Eigen::MatrixXd jb = Eigen::MatrixXd::Zero(rows, n);
      Eigen::MatrixXd jx(rows, nf);
      bool any_bias = false;
      for (size_t p = 0; p < blocks.size(); ++p) {
        const auto it = column_of_block_.find(blocks[p]);
        if (it != column_of_block_.end()) {
          jb.middleCols(it->second, jac[p].cols()) += jac[p];
          any_bias = true;
        } else {
          for (int c = 0; c < nf; ++c) jx.col(c) = jac[p].col(m.free_columns[c]);
        }
      }
      hxx.noalias() += jx.transpose() * jx;
      if (any_bias) {
        info.data.noalias() += jb.transpose() * jb;
        hxb.noalias() += jx.transpose() * jb;
      }
    }
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(hxx);
    if (ldlt.info() == Eigen::Success && ldlt.isPositive() && ldlt.vectorD().minCoeff() > 0.0) {
      info.data.noalias() -= hxb.transpose() * ldlt.solve(hxb);
    } else {
      info.data.noalias() -= hxb.transpose() * hxx.completeOrthogonalDecomposition().pseudoInverse() * hxb;
    }
  }
  info.data = 0.5 * (info.data + info.data.transpose()).eval();
  if (common_offset_held_) {
    // No data information along the common shift u of the offsets: the
    // data seen as a function of the biases and the offsets' differences.
    Eigen::MatrixXd p = Eigen::MatrixXd::Identity(n, n);
    for (int i = 0; i < num_radars; ++i)
      for (int j = 0; j < num_radars; ++j) p(kNumBiases * num_radars + i, kNumBiases * num_radars + j) -= 1.0 / num_radars;
    info.data = (p.transpose() * info.data * p).eval();
    info.data = 0.5 * (info.data + info.data.transpose()).eval();
  }
  for (ceres::ResidualBlockId id : prior_blocks_) {
    EvaluateResidualBlock(*problem_, id, &blocks, &jac);
    const int c = column_of_block_.at(blocks[0]);
    const int k = static_cast<int>(jac[0].cols());
    info.prior.block(c, c, k, k) += jac[0].transpose() * jac[0];
  }
  return info;
}

std::vector<double*> TrajectoryProblem::FastPathBlocks() const {
  std::vector<double*> blocks;
  for (int r : fast_->slot_radars()) {
    blocks.push_back(const_cast<double*>(biases_[r].data()));
    blocks.push_back(const_cast<double*>(&time_offsets_[r]));
  }
  return blocks;
}

void TrajectoryProblem::SetTrajectory(int i, const Eigen::Vector3d& position_at_origin_enu,
                                      const Eigen::Vector3d& velocity_enu,
                                      const std::vector<Eigen::Vector3d>& accelerations) {
  TargetModel& m = targets_.at(i);
  std::fill(m.block, m.block + grid_.block_size(), 0.0);
  for (int a = 0; a < 3; ++a) {
    m.block[a] = position_at_origin_enu[a] - m.anchor_enu[a];
    m.block[3 + a] = velocity_enu[a];
  }
  const int n = std::min(grid_.intervals(), static_cast<int>(accelerations.size()));
  for (int k = 0; k < n; ++k)
    for (int a = 0; a < 3; ++a) m.block[WhiteAccelerationGrid::AccelerationIndex(k) + a] = accelerations[k][a];
  if (fast_) fast_->SetBlock(i, m.block);
}

bool TrajectoryProblem::TargetEcef(int target, double t, Eigen::Vector3d* ecef) const {
  for (const TargetModel& m : targets_) {
    if (m.target != target) continue;
    Eigen::Vector3d p;
    grid_.Evaluate(m.block, t, &p, nullptr);
    *ecef = frame_.origin_ecef + frame_.ecef_from_enu * (m.anchor_enu + p);
    return true;
  }
  return false;
}

}  // namespace radreg
