// `radreg calibrate --window_s W --limits L.json` (SPEC §5.4 stability and
// limits) on a simulated step (SPEC §5.3 bias_change), and the problem
// file's bias_change as a user writes it, right and wrong.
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

std::string StepProblem(const TempDir& tmp, const nlohmann::json& change) {
  auto j = nlohmann::json::parse(ReadBytes(SourcePath("problems/chen2012.json")));
  j["radars"][0]["bias_change"] = change;
  return WriteText(tmp, "step.json", j.dump(2));
}

TEST(StabilityCli, AStepIsReportedAndTheLimitsJudged) {
  TempDir tmp;
  const std::string problem = StepProblem(tmp, {{"at_s", 500}, {"bias", {{"azimuth_deg", 4}}}});
  const std::string run = tmp.Sub("run");
  Exit e = RunRadreg("simulate --problem " + problem + " --run 0 --out " + run, tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  const auto truth = nlohmann::json::parse(ReadBytes(run + "/truth.json"));
  EXPECT_DOUBLE_EQ(truth["bias_change"]["R1"]["at_s"].get<double>(), 500.0);
  EXPECT_DOUBLE_EQ(truth["bias_change"]["R1"]["biases"]["R1.azimuth_deg"].get<double>(), 4.0);
  EXPECT_EQ(truth["bias_change"]["R1"]["biases"].size(), 1u);
  EXPECT_FALSE(truth["bias_change"].contains("R2"));
  EXPECT_DOUBLE_EQ(truth["biases"]["R1.azimuth_deg"].get<double>(), 2.0);  // before the step

  const std::string report = tmp.Sub("r.json");
  e = RunRadreg("calibrate --plots " + run + "/plots.csv --sensors " + run + "/sensors.json --truth " + run +
                    "/truth.json --window_s 500 --limits " + SourcePath("data/limits_eurocontrol.json") +
                    " --report " + report,
                tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("stability: 2 windows of 500 s, 2 solved"));
  EXPECT_THAT(e.out, HasSubstr("NOT CONSTANT"));
  EXPECT_THAT(e.out, HasSubstr("limit 100: "));
  EXPECT_THAT(e.out, HasSubstr("warning: R1.azimuth_minus_yaw_deg is not constant over the sortie"));
  const auto r = nlohmann::json::parse(ReadBytes(report));
  const auto& st = r["stability"];
  EXPECT_DOUBLE_EQ(st["window_s"].get<double>(), 500.0);
  ASSERT_EQ(st["windows"].size(), 2u);
  for (const auto& w : st["windows"]) {
    EXPECT_GT(w["plots_used"].get<int>(), 0);
    EXPECT_TRUE(w["estimates"].contains("R1.range_m"));
    EXPECT_TRUE(w["estimates"]["R1.range_m"].contains("std"));
  }
  EXPECT_DOUBLE_EQ(st["windows"][1]["start_s"].get<double>(), 500.0);
  const auto& t = st["tests"]["R1.azimuth_minus_yaw_deg"];
  EXPECT_EQ(t["dof"].get<int>(), 1);
  EXPECT_LT(t["p_value"].get<double>(), 0.01);
  EXPECT_GT(t["chi2"].get<double>(), 6.63);  // χ²(1) at p = 0.01
  // The limits: every radar's range_m etc.; a verdict each.
  const auto& lim = r["limits"];
  for (const char* name : {"R1.range_m", "R2.range_gain", "R1.azimuth_minus_yaw_deg", "R2.elevation_deg"}) {
    ASSERT_TRUE(lim.contains(name)) << name;
    const std::string v = lim[name]["verdict"];
    EXPECT_TRUE(v == "pass" || v == "fail" || v == "cannot tell") << name << " " << v;
  }
  EXPECT_DOUBLE_EQ(lim["R1.range_m"]["limit"].get<double>(), 100.0);
  // R1's range offset is ~300 m with a std of tens of metres: outside ±100 m.
  EXPECT_EQ(lim["R1.range_m"]["verdict"], "fail");
}

TEST(StabilityCli, BadFlagsAreNamed) {
  TempDir tmp;
  const std::string run = SourcePath("data/chen2012_run0");
  const std::string args = "--plots " + run + "/plots.csv --sensors " + run + "/sensors.json";
  Exit e = RunRadreg("calibrate " + args + " --window_s -1", tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--window_s must be a finite number of seconds >= 0"));
  e = RunRadreg("calibrate " + args + " --window_s 0.01", tmp);
  EXPECT_NE(e.code, 0);
  EXPECT_THAT(e.err, HasSubstr("windows (at most 1000)"));
  e = RunRadreg("observe " + args + " --report " + tmp.Sub("o.json") + " --window_s 100", tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--window_s and --limits are flags of 'radreg calibrate'"));
  const std::string limits = WriteText(tmp, "l.json", R"({"R7.range_m": 5})");
  e = RunRadreg("calibrate " + args + " --limits " + limits, tmp);
  EXPECT_NE(e.code, 0);
  EXPECT_THAT(e.err, HasSubstr("l.json: R7.range_m: no radar \"R7\" among the calibrated radars (R1, R2)"));
  // A limits file that is the report: an output over an input.
  e = RunRadreg("calibrate " + args + " --limits " + limits + " --report " + limits, tmp);
  EXPECT_EQ(e.code, 2);
}

TEST(StabilityCli, ProblemBiasChangeErrorsNameTheKey) {
  TempDir tmp;
  const auto simulate = [&](const nlohmann::json& change) {
    return RunRadreg("simulate --problem " + StepProblem(tmp, change) + " --run 0 --out " + tmp.Sub("o"), tmp);
  };
  Exit e = simulate({{"at_s", 500}, {"bias", {{"time_offset_s", 1}}}});
  EXPECT_NE(e.code, 0);
  EXPECT_THAT(e.err, HasSubstr("radars[0].bias_change.bias.time_offset_s: a step in the clock offset is not supported"));
  e = simulate({{"at_s", 500}, {"bias", {{"azimuth", 1}}}});
  EXPECT_NE(e.code, 0);
  EXPECT_THAT(e.err, HasSubstr("radars[0].bias_change.bias.azimuth"));
  e = simulate({{"at_s", 500}, {"bias", nlohmann::json::object()}});
  EXPECT_NE(e.code, 0);
  EXPECT_THAT(e.err, HasSubstr("radars[0].bias_change.bias: must name at least one bias"));
  e = simulate({{"at", 500}, {"bias", {{"azimuth_deg", 1}}}});
  EXPECT_NE(e.code, 0);
  EXPECT_THAT(e.err, HasSubstr("radars[0].bias_change.at: unknown key"));
  e = simulate({{"bias", {{"azimuth_deg", 1}}}});
  EXPECT_NE(e.code, 0);
  EXPECT_THAT(e.err, HasSubstr("radars[0].bias_change.at_s: missing required key"));
}

}  // namespace
}  // namespace radreg
