// Tests of io/sensors_io: sensors JSON (SPEC §5.2) and problem JSON
// (SPEC §5.3, §6).
#include "io/sensors_io.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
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

// SPEC §5.2's example, completed.
json SensorsExample() {
  return json::parse(R"({
    "radars": [
      { "id": "R1",
        "noise": { "range_m": 50, "azimuth_deg": 0.5, "elevation_deg": 0.25 },
        "prior": { "mean": { "range_m": 10, "azimuth_deg": 1.5, "roll_deg": -0.5 },
                   "std":  { "range_m": 500, "range_gain": 0.02, "azimuth_deg": 3, "yaw_deg": null,
                             "roll_deg": 1 } },
        "fixed": [ "range_gain", "pitch_deg" ],
        "_comment": "keys beginning with _ are comments, an unknown key is an error" },
      { "id": "R2",
        "noise": { "range_m": 40, "azimuth_deg": 0.1, "elevation_deg": 0.2 } } ],
    "targets": { "T1": { "accel_noise_mps2": [1, 1, 0.1] },
                 "default": { "accel_noise_mps2": [2, 2, 0.5] } },
    "_version": 3, "description": "SPEC §5.2's example"
  })");
}

TEST(SensorsIo, ReadsTheSpecExampleInInternalUnits) {
  TempDir dir;
  const std::string path = WriteText(dir, "sensors.json", SensorsExample().dump(2));
  const Sensors s = ReadSensors(path);
  EXPECT_EQ(s.source, path);
  ASSERT_EQ(s.radars.size(), 2u);
  const RadarSensor& r1 = s.radars[0];
  EXPECT_EQ(r1.id, "R1");
  EXPECT_EQ(r1.sigma_range_m, 50.0);
  EXPECT_EQ(r1.sigma_azimuth_rad, DegToRad(0.5));
  EXPECT_EQ(r1.sigma_elevation_rad, DegToRad(0.25));
  EXPECT_TRUE(r1.has_prior);
  EXPECT_EQ(r1.prior_mean[kRange], 10.0);
  EXPECT_EQ(r1.prior_mean[kRangeGain], 0.0);
  EXPECT_EQ(r1.prior_mean[kAzimuth], DegToRad(1.5));
  EXPECT_EQ(r1.prior_mean[kRoll], DegToRad(-0.5));
  EXPECT_EQ(r1.prior_std[kRange], std::optional<double>(500.0));
  EXPECT_EQ(r1.prior_std[kRangeGain], std::optional<double>(0.02));  // unitless: no conversion
  EXPECT_EQ(r1.prior_std[kAzimuth], std::optional<double>(DegToRad(3.0)));
  EXPECT_FALSE(r1.prior_std[kYaw].has_value());        // null: no prior information
  EXPECT_FALSE(r1.prior_std[kElevation].has_value());  // absent: no prior information
  EXPECT_TRUE(r1.fixed[kRangeGain]);
  EXPECT_TRUE(r1.fixed[kPitch]);
  EXPECT_FALSE(r1.fixed[kRange]);
  EXPECT_FALSE(r1.time_offset_estimated);  // SPEC §6: absent, held at 0
  EXPECT_EQ(r1.time_offset_prior_mean_s, 0.0);

  const RadarSensor& r2 = s.radars[1];
  EXPECT_FALSE(r2.has_prior);  // plain least squares
  for (int i = 0; i < kNumBiases; ++i) {
    EXPECT_EQ(r2.prior_mean[i], 0.0);
    EXPECT_FALSE(r2.prior_std[i].has_value());
    EXPECT_FALSE(r2.fixed[i]);
  }
  ASSERT_EQ(s.target_motion.size(), 2u);
  EXPECT_EQ(s.target_motion.at("T1").accel_noise_mps2, (std::array<double, 3>{1, 1, 0.1}));
  EXPECT_EQ(s.target_motion.at("default").accel_noise_mps2, (std::array<double, 3>{2, 2, 0.5}));
  EXPECT_EQ(s.RadarIndex("R2"), 1);
}

TEST(SensorsIo, TimeOffsetIsFreedByThePriorAndHeldByFixed) {
  json j = SensorsExample();
  // Named with a null std: estimated, no prior information (SPEC §6).
  j["radars"][0]["prior"]["std"]["time_offset_s"] = nullptr;
  // Named with a mean and a std on R2.
  j["radars"][1]["prior"] = {{"mean", {{"time_offset_s", 0.25}}}, {"std", {{"time_offset_s", 0.5}}}};
  Sensors s = SensorsFromJson(j, "s.json");
  EXPECT_TRUE(s.radars[0].time_offset_estimated);
  EXPECT_FALSE(s.radars[0].time_offset_prior_std_s.has_value());
  EXPECT_TRUE(s.radars[1].time_offset_estimated);
  EXPECT_EQ(s.radars[1].time_offset_prior_mean_s, 0.25);  // seconds: no conversion
  EXPECT_EQ(s.radars[1].time_offset_prior_std_s, std::optional<double>(0.5));
  // "fixed" holds it at the prior mean.
  j["radars"][1]["fixed"] = {"time_offset_s"};
  s = SensorsFromJson(j, "s.json");
  EXPECT_FALSE(s.radars[1].time_offset_estimated);
  EXPECT_EQ(s.radars[1].time_offset_prior_mean_s, 0.25);
}

struct ErrorCase {
  const char* pointer;  // JSON pointer of the value to replace ("" = whole document)
  json value;           // replacement; a discarded value removes the key
  const char* expected;  // substring after "s.json: "
};

json Apply(json j, const ErrorCase& c) {
  const json::json_pointer ptr(c.pointer);
  if (c.value.is_discarded()) {
    j[ptr.parent_pointer()].erase(ptr.back());
  } else {
    j[ptr] = c.value;
  }
  return j;
}

const json kRemove = json(json::value_t::discarded);

TEST(SensorsIo, EveryErrorNamesTheFileAndTheKeyPath) {
  const std::vector<ErrorCase> cases = {
      {"/radars", kRemove, "radars: missing required key"},
      {"/radars", json::array(), "radars: must be a non-empty array, got an array"},
      {"/radars", json::object(), "radars: must be a non-empty array, got an object"},
      {"/radars/0", 5, "radars[0]: must be an object, got 5"},
      {"/radars/0/id", kRemove, "radars[0].id: missing required key"},
      {"/radars/0/id", "R 1", "radars[0].id: must be an identifier ([A-Za-z0-9_.-]+), got \"R 1\""},
      {"/radars/0/id", 1, "radars[0].id: must be a string, got 1"},
      {"/radars/1/id", "R1", "radars[1].id: duplicate id \"R1\" (already used by element [0])"},
      {"/radars/1/noise", kRemove, "radars[1].noise: missing required key"},
      {"/radars/1/noise", json::array(), "radars[1].noise: must be an object, got an array"},
      {"/radars/1/noise/range_m", -3, "radars[1].noise.range_m: must be > 0: a number in [1e-06, 1e+07] m ("},
      {"/radars/1/noise/range_m", 0, "radars[1].noise.range_m: must be > 0: a number in [1e-06, 1e+07] m ("},
      {"/radars/1/noise/range_m", kRemove, "radars[1].noise.range_m: missing required key"},
      {"/radars/0/noise/azimuth_deg", "abc", "radars[0].noise.azimuth_deg: must be a number, got \"abc\""},
      {"/radars/0/noise/elevation_deg", true, "radars[0].noise.elevation_deg: must be a number, got true"},
      {"/radars/0/noise/elevation_deg", std::numeric_limits<double>::quiet_NaN(),
       "radars[0].noise.elevation_deg: must be a finite number, got nan"},
      {"/radars/0/noise/range_m", std::numeric_limits<double>::infinity(),
       "radars[0].noise.range_m: must be a finite number, got inf"},
      {"/radars/0/comment", "x", "radars[0].comment: unknown key (known here: id, noise, prior, fixed"},
      {"/version", 3, "version: unknown key (known here: radars, targets"},
      {"/radars/0/prior", json::array(), "radars[0].prior: must be an object, got an array"},
      {"/radars/0/prior/mean/foo_deg", 1, "radars[0].prior.mean.foo_deg: unknown bias name \"foo_deg\""},
      {"/radars/0/prior/mean/range_m", "x", "radars[0].prior.mean.range_m: must be a number, got \"x\""},
      {"/radars/0/prior/mean/range_m", nullptr, "radars[0].prior.mean.range_m: must be a number, got null"},
      {"/radars/0/prior/mean/azimuth_deg", std::numeric_limits<double>::infinity(),
       "radars[0].prior.mean.azimuth_deg: must be a finite number, got inf"},
      {"/radars/0/prior/std/bar", 1, "radars[0].prior.std.bar: unknown bias name \"bar\""},
      {"/radars/0/prior/std/range_m", 0, "radars[0].prior.std.range_m: must be a number > 0, or null"},
      {"/radars/0/prior/std/range_m", -1, "radars[0].prior.std.range_m: must be a number > 0, or null"},
      {"/radars/0/prior/std/azimuth_deg", "3", "radars[0].prior.std.azimuth_deg: must be a number > 0"},
      {"/radars/0/prior/std/time_offset_s", -0.1, "radars[0].prior.std.time_offset_s: must be a number > 0"},
      {"/radars/0/fixed", "range_gain", "radars[0].fixed: must be an array, got \"range_gain\""},
      {"/radars/0/fixed/1", "rnage_m", "radars[0].fixed[1]: unknown bias name \"rnage_m\""},
      {"/radars/0/fixed/0", 3, "radars[0].fixed[0]: must be a string, got 3"},
      {"/targets", json::array({1}), "targets[0]: must be an object, got 1"},
      {"/targets/T1/accel_noise_mps2", json::array({1, 2}),
       "targets.T1.accel_noise_mps2: must be an array of 3 numbers, got an array"},
      {"/targets/T1/accel_noise_mps2/0", -1, "targets.T1.accel_noise_mps2[0]: must be a number >= 0, got -1"},
      {"/targets/T1/accel_noise_mps2", kRemove, "targets.T1.accel_noise_mps2: missing required key"},
      {"/targets/T 2", {{"accel_noise_mps2", {1, 1, 1}}}, "targets.T 2: target key must be a target id"},
      {"", json::array(), "must be an object, got an array"},
  };
  for (const ErrorCase& c : cases) {
    const json j = Apply(SensorsExample(), c);
    EXPECT_TRUE(ThrowsInputError([&] { SensorsFromJson(j, "s.json"); }, {std::string("s.json: ") + c.expected}))
        << c.pointer;
  }
}

TEST(SensorsIo, ErrorsFromAFileNameItsPath) {
  TempDir dir;
  json j = SensorsExample();
  j["radars"][1]["noise"]["range_m"] = -3;
  const std::string path = WriteText(dir, "p.json", j.dump(2));
  try {
    ReadSensors(path);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": radars[1].noise.range_m: must be > 0: a number in [1e-06, 1e+07] m (a radar's range noise "
                                            "beyond it means nothing, below it the solver divides by a square "
                                            "that leaves its arithmetic), got -3");
  }
}

TEST(SensorsIo, MalformedJsonNamesTheFileAndTheLine) {
  TempDir dir;
  const std::string path = WriteText(dir, "bad.json",
                                     "{\n  \"radars\": [\n    { \"id\": \"R1\",\n      \"noise\": { \"range_m\": 50, }\n"
                                     "  ]\n}\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadSensors(path); }, {path + ":4: invalid JSON at byte ", "syntax error"}));
  const std::string empty = WriteText(dir, "empty.json", "");
  EXPECT_TRUE(ThrowsInputError([&] { ReadSensors(empty); }, {empty + ":1: invalid JSON at byte"}));
}

// Found by tools/fuzz (sensors_fuzzer): nlohmann reports a number beyond
// a double as out_of_range without a position; it must still be an
// InputError naming the file and the line of the number.
TEST(SensorsIo, ANumberBeyondADoubleIsAnInputErrorWithItsLine) {
  TempDir dir;
  const std::string path = WriteText(dir, "sensors.json",
                                     "{ \"radars\": [\n  { \"id\": \"R1\",\n    \"noise\": { \"range_m\": 1e999 } } ] }\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadSensors(path); },
                               {path + ":3: invalid JSON: ", "1e999", "beyond the range of a double"}));
}

// Found by tools/fuzz: a prior std of 4.9e-324 degrees is a valid positive
// number in the file but 0 in radians, and the prior would divide by it.
// Now below the bound of a std (its inverse square leaves the solver's
// arithmetic long before that): refused, as 1e-300 is.
TEST(SensorsIo, APriorStdThatIsZeroInRadiansIsRefused) {
  json j = SensorsExample();
  for (const double tiny : {4.9e-324, 1e-300, 1e-10}) {
    j["radars"][0]["prior"]["std"]["azimuth_deg"] = tiny;
    EXPECT_TRUE(ThrowsInputError([&] { SensorsFromJson(j, "s.json"); },
                                 {"s.json: radars[0].prior.std.azimuth_deg: must be > 0: a number in [1e-09, "}))
        << tiny;
  }
  j["radars"][0]["prior"]["std"]["azimuth_deg"] = 1e-9;  // the bound itself: accepted
  EXPECT_GT(*SensorsFromJson(j, "s.json").radars[0].prior_std[kAzimuth], 0.0);
}

TEST(SensorsIo, MissingFileIsAnInputError) {
  TempDir dir;
  const std::string path = dir.File("absent.json");
  EXPECT_TRUE(ThrowsInputError([&] { ReadSensors(path); }, {path + ": cannot open: No such file"}));
  EXPECT_TRUE(ThrowsInputError([&] { ReadProblem(path); }, {path + ": cannot open"}));
  EXPECT_TRUE(ThrowsInputError([&] { ReadSensors(dir.path()); }, {dir.path() + ": cannot open: is a directory"}));
}

void ExpectSameSensors(const Sensors& a, const Sensors& b) {
  ASSERT_EQ(a.radars.size(), b.radars.size());
  for (size_t k = 0; k < a.radars.size(); ++k) {
    SCOPED_TRACE("radar " + std::to_string(k));
    const RadarSensor& x = a.radars[k];
    const RadarSensor& y = b.radars[k];
    EXPECT_EQ(x.id, y.id);
    EXPECT_EQ(x.sigma_range_m, y.sigma_range_m);
    EXPECT_EQ(x.sigma_azimuth_rad, y.sigma_azimuth_rad);
    EXPECT_EQ(x.sigma_elevation_rad, y.sigma_elevation_rad);
    EXPECT_EQ(x.prior_mean, y.prior_mean);
    EXPECT_EQ(x.prior_std, y.prior_std);
    EXPECT_EQ(x.fixed, y.fixed);
    EXPECT_EQ(x.has_prior, y.has_prior);
    EXPECT_EQ(x.time_offset_estimated, y.time_offset_estimated);
    EXPECT_EQ(x.time_offset_prior_mean_s, y.time_offset_prior_mean_s);
    EXPECT_EQ(x.time_offset_prior_std_s, y.time_offset_prior_std_s);
  }
  ASSERT_EQ(a.target_motion.size(), b.target_motion.size());
  for (const auto& [id, m] : a.target_motion) {
    ASSERT_EQ(b.target_motion.count(id), 1u) << id;
    EXPECT_EQ(m.accel_noise_mps2, b.target_motion.at(id).accel_noise_mps2) << id;
  }
}

TEST(SensorsIo, WriteThenReadIsExact) {
  TempDir dir;
  std::mt19937 rng(2012);
  std::uniform_real_distribution<double> u(0.001, 10.0);
  Sensors s;
  for (int k = 0; k < 4; ++k) {
    RadarSensor r;
    r.id = "R" + std::to_string(k + 1);
    r.sigma_range_m = 10 * u(rng);
    r.sigma_azimuth_rad = DegToRad(u(rng));  // values a reader produces
    r.sigma_elevation_rad = DegToRad(u(rng) / 3);
    if (k != 1) {
      r.has_prior = true;
      r.fixed[(k + 2) % kNumBiases] = true;
      for (int i = 0; i < kNumBiases; ++i) {
        if ((i + k) % 3 != 0) r.prior_std[i] = i >= kAzimuth ? DegToRad(u(rng)) : u(rng);
        // SPEC §5.2: a mean only with a std or for a fixed bias.
        if (r.prior_std[i] || r.fixed[i]) {
          r.prior_mean[i] = i >= kAzimuth ? DegToRad(u(rng) - 5) : i == kRangeGain ? (u(rng) - 5) / 10 : u(rng) - 5;
        }
      }
    }
    if (k == 2) {
      r.time_offset_estimated = true;  // estimated, no prior information
    } else if (k == 3) {
      r.time_offset_estimated = true;
      r.time_offset_prior_mean_s = u(rng);
      r.time_offset_prior_std_s = u(rng);
    } else if (k == 0) {
      r.time_offset_prior_mean_s = 0.125;  // held at a non-zero value
    }
    s.radars.push_back(r);
  }
  s.target_motion["T1"] = {{1.0, 1.0, 0.1}};
  s.target_motion["default"] = {{u(rng), u(rng), u(rng)}};
  const std::string path = dir.File("sensors.json");
  WriteSensors(path, s);
  const Sensors back = ReadSensors(path);
  ExpectSameSensors(s, back);
  EXPECT_EQ(back.source, path);
  for (const auto& e : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
  // File units: degrees for the angles.
  const json j = SensorsToJson(back);
  EXPECT_EQ(j["radars"][0]["noise"]["azimuth_deg"].get<double>(), RadToDeg(s.radars[0].sigma_azimuth_rad));
}

TEST(SensorsIo, WrittenFileHasTheSpecShape) {
  const Sensors s = SensorsFromJson(SensorsExample(), "s.json");
  const json j = SensorsToJson(s);
  EXPECT_EQ(j["radars"][0]["noise"], json::parse(R"({"range_m": 50, "azimuth_deg": 0.5, "elevation_deg": 0.25})"));
  EXPECT_EQ(j["radars"][0]["prior"]["mean"]["azimuth_deg"].get<double>(), 1.5);
  EXPECT_EQ(j["radars"][0]["prior"]["std"]["azimuth_deg"].get<double>(), 3.0);
  EXPECT_FALSE(j["radars"][0]["prior"]["std"].contains("yaw_deg"));
  EXPECT_EQ(j["radars"][0]["fixed"], json::parse(R"(["range_gain", "pitch_deg"])"));
  EXPECT_FALSE(j["radars"][1].contains("prior"));
  EXPECT_FALSE(j["radars"][1].contains("fixed"));
  EXPECT_EQ(j["targets"]["T1"]["accel_noise_mps2"], json::parse("[1, 1, 0.1]"));
  ExpectSameSensors(s, SensorsFromJson(j, "again"));
}

TEST(SensorsIo, WriteRefusesNonFiniteValuesAndLeavesNothing) {
  TempDir dir;
  Sensors s = SensorsFromJson(SensorsExample(), "s.json");
  s.radars[1].sigma_range_m = std::nan("");
  const std::string path = dir.File("sensors.json");
  EXPECT_TRUE(ThrowsInputError([&] { WriteSensors(path, s); },
                               {path + ": radars[1].noise.range_m: cannot write a non-finite value"}));
  EXPECT_TRUE(fs::is_empty(dir.path()));
  s = SensorsFromJson(SensorsExample(), "s.json");
  const std::string missing = dir.File("no/sensors.json");
  EXPECT_TRUE(ThrowsInputError([&] { WriteSensors(missing, s); }, {missing + ": cannot write"}));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

// SPEC §5.3's example with the §6 keys.
json ProblemExample() {
  return json::parse(R"({
    "name": "chen2012", "description": "test",
    "scan_interval_s": 5, "scans": 200, "monte_carlo_runs": 10, "seed": 2012,
    "fusion_center": { "lat_deg": 40.0, "lon_deg": 116.0, "height_m": 10.0 },
    "radars": [
      { "id": "R1",
        "platform": { "lat_deg": 40.0, "lon_deg": 116.0, "height_m": 10.0,
                      "enu_velocity_mps": [10, 10, 0],
                      "accel_noise_mps2": [0.1, 0.1, 0],
                      "stabilized": false,
                      "sway": { "heading": { "mean_deg": 45, "amplitude_deg": 1.5, "period_s": 17, "phase_deg": 30 },
                                "pitch": { "amplitude_deg": 0.5, "period_s": 9 } } },
        "noise": { "range_m": 50, "azimuth_deg": 0.5, "elevation_deg": 0.5 },
        "bias": { "range_m": 300, "range_gain": 0.01, "azimuth_deg": 2, "elevation_deg": 2,
                  "yaw_deg": 1, "pitch_deg": 1, "roll_deg": 1, "time_offset_s": 0.2 },
        "prior": { "mean": { "range_m": 0 }, "std": { "range_m": 500 } },
        "fixed": [ "range_gain" ],
        "scan_interval_s": 4, "scan_phase_s": 1.5, "max_range_m": 200000 },
      { "id": "R2",
        "platform": { "lat_deg": 40.4, "lon_deg": 115.8, "height_m": 10.0,
                      "enu_velocity_mps": [10, 10, 0] },
        "noise": { "range_m": 50, "azimuth_deg": 0.5, "elevation_deg": 0.5 },
        "bias": { "azimuth_deg": 2 } } ],
    "targets": [
      { "id": "T1", "enu_state": [60000, -150, 50000, 0, 5000, 1], "accel_noise_mps2": [1, 1, 0.1],
        "reference": { "interval_s": 1, "sigma_horizontal_m": 10, "sigma_vertical_m": 20 } },
      { "id": "T2", "enu_state": [1, 2, 3, 4, 5, 6] } ]
  })");
}

TEST(SensorsIoProblem, ReadsTheSpecExampleInInternalUnits) {
  TempDir dir;
  const std::string path = WriteText(dir, "p.json", ProblemExample().dump(1));
  const Problem p = ReadProblem(path);
  EXPECT_EQ(p.source, path);
  EXPECT_EQ(p.name, "chen2012");
  EXPECT_EQ(p.description, "test");
  EXPECT_EQ(p.scan_interval_s, 5.0);
  EXPECT_EQ(p.scans, 200);
  EXPECT_EQ(p.monte_carlo_runs, 10);
  EXPECT_EQ(p.seed, 2012u);
  EXPECT_EQ(p.fusion_center.lat_deg, 40.0);
  EXPECT_EQ(p.fusion_center.lon_deg, 116.0);
  EXPECT_EQ(p.fusion_center.height_m, 10.0);
  ASSERT_EQ(p.radars.size(), 2u);

  const ProblemRadar& r1 = p.radars[0];
  EXPECT_EQ(r1.sensor.id, "R1");
  EXPECT_EQ(r1.sensor.sigma_azimuth_rad, DegToRad(0.5));
  EXPECT_TRUE(r1.sensor.has_prior);
  EXPECT_EQ(r1.sensor.prior_std[kRange], std::optional<double>(500.0));
  EXPECT_TRUE(r1.sensor.fixed[kRangeGain]);
  EXPECT_EQ(r1.platform.initial_position.lat_deg, 40.0);
  EXPECT_EQ(r1.platform.enu_velocity_mps, (std::array<double, 3>{10, 10, 0}));
  EXPECT_EQ(r1.platform.accel_noise_mps2, (std::array<double, 3>{0.1, 0.1, 0}));
  EXPECT_FALSE(r1.platform.stabilized);
  EXPECT_EQ(r1.platform.heading.mean_rad, DegToRad(45.0));
  EXPECT_EQ(r1.platform.heading.amplitude_rad, DegToRad(1.5));
  EXPECT_EQ(r1.platform.heading.period_s, 17.0);
  EXPECT_EQ(r1.platform.heading.phase_rad, DegToRad(30.0));
  EXPECT_EQ(r1.platform.pitch.mean_rad, 0.0);
  EXPECT_EQ(r1.platform.pitch.amplitude_rad, DegToRad(0.5));
  EXPECT_EQ(r1.platform.pitch.period_s, 9.0);
  EXPECT_EQ(r1.platform.roll.amplitude_rad, 0.0);  // missing angle: 0
  EXPECT_EQ(r1.platform.roll.mean_rad, 0.0);
  const BiasVector expected = {300.0,         0.01,          DegToRad(2.0), DegToRad(2.0),
                               DegToRad(1.0), DegToRad(1.0), DegToRad(1.0)};
  EXPECT_EQ(r1.bias, expected);
  EXPECT_EQ(r1.time_offset_s, 0.2);
  EXPECT_EQ(r1.scan_interval_s, 4.0);
  EXPECT_EQ(r1.scan_phase_s, 1.5);
  EXPECT_EQ(r1.max_range_m, std::optional<double>(200000.0));

  // Defaults.
  const ProblemRadar& r2 = p.radars[1];
  EXPECT_TRUE(r2.platform.stabilized);
  EXPECT_EQ(r2.platform.accel_noise_mps2, (std::array<double, 3>{0, 0, 0}));
  EXPECT_FALSE(r2.sensor.has_prior);
  EXPECT_EQ(r2.bias, (BiasVector{0, 0, DegToRad(2.0), 0, 0, 0, 0}));
  EXPECT_EQ(r2.time_offset_s, 0.0);
  EXPECT_EQ(r2.scan_interval_s, 5.0);  // the problem's
  EXPECT_EQ(r2.scan_phase_s, 0.0);
  EXPECT_FALSE(r2.max_range_m.has_value());

  ASSERT_EQ(p.targets.size(), 2u);
  EXPECT_EQ(p.targets[0].id, "T1");
  EXPECT_EQ(p.targets[0].enu_state, (std::array<double, 6>{60000, -150, 50000, 0, 5000, 1}));
  EXPECT_EQ(p.targets[0].accel_noise_mps2, (std::array<double, 3>{1, 1, 0.1}));
  ASSERT_TRUE(p.targets[0].reference.has_value());
  EXPECT_EQ(p.targets[0].reference->interval_s, 1.0);
  EXPECT_EQ(p.targets[0].reference->sigma_horizontal_m, 10.0);
  EXPECT_EQ(p.targets[0].reference->sigma_vertical_m, 20.0);
  EXPECT_EQ(p.targets[1].accel_noise_mps2, (std::array<double, 3>{0, 0, 0}));
  EXPECT_FALSE(p.targets[1].reference.has_value());
}

TEST(SensorsIoProblem, OptionalTopLevelKeysHaveTheirDefaults) {
  json j = ProblemExample();
  j.erase("monte_carlo_runs");
  j.erase("seed");
  j.erase("description");
  const Problem p = ProblemFromJson(j, "p.json");
  EXPECT_EQ(p.monte_carlo_runs, 100);
  EXPECT_EQ(p.seed, 0u);
  EXPECT_EQ(p.description, "");
  j["seed"] = 18446744073709551615ull;  // the largest unsigned 64-bit seed
  EXPECT_EQ(ProblemFromJson(j, "p.json").seed, 18446744073709551615ull);
  j["seed"] = 7.0;  // an integral float is an integer
  EXPECT_EQ(ProblemFromJson(j, "p.json").seed, 7u);
}

TEST(SensorsIoProblem, EveryErrorNamesTheFileAndTheKeyPath) {
  const std::vector<ErrorCase> cases = {
      {"/name", kRemove, "name: missing required key"},
      {"/name", "", "name: must be a non-empty string"},
      {"/name", 3, "name: must be a string, got 3"},
      {"/description", 3, "description: must be a string, got 3"},
      {"/scan_interval_s", kRemove, "scan_interval_s: missing required key"},
      {"/scan_interval_s", 0, "scan_interval_s: must be a number > 0, got 0"},
      {"/scan_interval_s", -5, "scan_interval_s: must be a number > 0, got -5"},
      {"/scans", kRemove, "scans: missing required key"},
      {"/scans", 0, "scans: must be an integer >= 1, got 0"},
      {"/scans", -1, "scans: must be an integer >= 1, got -1"},
      {"/scans", 2.5, "scans: must be an integer >= 1, got 2.5"},
      {"/scans", "200", "scans: must be an integer >= 1, got \"200\""},
      {"/scans", 1e12, "scans: must be an integer in [1, 2147483647]"},
      {"/monte_carlo_runs", 0, "monte_carlo_runs: must be an integer >= 1, got 0"},
      {"/seed", -1, "seed: must be an integer in [0, 2^64 - 1], got -1"},
      {"/seed", 1.5, "seed: must be an integer in [0, 2^64 - 1], got 1.5"},
      {"/fusion_center", kRemove, "fusion_center: missing required key"},
      {"/fusion_center/lat_deg", 91, "fusion_center.lat_deg: must be a number in [-90, 90], got 91"},
      {"/fusion_center/lon_deg", kRemove, "fusion_center.lon_deg: missing required key"},
      {"/fusion_center/height_m", "10", "fusion_center.height_m: must be a number, got \"10\""},
      {"/radars", json::array(), "radars: must be a non-empty array"},
      {"/radars/1/id", "R1", "radars[1].id: duplicate id \"R1\""},
      {"/radars/1/noise/range_m", -3, "radars[1].noise.range_m: must be > 0: a number in [1e-06, 1e+07] m ("},
      {"/radars/0/platform", kRemove, "radars[0].platform: missing required key"},
      {"/radars/0/platform/lat_deg", -90.5, "radars[0].platform.lat_deg: must be a number in [-90, 90]"},
      {"/radars/0/platform/height_m", kRemove, "radars[0].platform.height_m: missing required key"},
      {"/radars/0/platform/enu_velocity_mps", kRemove, "radars[0].platform.enu_velocity_mps: missing required key"},
      {"/radars/0/platform/enu_velocity_mps", json::array({10, 10}),
       "radars[0].platform.enu_velocity_mps: must be an array of 3 numbers"},
      {"/radars/0/platform/enu_velocity_mps/2", "0", "radars[0].platform.enu_velocity_mps[2]: must be a number"},
      {"/radars/0/platform/accel_noise_mps2/1", -0.1,
       "radars[0].platform.accel_noise_mps2[1]: must be a number >= 0, got -0.1"},
      {"/radars/0/platform/stabilized", "no", "radars[0].platform.stabilized: must be true or false, got \"no\""},
      {"/radars/0/platform/sway", 1, "radars[0].platform.sway: must be an object, got 1"},
      {"/radars/0/platform/sway/heading/period_s", 0,
       "radars[0].platform.sway.heading.period_s: must be a number > 0, got 0"},
      {"/radars/0/platform/sway/pitch/period_s", kRemove,
       "radars[0].platform.sway.pitch.period_s: missing required key"},
      {"/radars/0/platform/sway/roll", {{"mean_deg", "x"}}, "radars[0].platform.sway.roll.mean_deg: must be a number"},
      {"/radars/0/bias", kRemove, "radars[0].bias: missing required key"},
      {"/radars/0/bias/azimuth", 2, "radars[0].bias.azimuth: unknown bias name \"azimuth\""},
      {"/radars/0/bias/range_m", "300", "radars[0].bias.range_m: must be a number, got \"300\""},
      {"/radars/0/bias/time_offset_s", nullptr, "radars[0].bias.time_offset_s: must be a number, got null"},
      {"/radars/0/prior/mean/gross_range_m", 1, "radars[0].prior.mean.gross_range_m: unknown bias name"},
      {"/radars/0/fixed/0", "offset", "radars[0].fixed[0]: unknown bias name \"offset\""},
      {"/radars/0/scan_interval_s", 0, "radars[0].scan_interval_s: must be a number > 0, got 0"},
      {"/radars/0/scan_phase_s", "1", "radars[0].scan_phase_s: must be a number"},
      {"/radars/0/max_range_m", -1, "radars[0].max_range_m: must be a number > 0, got -1"},
      {"/targets", kRemove, "targets: missing required key"},
      {"/targets", json::array(), "targets: must be a non-empty array"},
      {"/targets/0/id", kRemove, "targets[0].id: missing required key"},
      {"/targets/1/id", "T1", "targets[1].id: duplicate id \"T1\""},
      {"/targets/0/id", "T/1", "targets[0].id: must be an identifier"},
      {"/targets/0/enu_state", json::array({1, 2, 3, 4, 5}), "targets[0].enu_state: must be an array of 6 numbers"},
      {"/targets/0/accel_noise_mps2/2", -1, "targets[0].accel_noise_mps2[2]: must be a number >= 0, got -1"},
      {"/targets/0/reference/interval_s", 0, "targets[0].reference.interval_s: must be a number > 0, got 0"},
      {"/targets/0/reference/sigma_vertical_m", kRemove,
       "targets[0].reference.sigma_vertical_m: missing required key"},
      {"/targets/0/reference/sigma_horizontal_m", -10,
       "targets[0].reference.sigma_horizontal_m: must be a number >= 0, got -10"},
  };
  for (const ErrorCase& c : cases) {
    const json j = Apply(ProblemExample(), c);
    EXPECT_TRUE(ThrowsInputError([&] { ProblemFromJson(j, "p.json"); }, {std::string("p.json: ") + c.expected}))
        << c.pointer;
  }
}

TEST(SensorsIoProblem, AProblemFileReadsAsASensorsFile) {
  // SPEC §5.3: "a problem is a sensors file"; its target list gives the
  // target motion.
  const json j = ProblemExample();
  const Sensors s = SensorsFromJson(j, "p.json");
  const Problem p = ProblemFromJson(j, "p.json");
  const Sensors expected = p.ToSensors();
  ExpectSameSensors(expected, s);
  EXPECT_EQ(s.target_motion.at("T1").accel_noise_mps2, (std::array<double, 3>{1, 1, 0.1}));
}

TEST(SensorsIoProblem, TheShippedProblemsParse) {
  for (const char* name : {"chen2012.json", "chen2012_sway.json"}) {
    const std::string path = std::string(RADREG_SOURCE_DIR) + "/problems/" + name;
    if (!fs::exists(path)) continue;
    const Problem p = ReadProblem(path);
    EXPECT_FALSE(p.name.empty()) << path;
    EXPECT_GE(p.radars.size(), 1u) << path;
    EXPECT_GE(p.targets.size(), 1u) << path;
  }
}

}  // namespace
}  // namespace radreg
