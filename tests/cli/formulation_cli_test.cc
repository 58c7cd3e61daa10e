// `radreg calibrate` / `observe` with --formulation auto (the default) as a
// user runs them: the formulation chosen from the data, its reason in the
// report and on the terminal, explicit choices kept, the refusals; and the
// report's goodness_of_fit, with the warning of a fit that does not fit.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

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

// A problem shortened to `scans`, simulated into tmp/<name>.
std::string SimulateShort(const TempDir& tmp, const std::string& problem_name, int scans, const std::string& name) {
  auto problem = nlohmann::json::parse(ReadBytes(SourcePath("problems/" + problem_name)));
  problem["scans"] = scans;
  const std::string path = WriteText(tmp, name + ".json", problem.dump(2));
  const Exit e = RunRadreg("simulate --problem " + path + " --run 0 --out " + tmp.Sub(name), tmp);
  EXPECT_EQ(e.code, 0) << e.err;
  return tmp.Sub(name);
}

// The run's sensors file without the clock offsets' priors (held at 0).
std::string SensorsWithoutClockOffsets(const TempDir& tmp, const std::string& run) {
  auto s = nlohmann::json::parse(ReadBytes(run + "/sensors.json"));
  for (auto& r : s["radars"]) {
    if (!r.contains("prior")) continue;
    for (const char* part : {"mean", "std"})
      if (r["prior"].contains(part)) r["prior"][part].erase("time_offset_s");
  }
  return WriteText(tmp, "sensors_no_offsets.json", s.dump(2));
}

TEST(FormulationCli, SimultaneousScansChooseMl) {
  TempDir tmp;
  const Exit e = RunRadreg("calibrate --plots " + kRun + "/plots.csv --sensors " + kRun + "/sensors.json --report " +
                               tmp.Sub("r.json"),
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("ml formulation"));
  EXPECT_THAT(e.out, HasSubstr("formulation ml: chosen from the data (--formulation auto): 400 of 400 plots (100%)"));
  const auto j = nlohmann::json::parse(ReadBytes(tmp.Sub("r.json")));
  EXPECT_EQ(j["formulation"], "ml");
  EXPECT_THAT(j["formulation_reason"].get<std::string>(), HasSubstr("at least half"));
  // goodness_of_fit: 400 plots in 200 groups, 14 biases with a prior.
  const auto& g = j["goodness_of_fit"];
  EXPECT_EQ(g["dof"], 600);
  EXPECT_DOUBLE_EQ(g["normalised"].get<double>(), 2 * j["cost"].get<double>() / 600);
  EXPECT_DOUBLE_EQ(g["cost"].get<double>(), j["cost"].get<double>());
  EXPECT_EQ(g["fits"], true);
  EXPECT_THAT(e.out, HasSubstr("goodness of fit: 2·cost/dof = "));
  EXPECT_THAT(e.out, Not(HasSubstr("DOES NOT FIT")));
  // Explicit choices keep working and say so.
  const Exit p = RunRadreg("calibrate --plots " + kRun + "/plots.csv --sensors " + kRun +
                               "/sensors.json --formulation pairwise --report -",
                           tmp);
  ASSERT_EQ(p.code, 0) << p.err;
  const auto jp = nlohmann::json::parse(p.out);
  EXPECT_EQ(jp["formulation"], "pairwise");
  EXPECT_EQ(jp["formulation_reason"], "chosen by --formulation pairwise");
  EXPECT_EQ(jp["goodness_of_fit"]["dof"], 600);
  EXPECT_EQ(jp["goodness_of_fit"]["fits"], true);
}

TEST(FormulationCli, AsynchronousScansChooseTrajectory) {
  TempDir tmp;
  const std::string run = SimulateShort(tmp, "chen2012_async.json", 12, "async");
  // The clock offsets are free in the problem's sensors file: that rule.
  Exit e = RunRadreg("calibrate --plots " + run + "/plots.csv --sensors " + run + "/sensors.json --report " +
                         tmp.Sub("a.json"),
                     tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("trajectory formulation"));
  auto j = nlohmann::json::parse(ReadBytes(tmp.Sub("a.json")));
  EXPECT_EQ(j["formulation"], "trajectory");
  EXPECT_THAT(j["formulation_reason"].get<std::string>(), HasSubstr("clock offset time_offset_s of R1, R2 is free"));
  EXPECT_TRUE(j["goodness_of_fit"]["dof"].get<long>() > 0);
  // Held offsets: the scans alone decide (few plots are simultaneous).
  const std::string held = SensorsWithoutClockOffsets(tmp, run);
  e = RunRadreg("calibrate --plots " + run + "/plots.csv --sensors " + held + " --report " + tmp.Sub("b.json"), tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  j = nlohmann::json::parse(ReadBytes(tmp.Sub("b.json")));
  EXPECT_EQ(j["formulation"], "trajectory");
  EXPECT_THAT(j["formulation_reason"].get<std::string>(), HasSubstr("fewer than half"));
  // observe takes the same choice.
  e = RunRadreg("observe --plots " + run + "/plots.csv --sensors " + held + " --report " + tmp.Sub("o.json"), tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("formulation trajectory: chosen from the data"));
  j = nlohmann::json::parse(ReadBytes(tmp.Sub("o.json")));
  EXPECT_EQ(j["formulation"], "trajectory");
  EXPECT_TRUE(j["goodness_of_fit"]["normalised"].is_null());
  // An explicit ML formulation is taken as given: here no plot is
  // simultaneous, and it refuses the log as before.
  e = RunRadreg("calibrate --plots " + run + "/plots.csv --sensors " + held + " --formulation ml --report -", tmp);
  EXPECT_EQ(e.code, 1) << e.err;
  EXPECT_THAT(e.err, HasSubstr("no pair of radars saw a common target at the same time"));
}

TEST(FormulationCli, AReferenceChoosesTrajectory) {
  TempDir tmp;
  const std::string run = SimulateShort(tmp, "chen2012_adsb.json", 12, "adsb");
  const Exit e = RunRadreg("calibrate --plots " + run + "/plots.csv --sensors " + run + "/sensors.json --reference " +
                               run + "/reference.csv --report -",
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["formulation"], "trajectory");
  EXPECT_THAT(j["formulation_reason"].get<std::string>(), HasSubstr("a reference file is given"));
  EXPECT_GT(j["trajectory"]["reference_reports_used"].get<int>(), 0);
}

TEST(FormulationCli, Refusals) {
  TempDir tmp;
  const std::string run = SimulateShort(tmp, "chen2012_async.json", 12, "async");
  const std::string base = "calibrate --plots " + run + "/plots.csv --sensors " + run + "/sensors.json ";
  // --loss where the data call for the trajectory formulation.
  Exit e = RunRadreg(base + "--loss cauchy", tmp);
  EXPECT_EQ(e.code, 2) << e.err;
  EXPECT_THAT(e.err, HasSubstr("--loss is not supported by the trajectory formulation yet, and these data call for it"));
  EXPECT_THAT(e.err, HasSubstr("clock offset"));
  EXPECT_THAT(e.err, HasSubstr("--formulation ml or pairwise"));
  // ... and with the explicit trajectory formulation, as before.
  e = RunRadreg(base + "--formulation trajectory --loss cauchy", tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--loss is not supported with --formulation trajectory yet"));
  // --loss where auto picks ML is fine.
  e = RunRadreg("calibrate --plots " + kRun + "/plots.csv --sensors " + kRun + "/sensors.json --loss cauchy", tmp);
  EXPECT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("goodness of fit: not checked (a robust loss"));
  // Trajectory flags where auto picks ML.
  e = RunRadreg("calibrate --plots " + kRun + "/plots.csv --sensors " + kRun + "/sensors.json --trajectory_interval_s 5",
                tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("need --formulation trajectory (the formulation chosen from the data is ml"));
  // --reference with an explicit per-instant formulation.
  e = RunRadreg(base + "--formulation ml --reference x.csv", tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--reference needs --formulation trajectory"));
}

// The case: a trajectory interval of 1000 s on chen2012_async (its
// targets manoeuvre far faster) fits badly; the report and the terminal say so.
TEST(FormulationCli, AFitThatDoesNotFitWarns) {
  TempDir tmp;
  const std::string run = SimulateShort(tmp, "chen2012_async.json", 40, "async");
  const Exit e = RunRadreg("calibrate --plots " + run + "/plots.csv --sensors " + run +
                               "/sensors.json --formulation trajectory --trajectory_interval_s 1000 --report " +
                               tmp.Sub("r.json"),
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("DOES NOT FIT"));
  EXPECT_THAT(e.out, HasSubstr("warning: the model does not fit the data"));
  const auto j = nlohmann::json::parse(ReadBytes(tmp.Sub("r.json")));
  EXPECT_EQ(j["goodness_of_fit"]["fits"], false);
  EXPECT_GT(j["goodness_of_fit"]["normalised"].get<double>(), j["goodness_of_fit"]["interval"][1].get<double>());
  bool warned = false;
  for (const auto& w : j["warnings"])
    warned |= w.get<std::string>().find("the std are not to be trusted") != std::string::npos;
  EXPECT_TRUE(warned) << j["warnings"].dump();
}

}  // namespace
}  // namespace radreg
