// Reading a plot log (SPEC §5.1, io/plot_log.h): 2·10^6 plots (~240 MB, the
// 10^6-pair sortie of bench_support.h: 2 radars x 100 targets x 10,000
// scans), with 1 and 2 parsing threads. The file (and its sensors.json, for
// timing `radreg calibrate` on it) is generated once into
// /tmp/radreg_plot_log_benchmark/ and kept.
//   cmake -B build -DRADREG_BUILD_BENCHMARKS=ON && cmake --build build --target plot_log_benchmark
//   build/plot_log_benchmark
// BM_ReadPlotLog reads from the page cache (warm: the first, untimed
// warm-up read fills it); BM_ReadPlotLogCold drops the file from the page
// cache (posix_fadvise DONTNEED) before each read, so it reads the disk.
// MB/s is bytes of the file over wall time (UseRealTime); the CPU column is
// the whole process (MeasureProcessCPUTime), i.e. both threads.
// BM_ValidatePlotLog and BM_PrepareCalibrationData time the two loading
// steps `radreg calibrate` runs after the read, on the same plots.
#include <fcntl.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include <benchmark/benchmark.h>

#include "data/plot_geometry.h"
#include "io/validation.h"
#include "io/plot_log.h"
#include "io/sensors_io.h"
#include "sim/simulator.h"
#include "bench_support.h"

namespace radreg {
namespace {

namespace fs = std::filesystem;

const std::string& PlotFile() {
  static const std::string path = [] {
    const fs::path dir = fs::temp_directory_path() / "radreg_plot_log_benchmark";
    const fs::path plots = dir / "plots.csv", sensors = dir / "sensors.json";
    if (!fs::exists(plots) || !fs::exists(sensors)) {
      fs::create_directories(dir);
      const SimulatedRun run = Simulate(bench::BenchProblem(10000), 0, SimulationOptions{});
      WriteSensors(sensors.string(), run.sensors);
      WritePlotLog(plots.string(), run.plots);
    }
    return plots.string();
  }();
  return path;
}

void DropFromPageCache(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) return;
  ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
  ::close(fd);
}

void Read(benchmark::State& state, bool cold) {
  const std::string& path = PlotFile();
  PlotLogReading how;
  how.threads = static_cast<int>(state.range(0));
  const auto bytes = static_cast<int64_t>(fs::file_size(path));
  size_t plots = 0;
  if (!cold) plots = ReadPlotLog(path, how).plots.size();  // warm the page cache
  for (auto _ : state) {
    if (cold) {
      state.PauseTiming();
      DropFromPageCache(path);
      state.ResumeTiming();
    }
    const PlotLog log = ReadPlotLog(path, how);
    plots = log.plots.size();
    benchmark::DoNotOptimize(log.plots.data());
  }
  state.SetBytesProcessed(state.iterations() * bytes);
  state.counters["plots"] = static_cast<double>(plots);
  state.counters["file_MB"] = bytes / 1e6;
}

void BM_ReadPlotLog(benchmark::State& state) { Read(state, false); }
void BM_ReadPlotLogCold(benchmark::State& state) { Read(state, true); }

// The loading steps after the read, on the same plots (read once): the
// semantic checks (io/validation.h) and the per-plot constants and
// groups (PrepareCalibrationData); both on the loading threads.
const PlotLog& LoadedLog() {
  static const PlotLog log = ReadPlotLog(PlotFile());
  return log;
}
const Sensors& LoadedSensors() {
  static const Sensors sensors =
      ReadSensors((fs::temp_directory_path() / "radreg_plot_log_benchmark" / "sensors.json").string());
  return sensors;
}

void BM_ValidatePlotLog(benchmark::State& state) {
  const PlotLog& log = LoadedLog();
  const Sensors& sensors = LoadedSensors();
  ValidationOptions options;
  options.require_simultaneous = true;
  for (auto _ : state) {
    const ValidationReport report = ValidatePlotLog(log, sensors, options);
    benchmark::DoNotOptimize(report.groups);
  }
  state.counters["plots"] = static_cast<double>(log.plots.size());
}

void BM_PrepareCalibrationData(benchmark::State& state) {
  const PlotLog& log = LoadedLog();
  const Sensors& sensors = LoadedSensors();
  for (auto _ : state) {
    const CalibrationData data = PrepareCalibrationData(log, sensors);
    benchmark::DoNotOptimize(data.groups.data());
  }
  state.counters["plots"] = static_cast<double>(log.plots.size());
}

BENCHMARK(BM_ValidatePlotLog)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_PrepareCalibrationData)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_ReadPlotLog)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)
    ->UseRealTime()->MeasureProcessCPUTime();
BENCHMARK(BM_ReadPlotLogCold)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)
    ->UseRealTime()->MeasureProcessCPUTime()->Iterations(2);

}  // namespace
}  // namespace radreg

int main(int argc, char** argv) { return radreg::bench::BenchmarkMain(argc, argv); }
