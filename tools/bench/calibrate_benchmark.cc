// The whole batch calibration, RunBatch (batch/calibrate.h): from the
// prepared plots (load excluded) to the CalibrationResult, the Ceres solve,
// the information matrix, covariance and observability report included,
// on the synthetic problems of bench_support.h at 10^3 ... 10^6 plots.
//
//   BM_Calibrate/plots:P/ml:F/abcm:M/reference:R
//     F = 1 ML, 0 pairwise; M = 1 ABCM, 0 rotation; R = 1 the reference
//     path (BatchOptions::reference_autodiff: one auto-differentiated
//     functor per plot or pair, recomputing everything), 0 the fast path.
//   BM_Phases/...: the same, split into set-up (BatchProblem), solve and
//     information matrix, as counters (seconds; solve_cpu_s: the
//     solve's user + system time, all threads).
//   BM_PairwiseAgainstMl/plots:P/abcm:M/measured:G: accuracy, not speed:
//     the pairwise solution (G = 0 the fused geometry, the default; 1 the
//     paper's measured-point variant) against ML with the same model on the
//     same plots: worst |pairwise - ML| over the data-determined estimates
//     (and Δθ - Δϕ per radar) in ML std (max_dev_ml_std), the pitch and
//     roll std ratios pairwise/ML (min_/max_pitch_roll_std_ratio), R1's
//     elevation error against the truth in pairwise std, outer iterations.
//   BM_MlBiasCorrection/plots:P/abcm:M/correct:C: RunBatch of ML with
//     (C = 1, the default) and without (C = 0) the bias correction
//     (BatchOptions::ml_bias_correction); max_shift_std: the largest
//     correction in posterior std.
//   BM_AgainstTruth/plots:P/abcm:M/runs:R: accuracy over R simulated runs
//     (seeds 0..R-1) of the same geometry: per data-determined quantity
//     (and Δθ - Δϕ per radar) the mean over the runs of (estimate - truth)
//     in the estimator's own std, for ML (ml_: bias-corrected, the default;
//     mlraw_: ml_bias_correction = false) and fused pairwise. With R runs a
//     consistent, unbiased estimator's mean is 0 ± 1/√R; the counters are
//     the largest |mean| of each estimator, the range gains' means, and the
//     largest |mean of (pairwise - ML)| in ML std: whether a difference
//     between the two is one estimator's bias or both.
//
// Counters: ns_per_plot (wall), iterations (LM), peak_rss_MB (getrusage
// ru_maxrss of the whole process: run one size per process to read it for
// that size, e.g. --benchmark_filter='BM_Calibrate/plots:1000000/ml:0/.*').
//
// Build: cmake -S . -B build-bench -DRADREG_BUILD_BENCHMARKS=ON; run
// build-bench/calibrate_benchmark; see BENCHMARKS.md.
#include <algorithm>
#include <chrono>

#include <sys/resource.h>

#include <benchmark/benchmark.h>
#include <glog/logging.h>

#include "batch/calibrate.h"
#include "batch/information.h"
#include "bench_support.h"

namespace radreg::bench {
namespace {

BatchOptions OptionsFor(const benchmark::State& state) {
  BatchOptions o;
  o.formulation = state.range(1) ? Formulation::kMl : Formulation::kPairwise;
  o.model = state.range(2) ? ModelKind::kAbcm : ModelKind::kRotation;
  o.reference_autodiff = state.range(3) != 0;
  return o;
}

int ScansFor(int64_t plots) { return static_cast<int>(plots / (2 * kBenchTargets)); }

void BM_Calibrate(benchmark::State& state) {
  const BenchInput& in = CachedBenchInput(ScansFor(state.range(0)));
  const BatchOptions o = OptionsFor(state);
  const auto start = PriorMeans(in.data, in.sensors);
  double seconds = 0;
  int iterations = 0;
  bool converged = true;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const CalibrationResult r = RunBatch(in.data, in.sensors, o, true, start);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    iterations = r.iterations;
    converged &= r.converged;
    benchmark::DoNotOptimize(r.biases.data());
  }
  const double plots = static_cast<double>(in.data.plots.size());
  state.counters["plots"] = plots;
  state.counters["ns_per_plot"] = 1e9 * seconds / (state.iterations() * plots);
  state.counters["lm_iterations"] = iterations;
  state.counters["converged"] = converged;
  state.counters["peak_rss_MB"] = PeakRssMb();
}

// User + system time of the process so far (all threads).
double ProcessCpuSeconds() {
  rusage u;
  getrusage(RUSAGE_SELF, &u);
  return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void BM_Phases(benchmark::State& state) {
  const BenchInput& in = CachedBenchInput(ScansFor(state.range(0)));
  const BatchOptions o = OptionsFor(state);
  const auto start = PriorMeans(in.data, in.sensors);
  double setup = 0, solve = 0, info = 0, solve_cpu = 0;
  int lm_iterations = 0, residual_evaluations = 0, jacobian_evaluations = 0, polish_steps = 0;
  using Clock = std::chrono::steady_clock;
  auto since = [](Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); };
  for (auto _ : state) {
    auto t = Clock::now();
    BatchProblem bp(in.data, in.sensors, o, start);
    setup += since(t);
    t = Clock::now();
    const double cpu0 = ProcessCpuSeconds();
    const ceres::Solver::Summary summary = bp.Solve();
    solve += since(t);
    solve_cpu += ProcessCpuSeconds() - cpu0;
    lm_iterations = static_cast<int>(summary.iterations.size()) - 1;
    residual_evaluations = summary.num_residual_evaluations;
    jacobian_evaluations = summary.num_jacobian_evaluations;
    polish_steps = bp.polish().steps;
    t = Clock::now();
    const BiasInformation bi = ComputeBiasInformation(bp);
    info += since(t);
    benchmark::DoNotOptimize(bi.data.data());
  }
  const double n = static_cast<double>(state.iterations());
  state.counters["setup_s"] = setup / n;
  state.counters["solve_s"] = solve / n;
  state.counters["solve_cpu_s"] = solve_cpu / n;  // user + sys of the whole process (every thread)
  state.counters["information_s"] = info / n;
  // Of the last solve: Ceres' evaluations (the fast pairwise path computes
  // the normal equations at every trial point and reuses them for the
  // Jacobian evaluation of an accepted one) and the polish's steps.
  state.counters["lm_iterations"] = lm_iterations;
  state.counters["residual_evaluations"] = residual_evaluations;
  state.counters["jacobian_evaluations"] = jacobian_evaluations;
  state.counters["polish_steps"] = polish_steps;
  state.counters["peak_rss_MB"] = PeakRssMb();
}

void BM_PairwiseAgainstMl(benchmark::State& state) {
  const int scans = ScansFor(state.range(0));
  const BenchInput& in = CachedBenchInput(scans);
  BatchOptions o;
  o.model = state.range(1) ? ModelKind::kAbcm : ModelKind::kRotation;
  const auto start = PriorMeans(in.data, in.sensors);
  o.formulation = Formulation::kMl;
  const CalibrationResult ml = RunBatch(in.data, in.sensors, o, true, start);
  o.formulation = Formulation::kPairwise;
  o.pairwise_geometry = state.range(2) ? PairwiseGeometry::kMeasured : PairwiseGeometry::kFused;
  CalibrationResult pw;
  double seconds = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    pw = RunBatch(in.data, in.sensors, o, true, start);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  double max_dev = 0, min_ratio = 1e300, max_ratio = 0;
  for (int i = 0; i < ml.space.size(); ++i) {
    const int r = ml.space.radar[i], b = ml.space.bias[i];
    if (!ml.Std(i)) continue;
    if ((b == kPitch || b == kRoll) && pw.Std(i)) {
      min_ratio = std::min(min_ratio, *pw.Std(i) / *ml.Std(i));
      max_ratio = std::max(max_ratio, *pw.Std(i) / *ml.Std(i));
    }
    if (!ml.data_only.Determined(i)) continue;
    max_dev = std::max(max_dev, std::abs(pw.biases[r][b] - ml.biases[r][b]) / *ml.Std(i));
  }
  for (size_t r = 0; r < in.data.radar_ids.size(); ++r) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(ml.space.size());
    d[ml.space.Find(r, kAzimuth)] = 1.0;
    d[ml.space.Find(r, kYaw)] = -1.0;
    if (const auto s = ml.posterior.Std(d))
      max_dev = std::max(max_dev, std::abs((pw.biases[r][kAzimuth] - pw.biases[r][kYaw]) -
                                           (ml.biases[r][kAzimuth] - ml.biases[r][kYaw])) / *s);
  }
  const BiasVector truth = BenchProblem(scans).radars[0].bias;
  const int el = pw.space.Find(0, kElevation);
  state.counters["plots"] = static_cast<double>(in.data.plots.size());
  state.counters["solve_s"] = seconds / static_cast<double>(state.iterations());
  state.counters["max_dev_ml_std"] = max_dev;
  state.counters["min_pitch_roll_std_ratio"] = min_ratio;
  state.counters["max_pitch_roll_std_ratio"] = max_ratio;
  state.counters["r1_elevation_err_std"] = (pw.biases[0][kElevation] - truth[kElevation]) / *pw.Std(el);
  state.counters["ml_r1_elevation_err_std"] = (ml.biases[0][kElevation] - truth[kElevation]) / *ml.Std(el);
  state.counters["iterations"] = pw.iterations;
  state.counters["converged"] = pw.converged;
}

void BM_AgainstTruth(benchmark::State& state) {
  const int scans = ScansFor(state.range(0));
  const int runs = static_cast<int>(state.range(2));
  const Problem p = BenchProblem(scans);
  BatchOptions o;
  o.model = state.range(1) ? ModelKind::kAbcm : ModelKind::kRotation;
  // Per quantity: sums over runs of ML's and pairwise's error in own std and
  // of (pairwise - ML) in ML std. Quantities: data-determined parameters of
  // run 0's ML solution, then Δθ - Δϕ per radar.
  std::vector<std::string> names;
  std::vector<Eigen::VectorXd> dirs;
  std::vector<double> ml_sum, pw_sum, diff_sum, raw_sum, raw_diff_sum;
  double min_ratio = 1e300, max_ratio = 0;  // pairwise / corrected-ML pitch and roll std, over runs
  for (auto _ : state) {
    for (int run = 0; run < runs; ++run) {
      SimulatedRun sim = Simulate(p, run, SimulationOptions{});
      const CalibrationData data = PrepareCalibrationData(sim.plots, sim.sensors);
      const auto start = PriorMeans(data, sim.sensors);
      o.formulation = Formulation::kMl;
      o.ml_bias_correction = true;
      const CalibrationResult ml = RunBatch(data, sim.sensors, o, true, start);
      o.ml_bias_correction = false;
      const CalibrationResult raw = RunBatch(data, sim.sensors, o, true, start);
      o.formulation = Formulation::kPairwise;
      const CalibrationResult pw = RunBatch(data, sim.sensors, o, true, start);
      for (int i = 0; i < ml.space.size(); ++i) {
        const int b = ml.space.bias[i];
        if ((b == kPitch || b == kRoll) && ml.Std(i) && pw.Std(i)) {
          min_ratio = std::min(min_ratio, *pw.Std(i) / *ml.Std(i));
          max_ratio = std::max(max_ratio, *pw.Std(i) / *ml.Std(i));
        }
      }
      if (run == 0) {  // the quantities: run 0's data-determined ones
        for (int i = 0; i < ml.space.size(); ++i) {
          if (!ml.data_only.Determined(i)) continue;
          Eigen::VectorXd d = Eigen::VectorXd::Zero(ml.space.size());
          d[i] = 1.0;
          dirs.push_back(d);
          names.push_back(data.radar_ids[ml.space.radar[i]] + "." + kBiasNames[ml.space.bias[i]]);
        }
        for (size_t r = 0; r < data.radar_ids.size(); ++r) {
          Eigen::VectorXd d = Eigen::VectorXd::Zero(ml.space.size());
          d[ml.space.Find(r, kAzimuth)] = 1.0;
          d[ml.space.Find(r, kYaw)] = -1.0;
          dirs.push_back(d);
          names.push_back(data.radar_ids[r] + ".azimuth-yaw");
        }
        ml_sum.assign(names.size(), 0.0);
        pw_sum.assign(names.size(), 0.0);
        diff_sum.assign(names.size(), 0.0);
        raw_sum.assign(names.size(), 0.0);
        raw_diff_sum.assign(names.size(), 0.0);
      }
      auto value = [&](const CalibrationResult& res, const Eigen::VectorXd& d) {
        double v = 0;
        for (int i = 0; i < res.space.size(); ++i) v += d[i] * res.biases[res.space.radar[i]][res.space.bias[i]];
        return v;
      };
      auto truth = [&](const Eigen::VectorXd& d) {
        double v = 0;
        for (int i = 0; i < ml.space.size(); ++i) {
          const std::string& id = data.radar_ids[ml.space.radar[i]];
          const auto it = std::find(sim.truth.radar_ids.begin(), sim.truth.radar_ids.end(), id);
          v += d[i] * sim.truth.biases[it - sim.truth.radar_ids.begin()][ml.space.bias[i]];
        }
        return v;
      };
      for (size_t k = 0; k < dirs.size(); ++k) {
        const auto s_ml = ml.posterior.Std(dirs[k]), s_pw = pw.posterior.Std(dirs[k]);
        if (!s_ml || !s_pw) {
          state.SkipWithError(("run " + std::to_string(run) + ": " + names[k] + " has no std").c_str());
          return;
        }
        const double t = truth(dirs[k]), v_ml = value(ml, dirs[k]), v_pw = value(pw, dirs[k]);
        const double v_raw = value(raw, dirs[k]);
        ml_sum[k] += (v_ml - t) / *s_ml;
        pw_sum[k] += (v_pw - t) / *s_pw;
        diff_sum[k] += (v_pw - v_ml) / *s_ml;
        raw_sum[k] += (v_raw - t) / *s_ml;  // the same std: the correction leaves the information as it is
        raw_diff_sum[k] += (v_pw - v_raw) / *s_ml;
      }
    }
  }
  const double n = static_cast<double>(runs) * static_cast<double>(state.iterations());
  double ml_worst = 0, pw_worst = 0, diff_worst = 0, raw_worst = 0, raw_diff_worst = 0;
  for (size_t k = 0; k < names.size(); ++k) {
    ml_worst = std::max(ml_worst, std::abs(ml_sum[k] / n));
    pw_worst = std::max(pw_worst, std::abs(pw_sum[k] / n));
    diff_worst = std::max(diff_worst, std::abs(diff_sum[k] / n));
    raw_worst = std::max(raw_worst, std::abs(raw_sum[k] / n));
    raw_diff_worst = std::max(raw_diff_worst, std::abs(raw_diff_sum[k] / n));
    // Every quantity's means, for the table (a counter per quantity).
    state.counters["ml_" + names[k]] = ml_sum[k] / n;
    state.counters["mlraw_" + names[k]] = raw_sum[k] / n;
    state.counters["pw_" + names[k]] = pw_sum[k] / n;
  }
  // ml_: the default (bias-corrected) ML; mlraw_: ml_bias_correction = false.
  state.counters["ml_worst_mean_err_std"] = ml_worst;
  state.counters["mlraw_worst_mean_err_std"] = raw_worst;
  state.counters["pw_worst_mean_err_std"] = pw_worst;
  state.counters["worst_mean_diff_ml_std"] = diff_worst;
  state.counters["worst_mean_diff_mlraw_std"] = raw_diff_worst;
  state.counters["min_pitch_roll_std_ratio"] = min_ratio;
  state.counters["max_pitch_roll_std_ratio"] = max_ratio;
  state.counters["runs"] = runs;
}

// The ML calibration (RunBatch) with and without the bias correction
// (BatchOptions::ml_bias_correction): its cost.
void BM_MlBiasCorrection(benchmark::State& state) {
  const BenchInput& in = CachedBenchInput(ScansFor(state.range(0)));
  BatchOptions o;
  o.formulation = Formulation::kMl;
  o.model = state.range(1) ? ModelKind::kAbcm : ModelKind::kRotation;
  o.ml_bias_correction = state.range(2) != 0;
  const auto start = PriorMeans(in.data, in.sensors);
  double max_shift = 0;
  for (auto _ : state) {
    const CalibrationResult r = RunBatch(in.data, in.sensors, o, true, start);
    if (r.ml_bias_correction)
      for (double s : r.ml_bias_correction->shift_sigma) max_shift = std::max(max_shift, std::abs(s));
    benchmark::DoNotOptimize(r.biases.data());
  }
  state.counters["max_shift_std"] = max_shift;
}

void Sizes(benchmark::internal::Benchmark* b) {
  b->ArgNames({"plots", "ml", "abcm", "reference"});
  for (int64_t plots : {1000, 10000, 100000, 1000000})
    for (int ml : {0, 1})
      for (int abcm : {0, 1})
        for (int reference : {0, 1}) b->Args({plots, ml, abcm, reference});
  // 10^6 plot pairs (2 x 10^6 plots), pairwise.
  for (int abcm : {0, 1})
    for (int reference : {0, 1}) b->Args({2000000, 0, abcm, reference});
  b->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
}

BENCHMARK(BM_Calibrate)->Apply(Sizes);
BENCHMARK(BM_Phases)->Apply(Sizes);
BENCHMARK(BM_AgainstTruth)
    ->ArgNames({"plots", "abcm", "runs"})
    ->ArgsProduct({{100000}, {0, 1}, {20}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_MlBiasCorrection)
    ->ArgNames({"plots", "abcm", "correct"})
    ->ArgsProduct({{10000, 100000}, {0, 1}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->MeasureProcessCPUTime();
BENCHMARK(BM_PairwiseAgainstMl)
    ->ArgNames({"plots", "abcm", "measured"})
    ->ArgsProduct({{100000}, {0, 1}, {0, 1}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace radreg::bench

int main(int argc, char** argv) { return radreg::bench::BenchmarkMain(argc, argv); }
