// SPEC §5.1: target ids match [A-Za-z0-9_.:-]+ (the `:` of §7's import ids:
// S:4CA2B1, A:0452, A:0452.2, R1:T17, X3); radar ids stay [A-Za-z0-9_.-]+.
// Every reader and writer of target ids accepts them and refuses the rest.
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "data/plot.h"
#include "data/reference.h"
#include "data/sensors.h"
#include "data/truth.h"
#include "io/csv_util.h"
#include "io/plot_log.h"
#include "io/reference_io.h"
#include "io/sensors_io.h"
#include "io/truth_io.h"
#include "model/angles.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using ::radreg::testing::ReadAll;
using ::radreg::testing::TempDir;
using ::radreg::testing::ThrowsInputError;
using ::radreg::testing::WriteText;

const std::vector<std::string> kImportIds = {"S:4CA2B1", "A:0452", "A:0452.2", "R1:T17", "X3", "ship-1.r:T2", ":"};

TEST(TargetId, PatternHasTheColonForTargetsOnly) {
  for (const std::string& id : kImportIds) {
    EXPECT_TRUE(IsTargetId(id)) << id;
    EXPECT_FALSE(IsIdentifier(id) && id.find(':') != std::string::npos) << id;
  }
  for (const std::string id : {"", "R 1", "S;1", "a,b", "T\"1\"", "Rö", "S:4CA2B1 "}) EXPECT_FALSE(IsTargetId(id)) << id;
}

TEST(TargetId, PlotLogWritesAndReadsColonIdsAndRefusesThemAsRadars) {
  TempDir dir;
  PlotLog log;
  log.radar_ids = {"R1"};
  log.target_ids = kImportIds;
  for (size_t k = 0; k < kImportIds.size(); ++k) {
    Plot p;
    p.time_s = static_cast<double>(k);
    p.radar = 0;
    p.target = static_cast<int>(k);
    p.measured = {1e4, DegToRad(10.0), DegToRad(1.0)};
    p.radar_position = {40, 116, 10};
    log.plots.push_back(p);
  }
  const std::string path = dir.File("plots.csv");
  WritePlotLog(path, log);
  EXPECT_EQ(ReadPlotLog(path).target_ids, kImportIds);
  const std::string header = "time_s,radar,target,range_m,azimuth_deg,elevation_deg,lat_deg,lon_deg,height_m\n";
  const std::string bad = WriteText(dir, "bad.csv", header + "0,R:1,T1,1000,10,1,40,116,10\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(bad); },
                               {bad + ":2: radar: not an identifier ([A-Za-z0-9_.-]+) \"R:1\""}));
  const std::string bad_target = WriteText(dir, "bad2.csv", header + "0,R1,S;1,1000,10,1,40,116,10\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(bad_target); },
                               {bad_target + ":2: target: not an identifier ([A-Za-z0-9_.:-]+) \"S;1\""}));
  log.target_ids[1] = "A 0452";
  EXPECT_TRUE(ThrowsInputError([&] { WritePlotLog(dir.File("w.csv"), log); }, {"target: cannot write"}));
  log.target_ids[1] = "A:0452";
  log.radar_ids[0] = "R:1";
  EXPECT_TRUE(ThrowsInputError([&] { WritePlotLog(dir.File("w.csv"), log); }, {"radar: cannot write"}));
}

TEST(TargetId, ReferenceLogWritesAndReadsColonIds) {
  TempDir dir;
  ReferenceLog log;
  for (size_t k = 0; k < kImportIds.size(); ++k) {
    ReferenceReport r;
    r.time_s = static_cast<double>(k);
    r.target = kImportIds[k];
    r.position = Geodetic{40, 116, 8000};
    r.sigma_horizontal_m = 10;
    r.sigma_vertical_m = 20;
    log.reports.push_back(r);
  }
  const std::string path = dir.File("reference.csv");
  WriteReferenceLog(path, log);
  const ReferenceLog back = ReadReferenceLog(path);
  ASSERT_EQ(back.reports.size(), kImportIds.size());
  for (size_t k = 0; k < kImportIds.size(); ++k) EXPECT_EQ(back.reports[k].target, kImportIds[k]);
  log.reports[2].target = "S 1";
  EXPECT_TRUE(ThrowsInputError([&] { WriteReferenceLog(dir.File("w.csv"), log); }, {"target: cannot write report 2"}));
}

TEST(TargetId, TruthTargetsWriteAndReadColonIds) {
  TempDir dir;
  std::vector<TruthTarget> rows;
  for (size_t k = 0; k < kImportIds.size(); ++k) {
    TruthTarget t;
    t.time_s = static_cast<double>(k);
    t.true_time_s = t.time_s;
    t.target = kImportIds[k];
    t.x_ecef = Eigen::Vector3d(-2168000.5, 4384000.25, 4077985);
    rows.push_back(t);
  }
  const std::string path = dir.File("truth_targets.csv");
  WriteTruthTargets(path, rows);
  const std::vector<TruthTarget> back = ReadTruthTargets(path);
  ASSERT_EQ(back.size(), rows.size());
  for (size_t k = 0; k < rows.size(); ++k) EXPECT_EQ(back[k].target, kImportIds[k]);
}

TEST(TargetId, SensorsTargetsMapTakesColonIds) {
  TempDir dir;
  const std::string path = WriteText(dir, "sensors.json", R"({
    "radars": [{"id": "R1", "noise": {"range_m": 10, "azimuth_deg": 0.1, "elevation_deg": 0.1}}],
    "targets": {"S:4CA2B1": {"accel_noise_mps2": [1, 1, 0.1]}, "X3": {"accel_noise_mps2": [2, 2, 0.2]},
                "default": {"accel_noise_mps2": [3, 3, 0.3]}}
  })");
  Sensors s = ReadSensors(path);
  ASSERT_EQ(s.target_motion.count("S:4CA2B1"), 1u);
  EXPECT_EQ(s.target_motion.at("S:4CA2B1").accel_noise_mps2[0], 1.0);
  const std::string out = dir.File("out.json");
  WriteSensors(out, s);
  EXPECT_EQ(ReadSensors(out).target_motion.count("S:4CA2B1"), 1u);
  const std::string bad = WriteText(dir, "bad.json", R"({
    "radars": [{"id": "R1", "noise": {"range_m": 10, "azimuth_deg": 0.1, "elevation_deg": 0.1}}],
    "targets": {"S 1": {"accel_noise_mps2": [1, 1, 0.1]}}
  })");
  EXPECT_TRUE(ThrowsInputError([&] { ReadSensors(bad); }, {"target key must be a target id ([A-Za-z0-9_.:-]+)"}));
  s.target_motion["a,b"] = {{1, 1, 1}};
  EXPECT_TRUE(ThrowsInputError([&] { WriteSensors(dir.File("w.json"), s); }, {"cannot write: not a target id"}));
}

}  // namespace
}  // namespace radreg
