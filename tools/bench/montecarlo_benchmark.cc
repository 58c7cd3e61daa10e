// The paper's Monte Carlo (montecarlo/montecarlo.h): 100 runs of
// problems/chen2012.json with all nine estimators — the four batch
// calibrations at every checkpoint (every 10 scans, each from the previous
// one's solution), the five filters at every scan — and the Cramér-Rao
// bound, the run files written and summarised, as `radreg montecarlo`
// does, on 2 threads. Wall time of the whole study.
//
//   BM_MonteCarlo/runs:R/threads:T
#include <filesystem>
#include <sstream>
#include <string>

#include <benchmark/benchmark.h>
#include <glog/logging.h>
#include <unistd.h>

#include "bench_support.h"
#include "io/sensors_io.h"
#include "montecarlo/montecarlo.h"

namespace radreg::bench {
namespace {

void BM_MonteCarlo(benchmark::State& state) {
  const std::string path = std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json";
  const Problem p = ReadProblem(path);
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("radreg_mc_bench_" + std::to_string(getpid()));
  int k = 0;
  for (auto _ : state) {
    MonteCarloOptions o;
    o.problem_path = path;
    o.runs = static_cast<int>(state.range(0));
    o.threads = static_cast<int>(state.range(1));
    o.out_dir = (dir / std::to_string(k++)).string();
    o.progress = false;
    std::ostringstream log;
    ComputeMonteCarloRuns(p, o, log);
    SummarizeMonteCarlo({o.out_dir}, o.out_dir);
  }
  std::filesystem::remove_all(dir);
  state.counters["peak_rss_MB"] = PeakRssMb();
}

BENCHMARK(BM_MonteCarlo)
    ->ArgNames({"runs", "threads"})
    ->Args({100, 2})
    ->Args({10, 1})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
}  // namespace radreg::bench

int main(int argc, char** argv) { return radreg::bench::BenchmarkMain(argc, argv); }
