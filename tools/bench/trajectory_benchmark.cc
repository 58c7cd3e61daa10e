// The trajectory formulation (batch/trajectory_problem.h), RunBatch from the
// prepared plots to the CalibrationResult (solve, information, covariance,
// observability), on run 0 of the SPEC §6 problems, and their Monte Carlo.
//
//   BM_Trajectory/problem:P/scans:S/reference:R
//     P = 0 problems/chen2012_async.json, 1 problems/chen2012_adsb.json
//     (with its reference reports); S scans of it (the problem's own 200,
//     or fewer); R = 1 the joint problem (every trajectory a Ceres
//     parameter block, DENSE_SCHUR), 0 the fast path
//     (batch/reduced/trajectory_normal_equations.h).
//   BM_TrajectoryMonteCarlo/problem:P/runs:N: `radreg montecarlo` on the
//     problem (batch-ml-trajectory and its bound), 2 threads, wall time.
//   BM_TrajectorySortie/aircraft:A/scans:S/straight:L: a large
//     asynchronous sortie, RunBatch as BM_Trajectory. chen2012_async's
//     ships (noise, biases, clock offsets +0.3 / -0.2 s, prior) scanning
//     every 0.96 s and 1.2 s (its 4.8 s and 6 s scaled to a 1 s problem
//     interval, as bench_support.h keeps every sortie 1000 s long) with no
//     range limit, and A aircraft of bench_support.h's generator (20-150 km
//     out, 2-10 km high, 100-300 m/s): L = 0 manoeuvring (motion noise
//     chen2012_async's [1, 1, 0.1] m/s², simulated and assumed), L = 1
//     straight (noise 0: held axes). A = 200, S = 1000 is 3.75·10^5 plots.
//     The run folder is written once to /tmp/radreg_sortie_A_S_L (reused
//     when present) for timing the whole command:
//       radreg calibrate --formulation trajectory --plots DIR/plots.csv
//         --sensors DIR/sensors.json --report /tmp/r.json
//
// Counters: plots, lm_iterations, converged, peak_rss_MB.
#include <filesystem>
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

// The timed body: RunBatch from the prior means once per iteration, and the
// counters (plots, LM iterations, convergence, peak RSS).
void SolveEachIteration(benchmark::State& state, const CalibrationData& data, const Sensors& sensors,
                        const BatchOptions& o) {
  const auto start = PriorMeans(data, sensors);
  int iterations = 0;
  bool converged = true;
  for (auto _ : state) {
    const CalibrationResult r = RunBatch(data, sensors, o, true, start);
    iterations = r.iterations;
    converged &= r.converged;
    benchmark::DoNotOptimize(r.biases.data());
  }
  state.counters["plots"] = static_cast<double>(data.plots.size());
  state.counters["lm_iterations"] = iterations;
  state.counters["converged"] = converged;
  state.counters["peak_rss_MB"] = PeakRssMb();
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
  SolveEachIteration(state, data, run.sensors, o);
}

// See the header. Also writes the run folder (see there).
Problem SortieProblem(int aircraft, int scans, bool straight) {
  Problem p = ReadProblem(ProblemPath(0));
  const double scale = kSortieSeconds / scans / p.scan_interval_s;
  p.name = "sortie";
  p.scans = scans;
  p.scan_interval_s *= scale;
  for (ProblemRadar& r : p.radars) {
    r.scan_interval_s *= scale;
    r.scan_phase_s *= scale;
    r.max_range_m.reset();
  }
  const Problem generated = BenchProblem(scans, aircraft);
  p.targets = generated.targets;
  for (ProblemTarget& t : p.targets) t.accel_noise_mps2 = straight ? std::array<double, 3>{0.0, 0.0, 0.0}
                                                                   : std::array<double, 3>{1.0, 1.0, 0.1};
  return p;
}

void BM_TrajectorySortie(benchmark::State& state) {
  const int aircraft = static_cast<int>(state.range(0)), scans = static_cast<int>(state.range(1));
  const bool straight = state.range(2) != 0;
  const Problem p = SortieProblem(aircraft, scans, straight);
  const SimulatedRun run = Simulate(p, 0, SimulationOptions{});
  const std::string dir = "/tmp/radreg_sortie_" + std::to_string(aircraft) + "_" + std::to_string(scans) + "_" +
                          std::to_string(straight ? 1 : 0);
  if (!std::filesystem::exists(dir + "/plots.csv")) WriteRunFolder(dir, run);
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  BatchOptions o;
  o.formulation = Formulation::kTrajectory;
  o.trajectory.frame_origin = p.fusion_center;
  SolveEachIteration(state, data, run.sensors, o);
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
BENCHMARK(BM_TrajectorySortie)
    ->ArgNames({"aircraft", "scans", "straight"})
    ->Args({200, 1000, 0})
    ->Args({200, 1000, 1})
    ->Args({20, 1000, 0})
    ->Args({200, 100, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);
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
