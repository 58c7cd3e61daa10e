// A reproducible scenario (SPEC §5.3): a sensors file whose radars also
// carry their true biases and their platform, plus targets and timing.
// Internal units (m, rad, s).
#ifndef RADREG_DATA_PROBLEM_H_
#define RADREG_DATA_PROBLEM_H_

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "data/sensors.h"
#include "geodesy/geodesy.h"
#include "model/bias.h"

namespace radreg {

// angle(t) = mean + amplitude sin(2 pi t / period + phase)   (radians, s).
struct SwayAxis {
  double mean_rad = 0.0;
  double amplitude_rad = 0.0;
  double period_s = 1.0;
  double phase_rad = 0.0;
};

struct Platform {
  Geodetic initial_position;                       // the ship's own ENU origin
  std::array<double, 3> enu_velocity_mps{};        // initial velocity, own ENU
  std::array<double, 3> accel_noise_mps2{};        // white acceleration sigma
  bool stabilized = true;
  SwayAxis heading, pitch, roll;                   // used when !stabilized
};

struct ProblemRadar {
  RadarSensor sensor;  // id, noise, prior, fixed
  Platform platform;
  BiasVector bias{};   // the truth (internal units)
  // SPEC §6 (all optional in the file):
  double time_offset_s = 0.0;    // true clock offset Δt (bias.time_offset_s), s
  double scan_interval_s = 0.0;  // this radar's scan interval, s; ReadProblem puts the
                                 // problem's when the file has none (0 here: the problem's)
  double scan_phase_s = 0.0;     // true time of this radar's scan 0, s
  std::optional<double> max_range_m;  // no plot whose measured range exceeds it (m); empty: no limit
  // SPEC §5.3 `bias_change`: a step in the biases at a true time; empty: constant.
  std::optional<BiasStep> bias_change;
};

// A reference target's independent position reports (SPEC §6): every
// interval_s of true time, Gaussian errors in the local ENU frame at the
// target, sigma_horizontal_m on East and on North each, sigma_vertical_m
// on Up.
struct ReferenceSpec {
  double interval_s = 1.0;
  double sigma_horizontal_m = 0.0;
  double sigma_vertical_m = 0.0;
};

struct ProblemTarget {
  std::string id;
  std::array<double, 6> enu_state{};          // [x, vx, y, vy, z, vz] fusion-centre ENU
  std::array<double, 3> accel_noise_mps2{};   // white acceleration sigma
  std::optional<ReferenceSpec> reference;     // SPEC §6; empty: not a reference target
};

struct Problem {
  std::string source;  // file path, for messages
  std::string name;
  std::string description;
  double scan_interval_s = 0.0;
  int scans = 0;
  int monte_carlo_runs = 0;
  std::uint64_t seed = 0;
  Geodetic fusion_center;
  std::vector<ProblemRadar> radars;
  std::vector<ProblemTarget> targets;

  // True if the problem uses a feature of SPEC §6: a radar with a clock
  // offset, a scan interval other than the problem's, a scan phase or a
  // max_range_m, or a reference target. The simulator then writes the §6
  // forms of the truth files (every <radar>.time_offset_s in truth.json,
  // truth_targets.csv per plot with radar,true_time_s); otherwise the
  // synchronous forms of §5.5.
  bool HasSection6Features() const {
    for (const auto& r : radars) {
      if (r.time_offset_s != 0.0 || r.scan_phase_s != 0.0 || r.max_range_m) return true;
      if (r.scan_interval_s != 0.0 && r.scan_interval_s != scan_interval_s) return true;
    }
    for (const auto& t : targets) {
      if (t.reference) return true;
    }
    return false;
  }

  // The sensors file a calibrator is given for this problem (no truth).
  Sensors ToSensors() const {
    Sensors s;
    s.source = source;
    for (const auto& r : radars) s.radars.push_back(r.sensor);
    for (const auto& t : targets) s.target_motion[t.id] = TargetMotion{t.accel_noise_mps2};
    return s;
  }
};

}  // namespace radreg

#endif  // RADREG_DATA_PROBLEM_H_
