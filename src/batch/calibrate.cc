#include "batch/calibrate.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <utility>

#include <glog/logging.h>

#include "batch/information.h"
#include "batch/reduced/ml_normal_equations.h"
#include "util/parallel_for.h"
#include "util/solve_log.h"
#include "batch/model_error.h"
#include "batch/trajectory_problem.h"
#include "model/angles.h"

namespace radreg {

const char* DeterminedByName(DeterminedBy d) {
  switch (d) {
    case DeterminedBy::kData: return "data";
    case DeterminedBy::kDataAndPrior: return "data+prior";
    case DeterminedBy::kPrior: return "prior";
    case DeterminedBy::kNothing: return "nothing";
    case DeterminedBy::kFixed: return "fixed";
  }
  return "?";
}

std::vector<BiasVector> PriorMeans(const CalibrationData& data, const Sensors& sensors) {
  std::vector<BiasVector> m;
  for (int s : data.sensor_index) m.push_back(sensors.radars[s].prior_mean);
  return m;
}

namespace {

// What the report and the observability words say of each radar's plots:
// coverage (RadarCoverage) and context (RadarContext). One pass over the
// plots on the loading threads, in chunks reduced in chunk order (the
// result does not depend on the number of threads); at 2·10⁶ plots the
// three serial passes it replaces streamed the 392-byte PlotGeometry
// three times (0.17 s).
struct PlotSummary {
  std::vector<RadarCoverage> coverage;
  std::vector<RadarContext> contexts;
};

PlotSummary SummarisePlots(const CalibrationData& data) {
  const size_t radars = data.radar_ids.size();
  const long n = static_cast<long>(data.plots.size());
  constexpr long kChunk = 1 << 16;
  const int chunks = ChunkCount(n, kChunk);
  const int threads = LoadingThreads();
  struct Part {
    long plots = 0;
    long first = -1;  // the radar's first plot in the chunk
    double elevation_min = 1e300, elevation_max = -1e300, range_min = 1e300, range_max = -1e300;
    Eigen::Vector3d ecef_sum = Eigen::Vector3d::Zero();
  };
  // parts[c * radars + r]; then each radar's azimuths (degrees in [0, 360))
  // at its chunks' offsets.
  std::vector<Part> parts(static_cast<size_t>(chunks) * radars);
  ParallelForChunks(chunks, threads, [&](int c) {
    Part* part = parts.data() + static_cast<size_t>(c) * radars;
    for (long i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) ++part[data.plots[i].radar].plots;
  });
  std::vector<std::vector<double>> az(radars);
  std::vector<long> offset(parts.size(), 0);
  for (size_t r = 0; r < radars; ++r) {
    long total = 0;
    for (int c = 0; c < chunks; ++c) {
      offset[static_cast<size_t>(c) * radars + r] = total;
      total += parts[static_cast<size_t>(c) * radars + r].plots;
    }
    az[r].resize(total);
  }
  ParallelForChunks(chunks, threads, [&](int c) {
    Part* part = parts.data() + static_cast<size_t>(c) * radars;
    std::vector<long> next(offset.begin() + static_cast<long>(c) * radars,
                           offset.begin() + static_cast<long>(c + 1) * radars);
    for (long i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
      const PlotGeometry& g = data.plots[i];
      Part& v = part[g.radar];
      if (v.first < 0) v.first = i;
      az[g.radar][next[g.radar]++] = RadToDeg(WrapTwoPi(g.measured.azimuth));
      v.elevation_min = std::min(v.elevation_min, g.measured.elevation);
      v.elevation_max = std::max(v.elevation_max, g.measured.elevation);
      v.range_min = std::min(v.range_min, g.measured.range);
      v.range_max = std::max(v.range_max, g.measured.range);
      v.ecef_sum += g.radar_ecef;
    }
  });
  PlotSummary out;
  out.coverage.resize(radars);
  out.contexts.resize(radars);
  for (size_t r = 0; r < radars; ++r) {
    RadarCoverage& v = out.coverage[r];
    RadarContext& ctx = out.contexts[r];
    double elevation_min = 1e300, elevation_max = -1e300;
    v.range_min_m = 1e300;
    v.range_max_m = -1e300;
    long first = -1;
    for (int c = 0; c < chunks; ++c) {
      const Part& p = parts[static_cast<size_t>(c) * radars + r];
      if (p.plots == 0) continue;
      if (first < 0) first = p.first;
      v.plots += static_cast<int>(p.plots);
      elevation_min = std::min(elevation_min, p.elevation_min);
      elevation_max = std::max(elevation_max, p.elevation_max);
      v.range_min_m = std::min(v.range_min_m, p.range_min);
      v.range_max_m = std::max(v.range_max_m, p.range_max);
      ctx.mean_ecef += p.ecef_sum;
    }
    v.elevation_min_deg = v.plots ? RadToDeg(elevation_min) : 1e300;
    v.elevation_max_deg = v.plots ? RadToDeg(elevation_max) : -1e300;
    v.range_mean_m = data.mean_range_m[r];
    if (v.plots) {
      ctx.mean_ecef /= v.plots;
      ctx.ecef_from_enu = data.plots[first].ecef_from_enu;
    }
  }
  ParallelForChunks(static_cast<int>(radars), threads, [&](int r) {
    if (!az[r].empty()) out.coverage[r].azimuth_span_deg = 360.0 - LargestCircularGapDeg(az[r]);
  });
  for (size_t r = 0; r < radars; ++r) {
    RadarContext& ctx = out.contexts[r];
    const RadarCoverage& v = out.coverage[r];
    ctx.min_range_m = v.range_min_m;
    ctx.max_range_m = v.range_max_m;
    ctx.mean_range_m = v.range_mean_m;
    ctx.azimuth_span_deg = v.azimuth_span_deg;
  }
  return out;
}

void FinishResult(const CalibrationData& data, const BiasInformation& info, CalibrationResult* result);

// What every result says of its input before anything is estimated.
CalibrationResult ResultFor(const CalibrationData& data, const Sensors& sensors, const BatchOptions& options) {
  CalibrationResult res;
  res.options = options;
  res.radar_ids = data.radar_ids;
  res.mean_range_m = data.mean_range_m;
  res.plots_total = static_cast<int>(data.plots.size());
  res.sensors_without_plots = data.sensors_without_plots;
  for (int s : data.sensor_index) res.sensors.push_back(sensors.radars[s]);
  return res;
}

// The time of the information step (the information matrix, the
// covariance and the observability report: FinishResult), logged with the
// solver's report.
void LogInformationSeconds(const BatchOptions& options, std::chrono::steady_clock::time_point start) {
  char buf[120];
  std::snprintf(buf, sizeof buf, "information, covariance and observability: %.3f s",
                std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  SolveLog(options.log_per_solve, SolveLogLevel::kInfo, buf);
}

// The trajectory formulation's part of RunBatch: builds and solves the
// problem, fills the counts, estimates and parameter space of *res and
// returns the information.
BiasInformation RunTrajectory(const CalibrationData& data, const Sensors& sensors,
                              const BatchOptions& options, bool solve,
                              const std::vector<BiasVector>& start,
                              const std::vector<double>& start_time_offsets, CalibrationResult* res,
                              std::chrono::steady_clock::time_point* information_start,
                              const std::function<void(TrajectoryProblem*)>& set_trajectories = nullptr) {
  TrajectoryProblem tp(data, sensors, options, start, start_time_offsets);
  if (set_trajectories) set_trajectories(&tp);
  res->plots_used = tp.plots_used();
  res->multi_radar_groups = tp.targets_multi_radar();
  res->single_radar_groups = tp.targets_used() - tp.targets_multi_radar();
  res->plots_excluded_abcm = tp.plots_excluded_abcm();
  CalibrationResult::TrajectorySummary ts;
  ts.interval_s = tp.grid().interval_s();
  ts.origin_s = tp.grid().origin_s();
  ts.intervals = tp.grid().intervals();
  ts.frame_origin = tp.frame_origin();
  ts.targets = tp.targets_used();
  ts.targets_multi_radar = tp.targets_multi_radar();
  ts.targets_skipped = tp.targets_skipped();
  ts.references_used = tp.references_used();
  ts.references_excluded = tp.references_excluded();
  res->trajectory = ts;
  if (ts.references_excluded > 0) {
    res->warnings.push_back(std::to_string(ts.references_excluded) +
                            " reference reports excluded: farther in time from their target's plots than the "
                            "clock-offset margin plus one trajectory interval (the reference file's clock may "
                            "not match the plot log's)");
  }
  if (res->plots_excluded_abcm > 0) {
    res->warnings.push_back(std::to_string(res->plots_excluded_abcm) + " plots above " +
                            std::to_string(int(options.abcm_max_elevation_deg)) +
                            "° elevation excluded from the ABCM (its equivalent errors grow as tan ε); "
                            "the rotation model keeps them");
  }
  if (tp.targets_multi_radar() == 0) {
    res->warnings.push_back(
        "no target was seen by two radars: relative registration is impossible from these plots "
        "(the trajectory formulation needs at least one target seen by two radars, at any times)");
  }
  if (solve && tp.targets_used() > 0) {
    const ceres::Solver::Summary summary = tp.Solve();
    res->solved = true;
    res->converged = summary.termination_type == ceres::CONVERGENCE;
    res->termination = summary.message;
    res->cost = summary.final_cost;
    res->iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
    SolveLog(options.log_per_solve, SolveLogLevel::kInfo, summary.BriefReport());
  } else if (solve) {
    res->solved = true;
    res->termination = "nothing to solve";
  }
  // Goodness-of-fit counts (analysis/goodness_of_fit.h): 3 per plot and per
  // reference report; per target nf N motion-prior residuals and nf (N + 2)
  // spline coefficients over its nf axes with motion noise, 2 per held axis.
  {
    const long n = tp.grid().intervals();
    res->fit_data_residuals = 3L * (tp.plots_used() + tp.references_used());
    res->fit_eliminated = 0;
    for (const TrajectoryProblem::TargetModel& m : tp.targets()) {
      long nf = 0;
      for (int a = 0; a < 3; ++a) nf += m.sigma[a] > 0.0;
      res->fit_data_residuals += nf * n;
      res->fit_eliminated += nf * (n + 2) + 2 * (3 - nf);
    }
  }
  res->biases = tp.biases();
  res->time_offsets_s = tp.time_offsets();
  res->space = ParameterSpace::Free(data.radar_ids, tp.fixed(), tp.time_offset_free());
  if (IsAbcm(options.model) && res->solved) {
    ModelError e;
    e.shift_note = "not computed for the trajectory formulation";
    res->model_error = e;
  }
  *information_start = std::chrono::steady_clock::now();
  return tp.Information();
}

}  // namespace

namespace {

// BatchOptions::ml_bias_correction: β̃ = β̂ + H⁻¹ b(β̂) over the free
// parameters, H the posterior information (data + prior) and b the
// profile score's first-order bias (MlNormalEquations::ProfileScoreBias),
// from the fast path's aggregated cost function (built here at the
// solution when the problem was solved by the reference path).
MlBiasCorrection CorrectMlBias(const BatchProblem& bp, const Sensors& sensors, const std::vector<BiasVector>& start,
                               const BiasInformation& info, CalibrationResult* result) {
  CalibrationResult& res = *result;
  MlBiasCorrection c;
  if (bp.loss()) {
    c.note = "a robust loss is given (the correction is derived for Gaussian residuals)";
    return c;
  }
  if (res.space.size() == 0) {
    c.note = "every bias is fixed";
    return c;
  }
  std::optional<BatchProblem> fast;
  const MlNormalEquations* ml = bp.ml_normal_equations();
  if (ml == nullptr) {
    BatchOptions fo = bp.options();
    fo.reference_autodiff = false;
    fast.emplace(bp.data(), sensors, fo, start);
    fast->SetBiases(bp.biases());
    ml = fast->ml_normal_equations();
  }
  if (ml == nullptr) {
    c.note = "no group to correct";
    return c;
  }
  const std::vector<BiasVector>& biases = fast ? fast->biases() : bp.biases();
  std::vector<const double*> slot_biases;
  for (int r : ml->slot_radars()) slot_biases.push_back(biases[r].data());
  const MlNormalEquations::ScoreBias sb = ml->ProfileScoreBias(slot_biases.data());
  c.groups_left_out = sb.groups_left_out;
  Eigen::VectorXd b_global = Eigen::VectorXd::Zero(kNumBiases * static_cast<long>(res.radar_ids.size()));
  for (size_t s = 0; s < ml->slot_radars().size(); ++s)
    b_global.segment<kNumBiases>(kNumBiases * ml->slot_radars()[s]) = sb.b.segment<kNumBiases>(kNumBiases * s);
  const int m = res.space.size();
  Eigen::VectorXd b(m);
  for (int i = 0; i < m; ++i) b(i) = b_global(res.space.global[i]);
  const Eigen::MatrixXd h = res.space.Restrict(info.data) + res.space.Restrict(info.prior);
  const Eigen::VectorXd delta = h.completeOrthogonalDecomposition().solve(b);
  c.shift_sigma.assign(m, 0.0);
  for (int i = 0; i < m; ++i) {
    res.biases[res.space.radar[i]][res.space.bias[i]] += delta(i);
    if (const auto sd = res.Std(i); sd && *sd > 0.0) c.shift_sigma[i] = delta(i) / *sd;
  }
  c.applied = true;
  return c;
}

// Whether RunBatch checks an ML solve against the pairwise formulation
// (BatchOptions::ml_cross_check; not with a robust loss, whose
// down-weighting differs between the two).
bool WantsMlCrossCheck(const BatchOptions& options, bool solve) {
  return options.ml_cross_check && options.formulation == Formulation::kMl && solve &&
         options.loss == LossKind::kNone;
}

// The cross-check's pairwise solution of the same plots, from the same
// start (the biases held fixed are the start's in both).
CalibrationResult SolvePairwiseForCrossCheck(const CalibrationData& data, const Sensors& sensors,
                                             const BatchOptions& options, const std::vector<BiasVector>& start) {
  BatchOptions po = options;
  po.formulation = Formulation::kPairwise;
  po.ml_cross_check = false;
  po.log_per_solve = false;
  po.pairwise_tolerance_sigma = kMlCrossCheckPairwiseTolerance;
  return RunBatch(data, sensors, po, true, start);
}

// BatchOptions::ml_cross_check: the pairwise solution pw of the same plots
// against ML's, over the data-determined parameters and Δθ - Δϕ per radar.
MlCrossCheck CrossCheckMl(const CalibrationResult& pw, const CalibrationData& data, const BatchOptions& options,
                          CalibrationResult* ml) {
  MlCrossCheck check;
  if (!pw.converged) {
    check.note = "the pairwise solve did not converge (" + pw.termination + ")";
    return check;
  }
  const ParameterSpace& space = ml->space;
  auto consider = [&](const Eigen::VectorXd& d, const std::string& name) {
    const auto s = ml->posterior.Std(d);
    if (!s || !(*s > 0.0) || !ml->data_only.Determined(d)) return;
    double diff = 0.0;
    for (int i = 0; i < space.size(); ++i)
      diff += d[i] * (pw.biases[space.radar[i]][space.bias[i]] - ml->biases[space.radar[i]][space.bias[i]]);
    const double sigma = std::abs(diff) / *s;
    if (!check.computed || sigma > check.max_sigma) {
      check.max_sigma = sigma;
      check.max_quantity = name;
    }
    check.computed = true;
  };
  for (int i = 0; i < space.size(); ++i) consider(Eigen::VectorXd::Unit(space.size(), i), space.names[i]);
  for (size_t r = 0; r < data.radar_ids.size(); ++r) {
    const int az = space.Find(static_cast<int>(r), kAzimuth), yaw = space.Find(static_cast<int>(r), kYaw);
    if (az < 0 || yaw < 0) continue;
    Eigen::VectorXd d = Eigen::VectorXd::Zero(space.size());
    d[az] = 1.0;
    d[yaw] = -1.0;
    consider(d, data.radar_ids[r] + ".azimuth-yaw");
  }
  if (!check.computed) check.note = "no data-determined quantity to compare";
  if (check.computed && check.max_sigma > kMlCrossCheckSigmas) {
    char buf[900];
    const bool corrected = ml->ml_bias_correction && ml->ml_bias_correction->applied;
    if (corrected) {
      std::snprintf(buf, sizeof buf,
                    "ML (bias-corrected) and the pairwise formulation differ by %.2fσ (ML std) on %s (> %.1fσ): "
                    "the first-order correction of the per-instant ML's own bias (docs/ml_bias.md) does not "
                    "account for the difference (its higher orders at this noise, or plots the model does not "
                    "fit); the pairwise formulation has no such bias (docs/pairwise.md): compare with "
                    "--formulation pairwise",
                    check.max_sigma, check.max_quantity.c_str(), kMlCrossCheckSigmas);
    } else {
      std::snprintf(buf, sizeof buf,
                    "ML and the pairwise formulation differ by %.2fσ (ML std) on %s (> %.1fσ): with this many "
                    "plots the per-instant ML's own bias (O(σ²) per instant, from estimating every target "
                    "position with the biases) is comparable to its std; --ml_bias_correction removes it to "
                    "first order (docs/ml_bias.md), the pairwise formulation has none (docs/pairwise.md)",
                    check.max_sigma, check.max_quantity.c_str(), kMlCrossCheckSigmas);
    }
    ml->warnings.push_back(buf);
    SolveLog(options.log_per_solve, SolveLogLevel::kWarning, buf);
  }
  return check;
}

}  // namespace

CalibrationResult RunBatch(const CalibrationData& data, const Sensors& sensors,
                           const BatchOptions& options, bool solve,
                           const std::vector<BiasVector>& start,
                           const std::vector<double>& start_time_offsets) {
  const auto t0 = std::chrono::steady_clock::now();
  CalibrationResult res = ResultFor(data, sensors, options);
  res.time_offsets_s.assign(data.radar_ids.size(), 0.0);
  if (options.formulation == Formulation::kTrajectory) {
    std::chrono::steady_clock::time_point information_start;
    FinishResult(data, RunTrajectory(data, sensors, options, solve, start, start_time_offsets, &res, &information_start),
                 &res);
    LogInformationSeconds(options, information_start);
    res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    return res;
  }

  // The ML cross-check's pairwise solve comes first: its estimate, within
  // a few σ of ML's (their difference is ML's incidental-parameter bias),
  // is where ML starts (at 10⁶ plots 3 Levenberg-Marquardt iterations
  // instead of 5 from the prior mean, 3.6·10³ σ away). ML's minimum does
  // not depend on the start (the polish takes it there to ~1e-8 σ).
  std::optional<CalibrationResult> pairwise;
  auto setup_start = t0;
  if (WantsMlCrossCheck(options, solve)) {
    pairwise = SolvePairwiseForCrossCheck(data, sensors, options, start);
    setup_start = std::chrono::steady_clock::now();
    SolveLog(options.log_per_solve, SolveLogLevel::kInfo,
             "the cross-check's pairwise solve: " +
                 std::to_string(std::chrono::duration<double>(setup_start - t0).count()) + " s");
  }
  BatchProblem bp(data, sensors, options, pairwise && pairwise->converged ? pairwise->biases : start);
  SolveLog(options.log_per_solve, SolveLogLevel::kInfo,
           "setting up the problem: " +
               std::to_string(std::chrono::duration<double>(std::chrono::steady_clock::now() - setup_start).count()) +
               " s");
  res.plots_used = bp.plots_used();
  res.multi_radar_groups = bp.multi_radar_groups();
  res.single_radar_groups = bp.single_radar_groups();
  res.plots_excluded_abcm = bp.plots_excluded_abcm();
  if (res.plots_excluded_abcm > 0) {
    res.warnings.push_back(std::to_string(res.plots_excluded_abcm) +
                           " plots above " + std::to_string(int(options.abcm_max_elevation_deg)) +
                           "° elevation excluded from the ABCM (its equivalent errors grow as tan ε); "
                           "the rotation model keeps them");
  }
  if (res.multi_radar_groups == 0) {
    res.warnings.push_back(
        "no target was seen by two radars at the same instant: registration is impossible "
        "from these plots");
  }
  if (solve && res.multi_radar_groups > 0) {
    const ceres::Solver::Summary summary = bp.Solve();
    res.solved = true;
    res.converged = summary.termination_type == ceres::CONVERGENCE;
    res.termination = summary.message;
    res.cost = summary.final_cost;
    res.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
    SolveLog(options.log_per_solve, SolveLogLevel::kInfo, summary.BriefReport());
  } else if (solve) {
    res.solved = true;
    res.termination = "nothing to solve";
  }
  res.biases = bp.biases();
  res.zenith_undecidable_groups = bp.zenith_undecidable_groups();
  if (res.zenith_undecidable_groups > 0) {
    res.warnings.push_back(std::to_string(res.zenith_undecidable_groups) +
                           " groups left out: a plot within its elevation bias of the zenith can be the target "
                           "or its mirror image across the zenith, and the other radars' plots could not tell "
                           "which (docs/zenith.md)");
  }
  if (bp.loss()) {
    // One entry per (target, instant): in ML the plots sharing a target
    // block are listed together (with two radars the data cannot say which
    // of the two is wrong, only that they disagree); a pairwise block is a
    // group already. The entry's weight is the smallest of its blocks'.
    const auto& blocks = bp.data_blocks();
    for (size_t i = 0; i < blocks.size();) {
      size_t end = i + 1;
      if (blocks[i].target_block >= 0)
        while (end < blocks.size() && blocks[end].target_block == blocks[i].target_block) ++end;
      DownWeighted d;
      for (size_t k = i; k < end; ++k) {
        double s = 0;
        const double w = bp.BlockWeight(blocks[k], &s);
        if (w < d.weight) d.weight = w;
        d.residual = std::max(d.residual, std::sqrt(s));
        for (int m : blocks[k].plots) {
          d.lines.push_back(data.plots[m].line);
          d.radars.push_back(data.radar_ids[data.plots[m].radar]);
        }
      }
      const int first = blocks[i].plots[0];
      d.target = data.target_ids[data.plots[first].target];
      d.time_s = data.plots[first].time_s;
      if (d.weight < kDownWeightedBelow) res.down_weighted.push_back(d);
      i = end;
    }
    std::sort(res.down_weighted.begin(), res.down_weighted.end(),
              [](const DownWeighted& a, const DownWeighted& b) { return a.weight < b.weight; });
    SolveLog(options.log_per_solve, SolveLogLevel::kInfo,
             std::to_string(res.down_weighted.size()) + " (target, instant) groups down-weighted by the " +
                 LossName(options.loss) + " loss");
  }

  // Goodness-of-fit counts (analysis/goodness_of_fit.h): ML 3 residuals per
  // plot and 3 target coordinates per group; pairwise 3 (k - 1) residuals
  // per group of k plots and no target.
  res.fit_data_residuals = 3L * (res.plots_used - (options.formulation == Formulation::kMl ? 0 : res.multi_radar_groups));
  res.fit_data_residuals -= 3L * res.zenith_undecidable_groups;  // pairs: 3 residuals each (groups: at least 3)
  res.fit_eliminated = options.formulation == Formulation::kMl ? 3L * res.multi_radar_groups : 0;
  res.space = ParameterSpace::Free(data.radar_ids, bp.fixed());
  const auto information_start = std::chrono::steady_clock::now();
  const BiasInformation info = ComputeBiasInformation(bp);
  FinishResult(data, info, &res);
  LogInformationSeconds(options, information_start);
  if (IsAbcm(options.model) && solve && res.multi_radar_groups > 0) {
    res.model_error = ComputeAbcmModelError(bp, start, sensors, res.space, res.posterior);
    const ModelError& e = *res.model_error;
    if (e.shift_computed && e.max_shift_sigma > kModelErrorWarningSigma) {
      char buf[600];
      std::snprintf(buf, sizeof buf,
                    "ABCM model error: one Gauss-Newton step of the exact rotation model from the ABCM "
                    "solution moves %s by %.2fσ (> %.1fσ; plots: max %.2fσ, RMS %.2fσ): the reported std "
                    "does not cover the ABCM's approximation error (use --model rotation%s)",
                    res.space.names[e.max_shift_parameter].c_str(), e.shift_sigma[e.max_shift_parameter],
                    kModelErrorWarningSigma, e.max_sigma, e.rms_sigma,
                    options.model == ModelKind::kAbcmAboutZero ? " or --abcm_linearization estimate" : "");
      res.warnings.push_back(buf);
      LOG(WARNING) << buf;
    }
  }
  if (options.ml_bias_correction && options.formulation == Formulation::kMl && solve &&
      res.multi_radar_groups > 0) {
    // After the ABCM's model error (evaluated at the minimiser of the cost,
    // where its gradient is zero), before the cross-check (which compares
    // the corrected estimate).
    res.ml_bias_correction = CorrectMlBias(bp, sensors, start, info, &res);
  }
  if (options.ml_cross_check && options.formulation == Formulation::kMl && solve && res.multi_radar_groups > 0) {
    if (pairwise) {
      res.ml_cross_check = CrossCheckMl(*pairwise, data, options, &res);
    } else {
      res.ml_cross_check = MlCrossCheck{};
      res.ml_cross_check->note = "a robust loss is given (compare by hand with --formulation pairwise and the same --loss)";
    }
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

namespace {

// The information-based part of a result, common to every formulation.
void FinishResult(const CalibrationData& data, const BiasInformation& info, CalibrationResult* result) {
  CalibrationResult& res = *result;
  const Eigen::MatrixXd h_data = res.space.Restrict(info.data);
  const Eigen::MatrixXd h_prior = res.space.Restrict(info.prior);
  res.posterior = PosteriorCovariance(h_data + h_prior);
  res.data_only = PosteriorCovariance(h_data);
  PlotSummary summary = SummarisePlots(data);
  res.coverage = std::move(summary.coverage);
  if (res.space.size() == 0) {
    res.warnings.push_back(
        "nothing to estimate: every bias (and clock offset) is fixed; the report gives the fit at the fixed "
        "values");
  }
  res.observability = AnalyzeObservability(h_data, res.space, summary.contexts);

  // The goodness of fit: prior residuals are the free parameters with a
  // prior std; the parameters those the posterior determines.
  {
    long priors = 0;
    for (int i = 0; i < res.space.size(); ++i) {
      const RadarSensor& sensor = res.sensors[res.space.radar[i]];
      priors += res.space.bias[i] == kTimeOffset ? sensor.time_offset_prior_std_s.has_value()
                                                 : sensor.prior_std[res.space.bias[i]].has_value();
    }
    const long determined = res.space.size() - res.posterior.null_dimension();
    const bool robust = res.options.loss != LossKind::kNone;
    res.fit = AssessFit(res.cost, res.fit_data_residuals + priors, res.fit_eliminated + determined,
                        res.fit_eliminated, res.solved && res.fit_data_residuals > 0 && !robust,
                        !res.solved                      ? "not solved (evaluated at given biases)"
                        : res.fit_data_residuals == 0 ? "nothing solved"
                                                         : "a robust loss: the cost is not a sum of squares");
    if (const auto w = FitWarning(res.fit)) res.warnings.push_back(*w);
  }

  for (int i = 0; i < res.space.size(); ++i) {
    const RadarSensor& sensor = res.sensors[res.space.radar[i]];
    const auto& prior_std = res.space.bias[i] == kTimeOffset ? sensor.time_offset_prior_std_s
                                                             : sensor.prior_std[res.space.bias[i]];
    const auto post = res.posterior.Std(i);
    DeterminedBy d;
    if (!post) {
      d = DeterminedBy::kNothing;
    } else if (!res.data_only.Determined(i)) {
      d = DeterminedBy::kPrior;
    } else if (!prior_std) {
      d = DeterminedBy::kData;
    } else {
      const double ratio = *post / *prior_std;
      d = ratio > 0.9 ? DeterminedBy::kPrior : ratio < 0.5 ? DeterminedBy::kData : DeterminedBy::kDataAndPrior;
    }
    res.determined_by.push_back(d);
  }

  // An estimate far outside its prior: the prior said such a value is
  // implausible, so the data more likely hold something the model does not
  // (a reference file on another clock moves the clock offsets by its
  // error; a gross outlier drags an offset). Said, not hidden.
  for (int i = 0; i < res.space.size(); ++i) {
    const RadarSensor& sensor = res.sensors[res.space.radar[i]];
    const int r = res.space.radar[i], b = res.space.bias[i];
    const auto& prior_std = b == kTimeOffset ? sensor.time_offset_prior_std_s : sensor.prior_std[b];
    if (!prior_std || !(*prior_std > 0.0)) continue;
    const double estimate = b == kTimeOffset ? res.time_offsets_s[r] : res.biases[r][b];
    const double mean = b == kTimeOffset ? sensor.time_offset_prior_mean_s : sensor.prior_mean[b];
    const double z = std::abs(estimate - mean) / *prior_std;
    if (z > kPriorConflictSigmas) {
      char buf[300];
      std::snprintf(buf, sizeof buf,
                    "%s is %.3g prior σ from its prior mean: the data and the prior disagree (an error the "
                    "model does not have, such as a reference file on another clock, or a wrong prior)",
                    res.space.names[i].c_str(), z);
      res.warnings.push_back(buf);
    }
  }

  // Coverage warnings for the biases asked for.
  for (size_t r = 0; r < data.radar_ids.size(); ++r) {
    const RadarCoverage& c = res.coverage[r];
    const bool attitude_free =
        res.space.Find(r, kPitch) >= 0 || res.space.Find(r, kRoll) >= 0;
    if (!attitude_free || c.plots == 0) continue;
    char buf[400];
    if (c.azimuth_span_deg < kMinAzimuthSpanDeg) {
      std::snprintf(buf, sizeof buf,
                    "%s: azimuths span only %.1f° (< %.0f°): pitch and roll separate from the "
                    "elevation offset only through azimuth spread",
                    data.radar_ids[r].c_str(), c.azimuth_span_deg, kMinAzimuthSpanDeg);
      res.warnings.push_back(buf);
    }
    if (std::max(std::abs(c.elevation_min_deg), std::abs(c.elevation_max_deg)) < kMinElevationDeg) {
      std::snprintf(buf, sizeof buf,
                    "%s: elevations stay within ±%.1f° (< %.0f°): pitch and roll separate from "
                    "the azimuth offset only at non-zero elevation",
                    data.radar_ids[r].c_str(),
                    std::max(std::abs(c.elevation_min_deg), std::abs(c.elevation_max_deg)),
                    kMinElevationDeg);
      res.warnings.push_back(buf);
    }
  }
  for (const auto& w : res.warnings) SolveLog(res.options.log_per_solve, SolveLogLevel::kWarning, w);
}

}  // namespace

CalibrationResult EvaluateTrajectoryModel(const CalibrationData& data, const Sensors& sensors,
                                          const BatchOptions& options, const std::vector<BiasVector>& biases,
                                          const std::vector<double>& time_offsets,
                                          const std::function<void(TrajectoryProblem*)>& set_trajectories) {
  CHECK(options.formulation == Formulation::kTrajectory);
  CalibrationResult res = ResultFor(data, sensors, options);
  std::chrono::steady_clock::time_point information_start;
  FinishResult(data,
               RunTrajectory(data, sensors, options, false, biases, time_offsets, &res, &information_start,
                             set_trajectories),
               &res);
  return res;
}

}  // namespace radreg
