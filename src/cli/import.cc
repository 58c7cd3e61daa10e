// `radreg import --asterix capture.pcap[,more.pcapng] --radar R1=25/1,R2=25/2
//  --nav R1=ship1.nmea,R2=ship2.nmea [--unstabilised R2] --out DIR` (SPEC §7):
// a recorded sortie as DIR/plots.csv, DIR/reference.csv and DIR/import.json;
// recording/import.h says what is read, skipped and written.
#include <filesystem>
#include <iostream>
#include <sstream>

#include <gflags/gflags.h>

#include "cli/command.h"
#include "cli/common_flags.h"
#include "io/output_paths.h"
#include "util/input_error.h"
#include "recording/import.h"

DEFINE_string(asterix, "", "Captures (pcap or pcapng, comma-separated) of ASTERIX CAT048/CAT021 over UDP.");
DEFINE_string(nav, "", "NMEA 0183 navigation per radar, ID=FILE comma-separated, e.g. R1=ship1.nmea,R2=ship2.nmea.");
DEFINE_string(unstabilised, "", "Radars (comma-separated) whose plots are in the deck frame: their plots get "
                                "heading/pitch/roll from PASHR.");
DEFINE_double(max_nav_gap_s, 2.0, "A plot in a navigation gap strictly longer than this (s) is skipped and counted.");
DEFINE_double(pashr_roll_sign, -1.0, "SPEC §3 roll = sign * PASHR roll (-1: PASHR roll positive starboard down).");
DEFINE_double(adsb_sigma_h_m, 0.0, "sigma per horizontal axis (m) for ADS-B reports without I021/090 NACp "
                                   "(0: such reports are skipped).");
DEFINE_double(adsb_sigma_v_m, 0.0, "vertical sigma (m) for ADS-B reports without I021/090 GVA (0: skipped).");

namespace radreg {

int RunImport(int argc, char** argv) {
  if (!ParseCommandFlags("import", __FILE__, {"out", "radar", "earth_radius_factor"}, &argc, &argv)) return 0;
  RequireFlag("asterix", FLAGS_asterix);
  RequireFlag("radar", FLAGS_radar);
  RequireFlag("nav", FLAGS_nav);
  RequireFlag("out", FLAGS_out);
  ImportOptions options;
  try {
    std::stringstream list(FLAGS_asterix);
    std::string entry;
    while (std::getline(list, entry, ',')) {
      if (entry.empty()) throw InputError("--asterix: an empty file name in '" + FLAGS_asterix + "'");
      options.captures.push_back(entry);
    }
    options.radars = ParseRadarSources(FLAGS_radar);
    options.nav = ParseNavSources(FLAGS_nav);
    std::stringstream u(FLAGS_unstabilised);
    while (std::getline(u, entry, ',')) {
      if (entry.empty()) throw InputError("--unstabilised: an empty radar id in '" + FLAGS_unstabilised + "'");
      options.unstabilised.insert(entry);
    }
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
  options.max_nav_gap_s = FLAGS_max_nav_gap_s;
  options.earth_radius_factor = FLAGS_earth_radius_factor;
  options.pashr_roll_sign = FLAGS_pashr_roll_sign;
  options.adsb_sigma_h_m = FLAGS_adsb_sigma_h_m;
  options.adsb_sigma_v_m = FLAGS_adsb_sigma_v_m;
  options.out_dir = FLAGS_out;
  if (options.pashr_roll_sign != 1.0 && options.pashr_roll_sign != -1.0) {
    throw UsageError("--pashr_roll_sign must be -1 or 1");
  }
  if (!(options.max_nav_gap_s > 0.0)) throw UsageError("--max_nav_gap_s must be > 0");
  namespace fs = std::filesystem;
  std::vector<NamedPath> inputs;
  for (const std::string& c : options.captures) inputs.push_back({"--asterix", c});
  for (const auto& [radar, path] : options.nav) inputs.push_back({"--nav " + radar, path});
  const auto in_out = [&](const char* file) { return (fs::path(options.out_dir) / file).string(); };
  CheckOutputPaths(inputs, {{"--out DIR (plots.csv)", in_out("plots.csv")},
                            {"--out DIR (reference.csv)", in_out("reference.csv")},
                            {"--out DIR (import.json)", in_out("import.json")}});
  RunImportRecording(options, std::cout);
  return 0;
}

}  // namespace radreg
