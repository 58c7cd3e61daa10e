// The trajectory formulation (batch/trajectory_problem.h), RunBatch from the
// prepared plots to the CalibrationResult (solve, information, covariance,
// observability), on run 0 of the SPEC §6 problems, and their Monte Carlo.
//
//   BM_Trajectory/problem:P/scans:S/reference:R
//     P = 0 problems/chen2012_async.json, 1 problems/chen2012_adsb.json
//     (with its reference reports); S scans of it (the problem's own 200,
//     or fewer); R = 1 the joint problem (every trajectory a Ceres
//     parameter block, DENSE_SCHUR), 0 the fast path
//     (batch/trajectory_normal_equations.h).
//   BM_TrajectoryMonteCarlo/problem:P/runs:N: `radreg montecarlo` on the
//     problem (batch-ml-trajectory and its bound), 2 threads, wall time.
//
// Counters: plots, lm_iterations, converged, peak_rss_MB.
#include <string>

#include <benchmark/benchmark.h>

#include "batch/calibrate.h"
#include "bench_support.h"
#include "cli/calibrate.h"
#include "io/sensors_io.h"
#include "sim/simulator.h"

namespace radreg::bench {
namespace {

std::string ProblemPath(int64_t which) {
  return std::string(RADREG_SOURCE_DIR) + (which ? "/problems/chen2012_adsb.json" : "/problems/chen2012_async.json");
}

void BM_Trajectory(benchmark::State& state) {
  Problem p = ReadProblem(ProblemPath(state.range(0)));
  p.scans = static_cast<int>(state.range(1));
  const SimulatedRun run = Simulate(p, 0, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  BatchOptions o;
  o.formulation = Formulation::kTrajectory;
  o.trajectory.interval_s = p.scan_interval_s;
  o.trajectory.frame_origin = p.fusion_center;
  o.reference_autodiff = state.range(2) != 0;
  if (!run.reference.reports.empty()) o.trajectory.reference = ReferencePoints(run.reference, data);
  const auto start = PriorMeans(data, run.sensors);
  int iterations = 0;
  bool converged = true;
  for (auto _ : state) {
    const CalibrationResult r = RunBatch(data, run.sensors, o, true, start);
    iterations = r.iterations;
    converged &= r.converged;
    benchmark::DoNotOptimize(r.biases.data());
  }
  state.counters["plots"] = static_cast<double>(data.plots.size());
  state.counters["lm_iterations"] = iterations;
  state.counters["converged"] = converged;
  state.counters["peak_rss_MB"] = PeakRssMb();
}

void BM_TrajectoryMonteCarlo(benchmark::State& state) {
  MonteCarloStudies(state, ProblemPath(state.range(0)), static_cast<int>(state.range(1)), 2);
}

BENCHMARK(BM_Trajectory)
    ->ArgNames({"problem", "scans", "reference"})
    ->Args({0, 200, 0})
    ->Args({1, 200, 0})
    ->Args({0, 60, 0})
    ->Args({0, 60, 1})
    ->Args({1, 60, 0})
    ->Args({1, 60, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();
BENCHMARK(BM_TrajectoryMonteCarlo)
    ->ArgNames({"problem", "runs"})
    ->Args({0, 100})
    ->Args({1, 100})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
}  // namespace radreg::bench

int main(int argc, char** argv) { return radreg::bench::BenchmarkMain(argc, argv); }
