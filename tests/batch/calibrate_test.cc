// End-to-end tests of the batch calibrator on simulated chen2012 runs.
#include "batch/calibrate.h"

#include <algorithm>
#include <cmath>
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
// rotation model recovers every free bias from zero to 1e-6 relative; the
// ABCM to within its O(bias²) model error.
TEST_P(NoiseFreeRecovery, RecoversTheTruth) {
  const Problem p = LoadProblem("chen2012.json");
  const SimulatedRun run = NoiseFree(p);
  const Sensors fixed = FixAtTruth(p, {kYaw, kPitch, kRoll});
  const Sensors s = GetParam().formulation == Formulation::kPairwise ? AsNoiseFree(fixed) : fixed;
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  BatchOptions o;
  o.formulation = GetParam().formulation;
  o.model = GetParam().model;
  const CalibrationResult r = RunBatch(data, s, o, true, Zeros(data.radar_ids.size()));
  ASSERT_TRUE(r.converged) << r.termination;
  EXPECT_EQ(r.observability.rank, 8);
  EXPECT_TRUE(r.observability.null_space.empty());
  for (size_t k = 0; k < data.radar_ids.size(); ++k) {
    for (int b : {kRange, kRangeGain, kAzimuth, kElevation}) {
      const double truth = p.radars[k].bias[b], est = r.biases[k][b];
      if (o.model == ModelKind::kRotation) {
        EXPECT_NEAR(est, truth, 1e-6 * std::abs(truth)) << BiasFullName(data.radar_ids[k], b);
      } else {
        // The ABCM drops terms of second order in the 1° attitude biases
        // (0.0175 rad): relative position errors ~3e-4, so ~3e-4 of the
        // range (30 m at 100 km) and a few hundredths of a degree in angle.
        // A factor 4 on that budget.
        const double tol = b == kRange ? 120.0 : b == kRangeGain ? 1.2e-3 : DegToRad(0.1);
        EXPECT_NEAR(est, truth, tol) << BiasFullName(data.radar_ids[k], b);
      }
    }
  }
  if (o.model == ModelKind::kRotation) {
    EXPECT_LT(r.cost, 1e-12);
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

// chen2012_sway: the platforms' sway tilts the yaw axis away from the
// radar's, so azimuth and yaw separate and the problem is of full rank with
// nothing fixed and no prior; noise-free data are recovered exactly by the
// rotation model, to its O(bias²) error by the ABCM.
TEST(Calibrate, SwayIsFullRankAndRecoveredWithNothingFixed) {
  const Problem p = LoadProblem("chen2012_sway.json");
  const SimulatedRun run = NoiseFree(p);
  for (Formulation f : {Formulation::kMl, Formulation::kPairwise}) {
    const Sensors s = f == Formulation::kPairwise ? AsNoiseFree(FixAtTruth(p, {})) : FixAtTruth(p, {});
    const CalibrationData data = PrepareCalibrationData(run.plots, s);
    for (ModelKind m : {ModelKind::kRotation, ModelKind::kAbcm}) {
      BatchOptions o;
      o.formulation = f;
      o.model = m;
      const CalibrationResult r = RunBatch(data, s, o, true, Zeros(data.radar_ids.size()));
      ASSERT_TRUE(r.converged) << r.termination;
      EXPECT_EQ(r.observability.rank, 14);
      for (size_t k = 0; k < data.radar_ids.size(); ++k)
        for (int b = 0; b < kNumBiases; ++b) {
          const double truth = p.radars[k].bias[b], est = r.biases[k][b];
          const double tol = m == ModelKind::kRotation
                                 ? 1e-6 * std::abs(truth)
                                 : (b == kRange ? 150.0 : b == kRangeGain ? 2e-3 : DegToRad(0.3));
          EXPECT_NEAR(est, truth, tol) << BiasFullName(data.radar_ids[k], b) << " " << FormulationName(f)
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
  // The ABCM: Δθ and Δϕ enter only as Δθ − Δϕ (eq. 4), an exact null
  // direction. (In the rotation model with pitch and roll held at 1°, the
  // yaw axis is tilted from the radar's and the pair is separable, weakly.)
  BatchOptions o;
  o.model = ModelKind::kAbcm;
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

// The Schur-eliminated information matrix is the inverse of Ceres' own
// covariance of the biases (of the fast path's reduced problem, whose cost
// function eliminates the targets itself).
TEST(Information, MatchesCeresCovariance) {
  const Problem p = LoadProblem("chen2012.json");
  const SimulatedRun run = Simulate(p, 3, SimulationOptions{});
  const Sensors s = run.sensors;  // the paper's prior: full rank
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  BatchProblem bp(data, s, BatchOptions{}, PriorMeans(data, s));
  bp.Solve();
  const BiasInformation info = ComputeBiasInformation(bp);
  const Eigen::MatrixXd ours = (info.data + info.prior).inverse();

  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  // Target blocks in metres next to angles in radians: the full matrix's
  // condition number is ~1e14 though the problem is well posed.
  co.min_reciprocal_condition_number = 1e-20;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks;
  const double* b0 = bp.biases()[0].data();
  const double* b1 = bp.biases()[1].data();
  blocks = {{b0, b0}, {b0, b1}, {b1, b1}};
  ASSERT_TRUE(cov.Compute(blocks, &bp.problem()));
  Eigen::MatrixXd theirs(14, 14);
  double tmp[49];
  const double* bb[2] = {b0, b1};
  for (int i = 0; i < 2; ++i)
    for (int j = 0; j < 2; ++j) {
      cov.GetCovarianceBlock(bb[i], bb[j], tmp);
      for (int a = 0; a < 7; ++a)
        for (int c = 0; c < 7; ++c) theirs(7 * i + a, 7 * j + c) = tmp[7 * a + c];
    }
  // Both invert the same information by different routes (ours: the
  // matrix; Ceres: an SVD of the fast path's compressed Jacobian, whose
  // rows come from an eigen-decomposition of the Jacobi-scaled H,
  // batch/normal_equations.h): they agree to the rounding of an inverse,
  // eps times the scaled matrix's condition number.
  const Eigen::MatrixXd full = info.data + info.prior;
  const Eigen::VectorXd d = full.diagonal().cwiseSqrt().cwiseInverse();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(d.asDiagonal() * full * d.asDiagonal());
  const double condition = svd.singularValues()[0] / svd.singularValues()[13];
  const double tolerance = std::max(1e-9, 100 * condition * std::numeric_limits<double>::epsilon());
  RecordProperty("condition", std::to_string(condition));
  EXPECT_LT(tolerance, 1e-6) << "the scaled information is not that ill-conditioned: a bug";
  for (int i = 0; i < 14; ++i)
    for (int j = 0; j < 14; ++j) {
      const double scale = std::sqrt(theirs(i, i) * theirs(j, j));
      EXPECT_NEAR(ours(i, j), theirs(i, j), tolerance * scale) << i << "," << j;
    }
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
