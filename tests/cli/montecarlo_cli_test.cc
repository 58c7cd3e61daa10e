// `radreg montecarlo` keeps its standard error to its own progress and
// summary: the per-solve reports (Ceres' brief report, the filters'
// timings) and the per-result coverage warnings of the thousands of solves
// inside a study go to VLOG(1) (util/solve_log.h), so the number of glog
// lines does not grow with the number of runs, whereas a standalone
// `radreg calibrate` of one run keeps its INFO and WARNING lines.
#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <gtest/gtest.h>
#include <sys/wait.h>

#include "support/test_support.h"

namespace radreg {
namespace {

using testing::ReadBytes;
using testing::SourcePath;
using testing::TempDir;
using testing::WriteText;

// Runs radreg with glog at INFO (ctest sets GLOG_minloglevel=2 for the
// tests themselves); returns its exit code, standard error in *err.
int RunLoud(const std::string& args, const TempDir& tmp, std::string* err) {
  const std::string out = tmp.Sub("stdout.txt"), err_path = tmp.Sub("stderr.txt");
  const std::string command = "GLOG_minloglevel=0 GLOG_v=0 " + std::string(RADREG_BINARY) + " " + args + " >" + out +
                              " 2>" + err_path + " </dev/null";
  const int status = std::system(command.c_str());
  *err = ReadBytes(err_path);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// glog lines ("I1218 ...", "W1218 ..."): the progress bar rewrites one
// line with '\r' and is not counted.
long GlogLines(const std::string& err) {
  long n = 0;
  size_t start = 0;
  while (start < err.size()) {
    size_t end = err.find('\n', start);
    if (end == std::string::npos) end = err.size();
    std::string line = err.substr(start, end - start);
    const size_t cr = line.rfind('\r');
    if (cr != std::string::npos) line = line.substr(cr + 1);
    if (line.size() > 5 && (line[0] == 'I' || line[0] == 'W' || line[0] == 'E') && std::isdigit(static_cast<unsigned char>(line[1])))
      ++n;
    start = end + 1;
  }
  return n;
}

std::string ShortProblem(const TempDir& tmp) {
  std::string text = ReadBytes(SourcePath("problems/chen2012.json"));
  const std::string key = "\"scans\": 200";
  const size_t at = text.find(key);
  EXPECT_NE(at, std::string::npos);
  text.replace(at, key.size(), "\"scans\": 20");
  return WriteText(tmp, "short.json", text);
}

TEST(MonteCarloCli, GlogLinesDoNotGrowWithTheRuns) {
  TempDir tmp;
  const std::string problem = ShortProblem(tmp);
  auto lines_of = [&](int runs, const std::string& out) {
    std::string err;
    const int code = RunLoud("montecarlo --problem " + problem + " --out " + tmp.Sub(out) + " --runs " +
                                 std::to_string(runs) + " --checkpoint_every 5 --figures=false --threads 1",
                             tmp, &err);
    EXPECT_EQ(code, 0) << err;
    return std::make_pair(GlogLines(err), err);
  };
  const auto [two, err2] = lines_of(2, "a");
  const auto [four, err4] = lines_of(4, "b");
  // Before: every one of 4 batch estimators x 4 checkpoints and 5 filters
  // wrote its report per run (~50 lines a run on this problem).
  EXPECT_EQ(two, four) << err2 << "\n----\n" << err4;
  EXPECT_LE(four, 5) << err4;
  EXPECT_EQ(err4.find("Ceres Solver Report"), std::string::npos) << err4;

  // The same run calibrated on its own still says what the solver did.
  std::string err;
  ASSERT_EQ(RunLoud("simulate --problem " + problem + " --run 0 --out " + tmp.Sub("run0"), tmp, &err), 0) << err;
  ASSERT_EQ(RunLoud("calibrate --plots " + tmp.Sub("run0/plots.csv") + " --sensors " + tmp.Sub("run0/sensors.json"),
                    tmp, &err),
            0)
      << err;
  EXPECT_NE(err.find("Ceres Solver Report"), std::string::npos) << err;
}

// The figure script is found in radreg's data directory beside the
// executable (share/radreg/ of the build tree here, io/data_files.h), not
// in the source tree: a copy of the program alone says where it looked and
// exits 1 after writing the study's numbers.
TEST(MonteCarloCli, FigureScriptComesFromTheDataDirectory) {
  TempDir tmp;
  const std::string problem = ShortProblem(tmp);
  const std::string args = " montecarlo --problem " + problem + " --runs 2 --checkpoint_every 5 --threads 1" +
                           " --estimators batch-ml-rotation --out ";
  const std::string err = tmp.Sub("stderr.txt");
  ASSERT_EQ(std::system(("MPLBACKEND=Agg " + std::string(RADREG_BINARY) + args + tmp.Sub("built") + " >/dev/null 2>" +
                         err).c_str()),
            0)
      << ReadBytes(err);
  EXPECT_TRUE(std::filesystem::exists(tmp.Sub("built/fig7_elevation.png"))) << ReadBytes(err);

  const std::string alone = tmp.Sub("alone");
  std::filesystem::create_directories(alone);
  std::filesystem::copy_file(RADREG_BINARY, alone + "/radreg");
  const int status = std::system((alone + "/radreg" + args + tmp.Sub("copied") + " >/dev/null 2>" + err).c_str());
  EXPECT_EQ(WEXITSTATUS(status), 1);
  EXPECT_NE(ReadBytes(err).find("the Monte Carlo figure script plot_montecarlo.py is not installed (looked in " +
                                tmp.Sub("share/radreg/plot_montecarlo.py") + ", " + alone +
                                "/share/radreg/plot_montecarlo.py)"),
            std::string::npos)
      << ReadBytes(err);
  EXPECT_TRUE(std::filesystem::exists(tmp.Sub("copied/summary.csv")));
  EXPECT_FALSE(std::filesystem::exists(tmp.Sub("copied/fig7_elevation.png")));
}

}  // namespace
}  // namespace radreg
