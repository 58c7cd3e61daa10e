// `radreg import` (SPEC §7) of a large recorded sortie, end to end: the
// capture read, ASTERIX decoding, navigation interpolation, conversion,
// the association (Mode S, Mode 3/A split, track-to-track under unknown
// biases) and writing plots.csv, reference.csv and import.json.
//
// The sortie (built once, in a child process so that its memory is not in
// the measured peak RSS): three ships 40-60 km apart, each radar with its
// own scan interval (4, 5, 6 s) and phase, biases of up to 1.5 deg and
// 300 m, a 250 km range limit, 2 hours; kAircraft aircraft flying straight
// across a 700 km box (each in a radar's cover for a part of the sortie
// only, so a radar sees some thousand short and long tracks): 40 % with a
// Mode S address, 30 % with a Mode 3/A code only (four of them squawking
// 7000 at once, far apart), 30 % with the radars' track numbers only.
// Simulated (sim/simulator.h), written as a run folder and exported
// (`radreg export`): about 10^6 CAT048 records (the exact count is the
// `records` counter).
//   cmake -B build -DRADREG_BUILD_BENCHMARKS=ON && cmake --build build --target import_benchmark
//   build/import_benchmark
// RADREG_IMPORT_BENCH_DIR=DIR keeps the generated capture and NMEA files
// in DIR/exported (reused when present), e.g. to time `radreg import` itself:
//   /usr/bin/time -v build/radreg import --asterix DIR/exported/capture.pcap
//       --radar R1=25/1,R2=25/2,R3=25/3
//       --nav R1=DIR/exported/R1.nmea,R2=DIR/exported/R2.nmea,R3=DIR/exported/R3.nmea --out DIR/imported
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <sstream>
#include <string>

#include "bench_support.h"
#include "recording/export.h"
#include "recording/import.h"

namespace radreg::bench {
namespace {

namespace fs = std::filesystem;

constexpr int kAircraft = 1150;
constexpr double kSortieS = 7200.0;

Problem ImportBenchProblem() {
  Problem p;
  p.source = "<benchmark>";
  p.name = "import_bench";
  p.scan_interval_s = 4.0;
  p.scans = static_cast<int>(kSortieS / p.scan_interval_s);
  p.seed = 15;
  p.fusion_center = {40.0, 116.0, 10.0};
  const Geodetic ships[3] = {{40.0, 116.0, 10.0}, {40.4, 115.8, 10.0}, {39.8, 116.5, 10.0}};
  const double bias_sign[3] = {1.0, -1.0, 0.5};
  for (int i = 0; i < 3; ++i) {
    ProblemRadar r;
    r.sensor.id = "R" + std::to_string(i + 1);
    r.sensor.sigma_range_m = 30.0;
    r.sensor.sigma_azimuth_rad = DegToRad(0.1);
    r.sensor.sigma_elevation_rad = DegToRad(0.2);
    r.platform.initial_position = ships[i];
    r.platform.enu_velocity_mps = {5.0, 3.0, 0.0};
    r.platform.accel_noise_mps2 = {0.05, 0.05, 0.0};
    const double s = bias_sign[i];
    r.bias = {300.0 * s, 0.0, DegToRad(1.5 * s), DegToRad(0.5 * s), 0.0, 0.0, 0.0};
    r.scan_interval_s = 4.0 + i;
    r.scan_phase_s = 1.3 * i;
    r.max_range_m = 250000.0;
    p.radars.push_back(r);
  }
  std::mt19937_64 rng(15);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int squawk_7000 = 0;
  for (int j = 0; j < kAircraft; ++j) {
    ProblemTarget t;
    const int kind = j % 10;
    char id[16];
    if (kind < 4) {
      std::snprintf(id, sizeof id, "S:%06X", 0x400000 + j);
    } else if (kind < 7) {
      // Unique codes, but four aircraft squawk 7000 (far apart: see below).
      const int code = (j % 100 == 5 && squawk_7000 < 4) ? 07000 : (01000 + j) & 07777;
      if (code == 07000) ++squawk_7000;
      std::snprintf(id, sizeof id, "A:%04o", code);
    } else {
      std::snprintf(id, sizeof id, "T%d", j + 1);
    }
    t.id = id;
    const double x = (unit(rng) - 0.5) * 700000.0, y = (unit(rng) - 0.5) * 700000.0;
    const double heading = 2.0 * kPi * unit(rng), speed = 120.0 + 130.0 * unit(rng);
    // Going out of the box within the sortie: start so that the straight
    // line crosses it around mid-sortie.
    const double back = speed * kSortieS * unit(rng) * 0.5;
    t.enu_state = {x - back * std::sin(heading), speed * std::sin(heading), y - back * std::cos(heading),
                   speed * std::cos(heading), 2000.0 + 9000.0 * unit(rng), 0.0};
    t.accel_noise_mps2 = {0.3, 0.3, 0.02};
    p.targets.push_back(t);
  }
  return p;
}

// The capture and NMEA files in dir/exported (made once).
void MakeSortie(const fs::path& dir) {
  if (fs::exists(dir / "exported" / "capture.pcap")) return;
  fs::create_directories(dir);
  const pid_t child = fork();
  if (child == 0) {
    const SimulatedRun run = Simulate(ImportBenchProblem(), 0, SimulationOptions{});
    WriteRunFolder((dir / "run").string(), run);
    ExportOptions o;
    o.run_dir = (dir / "run").string();
    o.radars = ParseRadarSources("R1=25/1,R2=25/2,R3=25/3");
    o.out_dir = (dir / "exported").string();
    std::ostringstream summary;
    ExportRun(o, summary);
    fs::remove_all(dir / "run");
    std::_Exit(0);
  }
  int status = 0;
  waitpid(child, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::fprintf(stderr, "import_benchmark: generating the sortie failed\n");
    std::exit(1);
  }
}

void BM_ImportSortie(benchmark::State& state) {
  const char* keep = std::getenv("RADREG_IMPORT_BENCH_DIR");
  const fs::path dir = keep ? fs::path(keep) : fs::temp_directory_path() / ("radreg_import_bench_" + std::to_string(getpid()));
  MakeSortie(dir);
  ImportOptions o;
  o.captures = {(dir / "exported" / "capture.pcap").string()};
  o.radars = ParseRadarSources("R1=25/1,R2=25/2,R3=25/3");
  o.nav = ParseNavSources("R1=" + (dir / "exported" / "R1.nmea").string() + ",R2=" +
                          (dir / "exported" / "R2.nmea").string() + ",R3=" + (dir / "exported" / "R3.nmea").string());
  o.out_dir = (dir / "imported").string();
  long records = 0, plots = 0, targets = 0, associated = 0, splits = 0;
  for (auto _ : state) {
    std::ostringstream summary;
    const ImportedSortie s = RunImportRecording(o, summary);
    records = s.summary["records"]["CAT048"].get<long>();
    plots = s.summary["plots"].get<long>();
    targets = static_cast<long>(s.summary["targets"].size());
    associated = 0;
    for (const auto& t : s.summary["targets"]) associated += t["kind"] == "associated";
    splits = s.summary["counted"]["mode_3a_splits"].get<long>();
  }
  state.counters["records"] = static_cast<double>(records);
  state.counters["plots"] = static_cast<double>(plots);
  state.counters["targets"] = static_cast<double>(targets);
  state.counters["associated"] = static_cast<double>(associated);
  state.counters["mode_3a_splits"] = static_cast<double>(splits);
  state.counters["peak_rss_MB"] = PeakRssMb();
  state.SetItemsProcessed(state.iterations() * records);
  if (!keep) fs::remove_all(dir);
}
BENCHMARK(BM_ImportSortie)->Unit(benchmark::kMillisecond)->Iterations(1)->MeasureProcessCPUTime()->UseRealTime();

}  // namespace
}  // namespace radreg::bench

int main(int argc, char** argv) { return radreg::bench::BenchmarkMain(argc, argv); }
