// libFuzzer target: the plot-log reader (SPEC §5.1, io/plot_log.h).
// ReadPlotLog either returns or throws InputError; what it returns,
// WritePlotLog writes, and reading that back gives the same plots.
#include <cmath>
#include <cstdint>
#include <string>

#include "io/plot_log.h"
#include "model/angles.h"
#include "tools/fuzz/fuzz_support.h"

namespace radreg::fuzz {
namespace {

// Azimuths are compared modulo 2 pi: one just below 2 pi may come back as 0.
void ExpectSameAzimuth(double a, double b, const std::string& what) {
  const double d = std::abs(a - b);
  if (Close(a, b) || Close(d, 2.0 * kPi)) return;
  ExpectClose(a, b, what);
}

void CheckRoundTrip(const PlotLog& log) {
  const std::string copy = ScratchDir() + "/copy.csv";
  MustNotThrow("WritePlotLog of a log ReadPlotLog accepted", [&] { WritePlotLog(copy, log); });
  PlotLog back;
  MustNotThrow("ReadPlotLog of WritePlotLog's output", [&] { back = ReadPlotLog(copy); });
  if (back.plots.size() != log.plots.size()) Finding("round trip changed the number of plots");
  if (back.radar_ids != log.radar_ids || back.target_ids != log.target_ids) Finding("round trip changed the ids");
  for (size_t i = 0; i < log.plots.size(); ++i) {
    const Plot &a = log.plots[i], &b = back.plots[i];
    const std::string at = "plot " + std::to_string(i) + " ";
    if (a.radar != b.radar || a.target != b.target) Finding(at + "changed radar or target");
    if (a.time_s != b.time_s) ExpectClose(a.time_s, b.time_s, at + "time_s");
    if (a.measured.range != b.measured.range) ExpectClose(a.measured.range, b.measured.range, at + "range_m");
    ExpectSameAzimuth(a.measured.azimuth, b.measured.azimuth, at + "azimuth");
    ExpectClose(a.measured.elevation, b.measured.elevation, at + "elevation");
    if (a.radar_position.lat_deg != b.radar_position.lat_deg || a.radar_position.lon_deg != b.radar_position.lon_deg ||
        a.radar_position.height_m != b.radar_position.height_m) {
      Finding(at + "changed the radar position");
    }
    if (a.attitude.stabilized != b.attitude.stabilized) Finding(at + "changed stabilized");
    if (!a.attitude.stabilized) {
      ExpectClose(a.attitude.heading, b.attitude.heading, at + "heading");
      ExpectClose(a.attitude.pitch, b.attitude.pitch, at + "pitch");
      ExpectClose(a.attitude.roll, b.attitude.roll, at + "roll");
    }
  }
}

}  // namespace
}  // namespace radreg::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radreg::fuzz;
  const std::string path = WriteInput("plots.csv", data, size);
  radreg::PlotLog log;
  if (AcceptsOrRejects("ReadPlotLog", [&] { log = radreg::ReadPlotLog(path); })) CheckRoundTrip(log);
  return 0;
}
