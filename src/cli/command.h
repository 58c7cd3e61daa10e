// The radreg command-line front end: one binary, one subcommand per file in
// cli/ (cli/simulate.cc, cli/calibrate.cc, ...), each with its own gflags.
//
// gflags is global, so ParseCommandFlags rejects any flag set on the
// command line that belongs to another subcommand, and `radreg <cmd> --help`
// lists only the flags of <cmd> (ShowUsageWithFlagsRestrict). Flags shared
// by several commands (--plots, --sensors, ...) live in cli/common_flags.cc
// and each command names which of them it takes.
//
// Exit codes: 0 success, 1 bad input or failure (InputError, logged with
// LOG(ERROR)), 2 usage error (UsageError).
#ifndef RADREG_CLI_COMMAND_H_
#define RADREG_CLI_COMMAND_H_

#include <string>
#include <vector>

#include "util/parallel_for.h"
#include "util/usage_error.h"

namespace radreg {

struct Command {
  const char* name;
  const char* summary;
  int (*run)(int argc, char** argv);
};

// The dispatch table, in the order `radreg help` lists it.
const std::vector<Command>& Commands();

// Parses argv (argv[0] is the command name) for a command whose flags are
// defined in `own_file` (pass __FILE__) plus the listed common flags.
// Returns false if --help was given (usage printed to stdout); throws
// UsageError for a flag of another command or a positional argument.
// With `positional` non-null, arguments that are not flags are returned
// there instead of being refused.
bool ParseCommandFlags(const char* command, const char* own_file,
                       const std::vector<std::string>& common_flags, int* argc, char*** argv,
                       std::vector<std::string>* positional = nullptr);

// Top-level entry: `radreg <command> [flags]`, `radreg help`, `radreg version`.
int RadregMain(int argc, char** argv);

int RunSimulate(int argc, char** argv);
int RunCalibrate(int argc, char** argv);
int RunObserve(int argc, char** argv);
int RunMonteCarlo(int argc, char** argv);
int RunMonteCarloMerge(int argc, char** argv);
int RunFilter(int argc, char** argv);
int RunCompare(int argc, char** argv);
int RunExport(int argc, char** argv);
int RunImport(int argc, char** argv);
int RunRender(int argc, char** argv);

}  // namespace radreg

#endif  // RADREG_CLI_COMMAND_H_
