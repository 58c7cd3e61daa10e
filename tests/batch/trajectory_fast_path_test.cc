// The trajectory formulation's fast path (batch/reduced/trajectory_normal_equations.h)
// against the joint problem Ceres' Schur solver eliminates
// (BatchOptions::reference_autodiff): the spline basis is the same set of
// trajectories, the band factorisation solves what the dense one does, and
// both give the same information at the same point and the same minimum.
#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "batch/reduced/band_cholesky.h"
#include "batch/calibrate.h"
#include "batch/trajectory_problem.h"
#include "batch/trajectory_test_support.h"
#include "cli/calibrate.h"
#include "residuals/trajectory.h"
#include "sim/simulator.h"

namespace radreg {
namespace {

using testing::LoadTestProblem;

// The spline coefficients describe the block's trajectory: positions and
// velocities agree everywhere (extrapolated ends included), and the two
// conversions are inverse.
TEST(WhiteAccelerationGrid, SplineBasisIsTheSameTrajectories) {
  const WhiteAccelerationGrid grid(-4.8, 4.8, 25);
  std::mt19937_64 rng(11);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<double> block(grid.block_size()), c(grid.block_size()), back(grid.block_size());
  for (int a = 0; a < 3; ++a) block[a] = 3e4 * n(rng), block[3 + a] = 200 * n(rng);
  for (int i = 6; i < grid.block_size(); ++i) block[i] = n(rng);
  grid.SplineFromBlock(block.data(), c.data());
  grid.BlockFromSpline(c.data(), back.data());
  for (int i = 0; i < grid.block_size(); ++i) EXPECT_NEAR(back[i], block[i], 1e-9 * (1.0 + std::abs(block[i]))) << i;
  std::uniform_real_distribution<double> u(-10.0, 130.0);
  for (int k = 0; k < 300; ++k) {
    const double t = k < 26 ? -4.8 + 4.8 * k : u(rng);
    Eigen::Vector3d p, v;
    grid.Evaluate(block.data(), t, &p, &v);
    double b[3], db[3];
    const int i = grid.SplineBasis(t, b, db);
    Eigen::Vector3d ps = Eigen::Vector3d::Zero(), vs = Eigen::Vector3d::Zero();
    for (int j = 0; j < 3; ++j) {
      ps += b[j] * Eigen::Map<const Eigen::Vector3d>(&c[3 * (i + j)]);
      vs += db[j] * Eigen::Map<const Eigen::Vector3d>(&c[3 * (i + j)]);
    }
    EXPECT_LT((ps - p).norm(), 1e-9 * (1.0 + p.norm())) << t;
    EXPECT_LT((vs - v).norm(), 1e-9 * (1.0 + v.norm())) << t;
  }
}

// The band Cholesky solves what Eigen's dense LLT solves, and refuses an
// indefinite matrix.
TEST(BandMatrix, SolvesAsDenseCholesky) {
  const int n = 60, p = 8;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(3 * n, n);
  for (int r = 0; r < 3 * n; ++r) {
    const int c0 = std::min(n - p - 1, r / 3);
    for (int c = c0; c <= c0 + p; ++c) j(r, c) = g(rng);
  }
  const Eigen::MatrixXd a = j.transpose() * j;
  BandMatrix band(n, p);
  for (int c = 0; c < n; ++c)
    for (int r = c; r <= std::min(n - 1, c + p); ++r) band(r, c) = a(r, c);
  EXPECT_LT((band.Dense() - a).norm(), 1e-15 * a.norm());
  ASSERT_TRUE(band.Factorize());
  Eigen::VectorXd x = Eigen::VectorXd::NullaryExpr(n, [&]() { return g(rng); });
  const Eigen::VectorXd expected = a.llt().solve(x);
  band.Solve(x);
  EXPECT_LT((x - expected).norm(), 1e-10 * expected.norm());
  BandMatrix indefinite(2, 1);
  indefinite(0, 0) = 1.0, indefinite(1, 0) = 2.0, indefinite(1, 1) = 1.0;
  EXPECT_FALSE(indefinite.Factorize());
}

BatchOptions Options(const Problem& p, bool reference_autodiff) {
  BatchOptions o;
  o.formulation = Formulation::kTrajectory;
  o.trajectory.interval_s = p.scan_interval_s;
  o.trajectory.frame_origin = p.fusion_center;
  o.reference_autodiff = reference_autodiff;
  o.threads = 1;
  return o;
}

// Same information at the same point (the start: straight-line
// trajectories, biases and offsets off the truth), with and without the
// reference, and with held axes (σ = 0); then the same minimum, both polished (PolishMinimum): every
// estimate within 1e-6 σ, the trajectories within 1 mm, the covariance to
// 1e-6. Noisy chen2012_adsb, 30 scans (the joint problem needs ~10 s).
TEST(TrajectoryFastPath, MatchesTheJointProblem) {
  Problem p = LoadTestProblem("chen2012_adsb.json");
  p.scans = 30;
  const SimulatedRun run = Simulate(p, 2, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  // Held axes: the vertical of every target (σ_up = 0: a straight line in
  // Up, the band bordered), and all three of T1 (constant velocity).
  Sensors held = run.sensors;
  held.target_motion["default"].accel_noise_mps2 = {1.0, 1.0, 0.0};
  for (const std::string& id : data.target_ids) held.target_motion[id].accel_noise_mps2 = {1.0, 1.0, 0.0};
  held.target_motion["T1"].accel_noise_mps2 = {0.0, 0.0, 0.0};
  for (int variant = 0; variant < 3; ++variant) {
    const bool with_reference = variant == 1;
    const Sensors& sensors = variant == 2 ? held : run.sensors;
    BatchOptions fast_o = Options(p, false), joint_o = Options(p, true);
    if (with_reference) {
      fast_o.trajectory.reference = ReferencePoints(run.reference, data);
      joint_o.trajectory.reference = fast_o.trajectory.reference;
    }
    const std::vector<BiasVector> start = PriorMeans(data, sensors);
    TrajectoryProblem fast(data, sensors, fast_o, start, {});
    TrajectoryProblem joint(data, sensors, joint_o, start, {});
    ASSERT_TRUE(fast.fast_path());
    ASSERT_FALSE(joint.fast_path());
    const BiasInformation fi = fast.Information(), ji = joint.Information();
    EXPECT_LT((fi.data - ji.data).norm(), 1e-9 * ji.data.norm()) << variant;
    EXPECT_LT((fi.prior - ji.prior).norm(), 1e-12 * (1.0 + ji.prior.norm()));

    const ceres::Solver::Summary fs = fast.Solve();
    const ceres::Solver::Summary js = joint.Solve();
    // The joint problem stops at Ceres' function tolerance (1e-10 for this
    // formulation, trajectory_problem.cc: ~1e-4 σ from the minimum along
    // the weakest directions); polished as the fast path is, both locate
    // the minimum to ~1e-8 σ.
    const PolishSummary jp = PolishMinimum(&joint.problem(), 1);
    std::printf("variant %d: fast %d iterations + %d polish steps, cost %.12g; joint %d iterations + %d, cost %.12g\n",
                variant, static_cast<int>(fs.iterations.size()) - 1, fast.polish().steps, fs.final_cost,
                static_cast<int>(js.iterations.size()) - 1, jp.steps, js.final_cost);
    ASSERT_TRUE(fs.IsSolutionUsable() && js.IsSolutionUsable());
    EXPECT_NEAR(fs.final_cost, js.final_cost, 1e-9 * js.final_cost);
    const ParameterSpace space = ParameterSpace::Free(data.radar_ids, fast.fixed(), fast.time_offset_free());
    const BiasInformation fi2 = fast.Information(), ji2 = joint.Information();
    const PosteriorCovariance fc(space.Restrict(fi2.data) + space.Restrict(fi2.prior));
    const PosteriorCovariance jc(space.Restrict(ji2.data) + space.Restrict(ji2.prior));
    for (int i = 0; i < space.size(); ++i) {
      const int r = space.radar[i], b = space.bias[i];
      const double f = b == kTimeOffset ? fast.time_offsets()[r] : fast.biases()[r][b];
      const double j = b == kTimeOffset ? joint.time_offsets()[r] : joint.biases()[r][b];
      const double sd = std::sqrt(jc.matrix()(i, i));
      std::printf("  %-22s (fast - joint)/σ %+.2e\n", space.names[i].c_str(), (f - j) / sd);
      EXPECT_LT(std::abs(f - j), 1e-6 * sd) << space.names[i];
    }
    EXPECT_LT((fc.matrix() - jc.matrix()).norm(), 1e-6 * jc.matrix().norm());
    for (size_t t = 0; t < fast.targets().size(); ++t) {
      Eigen::Vector3d a, b;
      ASSERT_TRUE(fast.TargetEcef(fast.targets()[t].target, 60.0, &a));
      ASSERT_TRUE(joint.TargetEcef(joint.targets()[t].target, 60.0, &b));
      EXPECT_LT((a - b).norm(), 1e-3) << t;
    }
  }
}

}  // namespace
}  // namespace radreg
