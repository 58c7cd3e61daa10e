#include "cli/command.h"

#include <algorithm>
#include <cstring>
#include <exception>
#include <iostream>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "util/input_error.h"

DECLARE_bool(help);
DECLARE_bool(helpfull);

namespace radreg {
namespace {

constexpr const char* kCommonFlagsFile = "cli/common_flags.cc";

// The path of a flag-defining file relative to src/, e.g. "cli/simulate.cc".
std::string ShortFile(const std::string& file) {
  const auto pos = file.rfind("cli/");
  return pos == std::string::npos ? file : file.substr(pos);
}

int Help(int, char**) {
  std::cout << "radreg " << RADREG_VERSION
            << ": registration of mobile 3-D radars (Chen et al. 2012, ABCM)\n\n"
               "usage: radreg <command> [--flags]    radreg <command> --help\n\ncommands:\n";
  for (const Command& c : Commands()) {
    std::cout << "  " << c.name << std::string(12 - std::min<size_t>(11, strlen(c.name)), ' ')
              << c.summary << "\n";
  }
  std::cout << "\nFormats: see SPEC §5 (README.md). Angles are degrees in files and flags.\n";
  return 0;
}

int Version(int, char**) {
  std::cout << "radreg " << RADREG_VERSION << "\n";
  return 0;
}

}  // namespace

const std::vector<Command>& Commands() {
  static const std::vector<Command> commands = {
      {"simulate", "simulate one run of a problem into a run folder (SPEC §5.5)", RunSimulate},
      {"calibrate", "estimate the biases from a plot log in one batch (report, SPEC §5.4)",
       RunCalibrate},
      {"observe", "observability report of a plot log's geometry, without solving", RunObserve},
      {"filter", "estimate the biases scan by scan with a recursive filter (history, SPEC §5.6)",
       RunFilter},
      {"compare", "check a filter history against a calibration report, in batch σ", RunCompare},
      {"render", "an existing report (SPEC §5.4) with its plots and sensors as one HTML page (--html)", RunRender},
      {"montecarlo", "the paper's Monte Carlo: every estimator, RMSE, CRB, NEES, figures (SPEC §5.7)",
       RunMonteCarlo},
      {"montecarlo-merge", "combine Monte Carlo shards (--first_run/--runs) into one result",
       RunMonteCarloMerge},
      {"export", "a run folder as a recording: ASTERIX capture.pcap and NMEA per radar (SPEC §7)",
       RunExport},
      {"import", "a recorded sortie (ASTERIX pcap + NMEA) as plots.csv, reference.csv, import.json (SPEC §7)",
       RunImport},
      {"help", "list the commands", Help},
      {"version", "print the version", Version},
  };
  return commands;
}

bool ParseCommandFlags(const char* command, const char* own_file,
                       const std::vector<std::string>& common_flags, int* argc, char*** argv,
                       std::vector<std::string>* positional) {
  const std::string own = ShortFile(own_file);
  gflags::SetUsageMessage(std::string("radreg ") + command + " [--flags]");
  gflags::ParseCommandLineNonHelpFlags(argc, argv, /*remove_flags=*/true);
  if (FLAGS_help || FLAGS_helpfull) {
    std::cout << "radreg " << command << ": flags\n";
    std::vector<gflags::CommandLineFlagInfo> flags;
    gflags::GetAllFlags(&flags);
    for (const auto& f : flags) {
      const std::string file = ShortFile(f.filename);
      const bool common = file == kCommonFlagsFile &&
                          std::find(common_flags.begin(), common_flags.end(), f.name) != common_flags.end();
      if (file != own && !common) continue;
      std::cout << "  --" << f.name << " (" << f.description << ") type: " << f.type
                << " default: " << (f.default_value.empty() ? "\"\"" : f.default_value) << "\n";
    }
    return false;
  }
  if (positional) {
    for (int i = 1; i < *argc; ++i) positional->push_back((*argv)[i]);
  } else if (*argc > 1) {
    throw UsageError(std::string("unexpected argument '") + (*argv)[1] + "'");
  }
  std::vector<gflags::CommandLineFlagInfo> flags;
  gflags::GetAllFlags(&flags);
  for (const auto& f : flags) {
    if (f.is_default) continue;
    const std::string file = ShortFile(f.filename);
    if (file == own) continue;
    if (file == kCommonFlagsFile &&
        std::find(common_flags.begin(), common_flags.end(), f.name) != common_flags.end())
      continue;
    // glog's and gflags' own flags (--v, --logtostderr, ...) are allowed.
    if (file.rfind("cli/", 0) != 0) continue;
    throw UsageError("--" + f.name + " is not a flag of 'radreg " + command + "'");
  }
  return true;
}

int RadregMain(int argc, char** argv) {
  FLAGS_logtostderr = true;
  google::InitGoogleLogging(argv[0]);
  if (argc < 2) {
    Help(0, nullptr);
    return 2;
  }
  std::string name = argv[1];
  if (name == "--help" || name == "-h") name = "help";
  if (name == "--version") name = "version";
  for (const Command& c : Commands()) {
    if (name != c.name) continue;
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const UsageError& e) {
      LOG(ERROR) << "radreg " << name << ": " << e.what() << " (see radreg " << name << " --help)";
      return 2;
    } catch (const InputError& e) {
      LOG(ERROR) << e.what();
      return 1;
    } catch (const std::exception& e) {
      LOG(ERROR) << "radreg " << name << ": " << e.what();
      return 1;
    }
  }
  LOG(ERROR) << "unknown command '" << name << "' (radreg help lists the commands)";
  return 2;
}

}  // namespace radreg
