// End-to-end tests of the batch calibrator on simulated chen2012 runs.
#include "batch/calibrate.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>

#include <ceres/covariance.h>
#include <Eigen/SVD>
#include <gtest/gtest.h>

#include "batch/information.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "sim/simulator.h"

namespace radreg {
namespace {

Problem LoadProblem(const std::string& name) {
  return ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/" + name);
}

SimulatedRun NoiseFree(const Problem& p) {
  SimulationOptions o;
  o.measurement_noise = false;
  return Simulate(p, 0, o);
}

// Sensors with no prior, and the named biases fixed at their true values.
Sensors FixAtTruth(const Problem& p, const std::vector<int>& fixed) {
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
  }
  return s;
}

std::vector<BiasVector> Zeros(size_t n) { return std::vector<BiasVector>(n, BiasVector{}); }

// Noise-free plots are what plots with σ → 0 look like. The pairwise
// formulation removes the mean offset that noise of the stated σ makes in
// each implied position (~r σ², docs/pairwise.md), which noise-free plots
// do not have: for them the sensors must say so. σ / 1000 makes that
// offset 1e-6 of itself (µm) and leaves the relative weights unchanged.
Sensors AsNoiseFree(Sensors s) {
  for (RadarSensor& r : s.radars) {
    r.sigma_range_m *= 1e-3;
    r.sigma_azimuth_rad *= 1e-3;
    r.sigma_elevation_rad *= 1e-3;
  }
  return s;
}

struct Case {
  Formulation formulation;
  ModelKind model;
};

class NoiseFreeRecovery : public ::testing::TestWithParam<Case> {};

// Noise-free chen2012 with yaw, pitch and roll fixed at the truth: the exact
// rotation model recovers every free bias from zero to 1e-6 relative, and so
// does the ABCM linearised about the estimate (at its fixed point its
// prediction is the exact model's, whatever the biases).
TEST_P(NoiseFreeRecovery, RecoversTheTruth) {
  const Problem p = LoadProblem("chen2012.json");
  const SimulatedRun run = NoiseFree(p);
  const Sensors fixed = FixAtTruth(p, {kYaw, kPitch, kRoll});
  const Sensors s = GetParam().formulation == Formulation::kPairwise ? AsNoiseFree(fixed) : fixed;
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  BatchOptions o;
  o.ml_bias_correction = false;  // the exact minimiser (docs/ml_bias.md: the correction is noisy data's expected bias)
  o.formulation = GetParam().formulation;
  o.model = GetParam().model;
  const CalibrationResult r = RunBatch(data, s, o, true, Zeros(data.radar_ids.size()));
  ASSERT_TRUE(r.converged) << r.termination;
  EXPECT_EQ(r.observability.rank, 8);
  EXPECT_TRUE(r.observability.null_space.empty());
  for (size_t k = 0; k < data.radar_ids.size(); ++k) {
    for (int b : {kRange, kRangeGain, kAzimuth, kElevation}) {
      const double truth = p.radars[k].bias[b], est = r.biases[k][b];
      EXPECT_NEAR(est, truth, 1e-6 * std::abs(truth)) << BiasFullName(data.radar_ids[k], b);
    }
  }
  EXPECT_LT(r.cost, 1e-12);
  if (o.model == ModelKind::kAbcm) {
    ASSERT_TRUE(r.model_error.has_value());
    EXPECT_TRUE(r.model_error->shift_computed);
    // At the fixed point the exact model agrees with the ABCM to rounding.
    EXPECT_LT(r.model_error->max_sigma, 1e-6);
    EXPECT_LT(r.model_error->max_shift_sigma, 1e-6);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Formulations, NoiseFreeRecovery,
    ::testing::Values(Case{Formulation::kMl, ModelKind::kRotation},
                      Case{Formulation::kPairwise, ModelKind::kRotation},
                      Case{Formulation::kMl, ModelKind::kAbcm},
                      Case{Formulation::kPairwise, ModelKind::kAbcm}),
    [](const auto& info) {
      return std::string(FormulationName(info.param.formulation)) + "_" + ModelName(info.param.model);
    });

class NoiseFreeAboutZero : public ::testing::TestWithParam<Formulation> {};

// The paper's conversion about zero (--abcm_linearization zero) drops terms
// of second order in the biases (Appendix A), so its noise-free estimate
// errs by O(bias²): halving every bias of the truth divides each error by 4,
// up to the next order (relative O(bias), the 1° attitude biases: 0.0175,
// times the products' coefficients: ±15% allowed). The error is measured
// against the exact (rotation) model's estimate from the same plots with
// the same formulation: that is the truth for ML, and for the consistent
// pairwise formulation it removes its O(σ²) noise-conversion correction
// (present with noise-free data too, independent of the biases), leaving
// only the ABCM's own model error.
TEST_P(NoiseFreeAboutZero, ErrorIsSecondOrderInTheBiases) {
  const Problem full = LoadProblem("chen2012.json");
  double errors[2][2][4];  // [scale][radar][bias]
  for (int h = 0; h < 2; ++h) {
    Problem p = full;
    for (auto& radar : p.radars)
      for (double& v : radar.bias) v *= h == 0 ? 1.0 : 0.5;
    const SimulatedRun run = NoiseFree(p);
    const Sensors s = FixAtTruth(p, {kYaw, kPitch, kRoll});
    const CalibrationData data = PrepareCalibrationData(run.plots, s);
    BatchOptions o;
    o.formulation = GetParam();
    o.model = ModelKind::kAbcmAboutZero;
    const CalibrationResult r = RunBatch(data, s, o, true, Zeros(data.radar_ids.size()));
    ASSERT_TRUE(r.converged) << r.termination;
    o.model = ModelKind::kRotation;
    const CalibrationResult exact = RunBatch(data, s, o, true, Zeros(data.radar_ids.size()));
    ASSERT_TRUE(exact.converged) << exact.termination;
    ASSERT_EQ(data.radar_ids.size(), 2u);
    const int biases[4] = {kRange, kRangeGain, kAzimuth, kElevation};
    for (int k = 0; k < 2; ++k)
      for (int i = 0; i < 4; ++i) errors[h][k][i] = r.biases[k][biases[i]] - exact.biases[k][biases[i]];
    ASSERT_TRUE(r.model_error.has_value());
    EXPECT_GT(r.model_error->max_sigma, 0.0);
  }
  for (int k = 0; k < 2; ++k)
    for (int i = 0; i < 4; ++i) {
      // Errors below 1e-6 of the bias's scale (the solver's tolerance) are
      // not a model error to scale.
      const double scale[4] = {1.0, 1e-5, 1e-5, 1e-5};
      if (std::abs(errors[0][k][i]) < 1e-3 * scale[i]) continue;
      EXPECT_NEAR(errors[0][k][i] / errors[1][k][i], 4.0, 0.6) << "radar " << k << " bias " << i << ": "
                                                              << errors[0][k][i] << " vs " << errors[1][k][i];
    }
}

INSTANTIATE_TEST_SUITE_P(Formulations, NoiseFreeAboutZero,
                         ::testing::Values(Formulation::kMl, Formulation::kPairwise),
                         [](const auto& info) { return std::string(FormulationName(info.param)); });

// chen2012_sway: the platforms' sway tilts the yaw axis away from the
// radar's, so azimuth and yaw separate and the problem is of full rank with
// nothing fixed and no prior; noise-free data are recovered exactly by the
// rotation model and by the ABCM linearised about the estimate.
TEST(Calibrate, SwayIsFullRankAndRecoveredWithNothingFixed) {
  const Problem p = LoadProblem("chen2012_sway.json");
  const SimulatedRun run = NoiseFree(p);
  for (Formulation f : {Formulation::kMl, Formulation::kPairwise}) {
    const Sensors s = f == Formulation::kPairwise ? AsNoiseFree(FixAtTruth(p, {})) : FixAtTruth(p, {});
    const CalibrationData data = PrepareCalibrationData(run.plots, s);
    for (ModelKind m : {ModelKind::kRotation, ModelKind::kAbcm}) {
      BatchOptions o;
      o.ml_bias_correction = false;  // the exact minimiser (docs/ml_bias.md: the correction is noisy data's expected bias)
      o.formulation = f;
      o.model = m;
      const CalibrationResult r = RunBatch(data, s, o, true, Zeros(data.radar_ids.size()));
      ASSERT_TRUE(r.converged) << r.termination;
      EXPECT_EQ(r.observability.rank, 14);
      for (size_t k = 0; k < data.radar_ids.size(); ++k)
        for (int b = 0; b < kNumBiases; ++b) {
          const double truth = p.radars[k].bias[b], est = r.biases[k][b];
          EXPECT_NEAR(est, truth, 1e-6 * std::abs(truth)) << BiasFullName(data.radar_ids[k], b) << " " << FormulationName(f)
                                       << " " << ModelName(m);
        }
    }
  }
}

// Without a prior the azimuth offset and yaw of each radar cannot be told
// apart: the solve still converges, the null space is exactly those pairs,
// their std is null while Δθ − Δϕ is determined.
TEST(Calibrate, RankDeficientWithoutPriorIsReportedHonestly) {
  const Problem p = LoadProblem("chen2012.json");
  const SimulatedRun run = NoiseFree(p);
  const Sensors s = FixAtTruth(p, {kPitch, kRoll});
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  // The paper's ABCM (about zero): Δθ and Δϕ enter only as Δθ − Δϕ (eq.
  // 4), an exact null direction. (In the rotation model with pitch and roll
  // held at 1°, the yaw axis is tilted from the radar's and the pair is
  // separable, weakly; so it is in the ABCM linearised about the estimate,
  // whose frame is the estimate's attitude.)
  BatchOptions o;
  o.model = ModelKind::kAbcmAboutZero;
  const CalibrationResult r = RunBatch(data, s, o, true, Zeros(data.radar_ids.size()));
  EXPECT_TRUE(r.converged) << r.termination;
  ASSERT_EQ(r.observability.null_space.size(), 2u);
  EXPECT_EQ(r.observability.rank, 8);
  for (const NamedDirection& d : r.observability.null_space) {
    ASSERT_GE(d.combination.size(), 2u);
    // Exactly (1, 1)/√2 in the scaled coordinates (equal scales: the two
    // columns of the Jacobian are equal up to sign).
    ASSERT_EQ(d.combination.size(), 2u);
    EXPECT_NEAR(d.combination[0].second, std::sqrt(0.5), 1e-6);
    EXPECT_NEAR(d.combination[1].second, std::sqrt(0.5), 1e-6);
    EXPECT_NE(d.explanation.find("azimuth_minus_yaw_deg"), std::string::npos) << d.explanation;
  }
  for (size_t k = 0; k < 2; ++k) {
    EXPECT_FALSE(r.Std(r.space.Find(k, kAzimuth)).has_value());
    EXPECT_FALSE(r.Std(r.space.Find(k, kYaw)).has_value());
    EXPECT_TRUE(r.Std(r.space.Find(k, kRange)).has_value());
    Eigen::VectorXd c = Eigen::VectorXd::Zero(r.space.size());
    c[r.space.Find(k, kAzimuth)] = 1.0;
    c[r.space.Find(k, kYaw)] = -1.0;
    ASSERT_TRUE(r.posterior.Std(c).has_value());
    // Noise-free: Δθ − Δϕ recovered (to the ABCM's model error) though
    // neither is on its own.
    EXPECT_NEAR(r.biases[k][kAzimuth] - r.biases[k][kYaw],
                p.radars[k].bias[kAzimuth] - p.radars[k].bias[kYaw], DegToRad(0.05));
  }
}

// The paper's scenario without a prior, at the truth: the exact null space
// is each radar's azimuth against its yaw; the weakest determined direction
// (λ ≈ 1e-6 λmax, σ ≈ 1e-3 σmax) is a common rotation of both radars about
// an axis near the baseline.
TEST(Observe, Chen2012NullSpaceAndWeakestDirection) {
  const Problem p = LoadProblem("chen2012.json");
  const SimulatedRun run = NoiseFree(p);
  Sensors s = FixAtTruth(p, {});
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  std::vector<BiasVector> truth;
  for (const auto& r : p.radars) truth.push_back(r.bias);
  const CalibrationResult r = RunBatch(data, s, BatchOptions{}, false, truth);
  EXPECT_EQ(r.observability.parameters, 14);
  EXPECT_EQ(r.observability.rank, 12);
  ASSERT_EQ(r.observability.null_space.size(), 2u);
  for (const NamedDirection& d : r.observability.null_space) {
    // Azimuth and yaw of one radar carry > 99% of the direction.
    const std::string& a = d.combination[0].first;
    const std::string& b = d.combination[1].first;
    EXPECT_EQ(a.substr(0, 3), b.substr(0, 3));
    EXPECT_GT(d.combination[0].second * d.combination[0].second +
                  d.combination[1].second * d.combination[1].second, 0.99);
    EXPECT_LT(d.relative, 1e-6);
  }
  ASSERT_FALSE(r.observability.weak.empty());
  const NamedDirection& weakest = r.observability.weak.back();
  EXPECT_GT(weakest.relative, 1e-4);
  EXPECT_LT(weakest.relative, 1e-2);
  EXPECT_NE(weakest.explanation.find("common rotation"), std::string::npos) << weakest.explanation;
  EXPECT_NE(weakest.explanation.find("baseline"), std::string::npos) << weakest.explanation;
  double attitude = 0;
  for (const auto& [name, v] : weakest.combination)
    if (name.find("pitch") != std::string::npos || name.find("roll") != std::string::npos) attitude += v * v;
  EXPECT_GT(attitude, 0.7);
}

// The information radreg reports (the fast path: the target positions
// eliminated inside its cost function, analytic Jacobians) is the inverse
// of Ceres' own covariance of the biases, computed independently: DENSE_SVD
// of the Jacobian of the joint problem in biases AND target positions (the
// auto-differentiated reference, BatchOptions::reference_autodiff), the
// targets marginalised by Ceres, not by radreg, at the reference's own
// solution.
TEST(Information, MatchesCeresCovariance) {
  const Problem p = LoadProblem("chen2012.json");
  const SimulatedRun run = Simulate(p, 3, SimulationOptions{});
  const Sensors s = run.sensors;  // the paper's prior: full rank
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  // One thread each: Ceres' multi-threaded evaluation sums the threads'
  // parts in the order they finish, so where the reference's solver stops
  // (and the covariance compared there) moved by a few 1e-11 relative from
  // run to run, more under load; on one thread the test sees the same
  // numbers every time.
  BatchOptions ro;
  ro.reference_autodiff = true;
  ro.threads = 1;
  BatchProblem reference(data, s, ro, PriorMeans(data, s));
  ASSERT_EQ(reference.Solve().termination_type, ceres::CONVERGENCE);
  ASSERT_GT(reference.num_target_blocks(), 100);
  // The fast path moved to the reference's solution (its targets then at
  // their optimum for those biases, as the reference's are).
  BatchOptions fo;
  fo.threads = 1;
  BatchProblem fast(data, s, fo, PriorMeans(data, s));
  fast.Solve();
  ASSERT_NE(fast.ml_normal_equations(), nullptr);
  fast.SetBiases(reference.biases());
  const BiasInformation info = ComputeBiasInformation(fast);
  const Eigen::MatrixXd ours = (info.data + info.prior).inverse();

  // The joint Jacobian (every plot's 3 residuals and the priors, by every
  // bias and target coordinate) and its condition number.
  ceres::CRSMatrix crs;
  double cost = 0;
  ASSERT_TRUE(reference.problem().Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, &crs));
  Eigen::MatrixXd jacobian = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int r = 0; r < crs.num_rows; ++r)
    for (int k = crs.rows[r]; k < crs.rows[r + 1]; ++k) jacobian(r, crs.cols[k]) = crs.values[k];
  ASSERT_EQ(jacobian.cols(), 14 + 3 * reference.num_target_blocks());
  // Columns scaled to unit norm: Jacobi SVD (Ceres' DENSE_SVD is Eigen's
  // JacobiSVD) is accurate to eps times the condition number of the
  // column-scaled matrix, not of the raw one (Demmel & Veselić, SIAM J.
  // Matrix Anal. Appl. 13(4), 1992, doi 10.1137/0613074): metres next to
  // radians cost nothing.
  const Eigen::VectorXd column_norms = jacobian.colwise().norm().transpose();
  const Eigen::MatrixXd scaled = jacobian * column_norms.cwiseInverse().asDiagonal();
  const Eigen::BDCSVD<Eigen::MatrixXd> jsvd(scaled);
  const Eigen::VectorXd sv = jsvd.singularValues();
  const double condition = sv[0] / sv[sv.size() - 1];
  RecordProperty("scaled_jacobian_condition", std::to_string(condition));

  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  // Metres next to radians: well posed, but the raw joint Jacobian's
  // condition number is ~3e8 (Ceres' default cut is on its reciprocal).
  co.min_reciprocal_condition_number = 1e-20;
  ceres::Covariance cov(co);
  const double* b0 = reference.biases()[0].data();
  const double* b1 = reference.biases()[1].data();
  const std::vector<std::pair<const double*, const double*>> blocks = {{b0, b0}, {b0, b1}, {b1, b1}};
  ASSERT_TRUE(cov.Compute(blocks, &reference.problem()));
  Eigen::MatrixXd theirs(14, 14);
  double tmp[49];
  const double* bb[2] = {b0, b1};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      cov.GetCovarianceBlock(bb[i], bb[j], tmp);
      for (int a = 0; a < 7; ++a)
        for (int c = 0; c < 7; ++c) theirs(7 * i + a, 7 * j + c) = tmp[7 * a + c];
    }
  // Ceres' SVD: the covariance it inverts is exact for a Jacobian whose
  // columns are perturbed by ~eps of their norms, which moves (JᵀJ)⁻¹ by
  // ~2 eps cond(J D⁻¹) relative (D the column norms, above); ours inverts the Schur complement (rounding eps times the
  // scaled information's condition number, far smaller) of a Jacobian from
  // other arithmetic (analytic against autodiff: 1e-9, the fast path's
  // bound against the reference, tests/batch/fast_path_test.cc).
  const double tolerance = std::max(1e-9, 10 * 2 * condition * std::numeric_limits<double>::epsilon());
  EXPECT_LT(tolerance, 1e-6) << "the joint problem is not that ill-conditioned: a bug";
  double worst = 0;
  for (int i = 0; i < 14; ++i)
    for (int j = 0; j < 14; ++j) {
      const double scale = std::sqrt(theirs(i, i) * theirs(j, j));
      worst = std::max(worst, std::abs(ours(i, j) - theirs(i, j)) / scale);
      EXPECT_NEAR(ours(i, j), theirs(i, j), tolerance * scale) << i << "," << j << " condition " << condition;
    }
  std::printf("scaled joint Jacobian condition %.3g, tolerance %.3g, worst %.3g\n", condition, tolerance, worst);
}

// Noisy chen2012 runs with the paper's prior and, in each run, true biases
// drawn from that prior (so that the MAP estimate's error has exactly the
// posterior covariance in the linear-Gaussian limit): the RMS error over
// independent runs agrees with the reported std for every parameter and
// the derived quantities, and every estimate lies within 4σ of its truth.
TEST(Calibrate, ReportedStdMatchesSpreadOverRuns) {
  const Problem base = LoadProblem("chen2012.json");
  constexpr int kRuns = 40;
  const int n = 14;
  std::mt19937_64 rng(77);
  std::normal_distribution<double> normal;  // test-only draws; the simulator has its own
  Eigen::VectorXd ss = Eigen::VectorXd::Zero(n + 2), var = Eigen::VectorXd::Zero(n + 2);
  for (int k = 0; k < kRuns; ++k) {
    Problem p = base;
    for (auto& r : p.radars)
      for (int b = 0; b < kNumBiases; ++b) r.bias[b] = r.sensor.prior_mean[b] + *r.sensor.prior_std[b] * normal(rng);
    const SimulatedRun run = Simulate(p, 100 + k, SimulationOptions{});
    const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
    const CalibrationResult r = RunBatch(data, run.sensors, BatchOptions{}, true, PriorMeans(data, run.sensors));
    ASSERT_TRUE(r.converged) << "run " << 100 + k << ": " << r.termination;
    for (int i = 0; i < n; ++i) {
      const double e = r.biases[r.space.radar[i]][r.space.bias[i]] - p.radars[r.space.radar[i]].bias[r.space.bias[i]];
      const auto s = r.Std(i);
      ASSERT_TRUE(s.has_value());
      EXPECT_LT(std::abs(e), 4.0 * *s) << r.space.names[i] << " run " << 100 + k;
      ss[i] += e * e;
      var[i] += *s * *s;
    }
    for (int radar = 0; radar < 2; ++radar) {  // Δθ − Δϕ of each radar
      Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
      c[r.space.Find(radar, kAzimuth)] = 1.0;
      c[r.space.Find(radar, kYaw)] = -1.0;
      const double e = (r.biases[radar][kAzimuth] - r.biases[radar][kYaw]) -
                       (p.radars[radar].bias[kAzimuth] - p.radars[radar].bias[kYaw]);
      const double s = *r.posterior.Std(c);
      EXPECT_LT(std::abs(e), 4.0 * s);
      ss[n + radar] += e * e;
      var[n + radar] += s * s;
    }
  }
  for (int i = 0; i < n + 2; ++i) {
    // The RMS of kRuns N(0, σ²) errors is σ (1 ± 1/sqrt(2 kRuns) = ± 0.11):
    // a band of about ±4 of those.
    const double ratio = std::sqrt(ss[i] / var[i]);
    EXPECT_GT(ratio, 0.55) << i;
    EXPECT_LT(ratio, 1.45) << i;
  }
}

// The ABCM and the rotation model give nearly the same answer on chen2012.
// ML: the ABCM's equivalent errors are taken at the target's estimated
// position (eqs. 3-5), and the two agree to a small fraction of a σ in
// every parameter (20 runs measured: RMS 0.06σ, worst 0.18σ in gross
// range). Pairwise: eq. 6 takes them at the noisy measured point, and the
// noise acting through them moves the solution along the weak directions
// (20 runs: RMS 0.23σ, worst 0.73σ in gross range) — still inside 1σ.
TEST(Calibrate, AbcmAgreesWithRotationWithinTheirStd) {
  const Problem p = LoadProblem("chen2012.json");
  for (Formulation f : {Formulation::kMl, Formulation::kPairwise}) {
    const double bound = f == Formulation::kMl ? 0.3 : 1.0;
    for (int run_index : {0, 1, 2, 3}) {
      const SimulatedRun run = Simulate(p, run_index, SimulationOptions{});
      const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
      BatchOptions rot, abcm;
      rot.formulation = abcm.formulation = f;
      abcm.model = ModelKind::kAbcm;
      const CalibrationResult a = RunBatch(data, run.sensors, rot, true, PriorMeans(data, run.sensors));
      const CalibrationResult b = RunBatch(data, run.sensors, abcm, true, PriorMeans(data, run.sensors));
      ASSERT_TRUE(a.converged && b.converged);
      auto value = [&](const CalibrationResult& r, const Eigen::VectorXd& v) {
        double x = 0;
        for (int i = 0; i < r.space.size(); ++i) x += v[i] * r.biases[r.space.radar[i]][r.space.bias[i]];
        return x;
      };
      std::vector<Eigen::VectorXd> quantities;
      for (int i = 0; i < a.space.size(); ++i) quantities.push_back(Eigen::VectorXd::Unit(a.space.size(), i));
      for (int radar = 0; radar < 2; ++radar) {
        Eigen::VectorXd c = Eigen::VectorXd::Zero(a.space.size()), g = c;
        c[a.space.Find(radar, kAzimuth)] = 1.0;
        c[a.space.Find(radar, kYaw)] = -1.0;
        g[a.space.Find(radar, kRange)] = 1.0;
        g[a.space.Find(radar, kRangeGain)] = data.mean_range_m[radar];
        quantities.push_back(c);
        quantities.push_back(g);
      }
      for (size_t q = 0; q < quantities.size(); ++q) {
        const double d = value(a, quantities[q]) - value(b, quantities[q]);
        EXPECT_LT(std::abs(d), bound * *a.posterior.Std(quantities[q]))
            << FormulationName(f) << " run " << run_index << " quantity " << q;
      }
    }
  }
}

}  // namespace
}  // namespace radreg
