// `radreg montecarlo` and `radreg montecarlo-merge` (montecarlo/montecarlo.h).
//
//   radreg montecarlo --problem P [--runs 100] [--first_run 0] --out DIR
//                     [--truth_from_prior] [--estimators a,b,...] [--checkpoint_every 10]
//                     (SPEC §6 problems: batch-ml-trajectory, at the last scan only)
//                     [--threads 2] [--figures=false]
//   radreg montecarlo-merge DIR1 DIR2 ... --out DIR [--figures=false]
//
// montecarlo computes the runs into DIR/runs/, then the summary (CSV and
// Markdown) and the figures (tools/plot_montecarlo.py, matplotlib). Without
// matplotlib it says so and exits 1 unless --figures=false.
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include <gflags/gflags.h>
#include <glog/logging.h>
#include <nlohmann/json.hpp>

#include "cli/command.h"
#include "cli/common_flags.h"
#include "io/output_paths.h"
#include "io/atomic_file.h"
#include "io/data_files.h"
#include "io/json_util.h"
#include "util/input_error.h"
#include "io/sensors_io.h"
#include "montecarlo/montecarlo.h"

DEFINE_int32(runs, 100, "montecarlo: number of runs.");
DEFINE_int32(first_run, 0, "montecarlo: index of the first run (shards: --first_run K --runs N).");
DEFINE_int32(checkpoint_every, 10,
             "montecarlo: the batch and the bound are evaluated every this many scans (SPEC §6 problems: "
             "at the last scan only).");
DEFINE_bool(truth_from_prior, false,
            "montecarlo: draw each run's true biases from the prior (the Bayesian case) instead of "
            "the problem's fixed truth.");
DEFINE_string(estimators, "",
              "montecarlo: comma-separated estimators (default: all nine of SPEC §5.7; on a problem with "
              "SPEC §6 features, batch-ml-trajectory alone).");
DEFINE_string(filter_geometry, "measured",
              "montecarlo: the filters' sensitivities at the measured plots (as the paper) or at the "
              "fused target position (radreg's corrected filters): measured | fused.");
DEFINE_bool(figures, true, "Make the PNG figures with tools/plot_montecarlo.py (needs python3-matplotlib).");
DEFINE_string(python, "/usr/bin/python3", "The Python interpreter that has matplotlib (Debian's).");
DEFINE_string(plot_script, "",
              "The figure script (default: plot_montecarlo.py of radreg's data directory, share/radreg/).");

namespace radreg {
namespace {

std::vector<std::string> SplitCommas(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');)
    if (!item.empty()) out.push_back(item);
  return out;
}

// Runs the figure script; false (with the reason logged) if it cannot.
bool MakeFigures(const std::string& dir) {
  const std::string check = FLAGS_python + " -c 'import matplotlib' >/dev/null 2>&1";
  if (std::system(check.c_str()) != 0) {
    LOG(ERROR) << "cannot make the figures: " << FLAGS_python
               << " has no matplotlib (apt-get install python3-matplotlib), or pass --figures=false";
    return false;
  }
  std::string script = FLAGS_plot_script;
  if (script.empty()) {
    try {
      script = FindDataFile("plot_montecarlo.py", "the Monte Carlo figure script");
    } catch (const InputError& e) {
      LOG(ERROR) << "cannot make the figures: " << e.what() << ", or pass --figures=false";
      return false;
    }
  }
  const std::string cmd = FLAGS_python + " " + script + " " + dir;
  if (std::system(cmd.c_str()) != 0) {
    LOG(ERROR) << "the figure script failed: " << cmd;
    return false;
  }
  return true;
}

int Finish(const std::string& dir) {
  std::ifstream md(dir + "/summary.md");
  std::cout << md.rdbuf();
  std::cout << "\nwrote " << dir << "/summary.csv, curves.csv, summary.md";
  bool figures_ok = true;
  // A SPEC §6 study has its numbers at the last scan only: no curves to draw.
  bool section6 = false;
  {
    std::ifstream in(dir + "/study.json");
    const nlohmann::json study = nlohmann::json::parse(in, nullptr, false);
    section6 = study.is_object() && study.value("section6", false);
  }
  if (FLAGS_figures && section6) {
    std::cout << " (no figures: a SPEC §6 study is evaluated at the last scan only)";
  } else if (FLAGS_figures) {
    figures_ok = MakeFigures(dir);
    if (figures_ok) std::cout << " and the figures (fig7_*.png, fig8_*.png, fig9_*.png)";
  }
  std::cout << "\n";
  return figures_ok ? 0 : 1;
}

}  // namespace

int RunMonteCarlo(int argc, char** argv) {
  if (!ParseCommandFlags("montecarlo", __FILE__, {"problem", "out", "abcm_linearization", "threads"}, &argc, &argv)) return 0;
  MonteCarloOptions o;
  o.problem_path = FLAGS_problem;
  o.out_dir = FLAGS_out;
  o.runs = FLAGS_runs;
  o.first_run = FLAGS_first_run;
  o.checkpoint_every = FLAGS_checkpoint_every;
  o.truth_from_prior = FLAGS_truth_from_prior;
  o.estimators = SplitCommas(FLAGS_estimators);
  o.threads = FLAGS_threads;
  o.filter_geometry = FLAGS_filter_geometry;
  o.abcm_linearization = FLAGS_abcm_linearization;
  o.Check();
  // One read: the problem and its identity (study.json's problem_sha256)
  // come from the same bytes.
  const nlohmann::json problem_file = ParseJsonFile(o.problem_path);
  const Problem problem = ProblemFromJson(problem_file, o.problem_path);
  o.problem_sha256 = ProblemSha256(problem_file);
  const double seconds = ComputeMonteCarloRuns(problem, o, std::cerr);
  SummarizeMonteCarlo({o.out_dir}, o.out_dir);
  const int code = Finish(o.out_dir);
  std::cout << "wall time " << seconds << " s for " << o.runs << " runs on " << o.threads << " threads\n";
  return code;
}

int RunMonteCarloMerge(int argc, char** argv) {
  std::vector<std::string> dirs;
  if (!ParseCommandFlags("montecarlo-merge", __FILE__, {"out"}, &argc, &argv, &dirs)) return 0;
  RequireFlag("out", FLAGS_out);
  if (dirs.empty()) throw UsageError("name the shard folders: radreg montecarlo-merge DIR1 DIR2 ... --out DIR");
  // The merged summary goes into a folder of its own: into a shard it would
  // sit beside runs it does not describe.
  std::vector<NamedPath> inputs;
  for (const std::string& d : dirs) {
    if (SameFile(d, FLAGS_out))
      throw UsageError("--out " + FLAGS_out + " is the shard folder " + d +
                       ": a merge writes its summary into a folder of its own");
    inputs.push_back({"shard", d + "/study.json"});
  }
  std::error_code ec;
  if (std::filesystem::is_directory(FLAGS_out + "/runs", ec))
    throw UsageError("--out " + FLAGS_out + " holds a study's runs/: a merge writes its summary into a folder of its own");
  CheckOutputPaths(inputs, SummaryOutputs(FLAGS_out));
  SummarizeMonteCarlo(dirs, FLAGS_out);
  return Finish(FLAGS_out);
}

}  // namespace radreg
