// `radreg export RUN_DIR --radar R1=25/1,R2=25/2 [--date 2026-03-14] --out DIR`
// (SPEC §7): a run folder as DIR/capture.pcap (ASTERIX CAT048, and CAT021
// for reference reports) and DIR/<radar>.nmea; recording/export.h says
// what is written.
#include <filesystem>
#include <iostream>

#include <gflags/gflags.h>

#include "cli/command.h"
#include "cli/common_flags.h"
#include "io/output_paths.h"
#include "util/input_error.h"
#include "recording/export.h"

DEFINE_string(date, "2026-01-01", "UTC date (YYYY-MM-DD) of run time 0: the ZDA date and the day of the "
                                  "ASTERIX times of day.");

namespace radreg {

int RunExport(int argc, char** argv) {
  std::vector<std::string> positional;
  if (!ParseCommandFlags("export", __FILE__, {"out", "radar", "earth_radius_factor"}, &argc, &argv,
                         &positional)) {
    return 0;
  }
  if (positional.size() != 1) {
    throw UsageError("expected one run folder (radreg export RUN_DIR --radar ... --out DIR), got " +
                     std::to_string(positional.size()) + " arguments");
  }
  RequireFlag("radar", FLAGS_radar);
  RequireFlag("out", FLAGS_out);
  ExportOptions options;
  options.run_dir = positional[0];
  try {
    options.radars = ParseRadarSources(FLAGS_radar);
    ParseDate(FLAGS_date);
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
  options.date = FLAGS_date;
  options.out_dir = FLAGS_out;
  // What export reads (the run folder's plots.csv and reference.csv) may not
  // be what it writes (capture.pcap, <radar>.nmea), as in every command.
  namespace fs = std::filesystem;
  const auto in_run = [&](const char* file) { return (fs::path(options.run_dir) / file).string(); };
  const auto in_out = [&](const std::string& file) { return (fs::path(options.out_dir) / file).string(); };
  std::vector<NamedPath> outputs = {{"--out DIR (capture.pcap)", in_out("capture.pcap")}};
  for (const RadarSource& r : options.radars) {
    outputs.push_back({"--out DIR (" + r.radar + ".nmea)", in_out(r.radar + ".nmea")});
  }
  CheckOutputPaths({{"RUN_DIR (plots.csv)", in_run("plots.csv")}, {"RUN_DIR (reference.csv)", in_run("reference.csv")}},
                   outputs);
  options.earth_radius_factor = FLAGS_earth_radius_factor;
  ExportRun(options, std::cout);
  return 0;
}

}  // namespace radreg
