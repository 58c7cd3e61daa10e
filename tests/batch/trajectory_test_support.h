// A test-side simulator of SPEC §6 for the trajectory formulation's tests:
// radars with scan intervals and phases of their own and clock offsets, on
// the ships and targets of a problem (sim/motion.h, the same random streams
// as the simulator). Radar i's scan k happens at true time
// t = phase_i + k interval_i (0 <= t < scans T); the plot is stamped
// t + Δt_i, measured from the pose at t, and the log carries the INS record
// (position, attitude) at true time = the stamp.
#ifndef RADREG_TESTS_BATCH_TRAJECTORY_TEST_SUPPORT_H_
#define RADREG_TESTS_BATCH_TRAJECTORY_TEST_SUPPORT_H_

#include <algorithm>
#include <string>
#include <vector>

#include "batch/trajectory_options.h"
#include "data/plot.h"
#include "data/problem.h"
#include "data/sensors.h"
#include "geodesy/geodesy.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "model/direction.h"
#include "model/measurement.h"
#include "sim/motion.h"
#include "sim/random.h"

namespace radreg::testing {

struct AsyncSpec {
  std::vector<double> interval_s, phase_s, time_offset_s;  // per radar
};

struct AsyncRun {
  PlotLog plots;
  std::vector<WhiteAccelerationTrack> targets;  // fusion-centre ENU
  Geodetic fusion_center;
  double end_s = 0.0;
};

inline Problem LoadTestProblem(const std::string& name) {
  return ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/" + name);
}

inline AsyncRun SimulateAsync(const Problem& p, const AsyncSpec& a, bool measurement_noise,
                              bool process_noise, int run = 0) {
  AsyncRun out;
  const std::uint64_t seed = RunSeed(p.seed, run);
  const double T = p.scan_interval_s;
  const int intervals = p.scans + 2;  // stamps may run past the last scan
  out.end_s = p.scans * T;
  out.fusion_center = p.fusion_center;
  const LocalEnuFrame fusion(p.fusion_center);
  std::vector<WhiteAccelerationTrack> ships;
  std::vector<LocalEnuFrame> frames;
  for (size_t i = 0; i < p.radars.size(); ++i) {
    GaussianGenerator g(StreamSeed(seed, NoisePurpose::kPlatformMotion, static_cast<int>(i)));
    ships.push_back(PlatformTrack(p.radars[i].platform, T, intervals, process_noise ? &g : nullptr));
    frames.emplace_back(p.radars[i].platform.initial_position);
    out.plots.radar_ids.push_back(p.radars[i].sensor.id);
  }
  for (size_t j = 0; j < p.targets.size(); ++j) {
    GaussianGenerator g(StreamSeed(seed, NoisePurpose::kTargetMotion, static_cast<int>(j)));
    out.targets.push_back(TargetTrack(p.targets[j], T, intervals, process_noise ? &g : nullptr));
    out.plots.target_ids.push_back(p.targets[j].id);
  }
  for (size_t i = 0; i < p.radars.size(); ++i) {
    const ProblemRadar& radar = p.radars[i];
    GaussianGenerator noise(StreamSeed(seed, NoisePurpose::kMeasurement, static_cast<int>(i)));
    for (int k = 0;; ++k) {
      const double t = a.phase_s[i] + k * a.interval_s[i];
      if (t >= out.end_s) break;
      const double stamp = t + a.time_offset_s[i];
      if (stamp < 0.0) continue;
      const Geodetic at_t = frames[i].GeodeticFromEnu(ships[i].PositionAt(t));
      const Geodetic at_stamp = frames[i].GeodeticFromEnu(ships[i].PositionAt(stamp));
      const Eigen::Vector3d radar_ecef = EcefFromGeodetic(at_t);
      const Eigen::Matrix3d ecef_from_enu = EcefFromEnuRotation(at_t);
      const ReportedAttitude att = ReportedAttitudeAt(radar.platform, t);
      for (size_t j = 0; j < p.targets.size(); ++j) {
        const Eigen::Vector3d target = fusion.EcefFromEnu(out.targets[j].PositionAt(t));
        const Vec3<double> x = EnuFromEcef(radar_ecef, ecef_from_enu, Vec3<double>(target));
        Polar<double> m = MeasureFromEnu(x, radar.bias.data(), att);
        if (measurement_noise) {
          m.range += radar.sensor.sigma_range_m * noise.Gaussian();
          m.azimuth += radar.sensor.sigma_azimuth_rad * noise.Gaussian();
          m.elevation += radar.sensor.sigma_elevation_rad * noise.Gaussian();
        }
        FoldDirection(&m.azimuth, &m.elevation);  // as the simulator (SPEC §3)
        m.azimuth = WrapTwoPi(m.azimuth);
        Plot plot;
        plot.time_s = stamp;
        plot.radar = static_cast<int>(i);
        plot.target = static_cast<int>(j);
        plot.measured = m;
        plot.radar_position = at_stamp;
        plot.attitude = ReportedAttitudeAt(radar.platform, stamp);
        out.plots.plots.push_back(plot);
      }
    }
  }
  std::stable_sort(out.plots.plots.begin(), out.plots.plots.end(),
                   [](const Plot& x, const Plot& y) { return x.time_s < y.time_s; });
  return out;
}

// Reference reports of target j every interval_s of true time, with
// independent errors (σh East and North, σv Up) when noise is given.
inline std::vector<ReferencePoint> ReferenceReports(const AsyncRun& run, int target, double interval_s,
                                                    double sigma_h, double sigma_v,
                                                    GaussianGenerator* noise) {
  const LocalEnuFrame fusion(run.fusion_center);
  std::vector<ReferencePoint> out;
  for (double t = 0.0; t < run.end_s; t += interval_s) {
    ReferencePoint r;
    r.target = target;
    r.time_s = t;
    const Eigen::Vector3d truth = fusion.EcefFromEnu(run.targets[target].PositionAt(t));
    r.ecef_from_enu = EcefFromEnuRotation(GeodeticFromEcef(truth));
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    if (noise) e = Eigen::Vector3d(sigma_h * noise->Gaussian(), sigma_h * noise->Gaussian(), sigma_v * noise->Gaussian());
    r.ecef = truth + r.ecef_from_enu * e;
    r.ecef_from_enu = EcefFromEnuRotation(GeodeticFromEcef(r.ecef));
    r.sigma_horizontal_m = sigma_h;
    r.sigma_vertical_m = sigma_v;
    out.push_back(r);
  }
  return out;
}

}  // namespace radreg::testing

#endif  // RADREG_TESTS_BATCH_TRAJECTORY_TEST_SUPPORT_H_
