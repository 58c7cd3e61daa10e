// Refusing an output that would replace an input or another output.
//
// Every command names its inputs and outputs before it reads anything; an
// output whose resolved path (io/atomic_file.h ResolvedPath: symbolic links
// followed, made absolute, "." and ".." removed; hard links by SameFile) is
// an input's or another output's is a UsageError naming both flags, so no
// input is ever overwritten and nothing is written. "-" (stdout) and empty
// paths (not given) are not files.
#ifndef RADREG_IO_OUTPUT_PATHS_H_
#define RADREG_IO_OUTPUT_PATHS_H_

#include <string>
#include <vector>

namespace radreg {

struct NamedPath {
  std::string what;  // how the user named it: "--report", "--out DIR: plots.csv"
  std::string path;
  // An output folder that is written as a whole (montecarlo's runs/): an
  // input inside it is refused too.
  bool folder = false;
};

// UsageError "<output what> <path> is <input what> <path>: an output may not
// replace an input" (or "... is also <output what>: two outputs may not be
// one file").
void CheckOutputPaths(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs);

// The files `radreg simulate --out DIR` writes (sim/simulator.h
// WriteRunFolder), as outputs named "--out DIR (<file>)".
std::vector<NamedPath> RunFolderOutputs(const std::string& dir);

// The files a Monte Carlo summary writes into DIR (summary.csv, curves.csv,
// summary.md, the figures), as outputs.
std::vector<NamedPath> SummaryOutputs(const std::string& dir);

}  // namespace radreg

#endif  // RADREG_IO_OUTPUT_PATHS_H_
