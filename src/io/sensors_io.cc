// Sensors JSON (SPEC §5.2) and problem JSON (SPEC §5.3, §6).
//
// File units are the SPEC's (metres, degrees, seconds); everything in
// data/sensors.h and data/problem.h is internal (metres, radians, seconds).
// Bias names are those of SPEC §2 (model/bias.h kBiasNames) plus
// "time_offset_s" (SPEC §6), which lives outside the seven-bias block.
//
// Rules beyond the SPEC's wording, decided here:
//  - noise sigmas must be >= 0 (0 is allowed: noise-free simulations);
//    a prior std must be > 0, or null for "no prior information".
//  - "prior" present sets RadarSensor::has_prior; a bias that "std" does
//    not name (or names with null) has no prior information.
//  - time_offset_s is estimated iff the prior names it (in "mean" or in
//    "std") and "fixed" does not; otherwise held at its prior mean (0).
//  - a sensors file's "targets" may also be a problem's list of
//    {id, accel_noise_mps2} (SPEC §5.3: a problem is a sensors file).
//  - integers (scans, monte_carlo_runs, seed) may be written as floats
//    with an integral value; seed is an unsigned 64-bit integer.
//  - sway.<angle>.period_s is required only when amplitude_deg != 0; a
//    sway on a stabilised platform is validated, then ignored (warning).
//  - unknown keys are ignored everywhere except inside prior.mean,
//    prior.std, fixed and bias, whose keys are bias names.
//  - writing refuses non-finite values and bad ids (InputError), so that
//    ReadSensors(WriteSensors(x)) == x; angles are written as the degrees
//    that read back to the same radians (io/csv_util.h DegreesForFile).
#include "io/sensors_io.h"

#include <climits>
#include <map>
#include <ostream>
#include <set>
#include <string>

#include <glog/logging.h>

#include "io/atomic_file.h"
#include "io/csv_util.h"
#include "io/input_error.h"
#include "io/json_util.h"
#include "model/angles.h"
#include "model/bias.h"

namespace radreg {
namespace {

using nlohmann::json;

constexpr const char* kTimeOffsetName = "time_offset_s";
constexpr int kTimeOffsetKey = kNumBiases;  // BiasKey's index for kTimeOffsetName

// Index in the bias block of a file name, kTimeOffsetKey for
// "time_offset_s", -1 if unknown.
int BiasKey(const std::string& name) {
  if (name == kTimeOffsetName) return kTimeOffsetKey;
  return BiasIndexFromName(name);
}

std::string KnownBiasNames() {
  std::string s;
  for (const char* n : kBiasNames) s += std::string(n) + ", ";
  return s + kTimeOffsetName;
}

[[noreturn]] void UnknownBias(const JsonNode& node, const std::string& name) {
  node.Fail("unknown bias name " + Quoted(name) + " (known: " + KnownBiasNames() + ")");
}

// File unit -> internal unit of bias block entry i.
double BiasFromFile(int i, double value) { return i >= kAzimuth ? DegToRad(value) : value; }
// Internal unit -> file unit, exactly invertible by BiasFromFile where possible.
double BiasToFile(int i, double value) { return i >= kAzimuth ? DegreesForFile(value) : value; }

int IntegerAsInt(const JsonNode& node, int minimum) {
  const long long n = node.Integer(minimum);
  if (n > INT_MAX) node.FailGot("must be an integer in [" + std::to_string(minimum) + ", " +
                                std::to_string(INT_MAX) + "]");
  return static_cast<int>(n);
}

Geodetic ParseGeodetic(const JsonNode& node) {
  node.RequireObject();
  Geodetic g;
  g.lat_deg = node["lat_deg"].InRange(-90.0, 90.0);
  g.lon_deg = node["lon_deg"].Number();
  g.height_m = node["height_m"].Number();
  return g;
}

// The part of a radar that a sensors file and a problem file share: id,
// noise, prior, fixed (SPEC §5.2).
RadarSensor ParseRadarSensor(const JsonNode& r) {
  r.RequireObject();
  RadarSensor s;
  s.id = r["id"].Identifier();

  const JsonNode noise = r["noise"];
  noise.RequireObject();
  s.sigma_range_m = noise["range_m"].NonNegative();
  s.sigma_azimuth_rad = DegToRad(noise["azimuth_deg"].NonNegative());
  s.sigma_elevation_rad = DegToRad(noise["elevation_deg"].NonNegative());

  if (const auto prior = r.Optional("prior")) {
    prior->RequireObject();
    s.has_prior = true;
    if (const auto mean = prior->Optional("mean")) {
      mean->RequireObject();
      for (auto it = mean->value().begin(); it != mean->value().end(); ++it) {
        const JsonNode node = mean->Member(it.key(), it.value());
        const int b = BiasKey(it.key());
        if (b < 0) UnknownBias(node, it.key());
        const double v = node.Number();
        if (b == kTimeOffsetKey) {
          s.time_offset_prior_mean_s = v;
          s.time_offset_estimated = true;
        } else {
          s.prior_mean[b] = BiasFromFile(b, v);
        }
      }
    }
    if (const auto std_dev = prior->Optional("std")) {
      std_dev->RequireObject();
      for (auto it = std_dev->value().begin(); it != std_dev->value().end(); ++it) {
        const JsonNode node = std_dev->Member(it.key(), it.value());
        const int b = BiasKey(it.key());
        if (b < 0) UnknownBias(node, it.key());
        std::optional<double> sd;  // null: no prior information (SPEC §6)
        if (!node.IsNull()) {
          if (!node.value().is_number() || !(node.value().get<double>() > 0.0) ||
              !std::isfinite(node.value().get<double>())) {
            node.FailGot("must be a number > 0, or null for no prior information");
          }
          sd = b == kTimeOffsetKey ? node.Number() : BiasFromFile(b, node.Number());
          // A denormal number of degrees is 0 in radians: the prior would
          // divide by zero.
          if (!(*sd > 0.0)) node.FailGot("must be a number > 0 (it is 0 in radians)");
        }
        if (b == kTimeOffsetKey) {
          s.time_offset_prior_std_s = sd;
          s.time_offset_estimated = true;
        } else {
          s.prior_std[b] = sd;
        }
      }
    }
  }

  if (const auto fixed = r.Optional("fixed")) {
    const size_t n = fixed->Size();  // must be an array
    for (size_t i = 0; i < n; ++i) {
      const JsonNode node = (*fixed)[i];
      const std::string name = node.String();
      const int b = BiasKey(name);
      if (b < 0) UnknownBias(node, name);
      if (b == kTimeOffsetKey) {
        s.time_offset_estimated = false;
      } else {
        s.fixed[b] = true;
      }
    }
  }
  return s;
}

// Checks that radar ids are unique; `ids` maps id -> index seen so far.
void CheckUniqueId(const JsonNode& id_node, const std::string& id, size_t index,
                   std::map<std::string, size_t>* ids) {
  const auto [it, inserted] = ids->emplace(id, index);
  if (!inserted) {
    id_node.Fail("duplicate id " + Quoted(id) + " (already used by element [" + std::to_string(it->second) +
                 "])");
  }
}

// "targets" of SPEC §5.2: { "<id>" | "default": { "accel_noise_mps2": [3] } }.
// The list form of a problem file (SPEC §5.3) is accepted as well, since a
// problem is a sensors file: each element's id and accel_noise_mps2.
std::map<std::string, TargetMotion> ParseTargetMotion(const JsonNode& targets) {
  std::map<std::string, TargetMotion> motion;
  if (targets.value().is_array()) {
    for (size_t i = 0; i < targets.Size(); ++i) {
      const JsonNode t = targets[i];
      t.RequireObject();
      const JsonNode id_node = t["id"];
      const std::string id = id_node.Identifier();
      if (motion.count(id) != 0) id_node.Fail("duplicate target id " + Quoted(id));
      TargetMotion m;
      if (const auto a = t.Optional("accel_noise_mps2")) m.accel_noise_mps2 = a->Numbers<3>(true);
      motion[id] = m;
    }
    return motion;
  }
  targets.RequireObject();
  for (auto it = targets.value().begin(); it != targets.value().end(); ++it) {
    const JsonNode t = targets.Member(it.key(), it.value());
    if (!IsIdentifier(it.key())) {
      t.Fail("target key must be a target id ([A-Za-z0-9_.-]+) or \"default\", got " + Quoted(it.key()));
    }
    t.RequireObject();
    motion[it.key()] = TargetMotion{t["accel_noise_mps2"].Numbers<3>(true)};
  }
  return motion;
}

SwayAxis ParseSwayAxis(const JsonNode& node) {
  node.RequireObject();
  SwayAxis a;
  if (const auto v = node.Optional("mean_deg")) a.mean_rad = DegToRad(v->Number());
  if (const auto v = node.Optional("amplitude_deg")) a.amplitude_rad = DegToRad(v->Number());
  if (const auto v = node.Optional("phase_deg")) a.phase_rad = DegToRad(v->Number());
  // The period is needed only when the angle actually sways.
  if (a.amplitude_rad != 0.0 || node.Has("period_s")) a.period_s = node["period_s"].Positive();
  return a;
}

Platform ParsePlatform(const JsonNode& node) {
  node.RequireObject();
  Platform p;
  p.initial_position = ParseGeodetic(node);
  p.enu_velocity_mps = node["enu_velocity_mps"].Numbers<3>();
  if (const auto a = node.Optional("accel_noise_mps2")) p.accel_noise_mps2 = a->Numbers<3>(true);
  if (const auto s = node.Optional("stabilized")) p.stabilized = s->Bool();
  if (const auto sway = node.Optional("sway")) {
    sway->RequireObject();
    if (const auto a = sway->Optional("heading")) p.heading = ParseSwayAxis(*a);
    if (const auto a = sway->Optional("pitch")) p.pitch = ParseSwayAxis(*a);
    if (const auto a = sway->Optional("roll")) p.roll = ParseSwayAxis(*a);
    if (p.stabilized) {
      LOG(WARNING) << sway->source() << ": " << sway->path()
                   << ": ignored: sway applies only to \"stabilized\": false (SPEC §5.3)";
    }
  }
  return p;
}

ProblemRadar ParseProblemRadar(const JsonNode& r, double problem_scan_interval_s) {
  ProblemRadar radar;
  radar.sensor = ParseRadarSensor(r);
  radar.platform = ParsePlatform(r["platform"]);
  const JsonNode bias = r["bias"];
  bias.RequireObject();
  for (auto it = bias.value().begin(); it != bias.value().end(); ++it) {
    const JsonNode node = bias.Member(it.key(), it.value());
    const int b = BiasKey(it.key());
    if (b < 0) UnknownBias(node, it.key());
    if (b == kTimeOffsetKey) {
      radar.time_offset_s = node.Number();
    } else {
      radar.bias[b] = BiasFromFile(b, node.Number());
    }
  }
  radar.scan_interval_s = problem_scan_interval_s;
  if (const auto v = r.Optional("scan_interval_s")) radar.scan_interval_s = v->Positive();
  if (const auto v = r.Optional("scan_phase_s")) radar.scan_phase_s = v->Number();
  if (const auto v = r.Optional("max_range_m")) radar.max_range_m = v->Positive();
  return radar;
}

ProblemTarget ParseProblemTarget(const JsonNode& t) {
  t.RequireObject();
  ProblemTarget target;
  target.id = t["id"].Identifier();
  target.enu_state = t["enu_state"].Numbers<6>();
  if (const auto a = t.Optional("accel_noise_mps2")) target.accel_noise_mps2 = a->Numbers<3>(true);
  if (const auto ref = t.Optional("reference")) {
    ref->RequireObject();
    ReferenceSpec spec;
    spec.interval_s = (*ref)["interval_s"].Positive();
    spec.sigma_horizontal_m = (*ref)["sigma_horizontal_m"].NonNegative();
    spec.sigma_vertical_m = (*ref)["sigma_vertical_m"].NonNegative();
    target.reference = spec;
  }
  return target;
}

// A non-empty array under `key`.
JsonNode NonEmptyArray(const JsonNode& parent, const std::string& key) {
  const JsonNode node = parent[key];
  if (!node.value().is_array() || node.value().empty()) node.FailGot("must be a non-empty array");
  return node;
}

// ---- Writing -------------------------------------------------------------------

// Throws InputError "<dest>: <path>: cannot write a non-finite value" for
// values that JSON cannot hold (nlohmann would write null).
double Finite(double x, const std::string& dest, const std::string& path) {
  if (!std::isfinite(x)) {
    throw InputError(InputErrorMessage(dest, 0, path, "cannot write a non-finite value (" + FormatDouble(x) + ")"));
  }
  return x;
}

json SensorsToJsonFor(const Sensors& sensors, const std::string& dest) {
  json radars = json::array();
  for (size_t k = 0; k < sensors.radars.size(); ++k) {
    const RadarSensor& s = sensors.radars[k];
    const std::string at = "radars[" + std::to_string(k) + "]";
    if (!IsIdentifier(s.id)) {
      throw InputError(InputErrorMessage(dest, 0, at + ".id", "cannot write: not an identifier " + Quoted(s.id)));
    }
    json r;
    r["id"] = s.id;
    r["noise"] = {{"range_m", Finite(s.sigma_range_m, dest, at + ".noise.range_m")},
                  {"azimuth_deg", Finite(DegreesForFile(s.sigma_azimuth_rad), dest, at + ".noise.azimuth_deg")},
                  {"elevation_deg",
                   Finite(DegreesForFile(s.sigma_elevation_rad), dest, at + ".noise.elevation_deg")}};

    bool prior_information = s.has_prior || s.time_offset_estimated || s.time_offset_prior_mean_s != 0.0;
    for (int i = 0; i < kNumBiases; ++i) {
      prior_information = prior_information || s.prior_mean[i] != 0.0 || s.prior_std[i].has_value();
    }
    // A time offset named in the prior but not estimated is held at its
    // mean: say so with "fixed".
    const bool time_offset_in_prior = s.time_offset_estimated || s.time_offset_prior_mean_s != 0.0;
    if (prior_information) {
      json mean = json::object(), std_dev = json::object();
      for (int i = 0; i < kNumBiases; ++i) {
        const std::string name = kBiasNames[i];
        mean[name] = Finite(BiasToFile(i, s.prior_mean[i]), dest, at + ".prior.mean." + name);
        if (s.prior_std[i]) std_dev[name] = Finite(BiasToFile(i, *s.prior_std[i]), dest, at + ".prior.std." + name);
      }
      if (time_offset_in_prior) {
        mean[kTimeOffsetName] = Finite(s.time_offset_prior_mean_s, dest, at + ".prior.mean." + kTimeOffsetName);
        if (s.time_offset_estimated) {
          std_dev[kTimeOffsetName] =
              s.time_offset_prior_std_s
                  ? json(Finite(*s.time_offset_prior_std_s, dest, at + ".prior.std." + kTimeOffsetName))
                  : json(nullptr);
        }
      }
      r["prior"] = {{"mean", mean}, {"std", std_dev}};
    }
    json fixed = json::array();
    for (int i = 0; i < kNumBiases; ++i) {
      if (s.fixed[i]) fixed.push_back(kBiasNames[i]);
    }
    if (time_offset_in_prior && !s.time_offset_estimated) fixed.push_back(kTimeOffsetName);
    if (!fixed.empty()) r["fixed"] = fixed;
    radars.push_back(r);
  }
  json j;
  j["radars"] = radars;
  if (!sensors.target_motion.empty()) {
    json targets = json::object();
    for (const auto& [id, m] : sensors.target_motion) {
      const std::string at = "targets." + id + ".accel_noise_mps2";
      if (!IsIdentifier(id)) {
        throw InputError(InputErrorMessage(dest, 0, "targets", "cannot write: not a target id " + Quoted(id)));
      }
      targets[id] = {{"accel_noise_mps2",
                      {Finite(m.accel_noise_mps2[0], dest, at), Finite(m.accel_noise_mps2[1], dest, at),
                       Finite(m.accel_noise_mps2[2], dest, at)}}};
    }
    j["targets"] = targets;
  }
  return j;
}

}  // namespace

Sensors SensorsFromJson(const json& j, const std::string& source) {
  const JsonNode root(j, source, "");
  root.RequireObject();
  Sensors sensors;
  sensors.source = source;
  const JsonNode radars = NonEmptyArray(root, "radars");
  std::map<std::string, size_t> ids;
  for (size_t i = 0; i < radars.Size(); ++i) {
    sensors.radars.push_back(ParseRadarSensor(radars[i]));
    CheckUniqueId(radars[i]["id"], sensors.radars.back().id, i, &ids);
  }
  if (const auto targets = root.Optional("targets")) sensors.target_motion = ParseTargetMotion(*targets);
  return sensors;
}

Problem ProblemFromJson(const json& j, const std::string& source) {
  const JsonNode root(j, source, "");
  root.RequireObject();
  Problem p;
  p.source = source;
  p.name = root["name"].String();
  if (p.name.empty()) root["name"].Fail("must be a non-empty string");
  if (const auto d = root.Optional("description")) p.description = d->String();
  p.scan_interval_s = root["scan_interval_s"].Positive();
  p.scans = IntegerAsInt(root["scans"], 1);
  p.monte_carlo_runs = 100;
  if (const auto n = root.Optional("monte_carlo_runs")) p.monte_carlo_runs = IntegerAsInt(*n, 1);
  p.seed = 0;
  if (const auto s = root.Optional("seed")) p.seed = s->Unsigned64();
  p.fusion_center = ParseGeodetic(root["fusion_center"]);

  const JsonNode radars = NonEmptyArray(root, "radars");
  std::map<std::string, size_t> radar_ids;
  for (size_t i = 0; i < radars.Size(); ++i) {
    p.radars.push_back(ParseProblemRadar(radars[i], p.scan_interval_s));
    CheckUniqueId(radars[i]["id"], p.radars.back().sensor.id, i, &radar_ids);
  }
  const JsonNode targets = NonEmptyArray(root, "targets");
  std::map<std::string, size_t> target_ids;
  for (size_t i = 0; i < targets.Size(); ++i) {
    p.targets.push_back(ParseProblemTarget(targets[i]));
    CheckUniqueId(targets[i]["id"], p.targets.back().id, i, &target_ids);
  }
  return p;
}

Sensors ReadSensors(const std::string& path) { return SensorsFromJson(ParseJsonFile(path), path); }

Problem ReadProblem(const std::string& path) { return ProblemFromJson(ParseJsonFile(path), path); }

json SensorsToJson(const Sensors& sensors) {
  return SensorsToJsonFor(sensors, sensors.source.empty() ? "sensors" : sensors.source);
}

void WriteSensors(const std::string& path, const Sensors& sensors) {
  const json j = SensorsToJsonFor(sensors, path);  // validate before creating anything
  WriteFileAtomically(path, [&j](std::ostream& out) { out << j.dump(2) << "\n"; });
}

}  // namespace radreg
