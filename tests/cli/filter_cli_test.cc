// `radreg filter` and `radreg compare` as a user runs them, on the
// committed sample run (data/chen2012_run0): outputs, exit codes and every
// error path's message.
#include <algorithm>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "io/history.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using ::radreg::testing::Exit;
using ::radreg::testing::ReadBytes;
using ::radreg::testing::RunRadreg;
using ::radreg::testing::SourcePath;
using ::radreg::testing::TempDir;
using ::radreg::testing::WriteText;
using ::testing::HasSubstr;
using ::testing::Not;

const std::string kRun = SourcePath("data/chen2012_run0");
const std::string kPlots = kRun + "/plots.csv";
const std::string kSensors = kRun + "/sensors.json";

std::string FilterArgs(const std::string& method, const std::string& history) {
  return "filter --method " + method + " --plots " + kPlots + " --sensors " + kSensors + " --history " + history;
}

TEST(FilterCli, EveryMethodWritesItsHistory) {
  TempDir tmp;
  for (const std::string method : {"abcm-srukf", "aam-srukf", "aam-kf", "abcm-kf", "obem-kf"}) {
    SCOPED_TRACE(method);
    const std::string path = tmp.Sub(method + ".csv");
    const Exit e = RunRadreg(FilterArgs(method, path), tmp);
    ASSERT_EQ(e.code, 0) << e.err;
    EXPECT_THAT(e.out, HasSubstr("radreg filter: " + method));
    EXPECT_THAT(e.out, HasSubstr("200 scans, 200 with a measurement"));
    EXPECT_THAT(e.out, HasSubstr("R1.gross_range_m"));
    EXPECT_THAT(e.out, HasSubstr("history written to " + path));
    const History h = ReadHistory(path);  // the strict reader accepts it
    EXPECT_EQ(h.rows.front().scan, 0);
    EXPECT_EQ(h.rows.back().scan, 199);
    EXPECT_EQ(ReadBytes(path).rfind("scan,time_s,parameter,value,std\n", 0), 0u);
  }
}

TEST(FilterCli, HistoryToStdoutIsTheCsvAlone) {
  TempDir tmp;
  const Exit e = RunRadreg(FilterArgs("aam-kf", "-") + " --geometry measured", tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(e.out.rfind("scan,time_s,parameter,value,std\n", 0), 0u);
  // 200 scans × (12 states + 2 gross range rows) + header.
  EXPECT_EQ(std::count(e.out.begin(), e.out.end(), '\n'), 200 * 14 + 1);
  EXPECT_THAT(e.err, HasSubstr("measured geometry"));
}

TEST(CompareCli, PrintsTheTableAndFlagsBeyondThreeSigma) {
  TempDir tmp;
  const std::string report = tmp.Sub("r.json"), history = tmp.Sub("h.csv");
  ASSERT_EQ(RunRadreg("calibrate --plots " + kPlots + " --sensors " + kSensors + " --report " + report, tmp).code, 0);
  ASSERT_EQ(RunRadreg(FilterArgs("abcm-srukf", history), tmp).code, 0);
  Exit e = RunRadreg("compare --report " + report + " --history " + history, tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("last scan 199, t = 995 s"));
  EXPECT_THAT(e.out, HasSubstr("R1.gross_range_m"));
  EXPECT_THAT(e.out, HasSubstr("18 parameters compared, 0 beyond 3 batch σ"));
  EXPECT_THAT(e.out, Not(HasSubstr("BEYOND")));
  // An external filter's history, far off on one parameter: flagged, exit 0
  // unless --fail_beyond_sigma.
  const std::string off = tmp.Sub("off.csv");
  WriteText(off, "scan,time_s,parameter,value,std\n0,0,R1.elevation_deg,45,0.1\n0,0,R1.range_m,300,50\n");
  e = RunRadreg("compare --report " + report + " --history " + off, tmp);
  EXPECT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("BEYOND 3σ"));
  EXPECT_THAT(e.out, HasSubstr("beyond 3 batch σ: R1.elevation_deg"));
  EXPECT_THAT(e.out, HasSubstr("not in the history"));
  e = RunRadreg("compare --fail_beyond_sigma --report " + report + " --history " + off, tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("--fail_beyond_sigma"));
}

TEST(FilterCli, ErrorPaths) {
  TempDir tmp;
  const std::string h = tmp.Sub("h.csv");
  struct Case {
    std::string args;
    int code;
    std::string message;
  };
  WriteText(tmp.Sub("bad.csv"), "time_s,radar,target,range_m,azimuth_deg,elevation_deg,lat_deg,lon_deg,height_m\n"
                                "0,R1,T1,abc,1,1,40,116,10\n");
  WriteText(tmp.Sub("bad_history.csv"), "scan,time_s,parameter,value,std\n0,0,R1.range_m,1,x\n");
  const std::vector<Case> cases = {
      {"filter --plots " + kPlots + " --sensors " + kSensors + " --history " + h, 2, "--method is required"},
      {"filter --method aam-kf --plots " + kPlots + " --sensors " + kSensors, 2, "--history is required"},
      {"filter --method aam-kf --sensors " + kSensors + " --history " + h, 2, "--plots is required"},
      {FilterArgs("ekf", h), 2, "--method must be one of abcm-srukf|aam-srukf|aam-kf|abcm-kf|obem-kf, got 'ekf'"},
      {FilterArgs("aam-kf", h) + " --geometry exact", 2, "--geometry must be fused or measured"},
      {FilterArgs("aam-kf", h) + " --fail_beyond_sigma", 2, "--fail_beyond_sigma is not a flag of 'radreg filter'"},
      {FilterArgs("aam-kf", h) + " --formulation ml", 2, "--formulation is not a flag of 'radreg filter'"},
      {"filter --method aam-kf --plots " + tmp.Sub("bad.csv") + " --sensors " + kSensors + " --history " + h, 1,
       tmp.Sub("bad.csv") + ":2: range_m: not a number \"abc\""},
      {"filter --method aam-kf --plots " + kPlots + " --sensors " + tmp.Sub("none.json") + " --history " + h, 1,
       tmp.Sub("none.json") + ": cannot open"},
      {FilterArgs("aam-kf", tmp.Sub("no/such/dir/h.csv")), 1, tmp.Sub("no/such/dir/h.csv") + ": cannot write"},
      {"compare --history " + h, 2, "--report is required"},
      {"compare --report r.json", 2, "--history is required"},
      {"compare --method aam-kf --report r.json --history " + h, 2, "--method is not a flag of 'radreg compare'"},
      {"compare --report " + tmp.Sub("none.json") + " --history " + h, 1, tmp.Sub("none.json") + ": cannot open"},
      {"compare --report " + kRun + "/truth.json --history " + h, 1,
       kRun + "/truth.json: missing required key \"estimates\""},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.args);
    const Exit e = RunRadreg(c.args, tmp);
    EXPECT_EQ(e.code, c.code) << e.err;
    EXPECT_THAT(e.err, HasSubstr(c.message));
  }
  // A bad history names its file, line and column.
  const std::string report = tmp.Sub("r.json");
  ASSERT_EQ(RunRadreg("calibrate --plots " + kPlots + " --sensors " + kSensors + " --report " + report, tmp).code, 0);
  const Exit e = RunRadreg("compare --report " + report + " --history " + tmp.Sub("bad_history.csv"), tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr(tmp.Sub("bad_history.csv") + ":2: std: not a number \"x\""));
}

TEST(FilterCli, HelpListsTheFlags) {
  TempDir tmp;
  const Exit e = RunRadreg("filter --help", tmp);
  EXPECT_EQ(e.code, 0);
  EXPECT_THAT(e.out, HasSubstr("--method"));
  EXPECT_THAT(e.out, HasSubstr("--plots"));
  EXPECT_THAT(e.out, Not(HasSubstr("--formulation")));
  EXPECT_THAT(RunRadreg("help", tmp).out, HasSubstr("compare"));
}

}  // namespace
}  // namespace radreg
