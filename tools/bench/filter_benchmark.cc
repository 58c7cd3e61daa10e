// One pass of each recursive filter (filters/filter_runner.h: the SRUKF and
// KF methods of the paper's Table 1) over a plot log, scan by scan: scans
// per second, on one core (the filters are sequential).
//
//   BM_FilterPass/method:M/scans:S   method M of kFilterMethods (0
//     abcm-srukf, 1 aam-srukf, 2 aam-kf, 3 abcm-kf, 4 obem-kf) on run 0 of
//     problems/chen2012.json (2 radars, 1 target) lengthened to S scans.
//
// Counter scans_per_s: scans filtered per second of wall time, history
// rows included (RunFilter records every state variable at every scan).
#include <chrono>
#include <string>

#include <benchmark/benchmark.h>
#include <glog/logging.h>

#include "bench_support.h"
#include "filters/filter_runner.h"
#include "io/sensors_io.h"

namespace radreg::bench {
namespace {

const BenchInput& Chen2012Input(int scans) {
  static std::map<int, std::unique_ptr<BenchInput>> cache;
  auto& slot = cache[scans];
  if (!slot) {
    Problem p = ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json");
    p.scans = scans;
    const SimulatedRun run = Simulate(p, 0, SimulationOptions{});
    slot = std::make_unique<BenchInput>();
    slot->sensors = run.sensors;
    slot->data = PrepareCalibrationData(run.plots, run.sensors);
  }
  return *slot;
}

void BM_FilterPass(benchmark::State& state) {
  const BenchInput& in = Chen2012Input(static_cast<int>(state.range(1)));
  FilterOptions o;
  o.method = kFilterMethods[state.range(0)];
  double seconds = 0;
  int scans = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const FilterResult r = RunFilter(in.data, in.sensors, o);
    seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    scans = r.scans;
    benchmark::DoNotOptimize(r.state.data());
  }
  state.SetLabel(FilterMethodName(o.method));
  state.counters["scans"] = scans;
  state.counters["scans_per_s"] = scans * static_cast<double>(state.iterations()) / seconds;
}

BENCHMARK(BM_FilterPass)
    ->ArgNames({"method", "scans"})
    ->ArgsProduct({{0, 1, 2, 3, 4}, {200, 5000}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
}  // namespace radreg::bench

int main(int argc, char** argv) { return radreg::bench::BenchmarkMain(argc, argv); }
