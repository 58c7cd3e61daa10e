// radreg import (SPEC §7): simulate -> export -> import gives the run's
// plots back within the quantisations §7 lists, the same targets (ids
// mapped), the reference reports within their NACp/GVA bucket, and the same
// calibration within a small fraction of σ; the association of radars'
// own tracks under biases that defeat nearest-neighbour; the Mode 3/A
// split; every skip counted; bad input named; nothing half-written.
#include "recording/import.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <random>
#include <set>
#include <sstream>

#include "geodesy/geodesy.h"
#include "util/input_error.h"
#include "io/plot_log.h"
#include "io/reference_io.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "recording/asterix.h"
#include "recording/association.h"
#include "recording/nmea.h"
#include "recording/pcap.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace radreg {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::RunRadreg;
using testing::SourcePath;
using testing::TempDir;
using testing::ThrowsInputError;

const double kFoot = 0.3048;

double WrappedDiffDeg(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

void SimulateProblemInto(const Problem& p, int run, const std::string& dir) {
  WriteRunFolder(dir, Simulate(p, run, SimulationOptions{}));
}

void Export(const std::string& run, const std::string& out) {
  ExportOptions o;
  o.run_dir = run;
  o.radars = ParseRadarSources("R1=25/1,R2=25/2");
  o.out_dir = out;
  std::ostringstream summary;
  ExportRun(o, summary);
}

ImportOptions ImportOf(const std::string& exported, const std::string& out, std::set<std::string> unstabilised = {}) {
  ImportOptions o;
  o.captures = {exported + "/capture.pcap"};
  o.radars = ParseRadarSources("R1=25/1,R2=25/2");
  o.nav = ParseNavSources("R1=" + exported + "/R1.nmea,R2=" + exported + "/R2.nmea");
  o.unstabilised = unstabilised;
  o.out_dir = out;
  return o;
}

bool AnyUnstabilised(const PlotLog& log, int radar) {
  for (const Plot& p : log.plots)
    if (p.radar == radar && !p.attitude.stabilized) return true;
  return false;
}

// Key of a plot as the capture holds it: radar, 1/128-s stamp, ρ and θ codes.
struct Key {
  std::string radar;
  long long t, rho, theta;
  bool operator<(const Key& o) const { return std::tie(radar, t, rho, theta) < std::tie(o.radar, o.t, o.rho, o.theta); }
};
Key KeyOf(const PlotLog& log, const Plot& p) {
  return {log.radar_ids[static_cast<size_t>(p.radar)], std::llround(p.time_s * 128.0),
          std::llround(p.measured.range / 1852.0 * 256.0),
          std::llround(RadToDeg(p.measured.azimuth) / 360.0 * 65536.0) & 0xFFFF};
}

// Original plot index of every imported plot (by its capture key).
std::vector<size_t> MatchPlots(const PlotLog& original, const PlotLog& imported) {
  std::map<Key, size_t> index;
  for (size_t k = 0; k < original.plots.size(); ++k) {
    EXPECT_TRUE(index.emplace(KeyOf(original, original.plots[k]), k).second) << "two plots with one key";
  }
  std::vector<size_t> out;
  for (const Plot& p : imported.plots) {
    const auto it = index.find(KeyOf(imported, p));
    EXPECT_NE(it, index.end());
    out.push_back(it == index.end() ? 0 : it->second);
  }
  return out;
}

// Every original target is one imported target and the other way round.
// With `allow_split`, an original target may be several imported ones (a
// pair left unassociated) but never the other way round (a wrong merge).
void ExpectSameTargets(const PlotLog& original, const PlotLog& imported, const std::vector<size_t>& match,
                       bool allow_split = false) {
  std::map<int, int> to, from;
  for (size_t k = 0; k < imported.plots.size(); ++k) {
    const int a = original.plots[match[k]].target, b = imported.plots[k].target;
    if (!allow_split) {
      EXPECT_EQ(to.emplace(a, b).first->second, b) << "original " << original.target_ids[static_cast<size_t>(a)]
                                                   << " split: " << imported.target_ids[static_cast<size_t>(b)];
    }
    EXPECT_EQ(from.emplace(b, a).first->second, a) << "imported " << imported.target_ids[static_cast<size_t>(b)]
                                                   << " merges two targets";
  }
}

class ImportRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(ImportRoundTrip, PlotsTargetsReferenceAndCalibrationBack) {
  TempDir tmp;
  const std::string run = tmp.Sub("run"), exported = tmp.Sub("exported"), out = tmp.Sub("imported");
  const Problem problem = ReadProblem(SourcePath(std::string("problems/") + GetParam() + ".json"));
  SimulateProblemInto(problem, 0, run);
  Export(run, exported);
  const PlotLog original = ReadPlotLog(run + "/plots.csv");
  std::set<std::string> unstabilised;
  for (const char* radar : {"R1", "R2"})
    if (AnyUnstabilised(original, original.RadarIndex(radar))) unstabilised.insert(radar);
  std::ostringstream summary;
  RunImportRecording(ImportOf(exported, out, unstabilised), summary);
  const PlotLog imported = ReadPlotLog(out + "/plots.csv");
  const json report = json::parse(testing::ReadAll(out + "/import.json"));

  // Every plot back, nothing skipped, SIM counted.
  ASSERT_EQ(imported.plots.size(), original.plots.size());
  EXPECT_EQ(report["plots"].get<long>(), static_cast<long>(original.plots.size()));
  EXPECT_EQ(report["records"]["CAT048"].get<long>(), static_cast<long>(original.plots.size()));
  EXPECT_TRUE(report["skipped"].empty()) << report["skipped"].dump();
  EXPECT_EQ(report["counted"]["simulated"].get<long>(), static_cast<long>(original.plots.size()));
  const std::vector<size_t> match = MatchPlots(original, imported);
  const double r_eff = EffectiveEarthRadiusM(kDefaultEarthRadiusFactor);
  for (size_t k = 0; k < imported.plots.size(); ++k) {
    const Plot& q = imported.plots[k];
    const Plot& p = original.plots[match[k]];
    SCOPED_TRACE("imported plot " + std::to_string(k) + ", original line " + std::to_string(p.line));
    EXPECT_EQ(imported.radar_ids[static_cast<size_t>(q.radar)], original.radar_ids[static_cast<size_t>(p.radar)]);
    // Time 1/128 s, ρ 1/256 NM, θ 360/2^16 deg: half a step each.
    EXPECT_LE(std::fabs(q.time_s - p.time_s), 1.0 / 256.0 + 1e-9);
    EXPECT_LE(std::fabs(q.measured.range - p.measured.range), 1852.0 / 512.0 + 1e-9);
    EXPECT_LE(std::fabs(WrappedDiffDeg(RadToDeg(q.measured.azimuth), RadToDeg(p.measured.azimuth))),
              360.0 / 131072.0 + 1e-12);
    // Elevation from the 25-ft height: 12.5 ft over dh/de = r (R' + h_a) cos e / (R' + h), 1 % second order.
    const double h_a = q.radar_position.height_m;
    const double h = HeightFromElevation(q.measured.range, q.measured.elevation, h_a, kDefaultEarthRadiusFactor);
    const double dh_de = q.measured.range * (r_eff + h_a) * std::cos(p.measured.elevation) / (r_eff + h);
    EXPECT_LE(std::fabs(q.measured.elevation - p.measured.elevation), 1.01 * 12.5 * kFoot / dh_de + 1e-12);
    // Navigation: at whole-second stamps (synchronous problems) the NMEA
    // decimals (minutes 1e-6, heights 0.01 m, angles 0.01 deg); otherwise
    // also the ship's motion over the stamp's shift (|v| <= 20 m/s, 0.5
    // deg/s) and the resampling between 5-s records (a T^2 / 8 with
    // a <= 4 sigma_a = 0.4 m/s^2: 1.25 m).
    const bool whole = p.time_s == std::round(p.time_s);
    const double dt = std::fabs(q.time_s - p.time_s);
    const double pos_tol = whole ? 0.5e-6 / 60.0 * 111320.0 * 1.01 : 20.0 * dt + 1.25;
    const Eigen::Vector3d d = EcefFromGeodetic(q.radar_position) - EcefFromGeodetic(p.radar_position);
    EXPECT_LE(std::hypot(d[0], d[1], d[2]), std::sqrt(2.0) * pos_tol + 0.005 + 1e-6);
    EXPECT_EQ(q.attitude.stabilized, p.attitude.stabilized);
    if (!p.attitude.stabilized) {
      const double ang_tol = whole ? 0.005 + 1e-9 : 0.005 + 0.5 * dt + 0.05;
      EXPECT_LE(std::fabs(WrappedDiffDeg(RadToDeg(q.attitude.heading), RadToDeg(p.attitude.heading))), ang_tol);
      EXPECT_LE(std::fabs(RadToDeg(q.attitude.pitch - p.attitude.pitch)), ang_tol);
      EXPECT_LE(std::fabs(RadToDeg(q.attitude.roll - p.attitude.roll)), ang_tol);
    }
  }
  ExpectSameTargets(original, imported, match);

  // Reference: each report back within its quantisation, σ the bucket's
  // (EPU / 2.448 >= σ_h, VEPU / 1.96 >= σ_v: never optimistic).
  const bool has_reference = fs::exists(run + "/reference.csv");
  EXPECT_EQ(fs::exists(out + "/reference.csv"), has_reference);
  if (has_reference) {
    const ReferenceLog a = ReadReferenceLog(run + "/reference.csv");
    const ReferenceLog b = ReadReferenceLog(out + "/reference.csv");
    ASSERT_EQ(a.reports.size(), b.reports.size());
    EXPECT_EQ(report["reference_reports"].get<long>(), static_cast<long>(a.reports.size()));
    for (size_t k = 0; k < a.reports.size(); ++k) {
      EXPECT_EQ(b.reports[k].target, "S:000001");
      EXPECT_LE(std::fabs(b.reports[k].time_s - a.reports[k].time_s), 1.0 / 256.0 + 1e-9);
      EXPECT_LE(std::fabs(b.reports[k].position.lat_deg - a.reports[k].position.lat_deg), 90.0 / 1073741824.0 + 1e-12);
      EXPECT_LE(std::fabs(b.reports[k].position.lon_deg - a.reports[k].position.lon_deg), 90.0 / 1073741824.0 + 1e-12);
      EXPECT_LE(std::fabs(b.reports[k].position.height_m - a.reports[k].position.height_m), 3.125 * kFoot + 1e-9);
      EXPECT_GE(b.reports[k].sigma_horizontal_m, a.reports[k].sigma_horizontal_m);
      EXPECT_GE(b.reports[k].sigma_vertical_m, a.reports[k].sigma_vertical_m);
      EXPECT_EQ(b.reports[k].sigma_horizontal_m, 30.0 / 2.448);  // 10 m -> NACp 9
      EXPECT_EQ(b.reports[k].sigma_vertical_m, 45.0 / 1.96);     // 20 m -> GVA 2
    }
  }

  // Calibration of both logs with the problem's sensors (motion noise
  // under "default": the imported ids are known only after the import).
  // The quantisation adds independent errors of std step/sqrt(12) per plot:
  // ρ's 1852/256/sqrt(12) = 2.09 m is 0.042 σ_r (50 m), θ's 0.0016 deg is
  // 0.003 σ_θ; so the estimates differ by about 0.042 σ, and 0.25 σ is six
  // times that. (The reference σ of the bucket changes the weight of the
  // reference, a like-sized effect for chen2012_adsb.)
  Sensors sensors = problem.ToSensors();
  const TargetMotion motion = sensors.target_motion.begin()->second;
  sensors.target_motion.clear();
  sensors.target_motion["default"] = motion;
  WriteSensors(tmp.Sub("sensors.json"), sensors);
  const auto calibrate = [&](const std::string& dir, const std::string& name) {
    std::string args = "calibrate --plots " + dir + "/plots.csv --sensors " + tmp.Sub("sensors.json") +
                       " --report " + tmp.Sub(name);
    if (problem.HasSection6Features()) args += " --formulation trajectory";
    if (fs::exists(dir + "/reference.csv")) args += " --reference " + dir + "/reference.csv";
    const auto e = RunRadreg(args, tmp);
    EXPECT_EQ(e.code, 0) << e.err;
    return json::parse(testing::ReadAll(tmp.Sub(name)));
  };
  const json a = calibrate(run, "a.json"), b = calibrate(out, "b.json");
  int compared = 0;
  for (const auto& [name, e] : a["estimates"].items()) {
    if (!e["std"].is_number() || !b["estimates"][name]["std"].is_number()) continue;
    const double sigma = e["std"].get<double>();
    // A clock offset also moves with its radar's stamps, whose 1/128-s
    // rounding is systematic when its scans share a fraction of a second
    // (chen2012_async's R2 at 2 + 6k - 0.2 s: always 3.1 ms early).
    const bool clock = name.find("time_offset_s") != std::string::npos;
    EXPECT_LE(std::fabs(b["estimates"][name]["value"].get<double>() - e["value"].get<double>()),
              0.25 * sigma + (clock ? 1.0 / 256.0 : 0.0))
        << name;
    ++compared;
  }
  EXPECT_GT(compared, 0);
}

INSTANTIATE_TEST_SUITE_P(ShippedProblems, ImportRoundTrip,
                         ::testing::Values("chen2012", "chen2012_adsb", "chen2012_sway", "chen2012_async"));

// A sortie of many non-cooperative aircraft (track numbers only) in a
// dense box, radars with biases of 2 deg and 300 m of opposite signs (4 deg
// relative: 7 km at 100 km, more than the aircraft's spacing).
struct SceneBiases {
  double azimuth_deg = 2, elevation_deg = 0.5, range_m = 300, attitude_deg = 0;
};

Problem DenseScene(std::uint32_t seed, int aircraft, const SceneBiases& b = {}) {
  json p = json::parse(testing::ReadAll(SourcePath("problems/chen2012.json")));
  p["name"] = "dense";
  p["scans"] = 80;
  p["seed"] = seed;
  for (int r = 0; r < 2; ++r) {
    const double s = r == 0 ? 1.0 : -1.0;
    p["radars"][r]["noise"] = {{"range_m", 20}, {"azimuth_deg", 0.1}, {"elevation_deg", 0.1}};
    p["radars"][r]["bias"] = {{"range_m", b.range_m * s},           {"range_gain", 0},
                              {"azimuth_deg", b.azimuth_deg * s},   {"elevation_deg", b.elevation_deg * s},
                              {"yaw_deg", b.attitude_deg * s},      {"pitch_deg", b.attitude_deg * s},
                              {"roll_deg", b.attitude_deg * s}};
  }
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  json targets = json::array();
  for (int k = 0; k < aircraft; ++k) {
    const double x = 40000 + 50000 * u(rng), y = 40000 + 50000 * u(rng), z = 3000 + 7000 * u(rng);
    const double speed = 120 + 130 * u(rng), course = 2 * M_PI * u(rng);
    targets.push_back({{"id", "T" + std::to_string(k + 1)},
                       {"enu_state", {x, speed * std::sin(course), y, speed * std::cos(course), z, 0}},
                       {"accel_noise_mps2", {0.5, 0.5, 0.05}}});
  }
  p["targets"] = targets;
  return ProblemFromJson(p, "dense");
}

TEST(ImportAssociation, TracksUnderBiasesThatDefeatNearestNeighbour) {
  long pairs_total = 0;
  for (std::uint32_t seed : {11u, 12u, 13u}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    TempDir tmp;
    const std::string run = tmp.Sub("run"), exported = tmp.Sub("exported"), out = tmp.Sub("imported");
    SimulateProblemInto(DenseScene(seed, 30), 0, run);
    Export(run, exported);
    const PlotLog original = ReadPlotLog(run + "/plots.csv");
    const ImportedSortie sortie = ImportRecording(ImportOf(exported, out));
    const PlotLog& imported = sortie.plots;
    const std::vector<size_t> match = MatchPlots(original, imported);

    // Nearest neighbour (bias ignored) is wrong for some aircraft: the
    // scene is a test of the method.
    {
      int wrong = 0, checked = 0;
      std::map<long long, std::vector<std::pair<int, Eigen::Vector3d>>> r1, r2;
      const double zero[kNumBiases] = {0, 0, 0, 0, 0, 0, 0};
      for (const Plot& p : original.plots) {
        const Eigen::Vector3d x =
            EcefFromEnu(EcefFromGeodetic(p.radar_position), EcefFromEnuRotation(p.radar_position),
                        EnuFromMeasurementRotation(p.measured, zero, p.attitude));
        (p.radar == 0 ? r1 : r2)[std::llround(p.time_s * 1000)].emplace_back(p.target, x);
      }
      for (const auto& [t, list] : r2) {
        if (!r1.count(t)) continue;
        for (const auto& [target, x] : list) {
          int best = -1;
          double best_d = 1e300;
          for (const auto& [other, y] : r1.at(t)) {
            if ((x - y).norm() < best_d) {
              best_d = (x - y).norm();
              best = other;
            }
          }
          ++checked;
          wrong += best != target;
        }
      }
      EXPECT_GT(checked, 0);
      EXPECT_GT(wrong, checked / 20) << "nearest neighbour is wrong for " << wrong << " of " << checked << " plots";
      std::cout << "seed " << seed << ": nearest neighbour wrong for " << wrong << " of " << checked
                << " simultaneous R2 plots\n";
    }

    // The association: every aircraft one X target with both radars' tracks.
    ExpectSameTargets(original, imported, match);
    std::set<std::string> ids(imported.target_ids.begin(), imported.target_ids.end());
    EXPECT_EQ(ids.size(), 30u);
    for (const std::string& id : imported.target_ids) EXPECT_EQ(id[0], 'X') << id;
    const auto& targets = sortie.summary["targets"];
    ASSERT_EQ(targets.size(), 30u);
    for (size_t k = 0; k < targets.size(); ++k) {
      EXPECT_EQ(targets[k]["id"].get<std::string>(), "X" + std::to_string(k + 1));
      EXPECT_EQ(targets[k]["kind"].get<std::string>(), "associated");
      EXPECT_EQ(targets[k]["plots"].size(), 2u);
      EXPECT_GT(targets[k]["margin"].get<double>(), 0.0);
      ++pairs_total;
    }
    EXPECT_EQ(sortie.summary["counted"]["ambiguous_track_pairs"].get<long>(), 0);
  }
  EXPECT_EQ(pairs_total, 90);
}

// The bounds, opposite on the two radars: 3 deg azimuth, 2 deg
// elevation, 500 m range, 1 deg on each attitude angle; 10 runs of 30
// aircraft: >= 99 % of the cross-radar track pairs associated, none wrong
// (a pair not associated stays two single-radar targets).
TEST(ImportAssociation, TenRunsAtTheLargestBiases) {
  SceneBiases b;
  b.azimuth_deg = 3;
  b.elevation_deg = 2;
  b.range_m = 500;
  b.attitude_deg = 1;
  long right = 0, pairs = 0, ambiguous = 0;
  for (std::uint32_t seed = 100; seed < 110; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    TempDir tmp;
    const std::string run = tmp.Sub("run"), exported = tmp.Sub("exported");
    SimulateProblemInto(DenseScene(seed, 30, b), 0, run);
    Export(run, exported);
    const PlotLog original = ReadPlotLog(run + "/plots.csv");
    const ImportedSortie sortie = ImportRecording(ImportOf(exported, tmp.Sub("imported")));
    const std::vector<size_t> match = MatchPlots(original, sortie.plots);
    ExpectSameTargets(original, sortie.plots, match, /*allow_split=*/true);
    ambiguous += sortie.summary["counted"]["ambiguous_track_pairs"].get<long>();
    // A pair is right when both radars' plots of one aircraft carry one X id.
    std::map<int, std::set<std::string>> ids_of;  // original target -> imported ids
    for (size_t k = 0; k < match.size(); ++k) {
      ids_of[original.plots[match[k]].target].insert(
          sortie.plots.target_ids[static_cast<size_t>(sortie.plots.plots[k].target)]);
    }
    for (const auto& [target, ids] : ids_of) {
      ++pairs;
      right += ids.size() == 1 && ids.begin()->at(0) == 'X';
    }
  }
  std::cout << "cross-radar track pairs associated right: " << right << " of " << pairs << " (" << ambiguous
            << " left apart as ambiguous), none wrong\n";
  EXPECT_GE(right, 0.99 * static_cast<double>(pairs));
}

// The calibration from the associated plots of such a sortie: every bias
// the data determine, alone or with the prior (and R<i>.azimuth_minus_yaw_deg, which they determine
// on a stabilised platform) within 4 sigma of the truth.
TEST(ImportAssociation, CalibrationFromTheAssociatedPlotsFindsTheTruth) {
  SceneBiases b;
  b.azimuth_deg = 3;
  b.elevation_deg = 2;
  b.range_m = 500;
  b.attitude_deg = 1;
  TempDir tmp;
  const std::string run = tmp.Sub("run"), exported = tmp.Sub("exported"), out = tmp.Sub("imported");
  const Problem problem = DenseScene(100, 30, b);
  SimulateProblemInto(problem, 0, run);
  Export(run, exported);
  std::ostringstream summary;
  RunImportRecording(ImportOf(exported, out), summary);
  Sensors sensors = problem.ToSensors();
  const TargetMotion motion = sensors.target_motion.begin()->second;
  sensors.target_motion.clear();
  sensors.target_motion["default"] = motion;
  WriteSensors(tmp.Sub("sensors.json"), sensors);
  const auto e = RunRadreg("calibrate --plots " + out + "/plots.csv --sensors " + tmp.Sub("sensors.json") +
                               " --report " + tmp.Sub("report.json"),
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  const json report = json::parse(testing::ReadAll(tmp.Sub("report.json")));
  const json truth = json::parse(testing::ReadAll(run + "/truth.json"))["biases"];
  int checked = 0;
  for (const auto& [name, est] : report["estimates"].items()) {
    const std::string by = est["determined_by"].get<std::string>();
    if ((by != "data" && by != "data+prior") || !est["std"].is_number()) continue;
    EXPECT_LE(std::fabs(est["value"].get<double>() - truth[name].get<double>()), 4.0 * est["std"].get<double>())
        << name;
    std::cout << name << ": " << (est["value"].get<double>() - truth[name].get<double>()) / est["std"].get<double>()
              << " sigma from the truth\n";
    ++checked;
  }
  for (const char* radar : {"R1", "R2"}) {
    const json& d = report["derived"][std::string(radar) + ".azimuth_minus_yaw_deg"];
    ASSERT_TRUE(d["std"].is_number()) << radar;
    const double t = truth[std::string(radar) + ".azimuth_deg"].get<double>() - truth[std::string(radar) + ".yaw_deg"].get<double>();
    EXPECT_LE(std::fabs(d["value"].get<double>() - t), 4.0 * d["std"].get<double>()) << radar;
  }
  EXPECT_GE(checked, 4);
}

TEST(ImportAssociation, OneCodeWornByTwoAircraftIsSplitInOrderOfFirstPlot) {
  // Two aircraft far apart, both squawking 0452; a third with a Mode S address.
  json p = json::parse(testing::ReadAll(SourcePath("problems/chen2012.json")));
  p["scans"] = 40;
  p["targets"] = {{{"id", "A:0452"}, {"enu_state", {60000, -150, 50000, 0, 5000, 1}}, {"accel_noise_mps2", {1, 1, 0.1}}},
                  {{"id", "S:4CA2B1"}, {"enu_state", {20000, 100, 80000, 0, 8000, 0}}, {"accel_noise_mps2", {1, 1, 0.1}}}};
  const Problem problem = ProblemFromJson(p, "split");
  TempDir tmp;
  const std::string run = tmp.Sub("run"), exported = tmp.Sub("exported"), out = tmp.Sub("imported");
  SimulateProblemInto(problem, 0, run);
  // The Mode S aircraft's plots relabelled A:0452 in the plot log: two
  // aircraft 50 km apart wearing one code at once, on both radars.
  PlotLog log = ReadPlotLog(run + "/plots.csv");
  const int s = log.TargetIndex("S:4CA2B1");
  const int a = log.TargetIndex("A:0452");
  ASSERT_GE(s, 0);
  ASSERT_GE(a, 0);
  for (Plot& q : log.plots)
    if (q.target == s) q.target = a;
  log.target_ids.erase(log.target_ids.begin() + s);
  for (Plot& q : log.plots)
    if (q.target > s) --q.target;
  WritePlotLog(run + "/plots.csv", log);
  Export(run, exported);
  const ImportedSortie sortie = ImportRecording(ImportOf(exported, out));
  std::set<std::string> ids(sortie.plots.target_ids.begin(), sortie.plots.target_ids.end());
  EXPECT_EQ(ids, (std::set<std::string>{"A:0452", "A:0452.2"}));
  EXPECT_EQ(sortie.summary["counted"]["mode_3a_splits"].get<long>(), 1);
  // Each split target is one aircraft, the two different ones.
  const PlotLog original = ReadPlotLog(run + "/plots.csv");
  std::vector<size_t> match = MatchPlots(original, sortie.plots);
  // The aircraft of each plot: the unmodified simulation's target.
  const PlotLog unmodified = [&] {
    TempDir t2;
    SimulateProblemInto(problem, 0, t2.Sub("run"));
    return ReadPlotLog(t2.Sub("run") + "/plots.csv");
  }();
  ASSERT_EQ(unmodified.plots.size(), original.plots.size());
  std::map<std::string, std::set<std::string>> aircraft_of;
  for (size_t k = 0; k < sortie.plots.plots.size(); ++k) {
    const std::string& got = sortie.plots.target_ids[static_cast<size_t>(sortie.plots.plots[k].target)];
    const std::string& truth = unmodified.target_ids[static_cast<size_t>(unmodified.plots[match[k]].target)];
    aircraft_of[got].insert(truth);
  }
  EXPECT_EQ(aircraft_of["A:0452"].size(), 1u);
  EXPECT_EQ(aircraft_of["A:0452.2"].size(), 1u);
  EXPECT_NE(*aircraft_of["A:0452"].begin(), *aircraft_of["A:0452.2"].begin());
  // In order of first plot: A:0452 is the aircraft of the first imported plot.
  const std::string first_aircraft =
      unmodified.target_ids[static_cast<size_t>(unmodified.plots[match[0]].target)];
  EXPECT_EQ(*aircraft_of["A:0452"].begin(), first_aircraft);
}

// Two aircraft 4 km apart flying side by side, both squawking 0452, on
// both radars, each radar tracking them under two track numbers (as a
// radar's tracker does): closer than the 10 km split gate and than the
// radars' biases move their plots (chen2012: 2 deg of azimuth plus 1 deg of
// yaw and 2 deg of elevation on each: some 4 km at 70 km). They are two
// targets, each one aircraft with both radars' plots, and the split is
// counted in import.json; the two aircraft are never one target.
TEST(ImportAssociation, OneCodeWornByTwoAircraftAFewKilometresApartIsTwoTargets) {
  json p = json::parse(testing::ReadAll(SourcePath("problems/chen2012.json")));
  p["scans"] = 40;
  p["targets"] = {{{"id", "S:AAAAA1"}, {"enu_state", {60000, -150, 50000, 0, 5000, 0}}, {"accel_noise_mps2", {0.5, 0.5, 0.05}}},
                  {{"id", "S:AAAAA2"}, {"enu_state", {60000, -150, 54000, 0, 5300, 0}}, {"accel_noise_mps2", {0.5, 0.5, 0.05}}}};
  const Problem problem = ProblemFromJson(p, "close_pair");
  TempDir tmp;
  const std::string run = tmp.Sub("run"), exported = tmp.Sub("exported"), out = tmp.Sub("imported");
  SimulateProblemInto(problem, 0, run);
  Export(run, exported);
  // The capture with Mode 3/A 0452 instead of the addresses (the export
  // gave each aircraft its own track number on each radar).
  {
    const CaptureContents capture = ReadCapture(exported + "/capture.pcap");
    std::vector<UdpDatagram> rewritten;
    for (const UdpDatagram& d : capture.datagrams) {
      AsterixContents contents;
      DecodeAsterix(d.payload.data(), d.payload.size(), "test", &contents);
      ASSERT_TRUE(contents.cat021.empty());
      std::vector<std::vector<uint8_t>> records;
      for (Cat048Report r : contents.cat048) {
        ASSERT_TRUE(r.has_address && r.has_track);
        r.has_address = false;
        r.has_mode3a = true;
        r.mode3a = 00452;
        records.push_back(EncodeCat048Record(r));
      }
      UdpDatagram e = d;
      e.payload = AsterixBlock(48, records);
      rewritten.push_back(e);
    }
    WritePcap(exported + "/capture.pcap", rewritten);
  }
  const ImportedSortie sortie = ImportRecording(ImportOf(exported, out));
  const PlotLog original = ReadPlotLog(run + "/plots.csv");
  ASSERT_EQ(sortie.plots.plots.size(), original.plots.size());
  const std::vector<size_t> match = MatchPlots(original, sortie.plots);
  ExpectSameTargets(original, sortie.plots, match);  // one aircraft, one target, and the other way round
  EXPECT_EQ(sortie.plots.target_ids.size(), 2u);
  EXPECT_GE(sortie.summary["counted"]["mode_3a_splits"].get<long>(), 1);
  ASSERT_EQ(sortie.summary["targets"].size(), 2u);
  for (const auto& t : sortie.summary["targets"]) {
    EXPECT_EQ(t["plots"].size(), 2u) << t.dump();  // both radars' plots
    EXPECT_EQ(t["plots"]["R1"].get<long>(), 40) << t.dump();
    EXPECT_EQ(t["plots"]["R2"].get<long>(), 40) << t.dump();
  }
  std::cout << "two aircraft on one code 4 km apart: " << sortie.summary["targets"].dump() << ", counted "
            << sortie.summary["counted"].dump() << "\n";
}

// docs/recording.md "Bring your own recording": its sensors.json is
// docs/examples/sensors_two_ships.json, which the reader takes as the text
// explains, and the steps (import, then calibrate with and without the
// ADS-B reference) run on an exported sortie with it.
TEST(ImportReadme, BringYourOwnRecordingStepsRunWithTheHandWrittenSensorsFile) {
  const std::string readme = testing::ReadAll(SourcePath("docs/recording.md"));
  const size_t section = readme.find("## Bring your own recording");
  ASSERT_NE(section, std::string::npos);
  const size_t begin = readme.find("```json\n", section);
  ASSERT_NE(begin, std::string::npos);
  const size_t end = readme.find("```", begin + 8);
  ASSERT_NE(end, std::string::npos);
  const std::string fixture = SourcePath("docs/examples/sensors_two_ships.json");
  EXPECT_EQ(readme.substr(begin + 8, end - begin - 8), testing::ReadAll(fixture));

  const Sensors sensors = ReadSensors(fixture);
  ASSERT_EQ(sensors.radars.size(), 2u);
  const RadarSensor& r1 = sensors.radars[0];
  const RadarSensor& r2 = sensors.radars[1];
  EXPECT_EQ(r1.id, "R1");
  EXPECT_EQ(r2.id, "R2");
  EXPECT_EQ(r1.sigma_range_m, 50.0);
  EXPECT_NEAR(r1.sigma_azimuth_rad, DegToRad(0.5), 1e-15);
  EXPECT_TRUE(r1.has_prior && r2.has_prior);
  EXPECT_TRUE(r1.fixed[kRangeGain]);
  EXPECT_FALSE(r1.prior_std[kRangeGain].has_value());
  EXPECT_EQ(r2.prior_std[kRangeGain].value(), 0.02);
  EXPECT_FALSE(r2.fixed[kRangeGain]);
  EXPECT_NEAR(r2.prior_std[kAzimuth].value(), DegToRad(3.0), 1e-15);
  EXPECT_FALSE(r1.time_offset_estimated || r2.time_offset_estimated);
  ASSERT_EQ(sensors.target_motion.count("default"), 1u);
  EXPECT_EQ(sensors.target_motion.at("default").accel_noise_mps2[0], 1.0);

  TempDir tmp;
  const std::string run = tmp.Sub("run"), exported = tmp.Sub("exported"), out = tmp.Sub("imported");
  SimulateProblemInto(ReadProblem(SourcePath("problems/chen2012_adsb.json")), 0, run);
  Export(run, exported);
  const auto import = RunRadreg("import --asterix " + exported + "/capture.pcap --radar R1=25/1,R2=25/2 --nav R1=" +
                                    exported + "/R1.nmea,R2=" + exported + "/R2.nmea --out " + out,
                                tmp);
  ASSERT_EQ(import.code, 0) << import.err;
  for (const bool with_reference : {false, true}) {
    SCOPED_TRACE(with_reference ? "with the reference" : "plots only");
    const std::string report = tmp.Sub(with_reference ? "report_reference.json" : "report.json");
    const auto e = RunRadreg("calibrate --plots " + out + "/plots.csv" +
                                 (with_reference ? " --reference " + out + "/reference.csv" : std::string()) +
                                 " --sensors " + fixture + " --report " + report,
                             tmp);
    ASSERT_EQ(e.code, 0) << e.err;
    const json r = json::parse(testing::ReadAll(report));
    EXPECT_EQ(r["estimates"]["R1.range_gain"]["determined_by"].get<std::string>(), "fixed");
    EXPECT_EQ(r["estimates"]["R2.range_gain"]["determined_by"].get<std::string>(), "data");
    EXPECT_EQ(r["estimates"]["R1.range_m"]["determined_by"].get<std::string>(), "data");
  }
}

// A capture of hand-built records: every skip reason counted with its
// first message, the plots kept, nothing silent.
TEST(ImportCounts, EverySkipCountedAndNamed) {
  TempDir tmp;
  const std::string run = tmp.Sub("run"), exported = tmp.Sub("exported"), out = tmp.Sub("imported");
  SimulateProblemInto(ReadProblem(SourcePath("problems/chen2012.json")), 0, run);
  Export(run, exported);
  CaptureContents capture = ReadCapture(exported + "/capture.pcap");
  const size_t plots = 400;
  // Extra records in a datagram of their own at the first frame's time.
  Cat048Report base;
  base.has_source = true;
  base.sac = 25;
  base.sic = 1;
  base.has_time = true;
  base.time_of_day_128 = 10 * 128;
  base.has_descriptor = true;
  base.typ = 1;
  base.has_polar = true;
  base.rho_256 = 20000;
  base.theta_16 = 1000;
  base.has_height = true;
  base.height_25ft = 200;
  base.has_track = true;
  base.track = 77;
  std::vector<std::vector<uint8_t>> records;
  Cat048Report r = base;
  r.tst = true;
  records.push_back(EncodeCat048Record(r));  // test target
  r = base;
  r.sic = 9;
  records.push_back(EncodeCat048Record(r));  // unknown source
  r = base;
  r.has_height = false;
  records.push_back(EncodeCat048Record(r));  // 2-D plot
  r = base;
  r.has_track = false;
  records.push_back(EncodeCat048Record(r));  // no identity
  r = base;
  r.time_of_day_128 = 5000 * 128;
  records.push_back(EncodeCat048Record(r));  // outside the navigation
  Cat021Report adsb;
  adsb.has_source = adsb.has_address = adsb.has_time_position = adsb.has_position_hr = adsb.has_geometric_height = true;
  adsb.address = 0xABCDEF;
  adsb.time_position_128 = 10 * 128;
  adsb.lat_hr = 40 * (1 << 22);
  adsb.has_quality = adsb.has_nacp = adsb.has_gva = true;
  adsb.nacp = 9;
  adsb.gva = 2;
  UdpDatagram d = capture.datagrams.front();
  d.payload = AsterixBlock(48, records);
  const std::vector<uint8_t> cat21 = AsterixBlock(21, {EncodeCat021Record(adsb)});
  d.payload.insert(d.payload.end(), cat21.begin(), cat21.end());
  const std::vector<uint8_t> cat34 = {34, 0, 6, 0x80, 1, 2};
  d.payload.insert(d.payload.end(), cat34.begin(), cat34.end());
  capture.datagrams.push_back(d);
  WritePcap(tmp.Sub("more.pcap"), {d});
  ImportOptions o = ImportOf(exported, out);
  o.captures.push_back(tmp.Sub("more.pcap"));
  std::ostringstream summary;
  RunImportRecording(o, summary);
  const json j = json::parse(testing::ReadAll(out + "/import.json"));
  EXPECT_EQ(j["records"]["CAT048"].get<long>(), static_cast<long>(plots + 5));
  EXPECT_EQ(j["records"]["CAT021"].get<long>(), 1);
  EXPECT_EQ(j["records"]["CAT034_blocks"].get<long>(), 1);
  EXPECT_EQ(j["plots"].get<long>(), static_cast<long>(plots));
  const json& s = j["skipped"];
  EXPECT_EQ(s["cat048_test_target"].get<long>(), 1);
  EXPECT_EQ(s["cat048_unknown_source"].get<long>(), 1);
  EXPECT_EQ(s["cat048_no_height"].get<long>(), 1);
  EXPECT_EQ(s["cat048_no_identity"].get<long>(), 1);
  EXPECT_EQ(s["plot_outside_navigation"].get<long>(), 1);
  EXPECT_EQ(s["adsb_address_without_plots"].get<long>(), 1);
  EXPECT_EQ(s["category_not_read"].get<long>(), 1);
  EXPECT_THAT(j["skipped_first"]["cat048_unknown_source"].get<std::string>(),
              ::testing::HasSubstr("more.pcap: frame 1: byte "));
  EXPECT_THAT(j["skipped_first"]["cat048_unknown_source"].get<std::string>(),
              ::testing::HasSubstr("I048/010: SAC/SIC 25/9 is not in --radar"));
  EXPECT_FALSE(fs::exists(out + "/reference.csv"));  // no ADS-B report kept
  long total = 0;
  for (const auto& [reason, n] : s.items()) total += n.get<long>();
  EXPECT_EQ(total, 7);
  EXPECT_THAT(summary.str(), ::testing::HasSubstr("skipped 1 cat048_test_target"));
}

TEST(ImportErrors, BadInputNamedAndNothingWritten) {
  TempDir tmp;
  const std::string run = tmp.Sub("run"), exported = tmp.Sub("exported"), out = tmp.Sub("imported");
  SimulateProblemInto(ReadProblem(SourcePath("problems/chen2012.json")), 0, run);
  Export(run, exported);
  ImportOptions o = ImportOf(exported, out);
  o.nav = ParseNavSources("R1=" + exported + "/R1.nmea");
  EXPECT_TRUE(ThrowsInputError([&] { RunImportRecording(o, std::cout); }, {"--nav: radar R2 has no navigation file"}));
  o = ImportOf(exported, out);
  o.captures = {tmp.Sub("missing.pcap")};
  EXPECT_TRUE(ThrowsInputError([&] { RunImportRecording(o, std::cout); }, {"missing.pcap"}));
  testing::WriteText(tmp.Sub("bad.pcap"), "not a capture at all");
  o.captures = {tmp.Sub("bad.pcap")};
  EXPECT_TRUE(ThrowsInputError([&] { RunImportRecording(o, std::cout); }, {"bad.pcap"}));
  o = ImportOf(exported, out, {"R2"});  // R2 unstabilised, but its NMEA has no PASHR
  EXPECT_TRUE(ThrowsInputError([&] { RunImportRecording(o, std::cout); }, {"R2.nmea: no PASHR line"}));
  o = ImportOf(exported, out);
  o.radars = ParseRadarSources("R1=30/1,R2=30/2");  // no plot of these sources
  EXPECT_TRUE(ThrowsInputError([&] { RunImportRecording(o, std::cout); }, {"cat048_unknown_source"}));
  EXPECT_FALSE(fs::exists(out));
  EXPECT_THROW(ParseNavSources("R1=a,R1=b"), InputError);
  EXPECT_THROW(ParseNavSources("R1"), InputError);
}

TEST(ImportCli, CommandLineWritesTheFilesAndRefusesOutputsOverInputs) {
  TempDir tmp;
  const std::string run = tmp.Sub("run"), exported = tmp.Sub("exported"), out = tmp.Sub("imported");
  SimulateProblemInto(ReadProblem(SourcePath("problems/chen2012_adsb.json")), 0, run);
  Export(run, exported);
  const std::string base = "import --asterix " + exported + "/capture.pcap --radar R1=25/1,R2=25/2 --nav R1=" +
                           exported + "/R1.nmea,R2=" + exported + "/R2.nmea";
  const auto ok = RunRadreg(base + " --out " + out, tmp);
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_THAT(ok.out, ::testing::HasSubstr("CAT048"));
  for (const char* f : {"plots.csv", "reference.csv", "import.json"}) EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  // --out over an input: the folder holding the NMEA, with a plots.csv link to the capture.
  const std::string capture_before = testing::ReadAll(exported + "/capture.pcap");
  fs::create_symlink(exported + "/capture.pcap", tmp.Sub("link.csv"));
  const std::string linked = tmp.Sub("linked");
  fs::create_directories(linked);
  fs::create_symlink(exported + "/capture.pcap", linked + "/plots.csv");
  const auto over = RunRadreg(base + " --out " + linked, tmp);
  EXPECT_EQ(over.code, 2);
  EXPECT_THAT(over.err, ::testing::HasSubstr("--out DIR (plots.csv)"));
  EXPECT_EQ(testing::ReadAll(exported + "/capture.pcap"), capture_before);
  const auto no_nav = RunRadreg("import --asterix " + exported + "/capture.pcap --radar R1=25/1 --out " + out, tmp);
  EXPECT_EQ(no_nav.code, 2);
  EXPECT_THAT(no_nav.err, ::testing::HasSubstr("--nav is required"));
  const auto bad_sign = RunRadreg(base + " --pashr_roll_sign 2 --out " + out, tmp);
  EXPECT_EQ(bad_sign.code, 2);
}

}  // namespace
}  // namespace radreg
