// Synthetic registration problems for the benchmarks in tools/bench,
// generated in-process by the simulator (sim/simulator.h).
//
// The scenario is the paper's (problems/chen2012.json: two gyro-stabilised
// ships 45 km apart, the same biases and noise, radreg's prior) with
// `targets` targets instead of one, placed by a fixed-seed generator 20-150
// km from the fusion centre at 2-10 km altitude and flying straight at
// 100-300 m/s. The sortie lasts kSortieSeconds whatever the number of
// scans (scan interval = kSortieSeconds / scans), so every size sees the
// same geometry and only the number of plots changes: plots = 2 radars x
// targets x scans (10^6 = 2 x 100 x 5,000).
#ifndef RADREG_TOOLS_BENCH_BENCH_SUPPORT_H_
#define RADREG_TOOLS_BENCH_BENCH_SUPPORT_H_

#include <sys/resource.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <utility>

#include <benchmark/benchmark.h>
#include <glog/logging.h>

#include "data/plot_geometry.h"
#include "data/problem.h"
#include "io/sensors_io.h"
#include "montecarlo/montecarlo.h"
#include "model/angles.h"
#include "sim/simulator.h"
#include "sim/straight_aircraft.h"

namespace radreg::bench {

inline constexpr double kSortieSeconds = 1000.0;
inline constexpr int kBenchTargets = 100;

// The paper's radar R1/R2 (chen2012.json) on a ship at `position`.
inline ProblemRadar Chen2012Radar(const std::string& id, const Geodetic& position, bool stabilized) {
  ProblemRadar r;
  r.sensor.id = id;
  r.sensor.sigma_range_m = 50.0;
  r.sensor.sigma_azimuth_rad = DegToRad(0.5);
  r.sensor.sigma_elevation_rad = DegToRad(0.5);
  r.sensor.has_prior = true;
  const BiasVector prior_std = {500.0, 0.02, DegToRad(3), DegToRad(3), DegToRad(2), DegToRad(2), DegToRad(2)};
  for (int b = 0; b < kNumBiases; ++b) r.sensor.prior_std[b] = prior_std[b];
  r.platform.initial_position = position;
  r.platform.enu_velocity_mps = {10.0, 10.0, 0.0};
  r.platform.accel_noise_mps2 = {0.1, 0.1, 0.0};
  r.platform.stabilized = stabilized;
  if (!stabilized) {  // the sway of problems/chen2012_sway.json's kind
    r.platform.heading = {DegToRad(30), DegToRad(3), 17.0, 0.3};
    r.platform.pitch = {0.0, DegToRad(4), 9.0, 1.1};
    r.platform.roll = {0.0, DegToRad(6), 11.0, 2.0};
  }
  r.bias = {300.0, 0.01, DegToRad(2), DegToRad(2), DegToRad(1), DegToRad(1), DegToRad(1)};
  return r;
}

inline Problem BenchProblem(int scans, int targets = kBenchTargets, bool stabilized = true) {
  Problem p;
  p.source = "<benchmark>";
  p.name = "bench";
  p.scans = scans;
  p.scan_interval_s = kSortieSeconds / scans;
  p.seed = 2012;
  p.fusion_center = {40.0, 116.0, 10.0};
  p.radars.push_back(Chen2012Radar("R1", {40.0, 116.0, 10.0}, stabilized));
  p.radars.push_back(Chen2012Radar("R2", {40.4, 115.8, 10.0}, stabilized));
  p.targets = StraightAircraft(targets, 20120406);
  return p;
}

// A calibration input: the sensors file the calibrator is given and the
// prepared plots (what `radreg calibrate` has after loading).
struct BenchInput {
  Sensors sensors;
  CalibrationData data;
};

inline BenchInput MakeBenchInput(int scans, int targets = kBenchTargets, bool stabilized = true) {
  const Problem p = BenchProblem(scans, targets, stabilized);
  SimulatedRun run = Simulate(p, 0, SimulationOptions{});
  BenchInput in;
  in.sensors = run.sensors;
  in.data = PrepareCalibrationData(run.plots, run.sensors);
  return in;  // the run (plot log, truth) is freed here
}

// One input per (scans, stabilised), built on first use and kept: the
// simulation and load are not what is measured.
inline const BenchInput& CachedBenchInput(int scans, bool stabilized = true) {
  static std::map<std::pair<int, bool>, std::unique_ptr<BenchInput>> cache;
  auto& slot = cache[{scans, stabilized}];
  if (!slot) slot = std::make_unique<BenchInput>(MakeBenchInput(scans, kBenchTargets, stabilized));
  return *slot;
}

// Peak resident set of the process so far (getrusage ru_maxrss), MB.
inline double PeakRssMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_maxrss / 1024.0;
}

// The main() of every benchmark program: glog to WARNING and above (the
// calibrator's INFO lines would drown the table), then Google Benchmark.
// The body of a Monte Carlo benchmark: `radreg montecarlo` on the problem
// file (its default estimators), `runs` runs on `threads` threads, written
// and summarised in a temporary directory, once per benchmark iteration.
inline void MonteCarloStudies(benchmark::State& state, const std::string& problem_path, int runs, int threads) {
  const Problem p = ReadProblem(problem_path);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("radreg_mc_bench_" + std::to_string(getpid()));
  int k = 0;
  for (auto _ : state) {
    MonteCarloOptions o;
    o.problem_path = problem_path;
    o.runs = runs;
    o.threads = threads;
    o.out_dir = (dir / std::to_string(k++)).string();
    o.progress = false;
    std::ostringstream log;
    ComputeMonteCarloRuns(p, o, log);
    SummarizeMonteCarlo({o.out_dir}, o.out_dir);
  }
  std::filesystem::remove_all(dir);
  state.counters["peak_rss_MB"] = PeakRssMb();
}

inline int BenchmarkMain(int argc, char** argv) {
  google::InitGoogleLogging(argv[0]);
  FLAGS_minloglevel = 1;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}

}  // namespace radreg::bench

#endif  // RADREG_TOOLS_BENCH_BENCH_SUPPORT_H_
