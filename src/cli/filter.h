// `radreg filter` and `radreg compare`: the recursive estimators of the
// paper's Table 1 and their cross-check against a batch calibration.
//
//   radreg filter  --method abcm-srukf|aam-srukf|aam-kf|abcm-kf|obem-kf
//                  --plots P --sensors S --history H.csv|- [--geometry fused|measured]
//   radreg compare --report R.json --history H.csv [--fail_beyond_sigma]
//
// filter runs the method over the plot log (filters/filter_runner.h) from
// the sensors file's prior, writes the history of SPEC §5.6 and prints the
// final estimates (to stderr when the history goes to stdout). compare
// prints the table of report/compare.h; it exits 0 whatever it finds
// unless --fail_beyond_sigma is given, in which case a parameter beyond 3
// batch σ makes it exit 1. Both exit 1 for bad input (the message names
// the file) and 2 for a usage error.
//
// gflags are global and a command may only take the flags of its own
// file plus the common ones (cli/command.h), so the flags of both commands
// live in cli/filter.cc (--history is shared) and each command rejects the
// other's; their descriptions say which command takes them.
#ifndef RADREG_CLI_FILTER_H_
#define RADREG_CLI_FILTER_H_

#include <ostream>
#include <string>

#include "filters/filter_runner.h"

namespace radreg {

struct FilterCommandOptions {
  std::string plots_path;
  std::string sensors_path;
  std::string history_path;  // "-" for stdout
  FilterOptions filter;

  void Check() const;  // UsageError for a missing flag
};

// Returns the exit code (0); throws InputError / FilterDivergence.
int FilterImpl(const FilterCommandOptions& options, std::ostream& out);

// --method and --geometry parsed (UsageError naming the flag).
FilterOptions FilterOptionsFrom(const std::string& method, const std::string& geometry);

// The filter on plots and sensors in memory: validation (the checks every
// filter needs), then the run. What FilterImpl writes is made from it.
FilterResult FilterPlots(const PlotLog& log, const Sensors& sensors, const FilterOptions& options);

struct CompareOptions {
  std::string report_path;
  std::string history_path;
  bool fail_beyond_sigma = false;

  void Check() const;
};

// Prints the comparison to `out`; returns 1 when fail_beyond_sigma is set
// and a parameter is flagged, else 0.
int CompareImpl(const CompareOptions& options, std::ostream& out);


}  // namespace radreg

#endif  // RADREG_CLI_FILTER_H_
