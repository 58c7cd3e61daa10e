// The trajectory formulation (SPEC §6): the exact white-acceleration
// trajectory model, the radar-track interpolant, the chained Jacobian, and
// end-to-end calibrations of asynchronous radars with clock offsets and
// reference targets.
#include "batch/trajectory_problem.h"

#include <cmath>
#include <memory>
#include <cstdio>
#include <random>
#include <string>

#include <ceres/dynamic_autodiff_cost_function.h>
#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "batch/calibrate.h"
#include "batch/information.h"
#include "cli/calibrate.h"
#include "sim/simulator.h"
#include "batch/trajectory_test_support.h"
#include "model/angles.h"
#include "residuals/trajectory.h"
#include "residuals/trajectory_residual.h"

namespace radreg {
namespace {

using testing::AsyncRun;
using testing::AsyncSpec;
using testing::LoadTestProblem;
using testing::ReferenceReports;
using testing::SimulateAsync;

// The grid written in the simulator's parameters reproduces its track.
TEST(WhiteAccelerationGrid, ReproducesTheSimulatorsTrack) {
  GaussianGenerator noise(7);
  const WhiteAccelerationTrack track(Eigen::Vector3d(6e4, 5e4, 5e3), Eigen::Vector3d(-150, 20, 1),
                                     Eigen::Vector3d(1, 1, 0.1), 5.0, 20, &noise);
  const WhiteAccelerationGrid grid(0.0, 5.0, 20);
  std::vector<double> block(grid.block_size(), 0.0);
  const Eigen::Vector3d v0 = track.VelocityAt(0.0);
  for (int a = 0; a < 3; ++a) {
    block[a] = track.PositionAt(0.0)[a];
    block[3 + a] = v0[a];
  }
  for (int k = 0; k < 20; ++k)
    for (int a = 0; a < 3; ++a) block[WhiteAccelerationGrid::AccelerationIndex(k) + a] = track.accelerations()[k][a];
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> u(0.0, 100.0);
  for (int n = 0; n < 200; ++n) {
    const double t = n < 21 ? 5.0 * n : u(rng);
    Eigen::Vector3d p, v;
    grid.Evaluate(block.data(), t, &p, &v);
    EXPECT_LT((p - track.PositionAt(t)).norm(), 1e-9) << t;
    EXPECT_LT((v - track.VelocityAt(t)).norm(), 1e-11) << t;
    // The templated position (tests' autodiff reference) agrees.
    EXPECT_LT((grid.Position(block.data(), t) - p).norm(), 1e-9) << t;
  }
}

// The Hermite interpolant reproduces the samples, is exact for quadratic
// motion on an irregular grid and is C¹.
TEST(RadarTrack, ExactForQuadraticMotionAndContinuous) {
  std::vector<RadarTrack::Sample> samples;
  auto f = [](double t) { return Eigen::Vector3d(3 + 10 * t + 0.05 * t * t, -2 * t - 0.02 * t * t, 0.5); };
  const double times[] = {0.0, 4.8, 9.1, 15.0, 19.2, 24.0, 30.5};
  for (double t : times) {
    RadarTrack::Sample s;
    s.time_s = t;
    s.ecef_relative = f(t);
    s.lat_rad = 0.7 + 1e-6 * t;
    s.lon_rad = 2.0 - 1e-6 * t;
    samples.push_back(s);
  }
  const RadarTrack track(samples, Eigen::Vector3d::Zero());
  for (double t = -1.0; t <= 31.0; t += 0.37) {
    Vec3<double> x;
    Mat3<double> r;
    double att[3];
    track.At(t, &x, &r, att);
    if (t >= 0.0 && t <= 30.5) {
      EXPECT_LT((x - f(t)).norm(), 1e-9) << t;
    }
  }
  // C¹ across a node: one-sided derivatives by Jets agree.
  using J = ceres::Jet<double, 1>;
  for (double node : {4.8, 9.1, 24.0}) {
    Vec3<J> a, b;
    Mat3<J> r;
    J att[3];
    track.At(J(node - 1e-9, 0), &a, &r, att);
    track.At(J(node + 1e-9, 0), &b, &r, att);
    EXPECT_NEAR(a[0].v[0], b[0].v[0], 1e-6);
  }
}

// chen2012_sway, 12 scans, asynchronous radars with clock offsets: a
// trajectory problem at the true biases and offsets (0.1, -0.1) s, for the
// Jacobian checks below.
struct SwayTrajectoryCase {
  Problem p = LoadTestProblem("chen2012_sway.json");
  AsyncRun run;
  Sensors s;
  CalibrationData data;
  BatchOptions o;
  std::vector<BiasVector> start;
  std::unique_ptr<TrajectoryProblem> tp;

  SwayTrajectoryCase() {
    p.scans = 12;
    const AsyncSpec spec{{4.8, 6.0}, {0.0, 1.3}, {0.25, -0.2}};
    run = SimulateAsync(p, spec, true, true);
    s = p.ToSensors();
    for (auto& r : s.radars) r.time_offset_estimated = true;
    data = PrepareCalibrationData(run.plots, s);
    o.formulation = Formulation::kTrajectory;
    o.trajectory.interval_s = p.scan_interval_s;
    for (const auto& r : p.radars) start.push_back(r.bias);
    tp = std::make_unique<TrajectoryProblem>(data, s, o, start, std::vector<double>{0.1, -0.1});
  }
};

// The plot residual's chained Jacobian (autodiff over [β, Δt, p], the
// trajectory map analytic) equals full automatic differentiation through
// the trajectory, on swaying (unstabilised) platforms with clock offsets.
TEST(TrajectoryPlotCost, JacobianMatchesFullAutoDiff) {
  SwayTrajectoryCase c;
  const CalibrationData& data = c.data;
  const std::vector<BiasVector>& start = c.start;
  TrajectoryProblem& tp = *c.tp;
  const auto& target = tp.targets()[0];
  std::mt19937_64 rng(11);
  std::normal_distribution<double> z(0.0, 1.0);
  std::vector<double> block(target.block, target.block + tp.grid().block_size());
  for (double& b : block) b += 0.1 * z(rng);
  for (size_t m = 0; m < data.plots.size(); m += 2) {
    const PlotGeometry& g = data.plots[m];
    if (g.target != target.target) continue;
    TrajectoryPlotCost<RotationModel> chained(g, &tp.track(g.radar), tp.frame(), target.anchor_enu, tp.grid());
    auto* full_functor = new TrajectoryPlotFullAutoDiff<RotationModel>(g, &tp.track(g.radar), tp.frame(),
                                                                       target.anchor_enu, tp.grid());
    ceres::DynamicAutoDiffCostFunction<TrajectoryPlotFullAutoDiff<RotationModel>, 8> full(full_functor);
    full.AddParameterBlock(kNumBiases);
    full.AddParameterBlock(1);
    full.AddParameterBlock(tp.grid().block_size());
    full.SetNumResiduals(3);
    const double dt = g.radar == 0 ? 0.31 : -0.17;
    const double* params[3] = {start[g.radar].data(), &dt, block.data()};
    const int nb = tp.grid().block_size();
    std::vector<double> ja1(3 * kNumBiases), jb1(3), jc1(3 * nb), ja2(3 * kNumBiases), jb2(3), jc2(3 * nb);
    double* j1[3] = {ja1.data(), jb1.data(), jc1.data()};
    double* j2[3] = {ja2.data(), jb2.data(), jc2.data()};
    double r1[3], r2[3];
    ASSERT_TRUE(chained.Evaluate(params, r1, j1));
    ASSERT_TRUE(full.Evaluate(params, r2, j2));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(r1[k], r2[k], 1e-9 * (1 + std::abs(r2[k])));
    auto close = [](const std::vector<double>& a, const std::vector<double>& b, const char* what) {
      double scale = 0;
      for (double v : b) scale = std::max(scale, std::abs(v));
      for (size_t i = 0; i < a.size(); ++i) EXPECT_NEAR(a[i], b[i], 1e-9 * scale) << what << " " << i;
    };
    close(ja1, ja2, "bias");
    close(jb1, jb2, "time offset");
    close(jc1, jc2, "trajectory");
  }
}

// The inner solve's evaluation (the pose at τ computed once, e and ∂e/∂p
// from ResidualAtEnu differentiated in x_enu) against automatic
// differentiation of the whole measurement (TrajectoryPlotMeasurement's
// operator(), the pose interpolated in Jets): the same residual and ∂e/∂p,
// and the outer Jacobians in β and Δt from the pose and its rate
// (JacobiansAtPose), for each model, on a swaying platform.
template <class Model>
void ExpectPoseEvaluationMatchesAutoDiff() {
  SwayTrajectoryCase c;
  const CalibrationData& data = c.data;
  const std::vector<BiasVector>& start = c.start;
  TrajectoryProblem& tp = *c.tp;
  const auto& target = tp.targets()[0];
  std::mt19937_64 rng(12);
  std::normal_distribution<double> z(0.0, 1.0);
  int checked = 0;
  for (size_t m = 0; m < data.plots.size(); ++m) {
    const PlotGeometry& g = data.plots[m];
    if (g.target != target.target) continue;
    auto* functor = new TrajectoryPlotMeasurement<Model>(g, &tp.track(g.radar), tp.frame(), target.anchor_enu);
    const ceres::AutoDiffCostFunction<TrajectoryPlotMeasurement<Model>, 3, kNumBiases, 1, 3> whole(functor);
    const double dt = g.radar == 0 ? 0.31 : -0.17;
    BiasVector bias = start[g.radar];
    for (double& b : bias) b *= 1.0 + 0.3 * z(rng);
    Eigen::Vector3d position;
    tp.grid().Evaluate(target.block, g.time_s - dt, &position, nullptr);
    position += Eigen::Vector3d(z(rng), z(rng), z(rng)) * 300.0;
    const double* params[3] = {bias.data(), &dt, position.data()};
    double jb[3 * kNumBiases], jt[3], jp1[9], r1[3], jp2[9], r2[3];
    double* jac[3] = {jb, jt, jp1};
    ASSERT_TRUE(whole.Evaluate(params, r1, jac));
    functor->EvaluateAtPose(functor->PoseAt(dt), bias.data(), position.data(), r2, jp2);
    double scale = 0.0;
    for (double v : jp1) scale = std::max(scale, std::abs(v));
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(r2[k], r1[k], 1e-9 * (1.0 + std::abs(r1[k]))) << "plot " << m;
    for (int k = 0; k < 9; ++k) EXPECT_NEAR(jp2[k], jp1[k], 1e-12 * scale) << "plot " << m << " entry " << k;
    TrajectoryPlotPose pose, rate;
    functor->PoseAndRateAt(dt, &pose, &rate);
    double jb2[3 * kNumBiases], jt2[3];
    functor->JacobiansAtPose(pose, rate, bias.data(), position.data(), jb2, jt2);
    for (int k = 0; k < 3 * kNumBiases; ++k) {
      EXPECT_NEAR(jb2[k], jb[k], 1e-9 * (1.0 + std::abs(jb[k]))) << "plot " << m << " bias entry " << k;
    }
    double dt_scale = 0.0;
    for (double v : jt) dt_scale = std::max(dt_scale, std::abs(v));
    EXPECT_GT(dt_scale, 0.0);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(jt2[k], jt[k], 1e-9 * dt_scale) << "plot " << m << " time offset " << k;
    ++checked;
  }
  EXPECT_GT(checked, 10);
}

TEST(TrajectoryPlotMeasurement, PoseEvaluationMatchesAutoDiffRotation) {
  ExpectPoseEvaluationMatchesAutoDiff<RotationModel>();
}
TEST(TrajectoryPlotMeasurement, PoseEvaluationMatchesAutoDiffAbcm) { ExpectPoseEvaluationMatchesAutoDiff<AbcmModel>(); }
TEST(TrajectoryPlotMeasurement, PoseEvaluationMatchesAutoDiffAbcmAboutZero) {
  ExpectPoseEvaluationMatchesAutoDiff<AbcmAboutZeroModel>();
}


// chen2012 shortened to `scans` scans with a second target, the radars
// scanning every 4.8 s and 6 s (R2 1.3 s after R1) with clock offsets of
// +0.2 s and -0.15 s.
Problem AsyncProblem(int scans) {
  Problem p = LoadTestProblem("chen2012.json");
  p.scans = scans;
  ProblemTarget t2;
  t2.id = "T2";
  t2.enu_state = {20000, 120, -40000, 80, 8000, 0};
  t2.accel_noise_mps2 = {1, 1, 0.1};
  p.targets.push_back(t2);
  return p;
}
const AsyncSpec kAsync{{4.8, 6.0}, {0.0, 1.3}, {0.2, -0.15}};

// Sensors without priors, the named biases held at the truth, every clock
// offset free (no prior information).
Sensors Unconstrained(const Problem& p, const std::vector<int>& fixed) {
  Sensors s = p.ToSensors();
  for (size_t r = 0; r < s.radars.size(); ++r) {
    RadarSensor& rs = s.radars[r];
    rs.prior_std.fill(std::nullopt);
    rs.prior_mean.fill(0.0);
    rs.fixed.fill(false);
    for (int b : fixed) {
      rs.fixed[b] = true;
      rs.prior_mean[b] = p.radars[r].bias[b];
    }
    rs.time_offset_estimated = true;
    rs.time_offset_prior_std_s.reset();
  }
  return s;
}

[[maybe_unused]] std::vector<BiasVector> Truth(const Problem& p) {
  std::vector<BiasVector> t;
  for (const auto& r : p.radars) t.push_back(r.bias);
  return t;
}

BatchOptions TrajectoryOptionsFor(const Problem& p) {
  BatchOptions o;
  o.formulation = Formulation::kTrajectory;
  o.trajectory.interval_s = p.scan_interval_s;
  o.trajectory.frame_origin = p.fusion_center;
  return o;
}

void PrintObservability(const char* what, const CalibrationResult& r) {
  std::printf("%s: rank %d of %d\n", what, r.observability.rank, r.observability.parameters);
  for (const auto& d : r.observability.null_space) std::printf("  null %.2e: %s\n", d.relative, d.explanation.c_str());
  for (const auto& d : r.observability.weak) std::printf("  weak %.2e: %s\n", d.relative, d.explanation.c_str());
  for (int i = 0; i < r.space.size(); ++i) {
    const auto s = r.Std(i);
    std::printf("  %-22s %14.8g  std %s\n", r.space.names[i].c_str(),
                r.space.bias[i] == kTimeOffset ? r.time_offsets_s[r.space.radar[i]]
                                               : r.biases[r.space.radar[i]][r.space.bias[i]] * r.space.FileScale(i),
                s ? std::to_string(*s * r.space.FileScale(i)).c_str() : "null");
  }
}

// The recovery check of a noise-free run: every free bias within
// `relative` of its truth (an absolute floor for zero truths), the
// difference of the clock offsets within `dt_tol` s.
// With sigmas > 0 the bound on each bias is that many of its std instead.
void ExpectRecovered(const Problem& p, const CalibrationResult& r, double relative, double dt_tol,
                     double sigmas = 0.0) {
  for (int i = 0; i < r.space.size(); ++i) {
    const int k = r.space.radar[i], b = r.space.bias[i];
    if (b == kTimeOffset) continue;
    const double truth = p.radars[k].bias[b];
    const double tol = sigmas > 0 ? sigmas * r.Std(i).value_or(0.0)
                                  : relative * std::max(std::abs(truth), 1e-3);
    EXPECT_NEAR(r.biases[k][b], truth, tol) << r.space.names[i];
  }
  EXPECT_NEAR(r.time_offsets_s[1] - r.time_offsets_s[0], kAsync.time_offset_s[1] - kAsync.time_offset_s[0],
              dt_tol);
}

bool HasExplanation(const std::vector<NamedDirection>& v, const std::string& words) {
  for (const auto& d : v)
    if (d.explanation.find(words) != std::string::npos) return true;
  return false;
}

// Noise-free asynchronous data, targets at constant velocity (the motion
// prior is then unbiased): the exact model recovers every free bias and the
// difference of the clock offsets from zero to 1e-5 relative (measured:
// 1.5e-6 relative on the gain and angle offsets, from the common clock
// offset held at 0 instead of 0.025 s, see below; 1e-9 s on the offsets'
// difference); the common clock offset is the one null direction and is
// named. With the common offset at the truth: 1e-9.
TEST(Trajectory, NoiseFreeAsynchronousRecovery) {
  const Problem p = AsyncProblem(60);
  const AsyncRun run = SimulateAsync(p, kAsync, false, false);
  const Sensors s = Unconstrained(p, {kYaw, kPitch, kRoll});
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  BatchOptions o = TrajectoryOptionsFor(p);
  const CalibrationResult r = RunBatch(data, s, o, true,
                                       std::vector<BiasVector>(2, BiasVector{}), {0.0, 0.0});
  PrintObservability("noise-free, constant velocity", r);
  std::printf("cost %.3g, %d iterations, %.2f s\n", r.cost, r.iterations, r.seconds);
  ASSERT_TRUE(r.converged) << r.termination;
  ExpectRecovered(p, r, 1e-5, 1e-6);
  EXPECT_EQ(r.observability.parameters, 10);
  EXPECT_EQ(r.observability.rank, 9);
  ASSERT_EQ(r.observability.null_space.size(), 1u);
  EXPECT_TRUE(HasExplanation(r.observability.null_space, "clock offset common to all radars"));
  // Each offset alone is undetermined (null std), their difference is.
  EXPECT_FALSE(r.Std(r.space.Find(0, kTimeOffset)).has_value());
  Eigen::VectorXd c = Eigen::VectorXd::Zero(r.space.size());
  c[r.space.Find(1, kTimeOffset)] = 1.0;
  c[r.space.Find(0, kTimeOffset)] = -1.0;
  EXPECT_TRUE(r.posterior.Std(c).has_value());
  // The held common offset is where the 1e-6 comes from: held at the start's
  // mean 0 instead of the truth's 0.025 s, the radars' poses are taken
  // 0.025 s off, the ships' ENU frames turned by ~5e-8 rad (0.35 m on the
  // Earth's radius), which the angle offsets absorb. Started at the true
  // offsets (the common offset held at the truth) every bias and both
  // offsets come back to rounding: the model is exact.
  const CalibrationResult exact = RunBatch(data, s, o, true, std::vector<BiasVector>(2, BiasVector{}),
                                           kAsync.time_offset_s);
  ASSERT_TRUE(exact.converged) << exact.termination;
  ExpectRecovered(p, exact, 1e-9, 1e-9);
  EXPECT_NEAR(exact.time_offsets_s[0], kAsync.time_offset_s[0], 1e-9);
  EXPECT_NEAR(exact.time_offsets_s[1], kAsync.time_offset_s[1], 1e-9);
}

// The same asynchronous problem moved to the North Pole: R1 starts 220 m
// short of it heading North at 10 m/s (so it crosses the pole after 22 s,
// its longitude turning by 180°), R2 45 km away; the targets fly in the
// fusion-centre frame there. The radars' poses between their INS records
// (at τ = stamp - Δt) come from the interpolated ECEF position, so the
// model is as exact as at 40° N: every bias to 1e-9 and the offsets to
// 1e-9 s from noise-free data, started at the true offsets (the common one
// held there, as above). Interpolating latitude and longitude instead put
// the biases 10σ off.
TEST(Trajectory, NoiseFreeRecoveryAcrossTheNorthPole) {
  Problem p = AsyncProblem(60);
  p.fusion_center = {89.99, 0.0, 10.0};
  p.radars[0].platform.initial_position = {89.998, 0.0, 10.0};
  p.radars[0].platform.enu_velocity_mps = {0.0, 10.0, 0.0};
  p.radars[1].platform.initial_position = {89.6, 30.0, 10.0};
  const AsyncRun run = SimulateAsync(p, kAsync, false, false);
  // R1 does cross the pole: its logged longitude turns by about 180°.
  double lon_min = 1e9, lon_max = -1e9, lat_max = -90;
  for (const Plot& pl : run.plots.plots) {
    if (pl.radar != 0) continue;
    const double lon = std::remainder(pl.radar_position.lon_deg, 360.0);
    lon_min = std::min(lon_min, std::abs(lon));
    lon_max = std::max(lon_max, std::abs(lon));
    lat_max = std::max(lat_max, pl.radar_position.lat_deg);
  }
  ASSERT_LT(lon_min, 1.0);
  ASSERT_GT(lon_max, 179.0);
  ASSERT_GT(lat_max, 89.999);
  const Sensors s = Unconstrained(p, {kYaw, kPitch, kRoll});
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  // R1's pose between its records: the frame at the interpolated position
  // is the exact one there, while the frame of the interpolated latitude and
  // longitude is far off in the interval across the pole.
  {
    const TrajectoryProblem tp(data, s, TrajectoryOptionsFor(p), std::vector<BiasVector>(2, BiasVector{}),
                               kAsync.time_offset_s);
    const RadarTrack& track = tp.track(0);
    double worst_new = 0, worst_lat_lon = 0;
    for (double t = 0.1; t < 60.0; t += 0.2) {
      Vec3<double> x;
      Mat3<double> frame;
      double att[3];
      track.At(t, &x, &frame, att);
      const Eigen::Matrix3d exact = EcefFromEnuRotation(GeodeticFromEcef(x + tp.frame().origin_ecef));
      double v[RadarTrack::kChannels];
      track.Interpolate(t, v);
      worst_new = std::max(worst_new, (frame - exact).norm());
      worst_lat_lon = std::max(worst_lat_lon, (EcefFromEnuRotation(v[3], v[4]) - exact).norm());
    }
    EXPECT_LT(worst_new, 1e-9);
    EXPECT_GT(worst_lat_lon, 1e-2);  // what the old interpolation did
  }
  const CalibrationResult r =
      RunBatch(data, s, TrajectoryOptionsFor(p), true, std::vector<BiasVector>(2, BiasVector{}), kAsync.time_offset_s);
  ASSERT_TRUE(r.converged) << r.termination;
  ExpectRecovered(p, r, 1e-9, 1e-9);
  EXPECT_NEAR(r.time_offsets_s[0], kAsync.time_offset_s[0], 1e-9);
  EXPECT_NEAR(r.time_offsets_s[1], kAsync.time_offset_s[1], 1e-9);
}

// Manoeuvring targets and ships (process noise on), no measurement noise,
// the motion prior made negligible (σ × 1e3): the data determine the
// accelerations; what remains is the radar-track interpolation at τ =
// stamp - Δt across the ships' acceleration jumps (a few cm) and the prior's
// residual shrinkage. Measured: 0.28 m on Δr (5e-4 σ), 1.3e-3 s on the
// offsets' difference, 1.1e-3 σ on Δθ; bounds 5e-3 σ and 5e-3 s. (With the ships at
// constant velocity: 8e-3 m, 6e-5 s.)
TEST(Trajectory, NoiseFreeManoeuvringRecovery) {
  const Problem p = AsyncProblem(60);
  const AsyncRun run = SimulateAsync(p, kAsync, false, true);
  Sensors s = Unconstrained(p, {kYaw, kPitch, kRoll});
  for (auto& [id, m] : s.target_motion)
    for (double& v : m.accel_noise_mps2) v *= 1e3;
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  const CalibrationResult r = RunBatch(data, s, TrajectoryOptionsFor(p), true,
                                       std::vector<BiasVector>(2, BiasVector{}), {0.0, 0.0});
  PrintObservability("noise-free, manoeuvring", r);
  std::printf("cost %.3g, %d iterations, %.2f s\n", r.cost, r.iterations, r.seconds);
  ASSERT_TRUE(r.converged) << r.termination;
  ExpectRecovered(p, r, 0.0, 5e-3, 5e-3);
}

// A noisy run of chen2012_async (shortened to 60 scans): from the prior
// mean, every bias and clock offset within 4σ of the truth.
TEST(Trajectory, Chen2012AsyncNoisyWithinFourSigma) {
  Problem p = LoadTestProblem("chen2012_async.json");
  p.scans = 60;
  const SimulatedRun run = Simulate(p, 0, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  const CalibrationResult r = RunBatch(data, run.sensors, TrajectoryOptionsFor(p), true,
                                       PriorMeans(data, run.sensors));
  PrintObservability("chen2012_async, 60 scans, noisy", r);
  std::printf("cost %.3g, %d iterations, %.2f s\n", r.cost, r.iterations, r.seconds);
  ASSERT_TRUE(r.converged) << r.termination;
  for (int i = 0; i < r.space.size(); ++i) {
    const int k = r.space.radar[i], b = r.space.bias[i];
    const double est = b == kTimeOffset ? r.time_offsets_s[k] : r.biases[k][b];
    const double truth = b == kTimeOffset ? run.truth.TimeOffset(k) : p.radars[k].bias[b];
    ASSERT_TRUE(r.Std(i).has_value()) << r.space.names[i];
    std::printf("  %-22s error/σ %+.2f\n", r.space.names[i].c_str(), (est - truth) / *r.Std(i));
    EXPECT_LT(std::abs(est - truth), 4.0 * *r.Std(i)) << r.space.names[i];
  }
}

// The reported covariance is the inverse of the exact model's Fisher
// information: on a small chen2012_adsb run (6 scans), with and without the
// reference, the bias/clock-offset block of the inverse of the dense
// information of every parameter (biases, offsets, every trajectory entry;
// plot rows by full automatic differentiation through the trajectory,
// reference rows from the trajectory's linear map probed entry by entry)
// equals the covariance from the Schur-eliminated information.
TEST(Trajectory, CovarianceEqualsDenseFisherInformation) {
  Problem p = LoadTestProblem("chen2012_adsb.json");
  p.scans = 6;
  const SimulatedRun run = Simulate(p, 0, SimulationOptions{});
  const Sensors& s = run.sensors;
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  for (bool with_reference : {false, true}) {
    BatchOptions o = TrajectoryOptionsFor(p);
    // The exact model's information, the common clock offset included
    // (held by default without a reference: TrajectoryProblem's header).
    o.trajectory.estimate_common_offset = true;
    if (with_reference) o.trajectory.reference = ReferencePoints(run.reference, data);
    TrajectoryProblem tp(data, s, o, Truth(p), run.truth.time_offsets_s);
    const ParameterSpace space = ParameterSpace::Free(data.radar_ids, tp.fixed(), tp.time_offset_free());
    const BiasInformation info = tp.Information();
    const PosteriorCovariance schur(space.Restrict(info.data) + space.Restrict(info.prior));

    const int nb = space.size();
    int n = nb;
    std::vector<int> offset;
    for (const auto& m : tp.targets()) offset.push_back(n), n += static_cast<int>(m.free_columns.size());
    std::vector<Eigen::RowVectorXd> rows;
    const int radars = static_cast<int>(data.radar_ids.size());
    for (size_t t = 0; t < tp.targets().size(); ++t) {
      const auto& m = tp.targets()[t];
      const int bs = tp.grid().block_size();
      for (const PlotGeometry& g : data.plots) {
        if (g.target != m.target) continue;
        ceres::DynamicAutoDiffCostFunction<TrajectoryPlotFullAutoDiff<RotationModel>, 8> full(
            new TrajectoryPlotFullAutoDiff<RotationModel>(g, &tp.track(g.radar), tp.frame(), m.anchor_enu,
                                                          tp.grid()));
        full.AddParameterBlock(kNumBiases);
        full.AddParameterBlock(1);
        full.AddParameterBlock(bs);
        full.SetNumResiduals(3);
        const double* params[3] = {tp.biases()[g.radar].data(), &tp.time_offsets()[g.radar], m.block};
        std::vector<double> jb(3 * kNumBiases), jt(3), jx(3 * bs);
        double* jac[3] = {jb.data(), jt.data(), jx.data()};
        double res[3];
        ASSERT_TRUE(full.Evaluate(params, res, jac));
        for (int k = 0; k < 3; ++k) {
          Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(n);
          for (int b = 0; b < kNumBiases; ++b)
            if (int i = space.Find(g.radar, b); i >= 0) row[i] = jb[k * kNumBiases + b];
          if (int i = space.Find(g.radar, kTimeOffset); i >= 0) row[i] = jt[k];
          for (size_t c = 0; c < m.free_columns.size(); ++c) row[offset[t] + c] = jx[k * bs + m.free_columns[c]];
          rows.push_back(row);
        }
      }
      // Motion prior: one row per free acceleration entry.
      for (size_t c = 0; c < m.free_columns.size(); ++c) {
        const int col = m.free_columns[c];
        if (col < 6) continue;
        Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(n);
        row[offset[t] + c] = 1.0 / m.sigma[(col - 6) % 3];
        rows.push_back(row);
      }
      // Reference rows: W E_refᵀ R_f ∂p(t)/∂block, probed entry by entry
      // (p is linear in the block).
      for (const ReferencePoint& ref : o.trajectory.reference) {
        if (ref.target != m.target) continue;
        const Eigen::Vector3d w(1 / ref.sigma_horizontal_m, 1 / ref.sigma_horizontal_m, 1 / ref.sigma_vertical_m);
        const Eigen::Matrix3d l = w.asDiagonal() * ref.ecef_from_enu.transpose() * tp.frame().ecef_from_enu;
        std::vector<double> zero(bs, 0.0);
        const Eigen::Vector3d p0 = tp.grid().Position(zero.data(), ref.time_s);
        Eigen::MatrixXd d(3, m.free_columns.size());
        for (size_t c = 0; c < m.free_columns.size(); ++c) {
          std::vector<double> e(bs, 0.0);
          e[m.free_columns[c]] = 1.0;
          d.col(c) = l * (tp.grid().Position(e.data(), ref.time_s) - p0);
        }
        for (int k = 0; k < 3; ++k) {
          Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(n);
          row.segment(offset[t], d.cols()) = d.row(k);
          rows.push_back(row);
        }
      }
    }
    // Priors on the free biases and clock offsets.
    for (int i = 0; i < nb; ++i) {
      const RadarSensor& rs = s.radars[data.sensor_index[space.radar[i]]];
      const auto& sd = space.bias[i] == kTimeOffset ? rs.time_offset_prior_std_s : rs.prior_std[space.bias[i]];
      if (!sd) continue;
      Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(n);
      row[i] = 1.0 / *sd;
      rows.push_back(row);
    }
    Eigen::MatrixXd j(rows.size(), n);
    for (size_t r = 0; r < rows.size(); ++r) j.row(r) = rows[r];
    const Eigen::MatrixXd h = j.transpose() * j;
    const Eigen::MatrixXd cov = h.ldlt().solve(Eigen::MatrixXd::Identity(n, n)).topLeftCorner(nb, nb);
    (void)radars;
    for (int a = 0; a < nb; ++a) {
      for (int b = 0; b < nb; ++b) {
        const double scale = std::sqrt(cov(a, a) * cov(b, b));
        EXPECT_NEAR(schur.matrix()(a, b), cov(a, b), 1e-6 * scale)
            << space.names[a] << " " << space.names[b] << (with_reference ? " (reference)" : "");
      }
    }
  }
}

// Std (file units) of the linear function a named direction describes.
std::optional<double> DirectionStd(const CalibrationResult& r, const NamedDirection& d) {
  Eigen::VectorXd c = Eigen::VectorXd::Zero(r.space.size());
  for (const auto& [name, v] : d.combination_file_units)
    for (int i = 0; i < r.space.size(); ++i)
      if (r.space.names[i] == name) c[i] = v * r.space.FileScale(i);
  return r.posterior.Std(c);
}

const NamedDirection* FindDirection(const std::vector<NamedDirection>& v, const std::string& words) {
  for (const auto& d : v)
    if (d.explanation.find(words) != std::string::npos) return &d;
  return nullptr;
}

// chen2012_adsb (60 scans), observed at the truth without a prior, yaw held
// (the azimuth offset would trade against it): the reference determines
// what relative registration cannot see. Without the reference the common
// clock offset is a null direction (exactly so for targets at constant
// velocity; with manoeuvring targets only the acceleration grid would tell
// a time shift apart, which TrajectoryProblem does not take as
// information) and the rank rises by one with it, the common rotation about the
// baseline (its std falls 3.4-fold; 470-fold with constant-velocity
// targets); pitch and roll stds fall 20-50 fold (1000-3000 fold). That these stds are the
// exact model's is CovarianceEqualsDenseFisherInformation's check.
TEST(Trajectory, ReferenceDeterminesTheCommonDirections) {
  Problem p = LoadTestProblem("chen2012_adsb.json");
  p.scans = 60;
  for (bool process : {false, true}) {
    SimulationOptions so;
    so.process_noise = process;
    const SimulatedRun run = Simulate(p, 0, so);
    Sensors s = Unconstrained(p, {kYaw});
    const CalibrationData data = PrepareCalibrationData(run.plots, s);
    BatchOptions o = TrajectoryOptionsFor(p);
    const CalibrationResult without = RunBatch(data, s, o, false, Truth(p), run.truth.time_offsets_s);
    o.trajectory.reference = ReferencePoints(run.reference, data);
    const CalibrationResult with = RunBatch(data, s, o, false, Truth(p), run.truth.time_offsets_s);
    std::printf("process noise %d\n", process);
    PrintObservability("without reference", without);
    PrintObservability("with reference", with);
    for (int i = 0; i < with.space.size(); ++i) {
      const auto a = without.Std(i), b = with.Std(i);
      std::printf("  %-22s std ratio with/without %s\n", with.space.names[i].c_str(),
                  a && b ? std::to_string(*b / *a).c_str() : "-");
    }
    EXPECT_EQ(with.observability.parameters, 14);
    EXPECT_EQ(with.observability.rank, 14);
    EXPECT_TRUE(with.observability.null_space.empty());
    EXPECT_EQ(FindDirection(with.observability.weak, "common rotation"), nullptr);
    EXPECT_EQ(FindDirection(with.observability.weak, "clock offset common"), nullptr);
    // Without the reference the common clock offset is not separable (with
    // manoeuvring targets too: the exact model's view of it through the
    // acceleration grid is not taken as information, TrajectoryProblem).
    EXPECT_EQ(without.observability.rank, 13);
    ASSERT_EQ(without.observability.null_space.size(), 1u);
    EXPECT_TRUE(HasExplanation(without.observability.null_space, "clock offset common to all radars"));
    if (const NamedDirection* rot = FindDirection(without.observability.weak, "common rotation")) {
      const auto a = DirectionStd(without, *rot), b = DirectionStd(with, *rot);
      ASSERT_TRUE(a && b);
      std::printf("  baseline-rotation direction: std %.4g -> %.4g (ratio %.4f)\n", *a, *b, *b / *a);
      EXPECT_LT(*b / *a, process ? 0.5 : 0.01);  // measured 0.29 and 0.0021
    } else {
      ADD_FAILURE() << "no common rotation among the weak directions without the reference";
    }
    for (int k = 0; k < 2; ++k)
      for (int b : {kPitch, kRoll}) {
        const int i = with.space.Find(k, b);
        ASSERT_TRUE(without.Std(i) && with.Std(i));
        EXPECT_LT(*with.Std(i) / *without.Std(i), 0.1) << with.space.names[i];
      }
  }
}
// The per-instant ML is untouched by the trajectory formulation: RunBatch's
// estimates and covariance equal a BatchProblem solved and evaluated by hand
// (the synchronous special case; bit-for-bit up to 1e-12).
TEST(Trajectory, PerInstantMlIsUnchanged) {
  Problem p = LoadTestProblem("chen2012.json");
  p.scans = 40;
  const SimulatedRun run = Simulate(p, 0, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  // One thread: Ceres' multi-threaded Schur elimination sums in a varying
  // order (1e-14 relative differences run to run).
  BatchOptions o;
  o.ml_bias_correction = false;  // the exact minimiser (docs/ml_bias.md: the correction is noisy data's expected bias)
  o.threads = 1;
  const CalibrationResult r = RunBatch(data, run.sensors, o, true, PriorMeans(data, run.sensors));
  BatchProblem bp(data, run.sensors, o, PriorMeans(data, run.sensors));
  bp.Solve();
  const ParameterSpace space = ParameterSpace::Free(data.radar_ids, bp.fixed());
  const BiasInformation info = ComputeBiasInformation(bp);
  const PosteriorCovariance cov(space.Restrict(info.data) + space.Restrict(info.prior));
  ASSERT_EQ(r.space.names, space.names);
  for (size_t k = 0; k < data.radar_ids.size(); ++k)
    for (int b = 0; b < kNumBiases; ++b) EXPECT_NEAR(r.biases[k][b], bp.biases()[k][b], 1e-12);
  EXPECT_LT((r.posterior.matrix() - cov.matrix()).norm(), 1e-12 * cov.matrix().norm());
  EXPECT_EQ(r.time_offsets_s, std::vector<double>(2, 0.0));
}

}  // namespace
}  // namespace radreg
