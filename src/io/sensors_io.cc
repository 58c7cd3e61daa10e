// Sensors JSON (SPEC §5.2) and problem JSON (SPEC §5.3, §6).
//
// File units are the SPEC's (metres, degrees, seconds); everything in
// data/sensors.h and data/problem.h is internal (metres, radians, seconds).
// Bias names are those of SPEC §2 (model/bias.h kBiasNames) plus
// "time_offset_s" (SPEC §6), which lives outside the seven-bias block.
//
// Rules beyond the SPEC's wording, decided here:
//  - noise sigmas must be > 0 and a prior std > 0 (or null for "no prior
//    information"), within the magnitude bounds of BiasBounds/NoiseSigma
//    below: outside them a value means nothing in its unit, or its square
//    under- or overflows the solver's arithmetic (1e-300 m, 1e300 deg).
//    Prior means and a problem's true biases are bounded the same way.
//  - "prior" present sets RadarSensor::has_prior; a bias that "std" does
//    not name (or names with null) has no prior information, and then a
//    prior mean for it is an error unless the bias is fixed (SPEC §5.2).
//  - time_offset_s is estimated iff the prior names it (in "mean" or in
//    "std") and "fixed" does not; otherwise held at its prior mean (0).
//  - a sensors file's "targets" may also be a problem's list of
//    {id, accel_noise_mps2} (SPEC §5.3: a problem is a sensors file); a
//    sensors file that has "scans" is read as a problem, with the
//    problem's known keys.
//  - integers (scans, monte_carlo_runs, seed) may be written as floats
//    with an integral value; seed is an unsigned 64-bit integer.
//  - sway.<angle>.period_s is required only when amplitude_deg != 0; a
//    sway on a stabilised platform is validated, then ignored (warning).
//  - an unknown key is an error everywhere (SPEC §5.2, §5.3), "description"
//    and keys beginning with "_" excepted; a duplicate key is an error of
//    the JSON reader (io/json_util.h).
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
#include "util/input_error.h"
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

// Magnitude bounds in file units (SPEC §2 units) for a bias's value (prior
// mean, a problem's true bias) and for its std (prior std), so that no
// legitimate sensor is refused but 1e300 or 1e-300 is caught at reading
// instead of as a solver failure: a range bias beyond 10^7 m (the Earth's
// diameter) or a gain beyond ±1 (a range scaled to <= 0 or doubled) or an
// angle beyond ±360° means nothing; a std below 1e-6 m, 1e-12 (gain),
// 1e-9° or 1e-12 s is finer than anything measured (and its inverse square
// reaches the ends of the solver's arithmetic), above 1e150 its inverse
// square underflows.
struct Bounds {
  double value_max;
  double std_min;
  const char* unit;
};
Bounds BiasBounds(int b) {
  if (b == kTimeOffsetKey) return {1e9, 1e-12, "s"};
  if (b == kRange) return {1e7, 1e-6, "m"};
  if (b == kRangeGain) return {1.0, 1e-12, ""};
  return {360.0, 1e-9, "deg"};
}
constexpr double kStdMax = 1e150;
constexpr const char* kValueWhy = "beyond it a bias means nothing in its unit";
constexpr const char* kStdWhy =
    "outside it the std is finer than anything measured or its inverse square leaves the solver's arithmetic";

double BiasValue(const JsonNode& node, int b) {
  const Bounds bounds = BiasBounds(b);
  return node.Magnitude(0.0, bounds.value_max, bounds.unit, kValueWhy);
}
double BiasStd(const JsonNode& node, int b) {
  const Bounds bounds = BiasBounds(b);
  return node.Magnitude(bounds.std_min, kStdMax, bounds.unit, kStdWhy);
}
// A measurement noise σ: range in [1e-6, 1e7] m, an angle in [1e-9, 360]°
// (SPEC §5.2: > 0; noise-free simulation is a flag of radreg simulate).
double NoiseSigma(const JsonNode& node, bool range) {
  return range ? node.Magnitude(1e-6, 1e7, "m", "a radar's range noise beyond it means nothing, below it the "
                                                "solver divides by a square that leaves its arithmetic")
               : node.Magnitude(1e-9, 360.0, "deg", "an angle noise beyond a turn means nothing, below it the "
                                                    "solver divides by a square that leaves its arithmetic");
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

Geodetic ParseGeodetic(const JsonNode& node, const std::vector<std::string>& more_keys = {}) {
  node.RequireObject();
  std::vector<std::string> keys = {"lat_deg", "lon_deg", "height_m"};
  keys.insert(keys.end(), more_keys.begin(), more_keys.end());
  node.OnlyKeys(keys);
  Geodetic g;
  g.lat_deg = node["lat_deg"].InRange(-90.0, 90.0);
  g.lon_deg = node["lon_deg"].Number();
  g.height_m = node["height_m"].Number();
  return g;
}

// The keys of a radar in a sensors file and, more, in a problem file.
const std::vector<std::string>& RadarKeys(bool problem) {
  static const std::vector<std::string> sensors = {"id", "noise", "prior", "fixed"};
  static const std::vector<std::string> problems = {"id",    "noise",    "prior",           "fixed",
                                                    "platform", "bias", "scan_interval_s", "scan_phase_s",
                                                    "max_range_m", "bias_change"};
  return problem ? problems : sensors;
}

// The part of a radar that a sensors file and a problem file share: id,
// noise, prior, fixed (SPEC §5.2); `problem`: the radar of a problem file.
RadarSensor ParseRadarSensor(const JsonNode& r, bool problem) {
  r.RequireObject();
  r.OnlyKeys(RadarKeys(problem));
  RadarSensor s;
  s.id = r["id"].Identifier();

  const JsonNode noise = r["noise"];
  noise.RequireObject();
  noise.OnlyKeys({"range_m", "azimuth_deg", "elevation_deg"});
  s.sigma_range_m = NoiseSigma(noise["range_m"], true);
  s.sigma_azimuth_rad = DegToRad(NoiseSigma(noise["azimuth_deg"], false));
  s.sigma_elevation_rad = DegToRad(NoiseSigma(noise["elevation_deg"], false));

  // Prior means given, to check against std and fixed at the end.
  std::map<int, JsonNode> means;
  if (const auto prior = r.Optional("prior")) {
    prior->RequireObject();
    prior->OnlyKeys({"mean", "std"});
    s.has_prior = true;
    if (const auto mean = prior->Optional("mean")) {
      mean->RequireObject();
      for (auto it = mean->value().begin(); it != mean->value().end(); ++it) {
        const JsonNode node = mean->Member(it.key(), it.value());
        const int b = BiasKey(it.key());
        if (b < 0) UnknownBias(node, it.key());
        const double v = BiasValue(node, b);
        means.emplace(b, node);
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
          const double v = BiasStd(node, b);
          sd = b == kTimeOffsetKey ? v : BiasFromFile(b, v);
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
  // SPEC §5.2: a prior mean without a std is an error unless the bias is
  // fixed (without a std the mean is no information: only a held value).
  for (const auto& [b, node] : means) {
    const bool has_std = b == kTimeOffsetKey ? s.time_offset_prior_std_s.has_value() : s.prior_std[b].has_value();
    const bool fixed = b == kTimeOffsetKey ? !s.time_offset_estimated : s.fixed[b];
    if (!has_std && !fixed) {
      node.Fail("a prior mean without a std (prior.std." + std::string(b == kTimeOffsetKey ? kTimeOffsetName
                                                                                             : kBiasNames[b]) +
                " > 0): give the std, or list the bias in \"fixed\" to hold it at this value");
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
std::map<std::string, TargetMotion> ParseTargetMotion(const JsonNode& targets, bool problem) {
  std::map<std::string, TargetMotion> motion;
  if (targets.value().is_array()) {
    for (size_t i = 0; i < targets.Size(); ++i) {
      const JsonNode t = targets[i];
      t.RequireObject();
      if (problem) {
        t.OnlyKeys({"id", "enu_state", "accel_noise_mps2", "reference"});
      } else {
        t.OnlyKeys({"id", "accel_noise_mps2"});
      }
      const JsonNode id_node = t["id"];
      const std::string id = id_node.TargetId();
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
    if (!IsTargetId(it.key())) {
      t.Fail("target key must be a target id ([A-Za-z0-9_.:-]+) or \"default\", got " + Quoted(it.key()));
    }
    t.RequireObject();
    t.OnlyKeys({"accel_noise_mps2"});
    motion[it.key()] = TargetMotion{t["accel_noise_mps2"].Numbers<3>(true)};
  }
  return motion;
}

SwayAxis ParseSwayAxis(const JsonNode& node) {
  node.RequireObject();
  node.OnlyKeys({"mean_deg", "amplitude_deg", "period_s", "phase_deg"});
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
  p.initial_position =
      ParseGeodetic(node, {"enu_velocity_mps", "accel_noise_mps2", "stabilized", "sway"});
  p.enu_velocity_mps = node["enu_velocity_mps"].Numbers<3>();
  if (const auto a = node.Optional("accel_noise_mps2")) p.accel_noise_mps2 = a->Numbers<3>(true);
  if (const auto s = node.Optional("stabilized")) p.stabilized = s->Bool();
  if (const auto sway = node.Optional("sway")) {
    sway->RequireObject();
    sway->OnlyKeys({"heading", "pitch", "roll"});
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
  radar.sensor = ParseRadarSensor(r, /*problem=*/true);
  radar.platform = ParsePlatform(r["platform"]);
  const JsonNode bias = r["bias"];
  bias.RequireObject();
  for (auto it = bias.value().begin(); it != bias.value().end(); ++it) {
    const JsonNode node = bias.Member(it.key(), it.value());
    const int b = BiasKey(it.key());
    if (b < 0) UnknownBias(node, it.key());
    if (b == kTimeOffsetKey) {
      radar.time_offset_s = BiasValue(node, b);
    } else {
      radar.bias[b] = BiasFromFile(b, BiasValue(node, b));
    }
  }
  radar.scan_interval_s = problem_scan_interval_s;
  if (const auto v = r.Optional("scan_interval_s")) radar.scan_interval_s = v->Positive();
  if (const auto v = r.Optional("scan_phase_s")) radar.scan_phase_s = v->Number();
  if (const auto v = r.Optional("max_range_m")) radar.max_range_m = v->Positive();
  if (const auto change = r.Optional("bias_change")) {
    // SPEC §5.3: from true time at_s on, the named biases take new values.
    change->RequireObject();
    change->OnlyKeys({"at_s", "bias"});
    BiasStep step;
    step.at_s = (*change)["at_s"].Number();
    step.after = radar.bias;
    const JsonNode after = (*change)["bias"];
    after.RequireObject();
    if (after.value().empty()) after.FailGot("must name at least one bias");
    for (auto it = after.value().begin(); it != after.value().end(); ++it) {
      const JsonNode node = after.Member(it.key(), it.value());
      const int b = BiasKey(it.key());
      if (b < 0) UnknownBias(node, it.key());
      if (b == kTimeOffsetKey) {
        node.Fail("a step in the clock offset is not supported (only the seven biases of SPEC §2 may change)");
      }
      step.after[b] = BiasFromFile(b, BiasValue(node, b));
      step.changed[b] = true;
    }
    radar.bias_change = step;
  }
  return radar;
}

ProblemTarget ParseProblemTarget(const JsonNode& t) {
  t.RequireObject();
  t.OnlyKeys({"id", "enu_state", "accel_noise_mps2", "reference"});
  ProblemTarget target;
  target.id = t["id"].TargetId();
  target.enu_state = t["enu_state"].Numbers<6>();
  if (const auto a = t.Optional("accel_noise_mps2")) target.accel_noise_mps2 = a->Numbers<3>(true);
  if (const auto ref = t.Optional("reference")) {
    ref->RequireObject();
    ref->OnlyKeys({"interval_s", "sigma_horizontal_m", "sigma_vertical_m"});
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
      // A mean only where it means something (SPEC §5.2: with a std, or
      // for a fixed bias); a mean that cannot be written so is refused.
      for (int i = 0; i < kNumBiases; ++i) {
        const std::string name = kBiasNames[i];
        if (s.prior_std[i] || s.fixed[i]) {
          mean[name] = Finite(BiasToFile(i, s.prior_mean[i]), dest, at + ".prior.mean." + name);
        } else if (s.prior_mean[i] != 0.0) {
          throw InputError(InputErrorMessage(dest, 0, at + ".prior.mean." + name,
                                             "cannot write a prior mean without a std for a bias that is not fixed"));
        }
        if (s.prior_std[i]) std_dev[name] = Finite(BiasToFile(i, *s.prior_std[i]), dest, at + ".prior.std." + name);
      }
      if (time_offset_in_prior) {
        if (!s.time_offset_estimated || s.time_offset_prior_std_s) {
          mean[kTimeOffsetName] = Finite(s.time_offset_prior_mean_s, dest, at + ".prior.mean." + kTimeOffsetName);
        } else if (s.time_offset_prior_mean_s != 0.0) {
          throw InputError(InputErrorMessage(dest, 0, at + ".prior.mean." + kTimeOffsetName,
                                             "cannot write a prior mean without a std for a free clock offset"));
        }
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
      if (!IsTargetId(id)) {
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
  // A problem is a sensors file (SPEC §5.3): one with "scans" is read with
  // the problem's keys (and checked as a problem).
  const bool problem = root.Has("scans");
  if (problem) {
    (void)ProblemFromJson(j, source);
  } else {
    root.OnlyKeys({"radars", "targets"});
  }
  Sensors sensors;
  sensors.source = source;
  const JsonNode radars = NonEmptyArray(root, "radars");
  std::map<std::string, size_t> ids;
  for (size_t i = 0; i < radars.Size(); ++i) {
    sensors.radars.push_back(ParseRadarSensor(radars[i], problem));
    CheckUniqueId(radars[i]["id"], sensors.radars.back().id, i, &ids);
  }
  if (const auto targets = root.Optional("targets")) sensors.target_motion = ParseTargetMotion(*targets, problem);
  return sensors;
}

Problem ProblemFromJson(const json& j, const std::string& source) {
  const JsonNode root(j, source, "");
  root.RequireObject();
  root.OnlyKeys({"name", "scan_interval_s", "scans", "monte_carlo_runs", "seed", "fusion_center", "radars",
                 "targets"});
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
