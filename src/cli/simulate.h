// `radreg simulate`: one run of a problem into a run folder (SPEC §5.5;
// with reference.csv for a problem with reference targets, SPEC §6).
//
//   radreg simulate --problem problems/chen2012.json --run 0 --out DIR
//                   [--measurement_noise=false] [--process_noise=false]
//
// RunSimulate (cli/command.h) parses the flags into SimulateOptions and calls
// SimulateImpl, which tests call directly.
#ifndef RADREG_CLI_SIMULATE_H_
#define RADREG_CLI_SIMULATE_H_

#include <ostream>
#include <string>

#include "sim/simulator.h"

namespace radreg {

struct SimulateOptions {
  std::string problem_path;       // problem JSON (SPEC §5.3); required
  int run = 0;                    // Monte Carlo run index, >= 0
  std::string out_dir;            // run folder to write; required
  SimulationOptions simulation;   // noise switches

  // Throws UsageError for a missing path or a negative run.
  void Check() const;
};

// Reads the problem, simulates the run, writes the folder and prints a short
// human summary to `summary` (problem, run, scans and time span, per radar
// the plot count, for a SPEC §6 problem its scan interval, phase, clock
// offset and plots dropped beyond max_range_m, and range/azimuth/elevation
// spans; where it wrote, with the reference reports' count).
// InputError for a bad problem file or an unwritable folder.
void SimulateImpl(const SimulateOptions& options, std::ostream& summary);

// The summary SimulateImpl prints (exposed for tests).
std::string SimulationSummary(const Problem& problem, const SimulateOptions& options,
                              const SimulatedRun& run);

}  // namespace radreg

#endif  // RADREG_CLI_SIMULATE_H_
