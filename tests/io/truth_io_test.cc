// Tests of io/truth_io: truth.json and truth_targets.csv (SPEC §5.5, §6).
#include "io/truth_io.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <iterator>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "util/input_error.h"
#include "support/test_support.h"
#include "model/angles.h"
#include "model/bias.h"

namespace radreg {
namespace {

namespace fs = std::filesystem;
using ::radreg::testing::ReadAll;
using ::radreg::testing::TempDir;
using ::radreg::testing::ThrowsInputError;
using ::radreg::testing::WriteText;
using nlohmann::json;
using nlohmann::ordered_json;

bool NoTemporaries(const std::string& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return false;
  }
  return true;
}

// SPEC §4's biases for two radars, listed out of alphabetical order.
Truth ExampleTruth() {
  Truth t;
  t.problem = "chen2012";
  t.run = 7;
  t.seed = 18446744073709551615ull;
  t.radar_ids = {"Ship2", "Ship1"};
  const BiasVector b = {300.0, 0.01, DegToRad(2.0), DegToRad(2.0), DegToRad(1.0), DegToRad(1.0), DegToRad(1.0)};
  t.biases = {b, b};
  t.biases[1][kRange] = -12.5;
  return t;
}

json TruthJson() {
  return json::parse(R"({"problem": "chen2012", "run": 3, "seed": 2012, "tracks": "extra keys are welcome",
    "biases": {"R1.range_m": 300, "R1.range_gain": 0.01, "R1.azimuth_deg": 2, "R1.elevation_deg": 2,
               "R1.yaw_deg": 1, "R1.pitch_deg": 1, "R1.roll_deg": 1, "R1.time_offset_s": 0.1,
               "R2.range_m": 300, "R2.range_gain": 0.01, "R2.azimuth_deg": 2, "R2.elevation_deg": 2,
               "R2.yaw_deg": 1, "R2.pitch_deg": 1, "R2.roll_deg": 1}})");
}

TEST(TruthIo, WritesEveryBiasInFileUnits) {
  TempDir dir;
  const std::string path = dir.File("truth.json");
  WriteTruth(path, ExampleTruth());
  EXPECT_TRUE(NoTemporaries(dir.path()));
  const ordered_json j = ordered_json::parse(ReadAll(path));
  EXPECT_EQ(j["problem"], "chen2012");
  EXPECT_EQ(j["run"], 7);
  EXPECT_EQ(j["seed"].get<std::uint64_t>(), 18446744073709551615ull);
  ASSERT_EQ(j["biases"].size(), 14u);
  EXPECT_EQ(j["biases"]["Ship2.range_m"].get<double>(), 300.0);
  EXPECT_EQ(j["biases"]["Ship2.range_gain"].get<double>(), 0.01);
  EXPECT_EQ(j["biases"]["Ship2.azimuth_deg"].get<double>(), 2.0);  // degrees, exactly
  EXPECT_EQ(j["biases"]["Ship1.roll_deg"].get<double>(), 1.0);
  EXPECT_EQ(j["biases"]["Ship1.range_m"].get<double>(), -12.5);
  EXPECT_EQ(j["biases"].begin().key(), "Ship2.range_m");  // the Truth's order, not sorted
}

TEST(TruthIo, WriteThenReadIsExact) {
  TempDir dir;
  Truth t = ExampleTruth();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  t.radar_ids.push_back("R.3");
  t.biases.push_back({});
  for (int i = 0; i < kNumBiases; ++i) t.biases[2][i] = i >= kAzimuth ? DegToRad(u(rng)) : u(rng);
  const std::string path = dir.File("truth.json");
  WriteTruth(path, t);
  const Truth back = ReadTruth(path);
  EXPECT_EQ(back.source, path);
  EXPECT_EQ(back.problem, t.problem);
  EXPECT_EQ(back.run, t.run);
  EXPECT_EQ(back.seed, t.seed);
  EXPECT_EQ(back.radar_ids, t.radar_ids);  // file order kept ("Ship2" before "Ship1")
  ASSERT_EQ(back.biases.size(), t.biases.size());
  for (size_t r = 0; r < t.biases.size(); ++r) EXPECT_EQ(back.biases[r], t.biases[r]) << r;
}

TEST(TruthIo, ReadsInternalUnitsAndAcceptsTimeOffsetsAndExtraKeys) {
  TempDir dir;
  const std::string path = WriteText(dir, "truth.json", TruthJson().dump());
  const Truth t = ReadTruth(path);
  EXPECT_EQ(t.problem, "chen2012");
  EXPECT_EQ(t.run, 3);
  EXPECT_EQ(t.seed, 2012u);
  EXPECT_EQ(t.radar_ids, (std::vector<std::string>{"R1", "R2"}));
  EXPECT_EQ(t.biases[0][kAzimuth], DegToRad(2.0));
  EXPECT_EQ(t.biases[1][kRangeGain], 0.01);
}

TEST(TruthIo, EveryErrorNamesTheFileAndTheKey) {
  TempDir dir;
  struct Case {
    std::function<void(json&)> mutate;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {[](json& j) { j.erase("problem"); }, "problem: missing required key"},
      {[](json& j) { j["problem"] = 1; }, "problem: must be a string, got 1"},
      {[](json& j) { j["run"] = -1; }, "run: must be an integer >= 0, got -1"},
      {[](json& j) { j.erase("run"); }, "run: missing required key"},
      {[](json& j) { j["seed"] = "x"; }, "seed: must be an integer in [0, 2^64 - 1], got \"x\""},
      {[](json& j) { j.erase("biases"); }, "biases: missing required key"},
      {[](json& j) { j["biases"] = json::array(); }, "biases: must be an object, got an array"},
      {[](json& j) { j["biases"] = json::object(); }, "biases: no biases"},
      {[](json& j) { j["biases"].erase("R2.roll_deg"); }, "biases.R2.roll_deg: missing required key"},
      {[](json& j) { j["biases"]["R1.range_m"] = "300"; }, "biases.R1.range_m: must be a number, got \"300\""},
      {[](json& j) { j["biases"]["R1.range_m"] = nullptr; }, "biases.R1.range_m: must be a number, got null"},
      {[](json& j) { j["biases"]["R1.foo_deg"] = 1; }, "biases.R1.foo_deg: unknown bias name \"foo_deg\""},
      {[](json& j) { j["biases"]["R1.gross_range_m"] = 1; }, "biases.R1.gross_range_m: unknown bias name"},
      {[](json& j) { j["biases"]["range_m"] = 1; }, "biases.range_m: not a full bias name"},
      {[](json& j) { j["biases"]["R 3.range_m"] = 1; }, "biases.R 3.range_m: not a full bias name"},
      {[](json& j) { j = json::array(); }, "must be an object, got an array"},
  };
  for (const Case& c : cases) {
    json j = TruthJson();
    c.mutate(j);
    const std::string path = WriteText(dir, "truth.json", j.dump());
    EXPECT_TRUE(ThrowsInputError([&] { ReadTruth(path); }, {path + ": " + c.expected})) << c.expected;
  }
  const std::string bad = WriteText(dir, "bad.json", "{\"problem\": \"p\",\n\"run\": 1,\n\"seed\": 2\n\"biases\": {}}");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruth(bad); }, {bad + ":4: invalid JSON at byte"}));
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruth(dir.File("absent.json")); },
                               {dir.File("absent.json") + ": cannot open"}));
}

TEST(TruthIo, WriteRefusesInconsistentTruthAndLeavesNothing) {
  TempDir dir;
  const std::string path = dir.File("truth.json");
  Truth t = ExampleTruth();
  t.biases.pop_back();
  EXPECT_TRUE(ThrowsInputError([&] { WriteTruth(path, t); }, {path + ": biases: cannot write: 2 radar ids but 1"}));
  t = ExampleTruth();
  t.biases[0][kYaw] = std::nan("");
  EXPECT_TRUE(ThrowsInputError([&] { WriteTruth(path, t); }, {path + ": biases.Ship2.yaw_deg: cannot write"}));
  t = ExampleTruth();
  t.radar_ids[1] = "Ship2";
  EXPECT_TRUE(ThrowsInputError([&] { WriteTruth(path, t); }, {path + ": biases: cannot write: radar id \"Ship2\""}));
  EXPECT_TRUE(fs::is_empty(dir.path()));
  const std::string missing = dir.File("no/truth.json");
  EXPECT_TRUE(ThrowsInputError([&] { WriteTruth(missing, ExampleTruth()); }, {missing + ": cannot write"}));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(TruthIo, TimeOffsetsAreWrittenOnlyWhenTheTruthHasThem) {
  TempDir dir;
  // Synchronous (SPEC §5.5): no time_offset_s key at all.
  const std::string sync = dir.File("sync.json");
  WriteTruth(sync, ExampleTruth());
  EXPECT_EQ(ReadAll(sync).find("time_offset_s"), std::string::npos);
  EXPECT_TRUE(ReadTruth(sync).time_offsets_s.empty());
  // SPEC §6: every radar's, after its seven biases, read back exactly.
  Truth t = ExampleTruth();
  t.time_offsets_s = {0.3, -0.2000000000000001};
  const std::string path = dir.File("truth.json");
  WriteTruth(path, t);
  const ordered_json j = ordered_json::parse(ReadAll(path));
  ASSERT_EQ(j["biases"].size(), 16u);
  EXPECT_EQ(j["biases"]["Ship2.time_offset_s"].get<double>(), 0.3);
  auto it = j["biases"].begin();
  std::advance(it, 7);
  EXPECT_EQ(it.key(), "Ship2.time_offset_s");
  const Truth back = ReadTruth(path);
  EXPECT_EQ(back.time_offsets_s, t.time_offsets_s);
  EXPECT_EQ(back.TimeOffset(1), -0.2000000000000001);
  for (size_t r = 0; r < t.biases.size(); ++r) EXPECT_EQ(back.biases[r], t.biases[r]) << r;
  // A zero offset is still written when the truth has offsets.
  t.time_offsets_s = {0.0, 0.0};
  WriteTruth(path, t);
  EXPECT_EQ(ordered_json::parse(ReadAll(path))["biases"]["Ship1.time_offset_s"].get<double>(), 0.0);
  EXPECT_EQ(ReadTruth(path).time_offsets_s, (std::vector<double>{0.0, 0.0}));
}

TEST(TruthIo, AMissingTimeOffsetReadsAsZero) {
  // SPEC §6: "absent from a file it is 0" (TruthJson gives only R1's).
  TempDir dir;
  const Truth t = ReadTruth(WriteText(dir, "truth.json", TruthJson().dump()));
  EXPECT_EQ(t.time_offsets_s, (std::vector<double>{0.1, 0.0}));
  EXPECT_EQ(t.TimeOffset(0), 0.1);
  // A radar that has only a time offset still needs its seven biases.
  json j = TruthJson();
  j["biases"]["R3.time_offset_s"] = 0.5;
  const std::string path = WriteText(dir, "r3.json", j.dump());
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruth(path); }, {path + ": biases.R3.range_m: missing required key"}));
  j = TruthJson();
  j["biases"]["R1.time_offset_s"] = "0.1";
  const std::string bad = WriteText(dir, "bad.json", j.dump());
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruth(bad); }, {bad + ": biases.R1.time_offset_s: must be a number"}));
}

TEST(TruthIo, WriteRefusesBadTimeOffsets) {
  TempDir dir;
  const std::string path = dir.File("truth.json");
  Truth t = ExampleTruth();
  t.time_offsets_s = {0.1};
  EXPECT_TRUE(ThrowsInputError([&] { WriteTruth(path, t); }, {path + ": biases: cannot write: 2 radar ids but 1 time offsets"}));
  t.time_offsets_s = {0.1, std::numeric_limits<double>::infinity()};
  EXPECT_TRUE(ThrowsInputError([&] { WriteTruth(path, t); }, {path + ": biases.Ship1.time_offset_s: cannot write"}));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

std::vector<TruthTarget> ExampleTargets() {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-7e6, 7e6);
  std::vector<TruthTarget> rows;
  for (int k = 0; k < 500; ++k) {
    rows.push_back({5.0 * k + 0.001 * (k % 7), k % 2 ? "T2" : "T1", Eigen::Vector3d(u(rng), u(rng), u(rng)), "", 0.0});
  }
  rows[0].x_ecef = Eigen::Vector3d(-2168000.5, 4384000.25, 4077985.0);
  return rows;
}

TEST(TruthIo, TruthTargetsWriteThenReadIsExact) {
  TempDir dir;
  const std::vector<TruthTarget> rows = ExampleTargets();
  const std::string path = dir.File("truth_targets.csv");
  WriteTruthTargets(path, rows);
  EXPECT_TRUE(NoTemporaries(dir.path()));
  const std::string text = ReadAll(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), "time_s,target,x_ecef_m,y_ecef_m,z_ecef_m");
  EXPECT_NE(text.find("\n0,T1,-2168000.5,4384000.25,4077985\n"), std::string::npos);
  const std::vector<TruthTarget> back = ReadTruthTargets(path);
  ASSERT_EQ(back.size(), rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    ASSERT_EQ(back[k].time_s, rows[k].time_s) << k;
    ASSERT_EQ(back[k].target, rows[k].target) << k;
    ASSERT_EQ(back[k].x_ecef, rows[k].x_ecef) << k;  // bit for bit
  }
}

TEST(TruthIo, TruthTargetsAcceptTheSection6ColumnsAndAnyOrder) {
  TempDir dir;
  const std::string path = WriteText(dir, "truth_targets.csv",
                                     "# SPEC §6: two more columns\n"
                                     "radar,target,time_s,true_time_s,z_ecef_m,y_ecef_m,x_ecef_m\n"
                                     "R1,T1,5.2,5,3,2,1\n");
  const std::vector<TruthTarget> rows = ReadTruthTargets(path);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].time_s, 5.2);
  EXPECT_EQ(rows[0].target, "T1");
  EXPECT_EQ(rows[0].x_ecef, Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(rows[0].radar, "R1");
  EXPECT_EQ(rows[0].true_time_s, 5.0);
  // Without the two columns: no radar, the true time is the stamp.
  const std::string sync = WriteText(dir, "sync.csv", "time_s,target,x_ecef_m,y_ecef_m,z_ecef_m\n5.2,T1,1,2,3\n");
  const std::vector<TruthTarget> s = ReadTruthTargets(sync);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_EQ(s[0].radar, "");
  EXPECT_EQ(s[0].true_time_s, 5.2);
}

TEST(TruthIo, Section6TruthTargetsWriteThenReadIsExact) {
  TempDir dir;
  std::vector<TruthTarget> rows = ExampleTargets();
  for (size_t k = 0; k < rows.size(); ++k) {
    rows[k].radar = k % 3 ? "R1" : "R.2";
    rows[k].true_time_s = rows[k].time_s - (k % 3 ? 0.3 : -0.2);
  }
  const std::string path = dir.File("truth_targets.csv");
  WriteTruthTargets(path, rows);
  EXPECT_TRUE(NoTemporaries(dir.path()));
  const std::string text = ReadAll(path);
  EXPECT_EQ(text.substr(0, text.find('\n')), "time_s,target,x_ecef_m,y_ecef_m,z_ecef_m,radar,true_time_s");
  EXPECT_NE(text.find("\n0,T1,-2168000.5,4384000.25,4077985,R.2,0.2\n"), std::string::npos);
  const std::vector<TruthTarget> back = ReadTruthTargets(path);
  ASSERT_EQ(back.size(), rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    ASSERT_EQ(back[k].time_s, rows[k].time_s) << k;
    ASSERT_EQ(back[k].target, rows[k].target) << k;
    ASSERT_EQ(back[k].x_ecef, rows[k].x_ecef) << k;
    ASSERT_EQ(back[k].radar, rows[k].radar) << k;
    ASSERT_EQ(back[k].true_time_s, rows[k].true_time_s) << k;
  }
  // One form per file.
  rows[9].radar = "";
  EXPECT_TRUE(ThrowsInputError([&] { WriteTruthTargets(path, rows); }, {path + ": radar: cannot write: row 9: not an identifier"}));
  rows = ExampleTargets();
  rows[9].radar = "R1";
  EXPECT_TRUE(ThrowsInputError([&] { WriteTruthTargets(path, rows); }, {path + ": radar: cannot write: row 9: has a radar"}));
  rows = ExampleTargets();
  for (TruthTarget& r : rows) r.radar = "R1";
  rows[2].true_time_s = std::nan("");
  EXPECT_TRUE(ThrowsInputError([&] { WriteTruthTargets(path, rows); }, {path + ": true_time_s: cannot write"}));
}

TEST(TruthIo, Section6TruthTargetsErrorsNameFileLineAndColumn) {
  TempDir dir;
  std::string path = WriteText(dir, "a.csv", "time_s,target,x_ecef_m,y_ecef_m,z_ecef_m,radar\n0,T1,1,2,3,R1\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruthTargets(path); }, {path + ":1: true_time_s: missing column (required with radar"}));
  path = WriteText(dir, "b.csv", "time_s,target,x_ecef_m,y_ecef_m,z_ecef_m,true_time_s\n0,T1,1,2,3,0\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruthTargets(path); }, {path + ":1: radar: missing column (required with true_time_s"}));
  const std::string h = "time_s,target,x_ecef_m,y_ecef_m,z_ecef_m,radar,true_time_s\n";
  path = WriteText(dir, "c.csv", h + "0.3,T1,1,2,3,R1,0\n5.3,T1,1,2,3,R1,x5\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruthTargets(path); }, {path + ":3: true_time_s: not a number \"x5\""}));
  path = WriteText(dir, "d.csv", h + "0.3,T1,1,2,3,,0\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruthTargets(path); }, {path + ":2: radar: "}));
}

TEST(TruthIo, TruthTargetsErrorsNameFileLineAndColumn) {
  TempDir dir;
  const std::string header = "time_s,target,x_ecef_m,y_ecef_m,z_ecef_m\n";
  std::string path = WriteText(dir, "a.csv", "time_s,target,x_ecef_m,z_ecef_m\n0,T1,1,2\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruthTargets(path); }, {path + ":1: y_ecef_m: missing required column"}));
  path = WriteText(dir, "b.csv", header + "0,T1,1,2,3\n5,T1,1,abc,3\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruthTargets(path); }, {path + ":3: y_ecef_m: not a number \"abc\""}));
  path = WriteText(dir, "c.csv", header + "0,T1,1,2,inf\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruthTargets(path); }, {path + ":2: z_ecef_m: not finite \"inf\""}));
  path = WriteText(dir, "d.csv", header + "0,T 1,1,2,3\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruthTargets(path); }, {path + ":2: target: not an identifier"}));
  path = WriteText(dir, "e.csv", header + "0,T1,1,2\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruthTargets(path); }, {path + ":2: z_ecef_m: too few fields"}));
  path = WriteText(dir, "f.csv", header);
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruthTargets(path); }, {path + ":1: no rows"}));
  path = WriteText(dir, "g.csv", "");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruthTargets(path); }, {path + ": empty file"}));
  path = dir.File("absent.csv");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruthTargets(path); }, {path + ": cannot open"}));
}

TEST(TruthIo, TruthTargetsWriteRefusesBadRowsAndLeavesNothing) {
  TempDir dir;
  const std::string path = dir.File("truth_targets.csv");
  std::vector<TruthTarget> rows = ExampleTargets();
  rows[4].x_ecef.y() = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(ThrowsInputError([&] { WriteTruthTargets(path, rows); }, {path + ": y_ecef_m: cannot write"}));
  rows = ExampleTargets();
  rows[2].target = "";
  EXPECT_TRUE(ThrowsInputError([&] { WriteTruthTargets(path, rows); }, {path + ": target: cannot write: row 2"}));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

}  // namespace
}  // namespace radreg

namespace radreg {
namespace {

// SPEC §5.3/§5.5 bias_change: written for the radars that have one (only
// the changed biases, file units), read back exactly; a name of another
// radar or an unknown key is an error naming the key.
TEST(TruthIo, BiasChangeWriteThenReadIsExact) {
  TempDir dir;
  Truth t = ExampleTruth();
  BiasStep step;
  step.at_s = 500.25;
  step.after = t.biases[1];
  step.after[kAzimuth] = DegToRad(3.125);
  step.after[kRange] = -40.0;
  step.changed[kAzimuth] = step.changed[kRange] = true;
  t.bias_changes = {std::nullopt, step};
  const std::string path = dir.File("truth.json");
  WriteTruth(path, t);
  const json j = json::parse(ReadAll(path));
  ASSERT_TRUE(j.contains("bias_change"));
  EXPECT_FALSE(j["bias_change"].contains("Ship2"));
  EXPECT_EQ(j["bias_change"]["Ship1"]["biases"].size(), 2u);
  EXPECT_DOUBLE_EQ(j["bias_change"]["Ship1"]["biases"]["Ship1.azimuth_deg"].get<double>(), 3.125);
  const Truth back = ReadTruth(path);
  ASSERT_EQ(back.bias_changes.size(), 2u);
  EXPECT_FALSE(back.bias_changes[0]);
  ASSERT_TRUE(back.bias_changes[1]);
  EXPECT_EQ(back.bias_changes[1]->at_s, 500.25);
  EXPECT_EQ(back.bias_changes[1]->after, step.after);
  EXPECT_EQ(back.bias_changes[1]->changed, step.changed);

  json bad = TruthJson();
  bad["bias_change"] = {{"R1", {{"at_s", 1}, {"biases", {{"R2.range_m", 1}}}}}};
  const std::string b = WriteText(dir, "b.json", bad.dump());
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruth(b); }, {"bias_change.R1.biases.R2.range_m: not a bias of R1"}));
  bad["bias_change"] = {{"R1", {{"at", 1}, {"biases", json::object()}}}};
  const std::string c = WriteText(dir, "c.json", bad.dump());
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruth(c); }, {"bias_change.R1.at: unknown key"}));
}

}  // namespace
}  // namespace radreg
