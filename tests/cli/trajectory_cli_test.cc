// `radreg calibrate --formulation trajectory` as a user runs it: on a short
// simulated chen2012_adsb run (asynchronous radars, clock offsets, a
// reference target), the report's clock offsets, trajectory summary and
// reference count, and the usage errors of the new flags.
#include <fstream>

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

// chen2012_adsb shortened to 12 scans, simulated into tmp/run.
std::string SimulateShortAdsb(const TempDir& tmp) {
  auto problem = nlohmann::json::parse(ReadBytes(SourcePath("problems/chen2012_adsb.json")));
  problem["scans"] = 12;
  const std::string path = WriteText(tmp, "problem.json", problem.dump(2));
  const Exit e = RunRadreg("simulate --problem " + path + " --run 0 --out " + tmp.Sub("run"), tmp);
  EXPECT_EQ(e.code, 0) << e.err;
  return tmp.Sub("run");
}

TEST(TrajectoryCli, CalibratesClockOffsetsWithAReference) {
  TempDir tmp;
  const std::string run = SimulateShortAdsb(tmp);
  const std::string report = tmp.Sub("report.json");
  const Exit e = RunRadreg("calibrate --plots " + run + "/plots.csv --sensors " + run +
                               "/sensors.json --truth " + run + "/truth.json --formulation trajectory "
                               "--trajectory_interval_s 5 --fusion_center 40,116,10 --reference " +
                               run + "/reference.csv --report " + report,
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("trajectory formulation"));
  EXPECT_THAT(e.out, HasSubstr("R1.time_offset_s"));
  const auto j = nlohmann::json::parse(ReadBytes(report));
  EXPECT_EQ(j["formulation"], "trajectory");
  EXPECT_EQ(j["converged"], true);
  EXPECT_EQ(j["parameters"].size(), 16u);
  for (const char* r : {"R1", "R2"}) {
    const auto& dt = j["estimates"][std::string(r) + ".time_offset_s"];
    EXPECT_TRUE(dt["std"].is_number()) << dt.dump();
    EXPECT_TRUE(dt["truth"].is_number()) << dt.dump();
    EXPECT_LT(std::abs(dt["error_sigma"].get<double>()), 4.0) << dt.dump();
  }
  EXPECT_EQ(j["trajectory"]["interval_s"], 5.0);
  EXPECT_EQ(j["trajectory"]["targets"], 4);
  EXPECT_GT(j["trajectory"]["reference_reports_used"].get<int>(), 0);
}

// ADS-B of an aircraft no radar saw (an import writes none, a user's own
// file may): its reports tie no trajectory, so they are skipped, counted and
// warned about, and the calibration uses the rest; a file of only such
// reports is an error.
TEST(TrajectoryCli, ReferenceReportsOfTargetsWithoutPlotsAreSkippedWithAWarning) {
  TempDir tmp;
  const std::string run = SimulateShortAdsb(tmp);
  std::string reference = ReadBytes(run + "/reference.csv");
  const std::string header = reference.substr(0, reference.find('\n') + 1);
  const std::string extra = "10,S:ABCDEF,40.2,116.2,9000,10,20\n11,S:ABCDEF,40.2,116.2,9000,10,20\n"
                            "12,S:000BAD,40.3,116.1,8000,10,20\n";
  const std::string with_extra = WriteText(tmp, "with_extra.csv", reference + extra);
  const std::string report = tmp.Sub("report.json");
  const Exit e = RunRadreg("calibrate --plots " + run + "/plots.csv --sensors " + run +
                               "/sensors.json --reference " + with_extra + " --report " + report,
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_THAT(e.out, HasSubstr("3 reference reports of 2 targets without plots"));
  const auto j = nlohmann::json::parse(ReadBytes(report));
  EXPECT_EQ(j["formulation"], "trajectory");
  bool warned = false;
  for (const auto& w : j["warnings"])
    warned = warned || w.get<std::string>().find("S:000BAD, S:ABCDEF") != std::string::npos;
  EXPECT_TRUE(warned) << j["warnings"].dump();

  const std::string only_extra = WriteText(tmp, "only_extra.csv", header + extra);
  const Exit none = RunRadreg("calibrate --plots " + run + "/plots.csv --sensors " + run +
                                  "/sensors.json --reference " + only_extra + " --report " + tmp.Sub("r2.json"),
                              tmp);
  EXPECT_NE(none.code, 0);
  EXPECT_THAT(none.err, HasSubstr("none of the 3 reference reports is of a target with plots in"));
}

TEST(TrajectoryCli, UsageErrors) {
  TempDir tmp;
  const std::string run = SourcePath("data/chen2012_run0");
  const std::string base = "calibrate --plots " + run + "/plots.csv --sensors " + run + "/sensors.json ";
  Exit e = RunRadreg(base + "--formulation pairwise --reference x.csv", tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--reference needs --formulation trajectory"));
  e = RunRadreg(base + "--trajectory_interval_s 5", tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("need --formulation trajectory"));
  e = RunRadreg(base + "--formulation trajectory --fusion_center 40,116", tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--fusion_center"));
  e = RunRadreg(base + "--formulation trajectory --loss cauchy", tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--loss"));
}

}  // namespace
}  // namespace radreg
