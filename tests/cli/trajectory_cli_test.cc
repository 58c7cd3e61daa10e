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
