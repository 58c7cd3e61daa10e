// The ABCM's consistency with rich data (docs/abcm.md): 40 Monte Carlo runs
// of bench_support.h's generated problem with 20 aircraft x 200 scans (8000
// plots; chen2012's ships, noise and prior), each run's truth drawn from
// the prior, the ML batch estimators (rotation and ABCM) at the last scan
// and the Cramér-Rao bound, summarised as `radreg montecarlo` does. The ABCM
// with its conversion linearised about the estimate (radreg's batch
// default, linearization:1) and about zero (the paper's, linearization:0).
//
//   BM_AbcmStudy/linearization:L
//
// Besides the wall time, the summary's table is printed: NEES and RMSE/CRB
// of every quantity and the ABCM's model-error table (runs warned, shifts).
// The summary stays in $RADREG_ABCM_STUDY_OUT/<L> if that is set.
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include <benchmark/benchmark.h>

#include "bench_support.h"

namespace radreg::bench {
namespace {

constexpr int kStudyTargets = 20;
constexpr int kStudyScans = 200;
constexpr int kStudyRuns = 40;

void BM_AbcmStudy(benchmark::State& state) {
  const bool about_estimate = state.range(0) != 0;
  Problem p = BenchProblem(kStudyScans, kStudyTargets);
  p.name = "abcm_study_20x200";
  const char* keep = std::getenv("RADREG_ABCM_STUDY_OUT");
  const std::filesystem::path dir =
      keep ? std::filesystem::path(keep)
           : std::filesystem::temp_directory_path() / ("radreg_abcm_bench_" + std::to_string(getpid()));
  std::string summary;
  for (auto _ : state) {
    MonteCarloOptions o;
    o.problem_path = "<benchmark: 20 aircraft x 200 scans>";
    o.runs = kStudyRuns;
    o.threads = 2;
    o.truth_from_prior = true;
    o.checkpoint_every = kStudyScans;  // the last scan only
    o.estimators = {"batch-ml-rotation", "batch-ml-abcm"};
    o.abcm_linearization = about_estimate ? "estimate" : "zero";
    o.out_dir = (dir / o.abcm_linearization).string();
    std::filesystem::remove_all(o.out_dir);
    o.progress = false;
    std::ostringstream log;
    ComputeMonteCarloRuns(p, o, log);
    SummarizeMonteCarlo({o.out_dir}, o.out_dir);
    std::ifstream in(o.out_dir + "/summary.md");
    std::stringstream ss;
    ss << in.rdbuf();
    summary = ss.str();
  }
  if (!keep) std::filesystem::remove_all(dir);
  std::cout << "\n--- ABCM linearised about " << (about_estimate ? "the estimate" : "zero") << " ---\n"
            << summary << std::endl;
  state.counters["peak_rss_MB"] = PeakRssMb();
}

BENCHMARK(BM_AbcmStudy)
    ->ArgNames({"linearization"})
    ->Arg(1)
    ->Arg(0)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime()
    ->Iterations(1);

}  // namespace
}  // namespace radreg::bench

int main(int argc, char** argv) { return radreg::bench::BenchmarkMain(argc, argv); }
