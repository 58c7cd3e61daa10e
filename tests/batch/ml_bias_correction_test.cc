// The ML bias correction (BatchOptions::ml_bias_correction,
// MlNormalEquations::ProfileScoreBias, docs/ml_bias.md).
//
// The per-instant ML estimates a target position per group along with the
// biases; with a fixed number of plots per position its profile score has
// an expectation of O(σ²) per group at the true biases,
//   E[g] = Σ_g ½ (P J_b)ᵀ h,  h = Σ_ij (H_xx⁻¹)_ij ∂²e/∂t_i∂t_j,
// which does not average out. These tests check (1) the second
// derivatives (nested Jets through the model's templates) against a closed
// form, (2) the formula against a Monte Carlo mean of the score at the
// truth, (3) that the corrected estimator is unbiased where the plain one
// is not.
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "batch/calibrate.h"
#include "batch/reduced/ml_normal_equations.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "residuals/hessian_jet.h"
#include "residuals/ml_residual.h"
#include "residuals/plot_models.h"
#include "sim/simulator.h"
#include "sim/straight_aircraft.h"

namespace radreg {
namespace {

Problem Chen2012() { return ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json"); }

// chen2012's ships, `targets` straight-flying aircraft × `scans` scans,
// noise scaled by `noise`.
Problem ManyGroups(int targets, int scans, double noise, unsigned seed) {
  Problem p = Chen2012();
  p.scans = scans;
  p.scan_interval_s = 5.0;
  for (auto& r : p.radars) {
    r.sensor.sigma_range_m *= noise;
    r.sensor.sigma_azimuth_rad *= noise;
    r.sensor.sigma_elevation_rad *= noise;
  }
  p.targets = StraightAircraft(targets, seed);
  return p;
}

// The true biases in the order of data.radar_ids.
std::vector<BiasVector> TruthFor(const CalibrationData& data, const Truth& truth) {
  std::vector<BiasVector> b;
  for (const std::string& id : data.radar_ids) b.push_back(truth.biases[truth.RadarIndex(id)]);
  return b;
}

// (1) The nested Jets' second derivatives of the predicted range,
// (1 + kr)|p| + Δr with p = T_p2ENUᵀ x (stabilised: a rotation by the
// attitude biases, |p| = |x|), against the closed form
// (1 + kr) (I - u uᵀ) / |x|, u = x / |x|; of the predicted azimuth and
// elevation against their symmetry; first derivatives and values against
// Ceres' plain Jets.
TEST(MlBiasCorrection, NestedJetsGiveTheSecondDerivatives) {
  PlotGeometry g;
  g.attitude = ReportedAttitude{};
  const double bias[kNumBiases] = {150.0, 0.3e-3, 0.01, -0.02, 0.004, -0.003, 0.002};
  const Eigen::Vector3d x(70000.0, 90000.0, 6000.0);
  Vec3<HessianJet> xj;
  for (int i = 0; i < 3; ++i) xj[i] = HessianJet::Seed(x[i], i);
  HessianJet bj[kNumBiases];
  for (int k = 0; k < kNumBiases; ++k) bj[k] = HessianJet(bias[k]);
  const Polar<HessianJet> p = RotationModel::Predict(g, xj, bj);

  const double r = x.norm();
  const Eigen::Vector3d u = x / r;
  const Eigen::Matrix3d expected =
      (1.0 + bias[kRangeGain]) * (Eigen::Matrix3d::Identity() - u * u.transpose()) / r;
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(p.range.Hessian(i, k), expected(i, k), 1e-12 * expected.norm()) << i << k;

  using J = ceres::Jet<double, 3>;
  Vec3<J> xp;
  for (int i = 0; i < 3; ++i) xp[i] = J(x[i], i);
  J bp[kNumBiases];
  for (int k = 0; k < kNumBiases; ++k) bp[k] = J(bias[k]);
  const Polar<J> q = RotationModel::Predict(g, xp, bp);
  const HessianJet* pc[3] = {&p.range, &p.azimuth, &p.elevation};
  const J* qc[3] = {&q.range, &q.azimuth, &q.elevation};
  for (int c = 0; c < 3; ++c) {
    EXPECT_DOUBLE_EQ(pc[c]->Value(), qc[c]->a);
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(pc[c]->Gradient(i), qc[c]->v[i], 1e-14 * qc[c]->v.norm());
    // Symmetric (mixed partials in either order), and not all zero.
    double norm = 0.0;
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) norm = std::max(norm, std::abs(pc[c]->Hessian(i, k)));
    EXPECT_GT(norm, 0.0);
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < i; ++k) EXPECT_NEAR(pc[c]->Hessian(i, k), pc[c]->Hessian(k, i), 1e-12 * norm);
  }
  // The azimuth is homogeneous of degree 0 in x (it does not change along
  // the line of sight), so x·∇θ = 0 and, differentiating, H x = -∇θ
  // (Euler's identity): a check of the angles' second derivatives.
  Eigen::Vector3d hx = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) hx[i] += p.azimuth.Hessian(i, k) * x[k];
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(hx[i], -p.azimuth.Gradient(i), 1e-12 * std::abs(q.azimuth.v.norm()));
}

// (2) ProfileScoreBias against the Monte Carlo mean of the reduced gradient
// at the true biases, both models. Over M independent runs the mean of g
// has covariance H/M (H the reduced information: Cov g = H at the truth),
// so each component must be within 4 sqrt(H_kk / M) of the predicted bias
// (the prediction's own run-to-run spread, through the solved targets, is
// second order: it is averaged too). The test can fail: some component's
// predicted bias must be beyond 6 of those stds (zero would fail).
TEST(MlBiasCorrection, PredictsTheMeanOfTheScoreAtTheTruth) {
  const int kRuns = 24;
  for (ModelKind model : {ModelKind::kRotation, ModelKind::kAbcm}) {
    const Problem p = ManyGroups(100, 100, 4.0, 7);
    Eigen::VectorXd mean_g, mean_b, h_diag;
    for (int run = 0; run < kRuns; ++run) {
      const SimulatedRun sim = Simulate(p, run, SimulationOptions{});
      const CalibrationData data = PrepareCalibrationData(sim.plots, sim.sensors);
      const std::vector<BiasVector> truth = TruthFor(data, sim.truth);
      BatchOptions o;
      o.formulation = Formulation::kMl;
      o.model = model;
      const BatchProblem bp(data, sim.sensors, o, truth);
      const MlNormalEquations* ml = bp.ml_normal_equations();
      ASSERT_NE(ml, nullptr);
      std::vector<const double*> slots;
      for (int r : ml->slot_radars()) slots.push_back(truth[r].data());
      const NormalEquations ne = ml->Accumulate(slots.data(), true);
      const MlNormalEquations::ScoreBias sb = ml->ProfileScoreBias(slots.data());
      // Ill-conditioned groups (a target next to a radar's vertical axis)
      // are left out: a handful of the 10⁴.
      EXPECT_LE(sb.groups_left_out, ml->num_groups() / 1000);
      if (run == 0) {
        mean_g = Eigen::VectorXd::Zero(ne.jtr.size());
        mean_b = mean_g;
        h_diag = ne.jtj.diagonal();
      }
      mean_g += ne.jtr / kRuns;
      mean_b += sb.b / kRuns;
    }
    const Eigen::VectorXd sd = (h_diag / kRuns).cwiseSqrt();
    for (int k = 0; k < mean_g.size(); ++k) {
      if (!(sd[k] > 0.0)) continue;
      EXPECT_LT(std::abs(mean_g[k] - mean_b[k]), 4.0 * sd[k])
          << ModelName(model) << " component " << k << ": mean g " << mean_g[k] << ", predicted " << mean_b[k]
          << ", sd " << sd[k];
    }
    // Somewhere the predicted bias is beyond 6 stds of the mean, so that a
    // prediction of zero (or of a wrong size) fails the comparison above.
    double strongest = 0.0;
    for (int k = 0; k < mean_g.size(); ++k)
      if (sd[k] > 0.0) strongest = std::max(strongest, std::abs(mean_b[k]) / sd[k]);
    EXPECT_GT(strongest, 6.0) << ModelName(model);
    for (int slot = 0; slot < 2; ++slot)
      for (int q : {kRange, kRangeGain}) {
        const int k = kNumBiases * slot + q;
        std::printf("%s slot %d %s: mean g %.4g, predicted %.4g, sd of the mean %.3g\n", ModelName(model), slot,
                    kBiasNames[q], mean_g[k], mean_b[k], sd[k]);
      }
  }
}

// (3) The estimator: chen2012's ships, 100 aircraft × 200 scans (4·10⁴
// plots), 4× its noise (σ√N 2.5 times the 10⁵-plot study's, where the
// plain ML's range gains were off by +1.0σ and +1.3σ). Over R runs the
// mean of (estimate - truth) / std of an unbiased estimator with an honest
// std is 0 ± 1/√R: the corrected estimate's must be within 3/√R on the
// range offsets and gains of both radars, where the bias is (docs/ml_bias.md);
// the plain estimate's (the correction subtracted back) beyond 3/√R on at
// least one of them, or the test could not tell the two apart.
TEST(MlBiasCorrection, RemovesTheBiasOfTheEstimate) {
  const int kRuns = 12;
  const Problem p = ManyGroups(100, 200, 4.0, 20120406);
  const int quantities[] = {kRange, kRangeGain};
  double corrected[2][2] = {{0, 0}, {0, 0}}, plain[2][2] = {{0, 0}, {0, 0}};
  for (int run = 0; run < kRuns; ++run) {
    const SimulatedRun sim = Simulate(p, run, SimulationOptions{});
    const CalibrationData data = PrepareCalibrationData(sim.plots, sim.sensors);
    const std::vector<BiasVector> truth = TruthFor(data, sim.truth);
    BatchOptions o;
    o.formulation = Formulation::kMl;
    const CalibrationResult r = RunBatch(data, sim.sensors, o, true, PriorMeans(data, sim.sensors));
    ASSERT_TRUE(r.converged) << r.termination;
    ASSERT_TRUE(r.ml_bias_correction.has_value());
    ASSERT_TRUE(r.ml_bias_correction->applied) << r.ml_bias_correction->note;
    for (int radar = 0; radar < 2; ++radar)
      for (int q = 0; q < 2; ++q) {
        const int i = r.space.Find(radar, quantities[q]);
        ASSERT_GE(i, 0);
        const double sd = *r.Std(i);
        const double err = (r.biases[radar][quantities[q]] - truth[radar][quantities[q]]) / sd;
        corrected[radar][q] += err / kRuns;
        plain[radar][q] += (err - r.ml_bias_correction->shift_sigma[i]) / kRuns;
      }
  }
  const double limit = 3.0 / std::sqrt(static_cast<double>(kRuns));
  double plain_worst = 0.0;
  for (int radar = 0; radar < 2; ++radar)
    for (int q = 0; q < 2; ++q) {
      std::printf("R%d %s: mean error corrected %+.2f, plain %+.2f (std units, ±%.2f)\n", radar + 1,
                  kBiasNames[quantities[q]], corrected[radar][q], plain[radar][q], 1.0 / std::sqrt(1.0 * kRuns));
      EXPECT_LT(std::abs(corrected[radar][q]), limit) << "R" << radar + 1 << " " << kBiasNames[quantities[q]];
      plain_worst = std::max(plain_worst, std::abs(plain[radar][q]));
    }
  EXPECT_GT(plain_worst, limit);
}

}  // namespace
}  // namespace radreg
