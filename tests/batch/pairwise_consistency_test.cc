// The consistent pairwise formulation (BatchOptions::pairwise_geometry =
// kFused, batch/reduced/pairwise_linearisation.h, docs/pairwise.md):
//
//  - FisherInformationAtTheTruth: on noise-free plots at the true biases
//    the fused target is the target, so the pairwise information
//    Σ J̃ᵀC⁻¹J̃ must equal the exact Fisher information of the ML
//    formulation (targets as nuisance, the Monte Carlo's Cramér-Rao bound)
//    to rounding; 1e-6 relative (each entry against sqrt(H_ii H_jj)) on
//    the paper's scenario, its swaying variant and three radars (stacked
//    differences), rotation model (the exact one), fast path and reference.
//  - ConversionBias: the noise's mean effect on the implied position
//    (ConversionBiasEnu, second order) against Gauss-Hermite quadrature of
//    the model's inverse itself (exact to O(σ⁴), a relative 2e-5 here).
//  - StartDoesNotMatter: the estimate is the fixed point, not a function of
//    where the weights were first computed: started at the prior mean and
//    at the truth, the solutions agree to 0.01 σ (both models; the fixed
//    point is located to 1e-8 σ, batch_problem.h).
//  - AgreesWithMl: on a richer problem (30 targets x 150 scans, 9000 plots)
//    every data-determined estimate is within 1 ML std of ML's and the
//    pitch and roll std within 15 % of ML's (the paper's variant is tens
//    of σ off and 6-9 % of ML's std at 10^5 plots): rotation against ML
//    rotation; the ABCM against ML with the ABCM and against the exact ML
//    (at half the biases: see the test).
#include <cmath>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "batch/batch_problem.h"
#include "batch/calibrate.h"
#include "batch/information.h"
#include "batch/reduced/pairwise_linearisation.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "sim/simulator.h"
#include "sim/straight_aircraft.h"

namespace radreg {
namespace {

Problem Chen2012(const std::string& name = "chen2012") {
  return ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/" + name + ".json");
}

// A third radar: R1's sensor on a ship 40 km south-east of it, biases of
// its own.
Problem WithThirdRadar(Problem p) {
  ProblemRadar r = p.radars[0];
  r.sensor.id = "R3";
  r.platform.initial_position.lat_deg -= 0.3;
  r.platform.initial_position.lon_deg += 0.35;
  r.bias = {-200.0, -0.005, DegToRad(-1.5), DegToRad(1.0), DegToRad(0.5), DegToRad(-0.8), DegToRad(1.2)};
  p.radars.push_back(r);
  return p;
}

// `targets` straight tracks 20-150 km out at 2-10 km, 100-300 m/s, fixed seed
// (the problem's own target has no reference, as these have none).
Problem WithTargets(Problem p, int targets, int scans) {
  p.scans = scans;
  p.targets = StraightAircraft(targets, 20120406);
  return p;
}

std::vector<BiasVector> TruthOf(const SimulatedRun& run, const CalibrationData& data) {
  std::vector<BiasVector> t;
  for (const std::string& id : data.radar_ids)
    for (size_t k = 0; k < run.truth.radar_ids.size(); ++k)
      if (run.truth.radar_ids[k] == id) t.push_back(run.truth.biases[k]);
  return t;
}

BatchOptions Options(Formulation f, ModelKind m, bool reference = false) {
  BatchOptions o;
  o.formulation = f;
  o.model = m;
  o.reference_autodiff = reference;
  return o;
}

struct Geometry {
  std::string name;
  Problem problem;
};

class FisherInformationAtTheTruth : public ::testing::TestWithParam<int> {};

std::vector<Geometry> Geometries() {
  Problem sway = Chen2012("chen2012_sway");
  sway.scans = 60;
  Problem chen = Chen2012();
  chen.scans = 60;
  Problem three = WithThirdRadar(Chen2012());
  three.scans = 60;
  Problem many = WithThirdRadar(WithTargets(Chen2012(), 5, 20));
  return {{"chen2012", chen}, {"chen2012_sway", sway}, {"three_radars", three}, {"three_radars_5_targets", many}};
}

TEST_P(FisherInformationAtTheTruth, EqualsMl) {
  const Geometry g = Geometries()[GetParam()];
  SimulationOptions so;
  so.measurement_noise = false;
  const SimulatedRun run = Simulate(g.problem, 3, so);
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  const std::vector<BiasVector> truth = TruthOf(run, data);
  ASSERT_EQ(truth.size(), data.radar_ids.size());
  bool has_group = false;
  for (const PlotGroup& grp : data.groups) has_group |= grp.members.size() >= 3;
  if (g.name.rfind("three", 0) == 0) {
    ASSERT_TRUE(has_group) << "no group of three radars";
  }

  const BiasInformation ml =
      ComputeBiasInformation(BatchProblem(data, run.sensors, Options(Formulation::kMl, ModelKind::kRotation), truth));
  for (bool reference : {false, true}) {
    const BiasInformation pw = ComputeBiasInformation(
        BatchProblem(data, run.sensors, Options(Formulation::kPairwise, ModelKind::kRotation, reference), truth));
    const int n = static_cast<int>(ml.data.rows());
    ASSERT_EQ(pw.data.rows(), n);
    double worst = 0.0;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double scale = std::sqrt(ml.data(i, i) * ml.data(j, j));
        worst = std::max(worst, std::abs(pw.data(i, j) - ml.data(i, j)) / scale);
        EXPECT_NEAR(pw.data(i, j), ml.data(i, j), 1e-6 * scale)
            << g.name << (reference ? " reference" : " fast") << " " << i << "," << j;
      }
    RecordProperty(reference ? "worst_reference" : "worst_fast", std::to_string(worst));
  }
}

INSTANTIATE_TEST_SUITE_P(Geometries, FisherInformationAtTheTruth, ::testing::Range(0, 4),
                         [](const auto& info) { return Geometries()[info.param].name; });

TEST(ConversionBias, MatchesQuadratureOfTheInverse) {
  // Probabilists' Gauss-Hermite, 5 points: exact for polynomials of degree 9.
  const double z[5] = {0.0, 1.3556261799742657, -1.3556261799742657, 2.8569700138728056, -2.8569700138728056};
  const double w[5] = {8.0 / 15.0, 0.2220759220056126, 0.2220759220056126, 0.01125741132772068, 0.01125741132772068};
  int checked = 0;
  for (const char* name : {"chen2012", "chen2012_sway"}) {
    const SimulatedRun run = Simulate(Chen2012(name), 2, SimulationOptions{});
    const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
    const std::vector<BiasVector> truth = TruthOf(run, data);
    for (size_t i = 0; i < data.plots.size(); i += 37) {
      const PlotGeometry& g = data.plots[i];
      const double* bias = truth[g.radar].data();
      const Eigen::Vector3d x = EnuFromMeasurementRotation(g.measured, bias, g.attitude);
      Eigen::Vector3d mean = Eigen::Vector3d::Zero();
      for (int a = 0; a < 5; ++a)
        for (int e = 0; e < 5; ++e) {
          const Polar<double> m{g.measured.range, g.measured.azimuth + g.sigma[1] * z[a],
                                g.measured.elevation + g.sigma[2] * z[e]};
          mean += w[a] * w[e] * EnuFromMeasurementRotation(m, bias, g.attitude);
        }
      const Eigen::Vector3d b = ConversionBiasEnu(g, x, bias, nullptr);
      EXPECT_LT((mean - x - b).norm(), 1e-4 * b.norm()) << name << " plot " << i << ": " << b.transpose();
      EXPECT_GT(b.norm(), 0.5 * x.norm() * g.sigma[1] * g.sigma[1]) << name << " plot " << i;
      ++checked;
    }
  }
  EXPECT_GT(checked, 10);
}

class StartDoesNotMatter : public ::testing::TestWithParam<ModelKind> {};

TEST_P(StartDoesNotMatter, PriorMeanOrTruth) {
  for (const Problem& p : {Chen2012(), WithThirdRadar(Chen2012())}) {
    const SimulatedRun run = Simulate(p, 5, SimulationOptions{});
    const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
    const BatchOptions o = Options(Formulation::kPairwise, GetParam());
    const CalibrationResult from_prior = RunBatch(data, run.sensors, o, true, PriorMeans(data, run.sensors));
    const CalibrationResult from_truth = RunBatch(data, run.sensors, o, true, TruthOf(run, data));
    ASSERT_TRUE(from_prior.converged) << from_prior.termination;
    ASSERT_TRUE(from_truth.converged) << from_truth.termination;
    for (int i = 0; i < from_prior.space.size(); ++i) {
      const auto s = from_prior.Std(i);
      ASSERT_TRUE(s) << from_prior.space.names[i];
      const double a = from_prior.biases[from_prior.space.radar[i]][from_prior.space.bias[i]];
      const double b = from_truth.biases[from_truth.space.radar[i]][from_truth.space.bias[i]];
      EXPECT_NEAR(b, a, 0.01 * *s) << p.radars.size() << " radars, " << from_prior.space.names[i];
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, StartDoesNotMatter, ::testing::Values(ModelKind::kRotation, ModelKind::kAbcm),
                         [](const auto& info) { return std::string(ModelName(info.param)); });

// The accelerated outer iteration (batch/reduced/fixed_point_acceleration.h) finds
// the plain iteration's fixed point: both stop at a step below 1e-8 σ of a
// map contracting by ~0.05, so each is within ~1e-9 σ of the fixed point;
// 1e-7 σ leaves room for a contraction up to 0.9. Both models, two and
// three radars, and in fewer re-linearisations (outer iterations).
class AccelerationKeepsTheFixedPoint : public ::testing::TestWithParam<ModelKind> {};

TEST_P(AccelerationKeepsTheFixedPoint, SameEstimate) {
  Problem rich = WithTargets(Chen2012(), 30, 150);
  for (const Problem& p : {Chen2012(), WithThirdRadar(Chen2012()), rich}) {
    const SimulatedRun run = Simulate(p, 3, SimulationOptions{});
    const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
    BatchOptions plain = Options(Formulation::kPairwise, GetParam());
    plain.pairwise_accelerate = false;
    const BatchOptions accelerated = Options(Formulation::kPairwise, GetParam());
    ASSERT_TRUE(accelerated.pairwise_accelerate);
    const auto start = PriorMeans(data, run.sensors);
    BatchProblem bp_plain(data, run.sensors, plain, start);
    BatchProblem bp_fast(data, run.sensors, accelerated, start);
    ASSERT_EQ(bp_plain.Solve().termination_type, ceres::CONVERGENCE);
    ASSERT_EQ(bp_fast.Solve().termination_type, ceres::CONVERGENCE);
    EXPECT_LE(bp_fast.pairwise_outer_iterations(), bp_plain.pairwise_outer_iterations());
    const CalibrationResult r = RunBatch(data, run.sensors, plain, true, start);
    for (int i = 0; i < r.space.size(); ++i) {
      const auto s = r.Std(i);
      ASSERT_TRUE(s) << r.space.names[i];
      const int radar = r.space.radar[i], bias = r.space.bias[i];
      EXPECT_NEAR(bp_fast.biases()[radar][bias], bp_plain.biases()[radar][bias], 1e-7 * *s)
          << p.radars.size() << " radars, " << p.targets.size() << " targets, " << r.space.names[i];
    }
  }
}

// A start on a sample of the pairs (BatchOptions::pairwise_sample_pairs:
// every 4th or 5th chunk of pairs and of groups here) reaches the whole problem's fixed
// point: within 1e-7 σ of the iteration from the prior mean, as the
// accelerated iteration above, in no more passes over all the pairs. Two
// radars (pairs) and three (groups, sampled by chunks of 256 as well).
TEST_P(AccelerationKeepsTheFixedPoint, SampleStartSameEstimate) {
  for (const Problem& p : {WithTargets(Chen2012(), 40, 500), WithThirdRadar(WithTargets(Chen2012(), 30, 300))}) {
    const SimulatedRun run = Simulate(p, 4, SimulationOptions{});
    const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
    BatchOptions whole = Options(Formulation::kPairwise, GetParam());
    whole.pairwise_sample_pairs = 0;
    BatchOptions sampled = whole;
    sampled.pairwise_sample_pairs = p.radars.size() == 2 ? 4096 : 2048;
    const auto start = PriorMeans(data, run.sensors);
    BatchProblem bp_whole(data, run.sensors, whole, start);
    BatchProblem bp_sampled(data, run.sensors, sampled, start);
    ASSERT_EQ(bp_whole.Solve().termination_type, ceres::CONVERGENCE);
    ASSERT_EQ(bp_sampled.Solve().termination_type, ceres::CONVERGENCE);
    EXPECT_EQ(bp_whole.pairwise_sample_iterations(), 0);
    EXPECT_GT(bp_sampled.pairwise_sample_iterations(), 0) << p.radars.size() << " radars";
    // Passes over all the pairs: the start's (whole only) and one per outer
    // iteration but the last.
    EXPECT_LE(bp_sampled.pairwise_outer_iterations() - 1, bp_whole.pairwise_outer_iterations());
    const CalibrationResult r = RunBatch(data, run.sensors, whole, true, start);
    for (int i = 0; i < r.space.size(); ++i) {
      const auto s = r.Std(i);
      ASSERT_TRUE(s) << r.space.names[i];
      const int radar = r.space.radar[i], bias = r.space.bias[i];
      EXPECT_NEAR(bp_sampled.biases()[radar][bias], bp_whole.biases()[radar][bias], 1e-7 * *s)
          << p.radars.size() << " radars, " << r.space.names[i];
      EXPECT_NEAR(bp_sampled.biases()[radar][bias], r.biases[radar][bias], 1e-7 * *s) << r.space.names[i];
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Models, AccelerationKeepsTheFixedPoint,
                         ::testing::Values(ModelKind::kRotation, ModelKind::kAbcm),
                         [](const auto& info) { return std::string(ModelName(info.param)); });

struct Pairing {
  ModelKind pairwise, ml;
};

class AgreesWithMl : public ::testing::TestWithParam<Pairing> {};

TEST_P(AgreesWithMl, RicherProblem) {
  Problem p = WithTargets(Chen2012(), 30, 150);
  if (GetParam().pairwise == ModelKind::kAbcm || GetParam().ml == ModelKind::kAbcm) {
    // The ABCM is first order in the biases: its model error, O(bias²),
    // shifts its estimates by ~1 σ here at the paper's biases (the range
    // gains, against the exact ML); at half the biases a quarter of that.
    for (ProblemRadar& r : p.radars)
      for (double& b : r.bias) b *= 0.5;
  }
  const SimulatedRun run = Simulate(p, 1, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  const auto start = PriorMeans(data, run.sensors);
  const CalibrationResult ml = RunBatch(data, run.sensors, Options(Formulation::kMl, GetParam().ml), true, start);
  const CalibrationResult pw =
      RunBatch(data, run.sensors, Options(Formulation::kPairwise, GetParam().pairwise), true, start);
  ASSERT_TRUE(ml.converged) << ml.termination;
  ASSERT_TRUE(pw.converged) << pw.termination;
  ASSERT_EQ(pw.space.size(), ml.space.size());
  int compared = 0;
  for (int i = 0; i < ml.space.size(); ++i) {
    const int r = ml.space.radar[i], b = ml.space.bias[i];
    const auto s = ml.Std(i);
    ASSERT_TRUE(s);
    ASSERT_TRUE(pw.Std(i));
    // Pitch and roll: known mostly through the prior (a common rotation
    // about the baseline is invisible), where the paper's variant claimed
    // ten times the information.
    if (b == kPitch || b == kRoll) {
      EXPECT_NEAR(*pw.Std(i), *s, 0.15 * *s) << ml.space.names[i] << " std";
    }
    // Data-determined: the data alone determine it (azimuth and yaw of a
    // radar only as their difference, below).
    if (!ml.data_only.Determined(i)) continue;
    ++compared;
    EXPECT_NEAR(pw.biases[r][b], ml.biases[r][b], *s) << ml.space.names[i];
  }
  EXPECT_GE(compared, 6);
  for (size_t r = 0; r < data.radar_ids.size(); ++r) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(ml.space.size());
    d[ml.space.Find(r, kAzimuth)] = 1.0;
    d[ml.space.Find(r, kYaw)] = -1.0;
    const auto s = ml.posterior.Std(d);
    ASSERT_TRUE(s);
    EXPECT_NEAR(pw.biases[r][kAzimuth] - pw.biases[r][kYaw], ml.biases[r][kAzimuth] - ml.biases[r][kYaw], *s)
        << data.radar_ids[r] << " azimuth - yaw";
  }
}

INSTANTIATE_TEST_SUITE_P(Models, AgreesWithMl,
                         ::testing::Values(Pairing{ModelKind::kRotation, ModelKind::kRotation},
                                           Pairing{ModelKind::kAbcm, ModelKind::kAbcm},
                                           Pairing{ModelKind::kAbcm, ModelKind::kRotation}),
                         [](const auto& info) {
                           return std::string(ModelName(info.param.pairwise)) + "_against_ml_" +
                                  ModelName(info.param.ml);
                         });

}  // namespace
}  // namespace radreg
