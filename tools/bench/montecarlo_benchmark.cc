// The paper's Monte Carlo (montecarlo/montecarlo.h): 100 runs of
// problems/chen2012.json with all nine estimators — the four batch
// calibrations at every checkpoint (every 10 scans, each from the previous
// one's solution), the five filters at every scan — and the Cramér-Rao
// bound, the run files written and summarised, as `radreg montecarlo`
// does, on 2 threads. Wall time of the whole study.
//
//   BM_MonteCarlo/runs:R/threads:T
#include <string>

#include <benchmark/benchmark.h>

#include "bench_support.h"

namespace radreg::bench {
namespace {

void BM_MonteCarlo(benchmark::State& state) {
  MonteCarloStudies(state, std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json",
                    static_cast<int>(state.range(0)), static_cast<int>(state.range(1)));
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
