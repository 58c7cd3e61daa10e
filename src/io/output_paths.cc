#include "io/output_paths.h"

#include <initializer_list>

#include "io/atomic_file.h"
#include "util/usage_error.h"

namespace radreg {
namespace {

bool IsFile(const std::string& path) { return !path.empty() && path != "-"; }

std::string Named(const NamedPath& p) { return p.what + " " + p.path; }

// True if `path` lies inside folder `dir` (both resolved).
bool Inside(const std::string& path, const std::string& dir) {
  const std::string d = ResolvedPath(dir);
  const std::string f = ResolvedPath(path);
  return f.size() > d.size() && f.compare(0, d.size(), d) == 0 && (d.back() == '/' || f[d.size()] == '/');
}

std::vector<NamedPath> FilesIn(const std::string& dir, const std::string& flag,
                               std::initializer_list<const char*> files) {
  std::vector<NamedPath> out;
  for (const char* f : files) out.push_back({flag + " " + dir + " (its " + f + ")", dir + "/" + f});
  return out;
}

}  // namespace

void CheckOutputPaths(const std::vector<NamedPath>& inputs, const std::vector<NamedPath>& outputs) {
  for (size_t o = 0; o < outputs.size(); ++o) {
    const NamedPath& out = outputs[o];
    if (!IsFile(out.path)) continue;
    for (const NamedPath& in : inputs) {
      if (!IsFile(in.path)) continue;
      if (SameFile(out.path, in.path) || (out.folder && Inside(in.path, out.path))) {
        throw UsageError(out.what + " would replace the input " + Named(in) +
                         (out.folder ? " (inside it)" : "") +
                         ": an output may not be an input (both resolve to " + ResolvedPath(in.path) + ")");
      }
    }
    for (size_t k = 0; k < o; ++k) {
      const NamedPath& other = outputs[k];
      if (!IsFile(other.path)) continue;
      if (SameFile(out.path, other.path)) {
        throw UsageError(out.what + " and " + other.what + " are one file (" + ResolvedPath(out.path) +
                         "): two outputs may not be one file");
      }
    }
  }
}

std::vector<NamedPath> RunFolderOutputs(const std::string& dir) {
  return FilesIn(dir, "--out", {"plots.csv", "sensors.json", "truth.json", "truth_targets.csv", "reference.csv"});
}

std::vector<NamedPath> SummaryOutputs(const std::string& dir) {
  return FilesIn(dir, "--out",
                 {"summary.csv", "curves.csv", "summary.md", "study.json", "fig7_gross_range.png",
                  "fig7_azimuth_minus_yaw.png", "fig7_elevation.png", "fig8_pitch.png", "fig8_roll.png",
                  "fig9_position.png"});
}

}  // namespace radreg
