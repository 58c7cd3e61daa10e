// Tests of sim/simulator and `radreg simulate`: the shape of a simulated run,
// its reproducibility, the independence of its noise streams, and that its
// plots are the measurement model of the truth plus N(0, sigma^2) noise.
#include "sim/simulator.h"

#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "support/test_support.h"

#include "cli/simulate.h"
#include "geodesy/geodesy.h"
#include "util/input_error.h"
#include "io/plot_log.h"
#include "io/reference_io.h"
#include "io/sensors_io.h"
#include "io/truth_io.h"
#include "model/angles.h"
#include "model/measurement.h"
#include "sim/motion.h"
#include "sim/random.h"

namespace radreg {
namespace {

namespace fs = std::filesystem;
using ::radreg::testing::Exit;
using ::radreg::testing::ReadBytes;
using ::radreg::testing::RunRadreg;
using ::radreg::testing::TempDir;
using ::radreg::testing::ThrowsInputError;

const std::string kChen2012 = std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json";
const std::string kChen2012Sway = std::string(RADREG_SOURCE_DIR) + "/problems/chen2012_sway.json";
const std::string kAsync = std::string(RADREG_SOURCE_DIR) + "/problems/chen2012_async.json";
const std::string kAdsb = std::string(RADREG_SOURCE_DIR) + "/problems/chen2012_adsb.json";
const char* const kRunFiles[] = {"plots.csv", "sensors.json", "truth.json", "truth_targets.csv"};

// A fresh temporary directory, removed at the end of the test.
// Byte equality of two files, reported by name and first differing offset
// (not by dumping both files).
void ExpectSameBytes(const std::string& a_path, const std::string& b_path,
                     const std::string& note = "") {
  const std::string a = ReadBytes(a_path), b = ReadBytes(b_path);
  EXPECT_FALSE(a.empty()) << a_path << " is empty or missing";
  if (a == b) return;
  size_t i = 0;
  while (i < a.size() && i < b.size() && a[i] == b[i]) ++i;
  ADD_FAILURE() << a_path << " and " << b_path << " differ (sizes " << a.size() << ", "
                << b.size() << ", first difference at byte " << i << ")" << note;
}

// Measured minus the model's prediction from the truth, per plot: range (m),
// azimuth wrapped to (-pi, pi], elevation (rad). The prediction is
// recomputed independently of the simulator's bookkeeping: true biases from
// the truth, the target from the truth targets (ECEF) at the plot's time,
// the radar's ECEF position and ENU rotation from the plot's own geodetic
// position, then MeasureFromEnu with the plot's reported attitude.
struct PlotError {
  int radar;
  double d[3];
};

std::vector<PlotError> ModelErrors(const PlotLog& log, const Truth& truth,
                                   const std::vector<TruthTarget>& truth_targets) {
  std::map<std::pair<double, std::string>, Eigen::Vector3d> target_at;
  for (const TruthTarget& t : truth_targets) target_at[{t.time_s, t.target}] = t.x_ecef;
  std::vector<PlotError> errors;
  for (const Plot& p : log.plots) {
    const auto it = target_at.find({p.time_s, log.target_ids[p.target]});
    EXPECT_NE(it, target_at.end()) << "no truth for a plot at " << p.time_s;
    if (it == target_at.end()) continue;
    const int r = truth.RadarIndex(log.radar_ids[p.radar]);
    EXPECT_GE(r, 0);
    if (r < 0) continue;
    const Vec3<double> x_enu = EnuFromEcef(EcefFromGeodetic(p.radar_position),
                                           EcefFromEnuRotation(p.radar_position),
                                           Vec3<double>(it->second));
    const Polar<double> predicted = MeasureFromEnu(x_enu, truth.biases[r].data(), p.attitude);
    errors.push_back({p.radar,
                      {p.measured.range - predicted.range,
                       WrapPi(p.measured.azimuth - predicted.azimuth),
                       p.measured.elevation - predicted.elevation}});
  }
  return errors;
}

// Noise-free: every plot is the model's prediction, to 1e-9 relative
// (range, ~1e5 m: rounding of the geodesy ~1e-9 m) and 1e-9 rad (angles;
// also covers the degree round trip of a file, ~1e-16 rad).
void ExpectNoiseFree(const PlotLog& log, const Truth& truth,
                     const std::vector<TruthTarget>& truth_targets) {
  const std::vector<PlotError> errors = ModelErrors(log, truth, truth_targets);
  ASSERT_EQ(errors.size(), log.plots.size());
  for (size_t i = 0; i < errors.size(); ++i) {
    const double range = log.plots[i].measured.range;
    ASSERT_LE(std::abs(errors[i].d[0]), 1e-9 * range) << "plot " << i;
    ASSERT_LE(std::abs(errors[i].d[1]), 1e-9) << "plot " << i;
    ASSERT_LE(std::abs(errors[i].d[2]), 1e-9) << "plot " << i;
  }
}

// Normalised residuals (error / sigma) per radar and coordinate: mean 0
// within 5/sqrt(N) (standard error 1/sqrt(N)) and variance 1 within
// 5 sqrt(2/N) (the sample variance of N standard normals has standard
// deviation sqrt(2/(N-1)) ~ sqrt(2/N)).
void ExpectStandardNormalResiduals(const Problem& problem, const SimulatedRun& run) {
  const std::vector<PlotError> errors = ModelErrors(run.plots, run.truth, run.truth_targets);
  ASSERT_EQ(errors.size(), run.plots.plots.size());
  for (size_t r = 0; r < problem.radars.size(); ++r) {
    const RadarSensor& s = problem.radars[r].sensor;
    const double sigma[3] = {s.sigma_range_m, s.sigma_azimuth_rad, s.sigma_elevation_rad};
    for (int c = 0; c < 3; ++c) {
      double n = 0.0, sum = 0.0, sum_sq = 0.0;
      for (const PlotError& e : errors) {
        if (e.radar != static_cast<int>(r)) continue;
        const double z = e.d[c] / sigma[c];
        n += 1.0;
        sum += z;
        sum_sq += z * z;
      }
      ASSERT_GT(n, 0.0);
      const double mean = sum / n, var = sum_sq / n - mean * mean;
      EXPECT_NEAR(mean, 0.0, 5.0 / std::sqrt(n)) << s.id << " coordinate " << c;
      EXPECT_NEAR(var, 1.0, 5.0 * std::sqrt(2.0 / n)) << s.id << " coordinate " << c;
    }
  }
}

SimulationOptions Noise(bool measurement, bool process) {
  SimulationOptions o;
  o.measurement_noise = measurement;
  o.process_noise = process;
  return o;
}

TEST(Simulator, Chen2012HasFourHundredPlotsInScanRadarTargetOrder) {
  const Problem problem = ReadProblem(kChen2012);
  const SimulatedRun run = Simulate(problem, 0, SimulationOptions());
  ASSERT_EQ(run.plots.plots.size(), 400u);  // 200 scans x 2 radars x 1 target
  ASSERT_EQ(run.truth_targets.size(), 200u);
  EXPECT_EQ(run.plots.radar_ids, (std::vector<std::string>{"R1", "R2"}));
  EXPECT_EQ(run.plots.target_ids, std::vector<std::string>{"T1"});
  for (int k = 0; k < 200; ++k) {
    for (int i = 0; i < 2; ++i) {
      const Plot& p = run.plots.plots[2 * k + i];
      EXPECT_EQ(p.time_s, 5.0 * k);
      EXPECT_EQ(p.radar, i);
      EXPECT_EQ(p.target, 0);
      EXPECT_TRUE(p.attitude.stabilized);
      EXPECT_GE(p.measured.azimuth, 0.0);
      EXPECT_LT(p.measured.azimuth, 2.0 * kPi);
    }
    EXPECT_EQ(run.truth_targets[k].time_s, 5.0 * k);
    EXPECT_EQ(run.truth_targets[k].target, "T1");
  }
  // Truth and sensors.
  EXPECT_EQ(run.truth.problem, "chen2012");
  EXPECT_EQ(run.truth.run, 0);
  EXPECT_EQ(run.truth.radar_ids, (std::vector<std::string>{"R1", "R2"}));
  for (int i = 0; i < 2; ++i) EXPECT_EQ(run.truth.biases[i], problem.radars[i].bias);
  ASSERT_EQ(run.sensors.radars.size(), 2u);
  EXPECT_EQ(run.sensors.radars[1].id, "R2");
  // Scan 0: the radars are at their ships' initial positions and the target
  // at its initial state in the fusion-centre frame, which is R1's initial
  // position (SPEC §4). 1e-9 deg ~ 0.1 mm; 1e-6 m: the geodetic round trip.
  for (int i = 0; i < 2; ++i) {
    const Geodetic& g = run.plots.plots[i].radar_position;
    const Geodetic& g0 = problem.radars[i].platform.initial_position;
    EXPECT_NEAR(g.lat_deg, g0.lat_deg, 1e-9);
    EXPECT_NEAR(g.lon_deg, g0.lon_deg, 1e-9);
    EXPECT_NEAR(g.height_m, g0.height_m, 1e-6);
  }
  const LocalEnuFrame fc(problem.fusion_center);
  EXPECT_LT((fc.EnuFromEcef(run.truth_targets[0].x_ecef) - Eigen::Vector3d(60000, 50000, 5000))
                .norm(),
            1e-6);
}

TEST(Simulator, RunFolderIsComplete) {
  TempDir tmp;
  const Problem problem = ReadProblem(kChen2012);
  const SimulatedRun run = Simulate(problem, 0, SimulationOptions());
  const std::string dir = tmp.Sub("nested/run0");  // parents created too
  WriteRunFolder(dir, run);
  for (const char* f : kRunFiles) EXPECT_TRUE(fs::is_regular_file(dir + "/" + f)) << f;
  const PlotLog log = ReadPlotLog(dir + "/plots.csv");
  EXPECT_EQ(log.plots.size(), 400u);
  const Truth truth = ReadTruth(dir + "/truth.json");
  EXPECT_EQ(truth.problem, "chen2012");
  EXPECT_EQ(truth.seed, run.truth.seed);
  EXPECT_EQ(ReadTruthTargets(dir + "/truth_targets.csv").size(), 200u);
  const Sensors sensors = ReadSensors(dir + "/sensors.json");
  ASSERT_EQ(sensors.radars.size(), 2u);
  EXPECT_EQ(sensors.radars[0].sigma_range_m, 50.0);
  EXPECT_TRUE(sensors.radars[0].prior_std[kRange].has_value());
}

TEST(Simulator, SameRunGivesTheSameBytes) {
  TempDir tmp;
  const Problem problem = ReadProblem(kChen2012);
  WriteRunFolder(tmp.Sub("a"), Simulate(problem, 3, SimulationOptions()));
  WriteRunFolder(tmp.Sub("b"), Simulate(problem, 3, SimulationOptions()));
  for (const char* f : kRunFiles) ExpectSameBytes(tmp.Sub("a/") + f, tmp.Sub("b/") + f);
}

TEST(Simulator, DifferentRunsDiffer) {
  TempDir tmp;
  const Problem problem = ReadProblem(kChen2012);
  const SimulatedRun r0 = Simulate(problem, 0, SimulationOptions());
  const SimulatedRun r1 = Simulate(problem, 1, SimulationOptions());
  EXPECT_NE(r0.truth.seed, r1.truth.seed);
  WriteRunFolder(tmp.Sub("r0"), r0);
  WriteRunFolder(tmp.Sub("r1"), r1);
  EXPECT_TRUE(ReadBytes(tmp.Sub("r0/plots.csv")) != ReadBytes(tmp.Sub("r1/plots.csv")));
  EXPECT_TRUE(ReadBytes(tmp.Sub("r0/truth_targets.csv")) !=
              ReadBytes(tmp.Sub("r1/truth_targets.csv")));
  for (size_t i = 0; i < r0.plots.plots.size(); ++i) {
    ASSERT_NE(r0.plots.plots[i].measured.range, r1.plots.plots[i].measured.range) << i;
  }
  // A run depends on the problem's seed, not on how many runs it asks for.
  Problem more_runs = problem;
  more_runs.monte_carlo_runs = 7;
  EXPECT_EQ(Simulate(more_runs, 1, SimulationOptions()).plots.plots[5].measured.range,
            r1.plots.plots[5].measured.range);
  Problem other_seed = problem;
  other_seed.seed = problem.seed + 1;
  EXPECT_NE(Simulate(other_seed, 1, SimulationOptions()).plots.plots[5].measured.range,
            r1.plots.plots[5].measured.range);
}

TEST(Simulator, MeasurementNoiseOffKeepsTheTrajectories) {
  const Problem problem = ReadProblem(kChen2012);
  const SimulatedRun noisy = Simulate(problem, 2, Noise(true, true));
  const SimulatedRun exact = Simulate(problem, 2, Noise(false, true));
  ASSERT_EQ(noisy.plots.plots.size(), exact.plots.plots.size());
  for (size_t i = 0; i < noisy.truth_targets.size(); ++i) {
    EXPECT_EQ(noisy.truth_targets[i].x_ecef, exact.truth_targets[i].x_ecef) << i;
  }
  int differ = 0;
  for (size_t i = 0; i < noisy.plots.plots.size(); ++i) {
    const Plot& a = noisy.plots.plots[i];
    const Plot& b = exact.plots.plots[i];
    EXPECT_EQ(a.radar_position.lat_deg, b.radar_position.lat_deg) << i;
    EXPECT_EQ(a.radar_position.lon_deg, b.radar_position.lon_deg) << i;
    EXPECT_EQ(a.radar_position.height_m, b.radar_position.height_m) << i;
    differ += a.measured.range != b.measured.range;
  }
  EXPECT_EQ(differ, 400);
  // ... and the ships did move with process noise: not exactly 10 m/s NE.
  const SimulatedRun straight = Simulate(problem, 2, Noise(false, false));
  EXPECT_NE(straight.plots.plots.back().radar_position.lat_deg,
            exact.plots.plots.back().radar_position.lat_deg);
}

TEST(Simulator, ProcessNoiseOffKeepsTheMeasurementNoise) {
  // Separate streams: the noise samples (measured minus the model) are the
  // same whether the trajectories are noisy or straight. Tolerance: the
  // samples are recovered as (prediction + noise) - prediction, rounded at
  // ulp(1e5 m) ~ 1.5e-11 m and ulp(2 pi) ~ 9e-16 rad; 1e-9 leaves room,
  // while two independent samples differ by ~sigma (50 m, 0.009 rad).
  const Problem problem = ReadProblem(kChen2012);
  const SimulatedRun a = Simulate(problem, 4, Noise(true, true));
  const SimulatedRun b = Simulate(problem, 4, Noise(true, false));
  EXPECT_NE(a.truth_targets.back().x_ecef, b.truth_targets.back().x_ecef);
  const std::vector<PlotError> ea = ModelErrors(a.plots, a.truth, a.truth_targets);
  const std::vector<PlotError> eb = ModelErrors(b.plots, b.truth, b.truth_targets);
  ASSERT_EQ(ea.size(), eb.size());
  for (size_t i = 0; i < ea.size(); ++i) {
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(ea[i].d[c], eb[i].d[c], 1e-9) << i << " " << c;
  }
  // Without process noise the target flies exactly at constant velocity in
  // the fusion-centre frame (1e-6 m: the ECEF round trip of ~1e5 m).
  const LocalEnuFrame fc(problem.fusion_center);
  for (const TruthTarget& t : b.truth_targets) {
    const Eigen::Vector3d expected(60000 - 150 * t.time_s, 50000, 5000 + t.time_s);
    EXPECT_LT((fc.EnuFromEcef(t.x_ecef) - expected).norm(), 1e-6) << t.time_s;
  }
}

TEST(Simulator, NoiseFreePlotsAreTheModelOfTheTruthInTheFiles) {
  // Read back from the run folder, as a calibrator would: files only.
  TempDir tmp;
  const Problem problem = ReadProblem(kChen2012);
  WriteRunFolder(tmp.Sub("run"), Simulate(problem, 0, Noise(false, true)));
  ExpectNoiseFree(ReadPlotLog(tmp.Sub("run/plots.csv")), ReadTruth(tmp.Sub("run/truth.json")),
                  ReadTruthTargets(tmp.Sub("run/truth_targets.csv")));
}

TEST(Simulator, LongRunResidualsAreStandardNormal) {
  Problem problem = ReadProblem(kChen2012);
  problem.scans = 20000;  // N = 20000 plots per radar
  const SimulatedRun run = Simulate(problem, 0, SimulationOptions());
  ASSERT_EQ(run.plots.plots.size(), 40000u);
  ExpectStandardNormalResiduals(problem, run);
}

TEST(Simulator, SwayPlotsCarryTheReportedAttitude) {
  const Problem problem = ReadProblem(kChen2012Sway);
  const SimulatedRun run = Simulate(problem, 0, SimulationOptions());
  ASSERT_EQ(run.plots.plots.size(), 400u);
  for (const Plot& p : run.plots.plots) {
    const Platform& platform = problem.radars[p.radar].platform;
    ASSERT_FALSE(p.attitude.stabilized);
    const double arg = 2.0 * kPi * p.time_s / platform.pitch.period_s + platform.pitch.phase_rad;
    EXPECT_NEAR(p.attitude.pitch, platform.pitch.mean_rad + platform.pitch.amplitude_rad * std::sin(arg),
                1e-15);
  }
  // The log carries the INS attitude, so the written file has the columns.
  TempDir tmp;
  WriteRunFolder(tmp.Sub("run"), run);
  const PlotLog log = ReadPlotLog(tmp.Sub("run/plots.csv"));
  ASSERT_EQ(log.plots.size(), 400u);
  EXPECT_FALSE(log.plots[7].attitude.stabilized);
  EXPECT_NEAR(log.plots[7].attitude.roll, run.plots.plots[7].attitude.roll, 1e-15);
}

TEST(Simulator, SwayNoiseFreePlotsAreTheModelOfTheTruthInTheFiles) {
  TempDir tmp;
  const Problem problem = ReadProblem(kChen2012Sway);
  WriteRunFolder(tmp.Sub("run"), Simulate(problem, 0, Noise(false, true)));
  ExpectNoiseFree(ReadPlotLog(tmp.Sub("run/plots.csv")), ReadTruth(tmp.Sub("run/truth.json")),
                  ReadTruthTargets(tmp.Sub("run/truth_targets.csv")));
}

TEST(Simulator, SwayLongRunResidualsAreStandardNormal) {
  Problem problem = ReadProblem(kChen2012Sway);
  problem.scans = 20000;
  const SimulatedRun run = Simulate(problem, 1, SimulationOptions());
  ExpectStandardNormalResiduals(problem, run);
}

TEST(Simulator, SwayChangesTheMeasurements) {
  // The sway must reach the measurement: the same run of the stabilised and
  // the swaying problem differ by degrees in azimuth/elevation, far beyond
  // the noise-free tolerance.
  const SimulatedRun still = Simulate(ReadProblem(kChen2012), 0, Noise(false, false));
  const SimulatedRun sway = Simulate(ReadProblem(kChen2012Sway), 0, Noise(false, false));
  double largest = 0.0;
  for (size_t i = 0; i < still.plots.plots.size(); ++i) {
    largest = std::max(largest, std::abs(WrapPi(still.plots.plots[i].measured.azimuth -
                                                sway.plots.plots[i].measured.azimuth)));
  }
  EXPECT_GT(largest, DegToRad(40.0));  // heading mean 45 deg
}

TEST(Simulator, RejectsAProblemWithoutRadarsOrTargets) {
  const Problem problem = ReadProblem(kChen2012);
  Problem no_radars = problem;
  no_radars.radars.clear();
  EXPECT_THROW(Simulate(no_radars, 0, SimulationOptions()), InputError);
  Problem no_targets = problem;
  no_targets.targets.clear();
  try {
    Simulate(no_targets, 0, SimulationOptions());
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("targets"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("chen2012.json"), std::string::npos) << e.what();
  }
  EXPECT_THROW(Simulate(problem, -1, SimulationOptions()), InputError);
}

TEST(Simulator, CommittedSampleIsCurrent) {
  // data/chen2012_run0 is `radreg simulate --problem problems/chen2012.json
  // --run 0 --out data/chen2012_run0`. If this fails after a deliberate
  // change of the simulator or the writers, regenerate it with that command.
  TempDir tmp;
  WriteRunFolder(tmp.Sub("run"), Simulate(ReadProblem(kChen2012), 0, SimulationOptions()));
  const std::string committed = std::string(RADREG_SOURCE_DIR) + "/data/chen2012_run0/";
  for (const char* f : kRunFiles) {
    ExpectSameBytes(committed + f, tmp.Sub("run/") + f,
                    ": the committed sample is stale; regenerate it with radreg simulate");
  }
}

// ---- SPEC §6: asynchronous radars, clock offsets, max_range_m, reference ----

// The problem's true time span: scans happen at 0 <= t < scans * interval.
double EndTime(const Problem& p) { return p.scans * p.scan_interval_s; }

// Radar i's scan true times, from SPEC §6 directly.
std::vector<double> ExpectedScanTimes(const Problem& p, size_t i) {
  const ProblemRadar& r = p.radars[i];
  std::vector<double> t;
  for (int k = 0; r.scan_phase_s + k * r.scan_interval_s < EndTime(p); ++k) {
    if (r.scan_phase_s + k * r.scan_interval_s >= 0.0) t.push_back(r.scan_phase_s + k * r.scan_interval_s);
  }
  return t;
}

// Ship i's track as the simulator draws it (sim/random.h seeding, the
// problem's interval as the acceleration grid), long enough for stamps
// after the end.
WhiteAccelerationTrack ShipTrack(const Problem& p, size_t i, int run) {
  GaussianGenerator g(StreamSeed(RunSeed(p.seed, run), NoisePurpose::kPlatformMotion, static_cast<int>(i)));
  return PlatformTrack(p.radars[i].platform, p.scan_interval_s, p.scans + 10, &g);
}

// A §6 problem with every plot kept: chen2012_async without max_range_m.
Problem AsyncUnlimited() {
  Problem p = ReadProblem(kAsync);
  for (ProblemRadar& r : p.radars) r.max_range_m.reset();
  return p;
}

TEST(SimulatorSection6, AsyncProblemsHaveTheStatedFeatures) {
  const Problem p = ReadProblem(kAsync);
  EXPECT_TRUE(p.HasSection6Features());
  EXPECT_FALSE(ReadProblem(kChen2012).HasSection6Features());
  EXPECT_FALSE(ReadProblem(kChen2012Sway).HasSection6Features());
  ASSERT_EQ(p.radars.size(), 2u);
  EXPECT_EQ(p.radars[0].scan_interval_s, 4.8);
  EXPECT_EQ(p.radars[1].scan_interval_s, 6.0);
  EXPECT_NE(p.radars[0].scan_phase_s, p.radars[1].scan_phase_s);
  EXPECT_EQ(p.radars[0].time_offset_s, 0.3);
  EXPECT_EQ(p.radars[1].time_offset_s, -0.2);
  EXPECT_EQ(p.targets.size(), 4u);
  for (const ProblemRadar& r : p.radars) {
    EXPECT_TRUE(r.max_range_m.has_value());
    EXPECT_TRUE(r.sensor.time_offset_estimated);  // the sensors part frees the offset
    ASSERT_TRUE(r.sensor.time_offset_prior_std_s.has_value());
    EXPECT_EQ(*r.sensor.time_offset_prior_std_s, 1.0);
  }
  const Problem adsb = ReadProblem(kAdsb);
  ASSERT_TRUE(adsb.targets[0].reference.has_value());
  EXPECT_EQ(adsb.targets[0].reference->interval_s, 1.0);
  EXPECT_EQ(adsb.targets[0].reference->sigma_horizontal_m, 10.0);
  EXPECT_EQ(adsb.targets[0].reference->sigma_vertical_m, 20.0);
}

TEST(SimulatorSection6, ScanTimesStampsAndOrder) {
  const Problem p = AsyncUnlimited();
  const SimulatedRun run = Simulate(p, 0, SimulationOptions());
  // Per radar: every scan at phase + k interval in [0, end), every target at each.
  ASSERT_EQ(run.truth_targets.size(), run.plots.plots.size());  // one row per plot
  size_t expected_plots = 0;
  for (size_t i = 0; i < p.radars.size(); ++i) {
    const std::vector<double> expected = ExpectedScanTimes(p, i);
    ASSERT_FALSE(expected.empty());
    EXPECT_EQ(expected.front(), p.radars[i].scan_phase_s);
    EXPECT_LT(expected.back(), EndTime(p));
    EXPECT_GE(expected.back() + p.radars[i].scan_interval_s, EndTime(p));
    expected_plots += expected.size() * p.targets.size();
    std::map<double, int> seen;  // true time -> plots
    for (size_t n = 0; n < run.plots.plots.size(); ++n) {
      const Plot& plot = run.plots.plots[n];
      const TruthTarget& tt = run.truth_targets[n];
      if (plot.radar != static_cast<int>(i)) continue;
      EXPECT_EQ(tt.radar, p.radars[i].sensor.id);
      EXPECT_EQ(tt.target, run.plots.target_ids[plot.target]);
      EXPECT_EQ(tt.time_s, plot.time_s);
      // The stamp is the true time plus the radar's clock offset.
      EXPECT_EQ(plot.time_s, tt.true_time_s + p.radars[i].time_offset_s) << n;
      ++seen[tt.true_time_s];
    }
    ASSERT_EQ(seen.size(), expected.size()) << p.radars[i].sensor.id;
    size_t k = 0;
    for (const auto& [t, count] : seen) {
      EXPECT_EQ(t, expected[k++]);
      EXPECT_EQ(count, static_cast<int>(p.targets.size())) << t;
    }
  }
  EXPECT_EQ(run.plots.plots.size(), expected_plots);
  // Order: stamp, then radar, then target.
  for (size_t n = 1; n < run.plots.plots.size(); ++n) {
    const Plot& a = run.plots.plots[n - 1];
    const Plot& b = run.plots.plots[n];
    EXPECT_TRUE(std::tie(a.time_s, a.radar, a.target) < std::tie(b.time_s, b.radar, b.target)) << n;
  }
  // Truth: every radar's clock offset.
  EXPECT_EQ(run.truth.time_offsets_s, (std::vector<double>{0.3, -0.2}));
}

TEST(SimulatorSection6, ThePhaseSkipsScansBeforeZeroAndTheEndIsExclusive) {
  Problem p = AsyncUnlimited();
  p.scans = 10;                        // true times [0, 50) s
  p.radars[0].scan_phase_s = -3.0;     // scans at -3 (skipped), 1.8, 6.6, ..., 49.8
  p.radars[1].scan_interval_s = 12.5;  // 2, 14.5, 27, 39.5 (52 is past the end)
  const SimulatedRun run = Simulate(p, 1, Noise(false, true));
  std::set<double> t0, t1;
  for (size_t n = 0; n < run.plots.plots.size(); ++n) {
    (run.plots.plots[n].radar == 0 ? t0 : t1).insert(run.truth_targets[n].true_time_s);
  }
  EXPECT_EQ(t0.size(), 11u);
  EXPECT_EQ(*t0.begin(), -3.0 + 4.8);
  EXPECT_EQ(*t0.rbegin(), -3.0 + 11 * 4.8);
  EXPECT_EQ(t1, (std::set<double>{2.0, 14.5, 27.0, 39.5}));
}

// Noise-free §6 plots: the measurement is MeasureFromEnu from the radar's
// pose at the TRUE time (its ship's track at true_time_s, attitude at that
// time) to the target at the true time (truth_targets), while the logged
// position (and INS attitude) is the ship at the STAMP.
void ExpectSection6NoiseFree(const Problem& p, int run_index, const SimulatedRun& run) {
  ASSERT_EQ(run.truth_targets.size(), run.plots.plots.size());
  std::vector<WhiteAccelerationTrack> tracks;
  for (size_t i = 0; i < p.radars.size(); ++i) tracks.push_back(ShipTrack(p, i, run_index));
  const auto ship_at = [&](size_t i, double t) {
    const LocalEnuFrame frame(p.radars[i].platform.initial_position);
    const Eigen::Vector3d enu =
        t >= 0.0 ? tracks[i].PositionAt(t) : Eigen::Vector3d(tracks[i].PositionAt(0) + t * tracks[i].VelocityAt(0));
    return frame.GeodeticFromEnu(enu);
  };
  for (size_t n = 0; n < run.plots.plots.size(); ++n) {
    const Plot& plot = run.plots.plots[n];
    const TruthTarget& tt = run.truth_targets[n];
    const size_t i = static_cast<size_t>(plot.radar);
    const Platform& platform = p.radars[i].platform;
    // Logged: the INS record at the stamp (1e-9 deg ~ 0.1 mm; 1e-6 m).
    const Geodetic at_stamp = ship_at(i, plot.time_s);
    ASSERT_NEAR(plot.radar_position.lat_deg, at_stamp.lat_deg, 1e-9) << n;
    ASSERT_NEAR(plot.radar_position.lon_deg, at_stamp.lon_deg, 1e-9) << n;
    ASSERT_NEAR(plot.radar_position.height_m, at_stamp.height_m, 1e-6) << n;
    const ReportedAttitude logged = ReportedAttitudeAt(platform, plot.time_s);
    ASSERT_EQ(plot.attitude.stabilized, logged.stabilized);
    ASSERT_NEAR(plot.attitude.heading, logged.heading, 1e-15) << n;
    ASSERT_NEAR(plot.attitude.roll, logged.roll, 1e-15) << n;
    // Measured: from the pose at the true time.
    const Geodetic pose = ship_at(i, tt.true_time_s);
    const Vec3<double> x_enu = EnuFromEcef(EcefFromGeodetic(pose), EcefFromEnuRotation(pose), Vec3<double>(tt.x_ecef));
    const Polar<double> predicted =
        MeasureFromEnu(x_enu, p.radars[i].bias.data(), ReportedAttitudeAt(platform, tt.true_time_s));
    ASSERT_LE(std::abs(plot.measured.range - predicted.range), 1e-9 * predicted.range) << n;
    ASSERT_LE(std::abs(WrapPi(plot.measured.azimuth - predicted.azimuth)), 1e-9) << n;
    ASSERT_LE(std::abs(plot.measured.elevation - predicted.elevation), 1e-9) << n;
  }
}

TEST(SimulatorSection6, NoiseFreePlotsMeasureFromThePoseAtTheTrueTime) {
  const Problem p = AsyncUnlimited();
  const SimulatedRun run = Simulate(p, 2, Noise(false, true));
  ExpectSection6NoiseFree(p, 2, run);
  // The offsets matter: R1's ship at its stamp (true time + 0.3 s) is ~3 m
  // north of where it measured from (10 m/s north: 2.7e-5 deg).
  const WhiteAccelerationTrack r1 = ShipTrack(p, 0, 2);
  const LocalEnuFrame frame(p.radars[0].platform.initial_position);
  for (size_t n = 0; n < run.plots.plots.size(); ++n) {
    if (run.plots.plots[n].radar != 0) continue;
    const double lat_true = frame.GeodeticFromEnu(r1.PositionAt(run.truth_targets[n].true_time_s)).lat_deg;
    EXPECT_GT(run.plots.plots[n].radar_position.lat_deg - lat_true, 2e-5);
    break;
  }
}

TEST(SimulatorSection6, NoiseFreeSwayingPlatformsWithClockOffsets) {
  // Unstabilised platforms: the INS attitude logged is that at the stamp, the
  // one the radar measured with that at the true time. A negative phase and
  // offset reach before t = 0 (ship extrapolated at its initial velocity).
  Problem p = ReadProblem(kChen2012Sway);
  p.scans = 40;
  p.radars[0].time_offset_s = 0.45;
  p.radars[0].scan_interval_s = 3.7;
  p.radars[1].time_offset_s = -0.35;
  p.radars[1].scan_phase_s = 0.1;
  ASSERT_TRUE(p.HasSection6Features());
  const SimulatedRun run = Simulate(p, 3, Noise(false, true));
  EXPECT_LT(run.plots.plots.front().time_s, 0.0);  // R2's first stamp: 0.1 - 0.35
  ExpectSection6NoiseFree(p, 3, run);
}

TEST(SimulatorSection6, NoiseFreeAsyncRunReadBackFromTheFiles) {
  TempDir tmp;
  const Problem p = AsyncUnlimited();
  WriteRunFolder(tmp.Sub("run"), Simulate(p, 0, Noise(false, true)));
  SimulatedRun back;
  back.plots = ReadPlotLog(tmp.Sub("run/plots.csv"));
  back.truth = ReadTruth(tmp.Sub("run/truth.json"));
  back.truth_targets = ReadTruthTargets(tmp.Sub("run/truth_targets.csv"));
  EXPECT_EQ(back.truth.time_offsets_s, (std::vector<double>{0.3, -0.2}));
  ExpectSection6NoiseFree(p, 0, back);
}

TEST(SimulatorSection6, MaxRangeDropsExactlyThePlotsBeyondIt) {
  const Problem limited = ReadProblem(kAsync);
  const Problem unlimited = AsyncUnlimited();
  for (bool noise : {false, true}) {
    const SimulatedRun a = Simulate(limited, 4, Noise(noise, true));
    const SimulatedRun b = Simulate(unlimited, 4, Noise(noise, true));
    std::vector<long> dropped(2, 0);
    size_t n = 0;
    for (size_t bi = 0; bi < b.plots.plots.size(); ++bi) {
      const Plot& q = b.plots.plots[bi];
      const double max_range = *limited.radars[q.radar].max_range_m;
      if (q.measured.range > max_range) {
        ++dropped[q.radar];
        continue;
      }
      ASSERT_LT(n, a.plots.plots.size());
      const Plot& kept = a.plots.plots[n];
      // The same plot, bit for bit: the limit changes no other draw.
      EXPECT_EQ(kept.time_s, q.time_s);
      EXPECT_EQ(kept.radar, q.radar);
      EXPECT_EQ(kept.target, q.target);
      EXPECT_EQ(kept.measured.range, q.measured.range);
      EXPECT_EQ(kept.measured.azimuth, q.measured.azimuth);
      EXPECT_EQ(kept.measured.elevation, q.measured.elevation);
      EXPECT_EQ(a.truth_targets[n].x_ecef, b.truth_targets[bi].x_ecef);
      ++n;
    }
    EXPECT_EQ(n, a.plots.plots.size());
    EXPECT_EQ(a.dropped_beyond_max_range, dropped);
    EXPECT_EQ(b.dropped_beyond_max_range, (std::vector<long>{0, 0}));
    for (long d : dropped) EXPECT_GT(d, 0) << "the problem's max_range_m should drop some plots";
    for (const Plot& q : a.plots.plots) EXPECT_LE(q.measured.range, *limited.radars[q.radar].max_range_m);
  }
}

TEST(SimulatorSection6, ReferenceReportsHaveTheStatedSigmas) {
  // 20000 reports of a target flying exactly at constant velocity (process
  // noise off: its true position is known in closed form). The errors in
  // the local ENU frame at the true position: mean 0 within 5/sqrt(N)
  // sigma, variance sigma^2 within 5 sqrt(2/N) relative, East-North and
  // North-Up correlations within 5/sqrt(N).
  Problem p = ReadProblem(kAdsb);
  p.scans = 4000;  // 20000 s
  p.targets.resize(1);
  p.targets[0].enu_state = {-20000, 10, 30000, -5, 8000, 0.1};  // stays near the fusion centre
  const SimulatedRun run = Simulate(p, 5, Noise(true, false));
  const ReferenceSpec& spec = *p.targets[0].reference;
  ASSERT_EQ(run.reference.reports.size(), 20000u);
  const LocalEnuFrame fc(p.fusion_center);
  const auto& s = p.targets[0].enu_state;
  double sum[3] = {0, 0, 0}, sum_sq[3] = {0, 0, 0}, en = 0, nu = 0;
  for (size_t m = 0; m < run.reference.reports.size(); ++m) {
    const ReferenceReport& r = run.reference.reports[m];
    ASSERT_EQ(r.time_s, m * 1.0);
    ASSERT_EQ(r.target, "T1");
    ASSERT_EQ(r.sigma_horizontal_m, 10.0);
    ASSERT_EQ(r.sigma_vertical_m, 20.0);
    const Eigen::Vector3d truth = fc.EcefFromEnu(Eigen::Vector3d(s[0] + s[1] * r.time_s, s[2] + s[3] * r.time_s,
                                                                 s[4] + s[5] * r.time_s));
    const Eigen::Vector3d e = EcefFromEnuRotation(GeodeticFromEcef(truth)).transpose() *
                              (EcefFromGeodetic(r.position) - truth);
    const double z[3] = {e.x() / spec.sigma_horizontal_m, e.y() / spec.sigma_horizontal_m,
                         e.z() / spec.sigma_vertical_m};
    for (int c = 0; c < 3; ++c) {
      sum[c] += z[c];
      sum_sq[c] += z[c] * z[c];
    }
    en += z[0] * z[1];
    nu += z[1] * z[2];
  }
  const double n = static_cast<double>(run.reference.reports.size());
  for (int c = 0; c < 3; ++c) {
    EXPECT_NEAR(sum[c] / n, 0.0, 5.0 / std::sqrt(n)) << c;
    EXPECT_NEAR(sum_sq[c] / n, 1.0, 5.0 * std::sqrt(2.0 / n)) << c;
  }
  EXPECT_NEAR(en / n, 0.0, 5.0 / std::sqrt(n));
  EXPECT_NEAR(nu / n, 0.0, 5.0 / std::sqrt(n));
  // measurement_noise = false: exact reports (1e-6 m: the geodetic round trip).
  const SimulatedRun exact = Simulate(p, 5, Noise(false, false));
  for (size_t m = 0; m < exact.reference.reports.size(); m += 997) {
    const ReferenceReport& r = exact.reference.reports[m];
    const Eigen::Vector3d truth = fc.EcefFromEnu(Eigen::Vector3d(s[0] + s[1] * r.time_s, s[2] + s[3] * r.time_s,
                                                                 s[4] + s[5] * r.time_s));
    EXPECT_LT((EcefFromGeodetic(r.position) - truth).norm(), 1e-6) << m;
  }
}

TEST(SimulatorSection6, ReferenceIsItsOwnStreamAndOrderedByTimeThenTarget) {
  // chen2012_adsb is chen2012_async with a reference on T1 and the same seed:
  // the plots and truth targets are the same bytes, only reference.csv is new.
  TempDir tmp;
  WriteRunFolder(tmp.Sub("async"), Simulate(ReadProblem(kAsync), 6, SimulationOptions()));
  WriteRunFolder(tmp.Sub("adsb"), Simulate(ReadProblem(kAdsb), 6, SimulationOptions()));
  for (const char* f : {"plots.csv", "truth_targets.csv"}) {
    ExpectSameBytes(tmp.Sub("async/") + f, tmp.Sub("adsb/") + f);
  }
  EXPECT_FALSE(fs::exists(tmp.Sub("async/reference.csv")));
  const ReferenceLog ref = ReadReferenceLog(tmp.Sub("adsb/reference.csv"));
  ASSERT_EQ(ref.reports.size(), 1000u);  // 1000 s at 1 Hz
  // Two reference targets at different rates: by time, then target.
  Problem two = ReadProblem(kAdsb);
  two.scans = 4;  // 20 s
  two.targets[2].reference = ReferenceSpec{2.5, 5.0, 7.0};
  const SimulatedRun run = Simulate(two, 0, SimulationOptions());
  ASSERT_EQ(run.reference.reports.size(), 20u + 8u);
  for (size_t m = 1; m < run.reference.reports.size(); ++m) {
    const ReferenceReport& a = run.reference.reports[m - 1];
    const ReferenceReport& b = run.reference.reports[m];
    EXPECT_TRUE(a.time_s < b.time_s || (a.time_s == b.time_s && a.target == "T1" && b.target == "T3")) << m;
  }
  // Adding the second reference target changes none of T1's reports.
  Problem one = two;
  one.targets[2].reference.reset();
  const SimulatedRun run1 = Simulate(one, 0, SimulationOptions());
  size_t m1 = 0;
  for (const ReferenceReport& r : run.reference.reports) {
    if (r.target != "T1") continue;
    EXPECT_EQ(r.position.lat_deg, run1.reference.reports[m1].position.lat_deg);
    EXPECT_EQ(r.position.height_m, run1.reference.reports[m1].position.height_m);
    ++m1;
  }
  EXPECT_EQ(m1, run1.reference.reports.size());
}

TEST(SimulatorSection6, SameRunGivesTheSameBytes) {
  TempDir tmp;
  const Problem p = ReadProblem(kAdsb);
  WriteRunFolder(tmp.Sub("a"), Simulate(p, 9, SimulationOptions()));
  WriteRunFolder(tmp.Sub("b"), Simulate(p, 9, SimulationOptions()));
  for (const char* f : kRunFiles) ExpectSameBytes(tmp.Sub("a/") + f, tmp.Sub("b/") + f);
  ExpectSameBytes(tmp.Sub("a/reference.csv"), tmp.Sub("b/reference.csv"));
  // The §6 truth forms.
  const std::string truth = ReadBytes(tmp.Sub("a/truth.json"));
  EXPECT_NE(truth.find("\"R1.time_offset_s\": 0.3"), std::string::npos) << truth;
  EXPECT_NE(truth.find("\"R2.time_offset_s\": -0.2"), std::string::npos) << truth;
  const std::string targets = ReadBytes(tmp.Sub("a/truth_targets.csv"));
  EXPECT_EQ(targets.substr(0, targets.find('\n')), "time_s,target,x_ecef_m,y_ecef_m,z_ecef_m,radar,true_time_s");
  EXPECT_EQ(ReadTruthTargets(tmp.Sub("a/truth_targets.csv")).size(), ReadPlotLog(tmp.Sub("a/plots.csv")).plots.size());
}

TEST(SimulatorSection6, SynchronousTruthKeepsTheSection5Forms) {
  TempDir tmp;
  WriteRunFolder(tmp.Sub("run"), Simulate(ReadProblem(kChen2012), 0, SimulationOptions()));
  EXPECT_EQ(ReadBytes(tmp.Sub("run/truth.json")).find("time_offset_s"), std::string::npos);
  const std::string targets = ReadBytes(tmp.Sub("run/truth_targets.csv"));
  EXPECT_EQ(targets.substr(0, targets.find('\n')), "time_s,target,x_ecef_m,y_ecef_m,z_ecef_m");
  EXPECT_FALSE(fs::exists(tmp.Sub("run/reference.csv")));
}

TEST(SimulatorSection6, RejectsBadSection6Values) {
  const Problem base = ReadProblem(kAdsb);
  const auto rejects = [](const Problem& p, const std::string& key) {
    return ThrowsInputError([&] { Simulate(p, 0, SimulationOptions()); }, {"chen2012_adsb.json", key});
  };
  Problem p = base;
  p.targets[0].reference->sigma_vertical_m = 0.0;
  EXPECT_TRUE(rejects(p, "targets[0].reference.sigma_vertical_m: must be > 0"));
  p = base;
  p.targets[0].reference->interval_s = -1.0;
  EXPECT_TRUE(rejects(p, "targets[0].reference.interval_s: must be > 0"));
  p = base;
  p.radars[1].max_range_m = 0.0;
  EXPECT_TRUE(rejects(p, "radars[1].max_range_m: must be > 0"));
  p = base;
  p.radars[0].scan_interval_s = -4.8;
  EXPECT_TRUE(rejects(p, "radars[0].scan_interval_s: must be > 0"));
  p = base;
  p.radars[0].time_offset_s = std::nan("");
  EXPECT_TRUE(rejects(p, "radars[0].bias.time_offset_s: must be finite"));
}

// ---- radreg simulate (the built binary) --------------------------------------

TEST(SimulateCli, WritesTheRunFolderAndASummary) {
  TempDir tmp;
  const std::string dir = tmp.Sub("run0");
  const Exit e = RunRadreg("simulate --problem " + kChen2012 + " --run 0 --out " + dir, tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  for (const char* f : kRunFiles) EXPECT_TRUE(fs::is_regular_file(dir + "/" + f)) << f;
  EXPECT_NE(e.out.find("chen2012"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("R1: 200 plots"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("R2: 200 plots"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find(dir), std::string::npos) << e.out;
}

TEST(SimulateCli, WritesReferenceCsvForAProblemWithReferenceTargets) {
  TempDir tmp;
  const std::string dir = tmp.Sub("adsb0");
  const Exit e = RunRadreg("simulate --problem " + kAdsb + " --run 0 --out " + dir, tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  for (const char* f : kRunFiles) EXPECT_TRUE(fs::is_regular_file(dir + "/" + f)) << f;
  EXPECT_TRUE(fs::is_regular_file(dir + "/reference.csv"));
  EXPECT_NE(e.out.find("reference.csv (1000 reports)"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("scans every 4.8 s from 0 s, clock offset 0.3 s"), std::string::npos) << e.out;
  EXPECT_NE(e.out.find("dropped beyond 150 km"), std::string::npos) << e.out;
  WriteRunFolder(tmp.Sub("lib"), Simulate(ReadProblem(kAdsb), 0, SimulationOptions()));
  ExpectSameBytes(dir + "/reference.csv", tmp.Sub("lib/reference.csv"));
  ExpectSameBytes(dir + "/plots.csv", tmp.Sub("lib/plots.csv"));
}

TEST(SimulateCli, FlagsReachTheSimulator) {
  // The binary with --run 5 --measurement_noise=false writes the same bytes
  // as the library called with those options.
  TempDir tmp;
  const Exit e = RunRadreg("simulate --problem " + kChen2012 +
                               " --run 5 --measurement_noise=false --out " + tmp.Sub("cli"),
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  WriteRunFolder(tmp.Sub("lib"), Simulate(ReadProblem(kChen2012), 5, Noise(false, true)));
  for (const char* f : kRunFiles) ExpectSameBytes(tmp.Sub("cli/") + f, tmp.Sub("lib/") + f);
  EXPECT_NE(e.out.find("measurement noise off"), std::string::npos) << e.out;
}

TEST(SimulateCli, MissingProblemIsAUsageError) {
  TempDir tmp;
  const Exit e = RunRadreg("simulate --out " + tmp.Sub("x"), tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("--problem is required"), std::string::npos) << e.err;
  EXPECT_FALSE(fs::exists(tmp.Sub("x")));
}

TEST(SimulateCli, MissingOutIsAUsageError) {
  TempDir tmp;
  const Exit e = RunRadreg("simulate --problem " + kChen2012, tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("--out is required"), std::string::npos) << e.err;
}

TEST(SimulateCli, NegativeRunIsAUsageError) {
  TempDir tmp;
  const Exit e = RunRadreg("simulate --problem " + kChen2012 + " --run=-1 --out " + tmp.Sub("x"), tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("--run"), std::string::npos) << e.err;
}

TEST(SimulateCli, AProblemFileThatDoesNotExistIsNamed) {
  TempDir tmp;
  const std::string missing = tmp.Sub("no_such_problem.json");
  const Exit e = RunRadreg("simulate --problem " + missing + " --out " + tmp.Sub("x"), tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_NE(e.err.find(missing), std::string::npos) << e.err;
}

TEST(SimulateCli, AFlagOfAnotherCommandIsRejected) {
  TempDir tmp;
  // --plots is a common flag that simulate does not take.
  const Exit e = RunRadreg("simulate --problem " + kChen2012 + " --out " + tmp.Sub("x") +
                               " --plots " + tmp.Sub("p.csv"),
                           tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("--plots is not a flag of 'radreg simulate'"), std::string::npos) << e.err;
  EXPECT_FALSE(fs::exists(tmp.Sub("x")));
}

TEST(SimulateCli, HelpListsOnlyItsOwnFlags) {
  TempDir tmp;
  const Exit e = RunRadreg("simulate --help", tmp);
  EXPECT_EQ(e.code, 0);
  for (const char* f : {"--problem", "--run", "--out", "--measurement_noise", "--process_noise"}) {
    EXPECT_NE(e.out.find(f), std::string::npos) << f << "\n" << e.out;
  }
  EXPECT_EQ(e.out.find("--plots"), std::string::npos) << e.out;
}

TEST(SimulateImpl, PrintsTheSummary) {
  TempDir tmp;
  SimulateOptions options;
  options.problem_path = kChen2012Sway;
  options.run = 1;
  options.out_dir = tmp.Sub("run");
  std::ostringstream summary;
  SimulateImpl(options, summary);
  EXPECT_NE(summary.str().find("chen2012_sway"), std::string::npos) << summary.str();
  EXPECT_NE(summary.str().find("200 scans every 5 s"), std::string::npos) << summary.str();
  EXPECT_TRUE(fs::is_regular_file(tmp.Sub("run/plots.csv")));
}

}  // namespace
}  // namespace radreg
