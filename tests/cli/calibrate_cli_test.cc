// `radreg calibrate` and `radreg observe` as a user runs them: on the
// committed sample run, their outputs and every error path's exit code and
// message.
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

const std::string kRun = SourcePath("data/chen2012_run0");
const std::string kPlots = kRun + "/plots.csv";
const std::string kSensors = kRun + "/sensors.json";
const std::string kTruth = kRun + "/truth.json";

TEST(CalibrateCli, WritesTheReportAndPrintsTheTable) {
  TempDir tmp;
  const std::string report = tmp.Sub("report.json");
  const Exit e = RunRadreg("calibrate --plots " + kPlots + " --sensors " + kSensors + " --truth " + kTruth +
                               " --report " + report + " --rectified " + tmp.Sub("rect.csv"),
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("converged"));
  EXPECT_THAT(e.out, HasSubstr("R1.azimuth_minus_yaw_deg"));
  EXPECT_THAT(e.out, HasSubstr("error/σ"));
  EXPECT_THAT(e.out, HasSubstr("not determined"));
  const auto j = nlohmann::json::parse(ReadBytes(report));
  EXPECT_EQ(j["model"], "rotation");
  EXPECT_EQ(j["converged"], true);
  EXPECT_EQ(j["plots_used"], 400);
  EXPECT_EQ(j["parameters"].size(), 14u);
  EXPECT_EQ(j["covariance"].size(), 14u);
  EXPECT_EQ(j["observability"]["rank"], 12);  // data alone: Δθ and Δϕ of each radar
  EXPECT_TRUE(j["estimates"]["R1.range_m"]["std"].is_number());
  EXPECT_TRUE(j["derived"]["R2.gross_range_m"]["at_range_m"].is_number());
  EXPECT_EQ(j["estimates"]["R1.azimuth_deg"]["determined_by"], "prior");
  // Rectified plots: one row per plot, plus header and comment.
  const std::string rect = ReadBytes(tmp.Sub("rect.csv"));
  EXPECT_EQ(std::count(rect.begin(), rect.end(), '\n'), 402);
}

TEST(CalibrateCli, ReportToStdoutIsJsonAlone) {
  TempDir tmp;
  const Exit e = RunRadreg("calibrate --plots " + kPlots + " --sensors " + kSensors +
                               " --formulation pairwise --model abcm --report -",
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  const auto j = nlohmann::json::parse(e.out);
  EXPECT_EQ(j["model"], "abcm");
  EXPECT_EQ(j["formulation"], "pairwise");
}

// Every ABCM calibration reports its model error (docs/abcm.md): about the
// estimate (the default) none is left at the fixed point; the paper's
// conversion about zero leaves a per-plot gap and a shift.
TEST(CalibrateCli, AbcmReportsItsModelError) {
  TempDir tmp;
  for (const char* lin : {"estimate", "zero"}) {
    const Exit e = RunRadreg("calibrate --plots " + kPlots + " --sensors " + kSensors +
                                 " --model abcm --abcm_linearization " + lin + " --report -",
                             tmp);
    ASSERT_EQ(e.code, 0) << e.err;
    const auto j = nlohmann::json::parse(e.out);
    EXPECT_EQ(j["abcm_linearization"], lin);
    ASSERT_TRUE(j.contains("model_error"));
    const auto& me = j["model_error"];
    EXPECT_EQ(me["plots"], j["plots_used"]);
    ASSERT_TRUE(me["shift_sigma"].is_object());
    EXPECT_TRUE(me["shift_sigma"].contains("R1.roll_deg"));
    if (std::string(lin) == "estimate") {
      EXPECT_LT(me["plot_max_sigma"].get<double>(), 1e-6);
      EXPECT_LT(me["max_shift_sigma"].get<double>(), 1e-4);
    } else {
      EXPECT_GT(me["plot_max_sigma"].get<double>(), 1e-3);
      EXPECT_GT(me["max_shift_sigma"].get<double>(), 1e-3);
    }
  }
  const Exit rot = RunRadreg("calibrate --plots " + kPlots + " --sensors " + kSensors + " --report -", tmp);
  ASSERT_EQ(rot.code, 0) << rot.err;
  EXPECT_FALSE(nlohmann::json::parse(rot.out).contains("model_error"));
}

TEST(CalibrateCli, WithoutAPriorTheNullSpaceHasNullStd) {
  TempDir tmp;
  auto sensors = nlohmann::json::parse(ReadBytes(kSensors));
  for (auto& r : sensors["radars"]) {
    r.erase("prior");
    r["fixed"] = {"pitch_deg", "roll_deg"};
  }
  WriteText(tmp.Sub("s.json"), sensors.dump());
  const std::string report = tmp.Sub("r.json");
  const Exit e = RunRadreg("calibrate --model abcm --plots " + kPlots + " --sensors " + tmp.Sub("s.json") +
                               " --report " + report,
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  const auto j = nlohmann::json::parse(ReadBytes(report));
  EXPECT_TRUE(j["estimates"]["R1.azimuth_deg"]["std"].is_null());
  EXPECT_TRUE(j["estimates"]["R1.yaw_deg"]["std"].is_null());
  EXPECT_TRUE(j["derived"]["R1.azimuth_minus_yaw_deg"]["std"].is_number());
  EXPECT_EQ(j["estimates"]["R1.pitch_deg"]["determined_by"], "fixed");
  EXPECT_EQ(j["observability"]["null_space"].size(), 2u);
  EXPECT_THAT(e.out, HasSubstr("undetermined"));
}

TEST(ObserveCli, WritesObservabilityWithoutEstimates) {
  TempDir tmp;
  const std::string report = tmp.Sub("obs.json");
  const Exit e = RunRadreg("observe --plots " + kPlots + " --sensors " + kSensors + " --at " + kTruth +
                               " --report " + report,
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  const auto j = nlohmann::json::parse(ReadBytes(report));
  EXPECT_FALSE(j.contains("estimates"));
  EXPECT_EQ(j["evaluated_at"], "truth");
  EXPECT_EQ(j["observability"]["parameters"], 14);
  EXPECT_EQ(j["observability"]["rank"], 12);
  EXPECT_TRUE(j["coverage"]["R1"]["azimuth_span_deg"].is_number());
  EXPECT_THAT(e.out, HasSubstr("common rotation"));
}

struct ErrorCase {
  const char* name;
  std::string args;
  int code;
  std::string message;
};

class CliErrors : public ::testing::TestWithParam<ErrorCase> {};

TEST_P(CliErrors, ExitCodeAndMessage) {
  TempDir tmp;
  WriteText(tmp.Sub("bad.csv"), "time_s,radar,target,range_m,azimuth_deg,elevation_deg,lat_deg,lon_deg,height_m\n"
                                "0,R1,T1,1000,10,abc,40,116,10\n");
  WriteText(tmp.Sub("other.csv"), "time_s,radar,target,range_m,azimuth_deg,elevation_deg,lat_deg,lon_deg,height_m\n"
                                  "0,R9,T1,1000,10,1,40,116,10\n");
  // R1 alone, twice as many radars in the sensors file as in the log.
  WriteText(tmp.Sub("single.csv"), "time_s,radar,target,range_m,azimuth_deg,elevation_deg,lat_deg,lon_deg,height_m\n"
                                   "0,R1,T1,1000,10,1,40,116,10\n5,R1,T1,1000,10,1,40,116,10\n");
  WriteText(tmp.Sub("dup.csv"), "time_s,radar,target,range_m,azimuth_deg,elevation_deg,lat_deg,lon_deg,height_m\n"
                                "0,R1,T1,1000,10,1,40,116,10\n0,R2,T1,1000,10,1,40.4,116,10\n"
                                "0,R1,T1,1000,10,1,40,116,10\n");
  WriteText(tmp.Sub("jump.csv"), "time_s,radar,target,range_m,azimuth_deg,elevation_deg,lat_deg,lon_deg,height_m\n"
                                 "0,R1,T1,1000,10,1,40,116,10\n0,R2,T1,1000,10,1,40.4,116,10\n"
                                 "5,R1,T1,1000,10,1,41,116,10\n5,R2,T1,1000,10,1,40.4,116,10\n");
  WriteText(tmp.Sub("apart.csv"), "time_s,radar,target,range_m,azimuth_deg,elevation_deg,lat_deg,lon_deg,height_m\n"
                                  "0,R1,T1,1000,10,1,40,116,10\n2.5,R2,T1,1000,10,1,40.4,116,10\n");
  WriteText(tmp.Sub("three.json"), R"({"radars":[{"id":"R1","noise":{"range_m":50,"azimuth_deg":0.5,"elevation_deg":0.5}},
                                    {"id":"R2","noise":{"range_m":50,"azimuth_deg":0.5,"elevation_deg":0.5}},
                                    {"id":"R3","noise":{"range_m":50,"azimuth_deg":0.5,"elevation_deg":0.5}}]})");
  WriteText(tmp.Sub("one.json"), R"({"radars":[{"id":"R1","noise":{"range_m":50,"azimuth_deg":0.5,"elevation_deg":0.5}}]})");
  WriteText(tmp.Sub("zero.json"), R"({"radars":[{"id":"R1","noise":{"range_m":0,"azimuth_deg":0.5,"elevation_deg":0.5}},
                                    {"id":"R2","noise":{"range_m":50,"azimuth_deg":0.5,"elevation_deg":0.5}}]})");
  std::string args = GetParam().args;
  for (const auto& [key, value] : {std::pair<std::string, std::string>{"@TMP", tmp.path()}}) {
    for (size_t p = args.find(key); p != std::string::npos; p = args.find(key)) args.replace(p, key.size(), value);
  }
  const Exit e = RunRadreg(args, tmp);
  EXPECT_EQ(e.code, GetParam().code) << e.err;
  EXPECT_THAT(e.err, HasSubstr(GetParam().message));
  EXPECT_TRUE(e.out.empty() || e.code == 0) << e.out;
}

INSTANTIATE_TEST_SUITE_P(
    Calibrate, CliErrors,
    ::testing::Values(
        ErrorCase{"MissingPlots", "calibrate --sensors " + kSensors, 2, "--plots is required"},
        ErrorCase{"MissingSensors", "calibrate --plots " + kPlots, 2, "--sensors is required"},
        ErrorCase{"ObserveNeedsReport", "observe --plots " + kPlots + " --sensors " + kSensors, 2,
                  "--report is required"},
        ErrorCase{"BadModel", "calibrate --plots " + kPlots + " --sensors " + kSensors + " --model euler", 2,
                  "--model: expected rotation or abcm"},
        ErrorCase{"BadAbcmLinearization",
                  "calibrate --plots " + kPlots + " --sensors " + kSensors + " --model abcm --abcm_linearization one",
                  2, "--abcm_linearization: expected estimate or zero"},
        ErrorCase{"BadFormulation", "calibrate --plots " + kPlots + " --sensors " + kSensors + " --formulation x",
                  2, "--formulation: expected ml, pairwise or trajectory"},
        ErrorCase{"ForeignFlag", "calibrate --plots " + kPlots + " --sensors " + kSensors + " --run 3", 2,
                  "--run is not a flag of 'radreg calibrate'"},
        ErrorCase{"AtIsObserveOnly", "calibrate --plots " + kPlots + " --sensors " + kSensors + " --at " + kTruth,
                  2, "--at is a flag of 'radreg observe'"},
        ErrorCase{"MissingPlotFile", "calibrate --plots @TMP/none.csv --sensors " + kSensors, 1, "none.csv"},
        ErrorCase{"BadPlotValue", "calibrate --plots @TMP/bad.csv --sensors " + kSensors, 1,
                  "bad.csv:2: elevation_deg: not a number"},
        ErrorCase{"UnknownRadar", "calibrate --plots @TMP/other.csv --sensors " + kSensors, 1,
                  "other.csv:2: radar: radar \"R9\" is not in the sensors file"},
        ErrorCase{"SensorsRadarWithoutPlots", "calibrate --plots " + kPlots + " --sensors @TMP/three.json", 1,
                  "three.json: radars[2].id: radar R3 has no plots in " + kPlots},
        ErrorCase{"SingleRadar", "calibrate --plots @TMP/single.csv --sensors @TMP/one.json", 1,
                  "single.csv: radar: only radar R1 has plots: registration needs at least two radars"},
        ErrorCase{"DuplicatePlot", "calibrate --plots @TMP/dup.csv --sensors " + kSensors, 1,
                  "dup.csv:4: time_s: radar R1 has two plots of target T1 at the same time (lines 2 and 4"},
        ErrorCase{"PlatformJump", "calibrate --plots @TMP/jump.csv --sensors " + kSensors, 1,
                  "jump.csv:4: lat_deg/lon_deg/height_m: radar R1's platform moves 111"},
        // (--formulation auto would take the trajectory formulation here.)
        ErrorCase{"NoCommonInstant",
                  "observe --plots @TMP/apart.csv --sensors " + kSensors + " --formulation ml --report @TMP/o.json",
                  1, "apart.csv: time_s: no pair of radars saw a common target at the same time"},
        ErrorCase{"FilterSingleRadar",
                  "filter --method aam-kf --plots @TMP/single.csv --sensors " + kSensors + " --history @TMP/h.csv", 1,
                  "radars[1].id: radar R2 has no plots in"},
        ErrorCase{"SingleRadarWithoutOthers",
                  "calibrate --plots @TMP/single.csv --sensors " + kSensors + " --allow_radars_without_plots", 1,
                  "only radar R1 has plots"},
        ErrorCase{"ZeroSigma", "calibrate --plots " + kPlots + " --sensors @TMP/zero.json", 1,
                  "radars[0].noise.range_m: must be > 0"},
        ErrorCase{"MissingTruth", "calibrate --plots " + kPlots + " --sensors " + kSensors + " --truth @TMP/t.json",
                  1, "t.json"},
        ErrorCase{"UnwritableReport",
                  "calibrate --plots " + kPlots + " --sensors " + kSensors + " --report @TMP/no/dir/r.json", 1,
                  "no/dir/r.json"}),
    [](const auto& info) { return std::string(info.param.name); });

INSTANTIATE_TEST_SUITE_P(
    MonteCarlo, CliErrors,
    ::testing::Values(
        ErrorCase{"MissingProblem", "montecarlo --out @TMP/mc", 2, "--problem is required"},
        ErrorCase{"MissingOut", "montecarlo --problem " + SourcePath("problems/chen2012.json"), 2, "--out is required"},
        ErrorCase{"NoRuns", "montecarlo --problem " + SourcePath("problems/chen2012.json") + " --out @TMP/mc --runs 0",
                  2, "--runs must be >= 1"},
        ErrorCase{"UnknownEstimator",
                  "montecarlo --problem " + SourcePath("problems/chen2012.json") + " --out @TMP/mc --estimators x", 2,
                  "--estimators: unknown estimator \"x\""},
        ErrorCase{"BadGeometry",
                  "montecarlo --problem " + SourcePath("problems/chen2012.json") + " --out @TMP/mc --filter_geometry y",
                  2, "--filter_geometry must be measured or fused"},
        ErrorCase{"MissingProblemFile", "montecarlo --problem @TMP/none.json --out @TMP/mc", 1,
                  "none.json: cannot open"},
        ErrorCase{"ForeignFlag",
                  "montecarlo --problem " + SourcePath("problems/chen2012.json") + " --out @TMP/mc --model abcm", 2,
                  "--model is not a flag of 'radreg montecarlo'"},
        ErrorCase{"MergeWithoutFolders", "montecarlo-merge --out @TMP/m", 2, "name the shard folders"},
        ErrorCase{"MergeMissingOut", "montecarlo-merge @TMP/a", 2, "--out is required"},
        ErrorCase{"MergeNotAStudy", "montecarlo-merge @TMP --out @TMP/m", 1, "study.json"},
        ErrorCase{"UnknownCommand", "frobnicate", 2, "frobnicate"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(CalibrateCli, ARadarWithoutPlotsIsListedWhenAllowed) {
  TempDir tmp;
  WriteText(tmp.Sub("three.json"), R"({"radars":[{"id":"R1","noise":{"range_m":50,"azimuth_deg":0.5,"elevation_deg":0.5}},
                                    {"id":"R2","noise":{"range_m":50,"azimuth_deg":0.5,"elevation_deg":0.5}},
                                    {"id":"R3","noise":{"range_m":50,"azimuth_deg":0.5,"elevation_deg":0.5}}]})");
  const std::string report = tmp.Sub("r.json");
  const Exit e = RunRadreg("calibrate --plots " + kPlots + " --sensors " + tmp.Sub("three.json") +
                               " --allow_radars_without_plots --report " + report,
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  const nlohmann::json j = nlohmann::json::parse(ReadBytes(report));
  EXPECT_EQ(j["radars_without_plots"], nlohmann::json::array({"R3"}));
  EXPECT_EQ(j["data_checks"]["radars_without_plots"], nlohmann::json::array({"R3"}));
  EXPECT_EQ(j["data_checks"]["plots"], 400);
  EXPECT_EQ(j["data_checks"]["simultaneous_groups"], 200);
  EXPECT_EQ(j["data_checks"]["plots_per_radar"]["R1"], 200);
  EXPECT_FALSE(j["estimates"].contains("R3.range_m"));
  EXPECT_TRUE(j["estimates"].contains("R1.range_m"));
}

TEST(CalibrateCli, NonConvergenceExitsOneAndSaysSo) {
  TempDir tmp;
  const std::string report = tmp.Sub("r.json");
  const Exit e = RunRadreg("calibrate --plots " + kPlots + " --sensors " + kSensors + " --max_iterations 1 --report " +
                               report + " --rectified " + tmp.Sub("rect.csv"),
                           tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("did not converge"));
  EXPECT_THAT(e.out, HasSubstr("DID NOT CONVERGE"));
  const auto j = nlohmann::json::parse(ReadBytes(report));
  EXPECT_EQ(j["converged"], false);
  EXPECT_FALSE(::radreg::testing::fs::exists(tmp.Sub("rect.csv")));
}

TEST(CalibrateCli, RobustLossListsDownWeightedPlots) {
  TempDir tmp;
  const std::string report = tmp.Sub("r.json");
  const Exit e = RunRadreg("calibrate --plots " + kPlots + " --sensors " + kSensors +
                               " --loss cauchy --loss-scale 2 --report " + report,
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  const auto j = nlohmann::json::parse(ReadBytes(report));
  EXPECT_EQ(j["loss"]["type"], "cauchy");
  ASSERT_FALSE(j["down_weighted"].empty());
  EXPECT_EQ(j["down_weighted"][0]["lines"].size(), 2u);  // both plots of the (target, instant)
  EXPECT_THAT(e.out, HasSubstr("down-weighted by the cauchy loss"));
}

TEST(CalibrateCli, PairwiseGeometryFlag) {
  TempDir tmp;
  // The paper's measured-point variant runs and is a different estimate
  // from the default (fused) one on the same plots.
  const Exit fused = RunRadreg("calibrate --plots " + kPlots + " --sensors " + kSensors +
                                   " --formulation pairwise --report -",
                               tmp);
  const Exit measured = RunRadreg("calibrate --plots " + kPlots + " --sensors " + kSensors +
                                      " --formulation pairwise --pairwise_geometry measured --report -",
                                  tmp);
  ASSERT_EQ(fused.code, 0) << fused.err;
  ASSERT_EQ(measured.code, 0) << measured.err;
  const auto jf = nlohmann::json::parse(fused.out), jm = nlohmann::json::parse(measured.out);
  EXPECT_NE(jf["estimates"]["R1.elevation_deg"]["value"], jm["estimates"]["R1.elevation_deg"]["value"]);
  Exit e = RunRadreg("calibrate --plots " + kPlots + " --sensors " + kSensors + " --pairwise_geometry measured", tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--pairwise_geometry needs --formulation pairwise"));
  e = RunRadreg("calibrate --plots " + kPlots + " --sensors " + kSensors +
                    " --formulation pairwise --pairwise_geometry paper",
                tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--pairwise_geometry: expected fused or measured, got \"paper\""));
}

TEST(CalibrateCli, HelpListsItsOwnFlagsOnly) {
  TempDir tmp;
  const Exit e = RunRadreg("calibrate --help", tmp);
  EXPECT_EQ(e.code, 0);
  EXPECT_THAT(e.out, HasSubstr("--formulation"));
  EXPECT_THAT(e.out, HasSubstr("--plots"));
  EXPECT_THAT(e.out, ::testing::Not(HasSubstr("--measurement_noise")));
}

}  // namespace
}  // namespace radreg
