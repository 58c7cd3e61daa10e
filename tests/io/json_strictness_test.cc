// The strictness of radreg's JSON readers (SPEC §5.2, §5.3): duplicate and
// unknown keys, noise and prior bounds, and the size bound of a JSON file.
#include <cmath>
#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "util/input_error.h"
#include "io/json_util.h"
#include "io/sensors_io.h"
#include "io/truth_io.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using ::radreg::testing::SourcePath;
using ::radreg::testing::TempDir;
using ::radreg::testing::ThrowsInputError;
using ::radreg::testing::WriteText;
using nlohmann::json;

const char* const kSensors = R"({
  "description": "two radars", "_note": "comments are welcome",
  "radars": [
    { "id": "R1", "noise": { "range_m": 50, "azimuth_deg": 0.5, "elevation_deg": 0.5 },
      "prior": { "mean": { "range_m": 10 }, "std": { "range_m": 500 } } },
    { "id": "R2", "noise": { "range_m": 50, "azimuth_deg": 0.5, "elevation_deg": 0.5 } } ] })";

const char* const kProblem = R"({
  "name": "p", "description": "d", "scan_interval_s": 5, "scans": 10, "seed": 1,
  "fusion_center": { "lat_deg": 40.0, "lon_deg": 116.0, "height_m": 10.0 },
  "radars": [
    { "id": "R1", "platform": { "lat_deg": 40.0, "lon_deg": 116.0, "height_m": 10.0, "enu_velocity_mps": [0, 0, 0] },
      "noise": { "range_m": 50, "azimuth_deg": 0.5, "elevation_deg": 0.5 }, "bias": { "range_m": 300 } } ],
  "targets": [ { "id": "T1", "enu_state": [60000, 0, 50000, 0, 5000, 0] } ] })";

TEST(JsonStrictness, TheExamplesRead) {
  TempDir dir;
  EXPECT_EQ(ReadSensors(WriteText(dir, "s.json", kSensors)).radars.size(), 2u);
  EXPECT_EQ(ReadProblem(WriteText(dir, "p.json", kProblem)).radars.size(), 1u);
}

// A duplicate key anywhere is an error naming its key path, whichever
// reader: the last one no longer silently wins.
TEST(JsonStrictness, ADuplicateKeyIsAnErrorNamingItsPath) {
  TempDir dir;
  struct Case {
    std::string text;
    std::string expected;
  };
  const std::vector<Case> cases = {
      {R"({"radars": [], "radars": []})", "d.json: radars: duplicate key"},
      {R"({"radars": [{"id": "R1", "noise": {"range_m": 50, "azimuth_deg": 0.5, "range_m": 5}}]})",
       "d.json: radars[0].noise.range_m: duplicate key"},
      {R"({"radars": [{"id": "R1"}, {"id": "R2", "prior": {"std": {}, "std": {}}}]})",
       "d.json: radars[1].prior.std: duplicate key"},
      {R"({"a": [[1, 2], {"b": [3, {"c": 1, "c": 2}]}]})", "d.json: a[1].b[1].c: duplicate key"},
  };
  for (const Case& c : cases) {
    const std::string path = WriteText(dir, "d.json", c.text);
    EXPECT_TRUE(ThrowsInputError([&] { ReadSensors(path); }, {c.expected})) << c.text;
    EXPECT_TRUE(ThrowsInputError([&] { ParseJsonFile<nlohmann::ordered_json>(path); }, {c.expected})) << c.text;
  }
  // truth.json (ordered_json) too.
  const std::string truth = WriteText(
      dir, "t.json", R"({"problem": "p", "run": 0, "seed": 1, "biases": {"R1.range_m": 1, "R1.range_m": 2}})");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTruth(truth); }, {"t.json: biases.R1.range_m: duplicate key"}));
}

// Property: a random nesting of objects and arrays with one key repeated
// in one object is refused with the path of that object; without the
// repeat it parses to the same value nlohmann gives.
TEST(JsonStrictness, DuplicateDetectionPropertyOnRandomDocuments) {
  TempDir dir;
  std::mt19937 rng(14);
  for (int trial = 0; trial < 200; ++trial) {
    // A chain of containers; the innermost object gets keys k0..kn.
    std::string open, close, path;
    const int depth = std::uniform_int_distribution<int>(0, 5)(rng);
    for (int d = 0; d < depth; ++d) {
      if (rng() % 2) {
        const int before = std::uniform_int_distribution<int>(0, 3)(rng);
        open += "[";
        for (int b = 0; b < before; ++b) open += (b % 2 ? "{\"x\": 1, \"y\": [1]}" : "[{}, 2]") + std::string(", ");
        path += "[" + std::to_string(before) + "]";
        close = "]" + close;
      } else {
        const std::string key = "o" + std::to_string(d);
        open += "{\"pad\": {\"pad\": 1}, \"" + key + "\": ";
        path += (path.empty() ? "" : ".") + key;
        close = "}" + close;
      }
    }
    const int keys = std::uniform_int_distribution<int>(1, 6)(rng);
    std::string inner = "{";
    for (int k = 0; k < keys; ++k) inner += (k ? ", \"k" : "\"k") + std::to_string(k) + "\": [" + std::to_string(k) + "]";
    const std::string unique = open + inner + "}" + close;
    const std::string path_unique = WriteText(dir, "u.json", unique);
    EXPECT_EQ(ParseJsonFile(path_unique), json::parse(unique)) << unique;
    const int repeated = std::uniform_int_distribution<int>(0, keys - 1)(rng);
    const std::string twice = open + inner + ", \"k" + std::to_string(repeated) + "\": 0}" + close;
    const std::string path_twice = WriteText(dir, "t.json", twice);
    const std::string where = (path.empty() ? "" : path + ".") + "k" + std::to_string(repeated);
    EXPECT_TRUE(ThrowsInputError([&] { ParseJsonFile(path_twice); }, {"t.json: " + where + ": duplicate key"}))
        << twice;
  }
}

TEST(JsonStrictness, AnUnknownKeyIsAnErrorInSensorsAndProblemFiles) {
  struct Case {
    const char* pointer;
    const char* expected;
  };
  const std::vector<Case> sensors_cases = {
      {"/radar", "s.json: radar: unknown key (known here: radars, targets"},
      {"/radars/0/nosie", "s.json: radars[0].nosie: unknown key (known here: id, noise, prior, fixed"},
      {"/radars/0/bias", "s.json: radars[0].bias: unknown key"},  // a sensors file carries no truth
      {"/radars/1/noise/range", "s.json: radars[1].noise.range: unknown key (known here: range_m, azimuth_deg"},
      {"/radars/0/prior/means", "s.json: radars[0].prior.means: unknown key (known here: mean, std"},
  };
  for (const Case& c : sensors_cases) {
    json j = json::parse(kSensors);
    j[json::json_pointer(c.pointer)] = 1;
    EXPECT_TRUE(ThrowsInputError([&] { SensorsFromJson(j, "s.json"); }, {c.expected})) << c.pointer;
  }
  const std::vector<Case> problem_cases = {
      {"/scan_intervals", "p.json: scan_intervals: unknown key"},
      {"/fusion_center/alt_m", "p.json: fusion_center.alt_m: unknown key (known here: lat_deg, lon_deg, height_m;"},
      {"/radars/0/platform/velocity", "p.json: radars[0].platform.velocity: unknown key"},
      {"/radars/0/platform/sway", "p.json: radars[0].platform.sway: must be an object"},
      {"/radars/0/plat", "p.json: radars[0].plat: unknown key"},
      {"/targets/0/state", "p.json: targets[0].state: unknown key (known here: id, enu_state"},
  };
  for (const Case& c : problem_cases) {
    json j = json::parse(kProblem);
    j[json::json_pointer(c.pointer)] = 1;
    EXPECT_TRUE(ThrowsInputError([&] { ProblemFromJson(j, "p.json"); }, {c.expected})) << c.pointer;
    // A problem read as a sensors file is checked as a problem.
    EXPECT_TRUE(ThrowsInputError([&] { SensorsFromJson(j, "p.json"); }, {c.expected})) << c.pointer;
  }
  json sway = json::parse(kProblem);
  sway["radars"][0]["platform"]["sway"] = {{"heading", {{"amplitude", 1}}}};
  EXPECT_TRUE(ThrowsInputError([&] { ProblemFromJson(sway, "p.json"); },
                               {"p.json: radars[0].platform.sway.heading.amplitude: unknown key"}));
  // Comments anywhere are fine.
  json comments = json::parse(kProblem);
  comments["radars"][0]["_why"] = "x";
  comments["radars"][0]["platform"]["description"] = "y";
  comments["targets"][0]["_"] = 3;
  EXPECT_NO_THROW(ProblemFromJson(comments, "p.json"));
  EXPECT_NO_THROW(SensorsFromJson(comments, "p.json"));
}

TEST(JsonStrictness, NoiseAndPriorBoundsNameTheKey) {
  struct Case {
    const char* pointer;
    json value;
    const char* expected;
  };
  const std::vector<Case> cases = {
      {"/radars/0/noise/range_m", 0, "radars[0].noise.range_m: must be > 0: a number in [1e-06, 1e+07] m"},
      {"/radars/0/noise/range_m", 1e-300, "radars[0].noise.range_m: must be > 0: a number in [1e-06, 1e+07] m ("},
      {"/radars/0/noise/range_m", 1e300, "radars[0].noise.range_m: must be > 0"},
      {"/radars/1/noise/azimuth_deg", -0.5, "radars[1].noise.azimuth_deg: must be > 0: a number in [1e-09, 360] deg"},
      {"/radars/1/noise/elevation_deg", 1e-300, "radars[1].noise.elevation_deg: must be > 0"},
      {"/radars/0/prior/mean/range_m", 1e300,
       "radars[0].prior.mean.range_m: must be a number in [-1e+07, 1e+07] m (beyond it a bias means nothing"},
      {"/radars/0/prior/std/range_m", 1e-300, "radars[0].prior.std.range_m: must be > 0: a number in [1e-06, 1e+150] m"},
      {"/radars/0/prior/std/range_m", 1e300, "radars[0].prior.std.range_m: must be > 0"},
      {"/radars/0/prior/std/azimuth_deg", 1e-12, "radars[0].prior.std.azimuth_deg: must be > 0: a number in [1e-09"},
      {"/radars/0/prior/std/range_gain", 1e-13, "radars[0].prior.std.range_gain: must be > 0: a number in [1e-12"},
      {"/radars/0/prior/mean/range_gain", -1.5, "radars[0].prior.mean.range_gain: must be a number in [-1, 1] ("},
      {"/radars/0/prior/mean/roll_deg", 400, "radars[0].prior.mean.roll_deg: must be a number in [-360, 360] deg"},
      // A mean without a std: an error unless the bias is fixed (SPEC §5.2).
      {"/radars/0/prior/mean/azimuth_deg", 1.5,
       "radars[0].prior.mean.azimuth_deg: a prior mean without a std (prior.std.azimuth_deg > 0)"},
      {"/radars/0/prior/mean/time_offset_s", 0.5, "radars[0].prior.mean.time_offset_s: a prior mean without a std"},
  };
  for (const Case& c : cases) {
    json j = json::parse(kSensors);
    j[json::json_pointer(c.pointer)] = c.value;
    EXPECT_TRUE(ThrowsInputError([&] { SensorsFromJson(j, "s.json"); }, {std::string("s.json: ") + c.expected}))
        << c.pointer;
  }
  // A null std is no prior information: a mean beside it still needs "fixed".
  json null_std = json::parse(kSensors);
  null_std["radars"][0]["prior"]["mean"]["yaw_deg"] = 1;
  null_std["radars"][0]["prior"]["std"]["yaw_deg"] = nullptr;
  EXPECT_TRUE(ThrowsInputError([&] { SensorsFromJson(null_std, "s.json"); },
                               {"s.json: radars[0].prior.mean.yaw_deg: a prior mean without a std"}));
  null_std["radars"][0]["fixed"] = {"yaw_deg"};
  EXPECT_NEAR(SensorsFromJson(null_std, "s.json").radars[0].prior_mean[kYaw], M_PI / 180, 1e-15);
  // The extremes inside the bounds read.
  json edges = json::parse(kSensors);
  edges["radars"][0]["noise"] = {{"range_m", 1e-6}, {"azimuth_deg", 360}, {"elevation_deg", 1e-9}};
  edges["radars"][0]["prior"]["std"]["range_m"] = 1e150;
  edges["radars"][0]["prior"]["mean"]["range_m"] = -1e7;
  EXPECT_NO_THROW(SensorsFromJson(edges, "s.json"));
  // A problem's true biases are bounded the same way.
  json p = json::parse(kProblem);
  p["radars"][0]["bias"]["range_m"] = 1e300;
  EXPECT_TRUE(ThrowsInputError([&] { ProblemFromJson(p, "p.json"); },
                               {"p.json: radars[0].bias.range_m: must be a number in [-1e+07, 1e+07] m"}));
}

// Property: every noise σ in the accepted band reads back (no legitimate
// sensor is refused), every one outside it is refused naming the key.
TEST(JsonStrictness, NoiseBoundPropertyOverMagnitudes) {
  for (double e = -320; e <= 308; e += 0.5) {
    const double sigma = std::pow(10.0, e);
    if (sigma == 0.0 || !std::isfinite(sigma)) continue;
    json j = json::parse(kSensors);
    j["radars"][1]["noise"]["range_m"] = sigma;
    j["radars"][1]["noise"]["elevation_deg"] = std::min(sigma, 1.0);
    const bool range_ok = sigma >= 1e-6 && sigma <= 1e7;
    const bool angle_ok = std::min(sigma, 1.0) >= 1e-9;
    if (range_ok && angle_ok) {
      EXPECT_EQ(SensorsFromJson(j, "s.json").radars[1].sigma_range_m, sigma) << sigma;
    } else {
      EXPECT_TRUE(ThrowsInputError([&] { SensorsFromJson(j, "s.json"); },
                                   {range_ok ? "radars[1].noise.elevation_deg: must be > 0"
                                             : "radars[1].noise.range_m: must be > 0"}))
          << sigma;
    }
  }
}

TEST(JsonStrictness, TheShippedFilesStillRead) {
  for (const char* p : {"problems/chen2012.json", "problems/chen2012_adsb.json", "problems/chen2012_async.json",
                        "problems/chen2012_sway.json"}) {
    EXPECT_NO_THROW(ReadProblem(SourcePath(p))) << p;
    EXPECT_NO_THROW(ReadSensors(SourcePath(p))) << p;
  }
  EXPECT_NO_THROW(ReadSensors(SourcePath("data/chen2012_run0/sensors.json")));
  // The fuzzers' seeds named valid_ are valid.
  for (const auto& e : std::filesystem::directory_iterator(SourcePath("tools/fuzz/corpus/sensors"))) {
    if (e.path().filename().string().rfind("valid_", 0) == 0) {
      EXPECT_NO_THROW(ReadSensors(e.path().string())) << e.path();
    }
  }
  for (const auto& e : std::filesystem::directory_iterator(SourcePath("tools/fuzz/corpus/problem"))) {
    if (e.path().filename().string().rfind("valid_", 0) == 0) {
      EXPECT_NO_THROW(ReadProblem(e.path().string())) << e.path();
    }
  }
  EXPECT_NO_THROW(ReadTruth(SourcePath("data/chen2012_run0/truth.json")));
}

TEST(JsonStrictness, AnEndlessOrHugeFileIsRefusedAtTheBound) {
  // /dev/zero never ends: the reader stops at the bound, not at the end of
  // memory.
  EXPECT_TRUE(ThrowsInputError([] { ReadSensors("/dev/zero"); },
                               {"/dev/zero: larger than the 256 MiB a radreg JSON file may have (or endless: not "
                                "a regular file)"}));
  TempDir dir;
  const std::string path = WriteText(dir, "big.json", std::string(2000, ' ') + "{}");
  EXPECT_TRUE(ThrowsInputError([&] { ReadTextFile(path, 1024); }, {"big.json: larger than the"}));
  EXPECT_EQ(ReadTextFile(path, 4096).size(), 2002u);
  EXPECT_TRUE(ThrowsInputError([&] { ReadSensors(dir.path()); }, {"cannot open: is a directory"}));
}

}  // namespace
}  // namespace radreg
