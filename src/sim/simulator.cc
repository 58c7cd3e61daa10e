#include "sim/simulator.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include <Eigen/Core>
#include <glog/logging.h>

#include "geodesy/geodesy.h"
#include "io/atomic_file.h"
#include "util/input_error.h"
#include "io/plot_log.h"
#include "io/reference_io.h"
#include "io/sensors_io.h"
#include "io/truth_io.h"
#include "model/angles.h"
#include "model/direction.h"
#include "model/measurement.h"
#include "sim/motion.h"
#include "sim/random.h"

namespace radreg {
namespace {

// Scans of a radar at true times phase + k·interval in [0, end_s), k >= 0.
double RadarScans(double phase_s, double interval_s, double end_s) {
  const double k_min = phase_s >= 0.0 ? 0.0 : std::ceil(-phase_s / interval_s);
  const double k_end = std::ceil((end_s - phase_s) / interval_s);  // first k at or after end_s
  return std::max(0.0, k_end - k_min);
}

// Refuses a problem that would make more than options.max_plots plots,
// track samples or reference reports, naming the key that makes them.
void CheckSize(const Problem& problem, const SimulationOptions& options, const std::string& file) {
  const double limit = options.max_plots;
  auto refuse = [&](const std::string& field, const std::string& what) {
    throw InputError(InputErrorMessage(file, 0, field,
                                       what + ", more than the limit of " + FormatDouble(limit) +
                                           " (radreg simulate --max_plots raises it)"));
  };
  // Every ship and target is tracked on the problem's grid of `scans` intervals.
  if (problem.scans > limit) refuse("scans", std::to_string(problem.scans) + " scans need as many track samples");
  const double end_s = problem.scans * problem.scan_interval_s;
  const double targets = static_cast<double>(problem.targets.size());
  double total = 0.0, largest = -1.0;
  size_t largest_radar = 0;
  for (size_t i = 0; i < problem.radars.size(); ++i) {
    const ProblemRadar& r = problem.radars[i];
    const double interval = r.scan_interval_s > 0.0 ? r.scan_interval_s : problem.scan_interval_s;
    const double plots = RadarScans(r.scan_phase_s, interval, end_s) * targets;
    total += plots;
    if (plots > largest) {
      largest = plots;
      largest_radar = i;
    }
    // A ship ahead of its clock is tracked for ceil(Δt / T) + 1 intervals more.
    const double samples = problem.scans + std::ceil(std::max(0.0, r.time_offset_s) / problem.scan_interval_s);
    if (samples > limit) {
      refuse("radars[" + std::to_string(i) + "].bias.time_offset_s",
             FormatDouble(r.time_offset_s) + " s with scan_interval_s " + FormatDouble(problem.scan_interval_s) +
                 " s needs " + FormatDouble(samples) + " track samples of its ship");
    }
  }
  if (total > limit) {
    const ProblemRadar& r = problem.radars[largest_radar];
    const bool own = r.scan_interval_s > 0.0;
    const std::string key = own ? "radars[" + std::to_string(largest_radar) + "].scan_interval_s"
                                : (problem.scan_interval_s * problem.scans > 0 ? "scan_interval_s" : "scans");
    refuse(key, FormatDouble(own ? r.scan_interval_s : problem.scan_interval_s) + " s over " + FormatDouble(end_s) +
                    " s (" + std::to_string(problem.scans) + " scans of scan_interval_s " +
                    FormatDouble(problem.scan_interval_s) + " s) and " + std::to_string(problem.targets.size()) +
                    " targets make " + FormatDouble(total) + " plots");
  }
  for (size_t j = 0; j < problem.targets.size(); ++j) {
    if (!problem.targets[j].reference) continue;
    const double reports = end_s / problem.targets[j].reference->interval_s;
    if (reports > limit) {
      refuse("targets[" + std::to_string(j) + "].reference.interval_s",
             FormatDouble(problem.targets[j].reference->interval_s) + " s over " + FormatDouble(end_s) +
                 " s makes " + FormatDouble(reports) + " reference reports");
    }
  }
}

void Validate(const Problem& problem, int run) {
  const std::string file = problem.source.empty() ? std::string("<problem>") : problem.source;
  auto fail = [&](const std::string& field, const std::string& what) {
    throw InputError(InputErrorMessage(file, 0, field, what));
  };
  if (problem.radars.empty()) fail("radars", "a problem needs at least one radar");
  if (problem.targets.empty()) fail("targets", "a problem needs at least one target");
  if (problem.scans < 1) fail("scans", "must be >= 1, got " + std::to_string(problem.scans));
  if (!(problem.scan_interval_s > 0.0)) {
    fail("scan_interval_s", "must be > 0, got " + FormatDouble(problem.scan_interval_s));
  }
  if (run < 0) fail("", "run must be >= 0, got " + std::to_string(run));
  // SPEC §6 fields (ReadProblem checks them too; a problem built in code may not be).
  for (size_t i = 0; i < problem.radars.size(); ++i) {
    const ProblemRadar& r = problem.radars[i];
    const std::string at = "radars[" + std::to_string(i) + "]";
    if (!std::isfinite(r.time_offset_s)) {
      fail(at + ".bias.time_offset_s", "must be finite, got " + FormatDouble(r.time_offset_s));
    }
    if (!(r.scan_interval_s >= 0.0) || !std::isfinite(r.scan_interval_s)) {
      fail(at + ".scan_interval_s", "must be > 0, got " + FormatDouble(r.scan_interval_s));
    }
    if (!std::isfinite(r.scan_phase_s)) {
      fail(at + ".scan_phase_s", "must be finite, got " + FormatDouble(r.scan_phase_s));
    }
    if (r.bias_change && !std::isfinite(r.bias_change->at_s)) {
      fail(at + ".bias_change.at_s", "must be finite, got " + FormatDouble(r.bias_change->at_s));
    }
    if (r.max_range_m && !(*r.max_range_m > 0.0)) {
      fail(at + ".max_range_m", "must be > 0, got " + FormatDouble(*r.max_range_m));
    }
  }
  for (size_t j = 0; j < problem.targets.size(); ++j) {
    if (!problem.targets[j].reference) continue;
    const ReferenceSpec& ref = *problem.targets[j].reference;
    const std::string at = "targets[" + std::to_string(j) + "].reference.";
    if (!(ref.interval_s > 0.0)) fail(at + "interval_s", "must be > 0, got " + FormatDouble(ref.interval_s));
    // reference.csv carries the sigmas as weights: a calibrator divides by them.
    if (!(ref.sigma_horizontal_m > 0.0)) {
      fail(at + "sigma_horizontal_m", "must be > 0 to simulate, got " + FormatDouble(ref.sigma_horizontal_m));
    }
    if (!(ref.sigma_vertical_m > 0.0)) {
      fail(at + "sigma_vertical_m", "must be > 0 to simulate, got " + FormatDouble(ref.sigma_vertical_m));
    }
  }
  for (size_t i = 0; i < problem.radars.size(); ++i) {
    const Platform& p = problem.radars[i].platform;
    if (p.stabilized) continue;
    const std::pair<const char*, const SwayAxis*> axes[] = {
        {"heading", &p.heading}, {"pitch", &p.pitch}, {"roll", &p.roll}};
    for (const auto& [name, axis] : axes) {
      if (!(axis->period_s > 0.0)) {
        fail("radars[" + std::to_string(i) + "].platform.sway." + name + ".period_s",
             "must be > 0, got " + FormatDouble(axis->period_s));
      }
    }
  }
}

std::string JoinPath(const std::string& dir, const std::string& file) {
  if (dir.empty() || dir.back() == '/') return dir + file;
  return dir + "/" + file;
}

// The ship's position (own initial ENU, m) at time t_s: its track, and
// before t = 0 (a stamp t + Δt of an early scan with Δt < 0) the initial
// state moving at the initial velocity.
Eigen::Vector3d ShipPositionAt(const WhiteAccelerationTrack& track, double t_s) {
  if (t_s >= 0.0) return track.PositionAt(t_s);
  return track.PositionAt(0.0) + t_s * track.VelocityAt(0.0);
}

// A simulated plot before the plots are put in order.
struct PendingPlot {
  Plot plot;
  double true_time_s;
  Eigen::Vector3d target_ecef;  // the target at true_time_s
};

}  // namespace

std::vector<WhiteAccelerationTrack> TargetTracks(const Problem& problem, int run,
                                                 const SimulationOptions& options) {
  const std::uint64_t run_seed = RunSeed(problem.seed, run);
  std::vector<WhiteAccelerationTrack> tracks;
  for (size_t j = 0; j < problem.targets.size(); ++j) {
    GaussianGenerator process(
        StreamSeed(run_seed, NoisePurpose::kTargetMotion, static_cast<int>(j)));
    tracks.push_back(TargetTrack(problem.targets[j], problem.scan_interval_s, problem.scans,
                                 options.process_noise ? &process : nullptr));
  }
  return tracks;
}

SimulatedRun Simulate(const Problem& problem, int run, const SimulationOptions& options) {
  Validate(problem, run);
  CheckSize(problem, options, problem.source.empty() ? std::string("<problem>") : problem.source);
  const bool section6 = problem.HasSection6Features();
  const std::uint64_t run_seed = RunSeed(problem.seed, run);
  const double interval_s = problem.scan_interval_s;
  const int scans = problem.scans;
  const double end_s = scans * interval_s;  // scans happen at true times t < end_s
  const size_t num_radars = problem.radars.size();
  const size_t num_targets = problem.targets.size();

  // Tracks: one process-noise stream per ship and per target. The white
  // acceleration's grid is the problem's scan interval (SPEC §5.3) for all.
  // A ship whose clock is ahead (Δt > 0) is logged up to Δt after end_s: its
  // track gets whole intervals more, drawn after (so not changing) the
  // first `scans` intervals' accelerations.
  std::vector<WhiteAccelerationTrack> ship_tracks;
  std::vector<LocalEnuFrame> ship_frames;
  std::vector<GaussianGenerator> measurement_noise;
  for (size_t i = 0; i < num_radars; ++i) {
    const ProblemRadar& radar = problem.radars[i];
    const int extra = radar.time_offset_s > 0.0
                          ? static_cast<int>(std::ceil(radar.time_offset_s / interval_s)) + 1
                          : 0;
    GaussianGenerator process(
        StreamSeed(run_seed, NoisePurpose::kPlatformMotion, static_cast<int>(i)));
    ship_tracks.push_back(PlatformTrack(radar.platform, interval_s, scans + extra,
                                        options.process_noise ? &process : nullptr));
    ship_frames.emplace_back(radar.platform.initial_position);
    measurement_noise.emplace_back(
        StreamSeed(run_seed, NoisePurpose::kMeasurement, static_cast<int>(i)));
  }
  const std::vector<WhiteAccelerationTrack> target_tracks = TargetTracks(problem, run, options);
  const LocalEnuFrame fusion_frame(problem.fusion_center);
  const auto target_ecef_at = [&](size_t j, double t) {
    return Eigen::Vector3d(fusion_frame.EcefFromEnu(target_tracks[j].PositionAt(t)));
  };

  SimulatedRun out;
  out.sensors = problem.ToSensors();
  out.truth.problem = problem.name;
  out.truth.run = run;
  out.truth.seed = run_seed;
  for (const ProblemRadar& r : problem.radars) {
    out.plots.radar_ids.push_back(r.sensor.id);
    out.truth.radar_ids.push_back(r.sensor.id);
    out.truth.biases.push_back(r.bias);
    if (section6) out.truth.time_offsets_s.push_back(r.time_offset_s);
  }
  for (const ProblemRadar& r : problem.radars) {
    if (!r.bias_change) continue;
    out.truth.bias_changes.clear();
    for (const ProblemRadar& q : problem.radars) out.truth.bias_changes.push_back(q.bias_change);
    break;
  }
  for (const ProblemTarget& t : problem.targets) out.plots.target_ids.push_back(t.id);
  out.dropped_beyond_max_range.assign(num_radars, 0);

  // Radar by radar, scan by scan, target by target: the draws of each
  // radar's noise stream come in that order.
  std::vector<PendingPlot> pending;
  for (size_t i = 0; i < num_radars; ++i) {
    const ProblemRadar& radar = problem.radars[i];
    const double radar_interval_s = radar.scan_interval_s > 0.0 ? radar.scan_interval_s : interval_s;
    const double offset_s = radar.time_offset_s;
    for (long k = 0;; ++k) {
      const double t = radar.scan_phase_s + k * radar_interval_s;  // true time
      if (t >= end_s) break;
      if (t < 0.0) continue;
      const double stamp = t + offset_s;
      // The pose the radar measures from (true time t), from the geodetic
      // position exactly as a calibrator reading the log computes it.
      const Geodetic position = ship_frames[i].GeodeticFromEnu(ShipPositionAt(ship_tracks[i], t));
      const Eigen::Vector3d radar_ecef = EcefFromGeodetic(position);
      const Eigen::Matrix3d ecef_from_enu = EcefFromEnuRotation(position);
      const ReportedAttitude attitude = ReportedAttitudeAt(radar.platform, t);
      // What the log carries: the INS record at the stamp (SPEC §6).
      const Geodetic logged_position =
          offset_s == 0.0 ? position
                          : ship_frames[i].GeodeticFromEnu(ShipPositionAt(ship_tracks[i], stamp));
      const ReportedAttitude logged_attitude =
          offset_s == 0.0 ? attitude : ReportedAttitudeAt(radar.platform, stamp);
      for (size_t j = 0; j < num_targets; ++j) {
        const Eigen::Vector3d target_ecef = target_ecef_at(j, t);
        const Vec3<double> x_enu = EnuFromEcef(radar_ecef, ecef_from_enu, Vec3<double>(target_ecef));
        const BiasVector& bias = radar.bias_change ? radar.bias_change->At(t, radar.bias) : radar.bias;
        Polar<double> m = MeasureFromEnu(x_enu, bias.data(), attitude);
        if (options.measurement_noise) {
          GaussianGenerator& g = measurement_noise[i];
          m.range += radar.sensor.sigma_range_m * g.Gaussian();
          m.azimuth += radar.sensor.sigma_azimuth_rad * g.Gaussian();
          m.elevation += radar.sensor.sigma_elevation_rad * g.Gaussian();
        }
        // Noise is drawn for every scheduled plot, kept or not, so that the
        // range limit changes no other plot.
        if (radar.max_range_m && m.range > *radar.max_range_m) {
          ++out.dropped_beyond_max_range[i];
          continue;
        }
        // A radar reports a direction: past the zenith (or nadir) the same
        // line of sight with the elevation in [-90°, 90°] (SPEC §3).
        FoldDirection(&m.azimuth, &m.elevation);
        m.azimuth = WrapTwoPi(m.azimuth);
        PendingPlot p;
        p.plot.time_s = stamp;
        p.plot.radar = static_cast<int>(i);
        p.plot.target = static_cast<int>(j);
        p.plot.measured = m;
        p.plot.radar_position = logged_position;
        p.plot.attitude = logged_attitude;
        p.true_time_s = t;
        p.target_ecef = target_ecef;
        pending.push_back(p);
      }
    }
  }
  // Plot order: stamp, then radar (problem order), then target (problem
  // order). For synchronous problems that is scan, radar, target.
  std::stable_sort(pending.begin(), pending.end(), [](const PendingPlot& a, const PendingPlot& b) {
    if (a.plot.time_s != b.plot.time_s) return a.plot.time_s < b.plot.time_s;
    if (a.plot.radar != b.plot.radar) return a.plot.radar < b.plot.radar;
    return a.plot.target < b.plot.target;
  });
  out.plots.plots.reserve(pending.size());
  for (const PendingPlot& p : pending) out.plots.plots.push_back(p.plot);

  for (size_t i = 0; i < num_radars; ++i) {
    const ProblemRadar& radar = problem.radars[i];
    long kept = 0;
    for (const PendingPlot& p : pending) kept += p.plot.radar == static_cast<int>(i);
    if (radar.max_range_m) {
      // Per run: VLOG, as a Monte Carlo simulates many (radreg simulate logs it).
      VLOG(1) << radar.sensor.id << ": " << out.dropped_beyond_max_range[i] << " of "
              << kept + out.dropped_beyond_max_range[i] << " plots beyond max_range_m "
              << FormatDouble(*radar.max_range_m) << " m dropped";
    }
    if (kept == 0) {
      LOG(WARNING) << radar.sensor.id << ": no plot (no scan in [0, " << end_s
                   << ") s, or all beyond max_range_m)";
    }
  }

  if (section6) {
    // One row per plot (SPEC §6): the stamp, the target at the true time.
    out.truth_targets.reserve(pending.size());
    for (const PendingPlot& p : pending) {
      out.truth_targets.push_back(TruthTarget{p.plot.time_s, problem.targets[p.plot.target].id,
                                              p.target_ecef, problem.radars[p.plot.radar].sensor.id,
                                              p.true_time_s});
    }
  } else {
    // Every target at every scan time (SPEC §5.5).
    out.truth_targets.reserve(static_cast<size_t>(scans) * num_targets);
    for (int k = 0; k < scans; ++k) {
      const double t = k * interval_s;
      for (size_t j = 0; j < num_targets; ++j) {
        out.truth_targets.push_back(TruthTarget{t, problem.targets[j].id, target_ecef_at(j, t), "", t});
      }
    }
  }

  // Reference reports (SPEC §6): every interval_s of true time from 0, the
  // true position plus (East, North, Up) errors drawn in that order from
  // the target's own stream, in the local ENU frame at the target.
  std::vector<std::pair<size_t, ReferenceReport>> reports;  // (target index, report)
  for (size_t j = 0; j < num_targets; ++j) {
    if (!problem.targets[j].reference) continue;
    const ReferenceSpec& ref = *problem.targets[j].reference;
    GaussianGenerator noise(StreamSeed(run_seed, NoisePurpose::kReference, static_cast<int>(j)));
    for (long m = 0;; ++m) {
      const double t = m * ref.interval_s;
      if (t >= end_s) break;
      const Eigen::Vector3d x_ecef = target_ecef_at(j, t);
      Eigen::Vector3d error_enu = Eigen::Vector3d::Zero();
      if (options.measurement_noise) {
        error_enu.x() = ref.sigma_horizontal_m * noise.Gaussian();
        error_enu.y() = ref.sigma_horizontal_m * noise.Gaussian();
        error_enu.z() = ref.sigma_vertical_m * noise.Gaussian();
      }
      ReferenceReport r;
      r.time_s = t;
      r.target = problem.targets[j].id;
      r.position = GeodeticFromEcef(x_ecef + EcefFromEnuRotation(GeodeticFromEcef(x_ecef)) * error_enu);
      r.sigma_horizontal_m = ref.sigma_horizontal_m;
      r.sigma_vertical_m = ref.sigma_vertical_m;
      reports.emplace_back(j, r);
    }
  }
  // By time, then target (problem order).
  std::stable_sort(reports.begin(), reports.end(), [](const auto& a, const auto& b) {
    if (a.second.time_s != b.second.time_s) return a.second.time_s < b.second.time_s;
    return a.first < b.first;
  });
  for (const auto& [j, r] : reports) out.reference.reports.push_back(r);
  return out;
}

void WriteRunFolder(const std::string& dir, const SimulatedRun& run) {
  EnsureDirectory(dir);
  WritePlotLog(JoinPath(dir, "plots.csv"), run.plots);
  WriteSensors(JoinPath(dir, "sensors.json"), run.sensors);
  WriteTruth(JoinPath(dir, "truth.json"), run.truth);
  WriteTruthTargets(JoinPath(dir, "truth_targets.csv"), run.truth_targets);
  if (!run.reference.reports.empty()) WriteReferenceLog(JoinPath(dir, "reference.csv"), run.reference);
}

}  // namespace radreg
