// The state layouts of the five methods (eqs. 1, 2, OBEM) and the stacked
// registration measurement of a scan (eq. 10) over the shared model.
#include "filters/registration_models.h"

#include <cmath>

#include <gtest/gtest.h>

#include "util/input_error.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "sim/simulator.h"

namespace radreg {
namespace {

Problem Chen2012() { return ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json"); }

struct Fixture {
  Problem problem = Chen2012();
  SimulatedRun run;
  CalibrationData data;
  explicit Fixture(bool noise = true) {
    SimulationOptions o;
    o.measurement_noise = noise;
    run = Simulate(problem, 0, o);
    data = PrepareCalibrationData(run.plots, run.sensors);
  }
  std::vector<BiasVector> Truth() const {
    std::vector<BiasVector> t;
    for (const auto& r : problem.radars) t.push_back(r.bias);
    return t;
  }
};

std::vector<std::string> Names(const StateLayout& l) {
  std::vector<std::string> n;
  for (const auto& e : l.elements()) n.push_back(e.name);
  return n;
}

TEST(StateLayout, TheStateVectorsOfThePaper) {
  const Fixture f;
  using V = std::vector<std::string>;
  // eq. 1: offsets of both radars, then attitudes of both.
  const V eq1 = {"R1.range_m", "R1.range_gain", "R1.azimuth_deg", "R1.elevation_deg",
                 "R2.range_m", "R2.range_gain", "R2.azimuth_deg", "R2.elevation_deg",
                 "R1.yaw_deg", "R1.pitch_deg", "R1.roll_deg",
                 "R2.yaw_deg", "R2.pitch_deg", "R2.roll_deg"};
  const V eq2 = {"R1.range_m", "R1.range_gain", "R1.azimuth_minus_yaw_deg", "R1.elevation_deg",
                 "R2.range_m", "R2.range_gain", "R2.azimuth_minus_yaw_deg", "R2.elevation_deg",
                 "R1.pitch_deg", "R1.roll_deg", "R2.pitch_deg", "R2.roll_deg"};
  const V obem(eq2.begin(), eq2.begin() + 8);
  for (const FilterMethod m : {FilterMethod::kAbcmSrukf, FilterMethod::kAamSrukf, FilterMethod::kAbcmKf})
    EXPECT_EQ(Names(StateLayout::ForMethod(m, f.data, f.run.sensors)), eq1) << FilterMethodName(m);
  EXPECT_EQ(Names(StateLayout::ForMethod(FilterMethod::kAamKf, f.data, f.run.sensors)), eq2);
  EXPECT_EQ(Names(StateLayout::ForMethod(FilterMethod::kObemKf, f.data, f.run.sensors)), obem);
}

TEST(StateLayout, PriorAndBlocks) {
  const Fixture f;
  const StateLayout l = StateLayout::ForMethod(FilterMethod::kAamKf, f.data, f.run.sensors);
  // Δθ − Δϕ: prior N(0 − 0, 3² + 2²) (degrees; chen2012.json's prior).
  const int g = l.Find(0, kAzimuth, true);
  ASSERT_GE(g, 0);
  EXPECT_DOUBLE_EQ(l.prior_mean()[g], 0.0);
  EXPECT_NEAR(l.prior_std()[g], DegToRad(std::sqrt(13.0)), 1e-15);
  EXPECT_DOUBLE_EQ(l.prior_std()[l.Find(1, kRange)], 500.0);
  // The bias blocks are affine in the state with Jacobian M_r; Δθ carries
  // the combination and Δϕ stays at its prior mean.
  Eigen::VectorXd x = l.prior_mean();
  for (int i = 0; i < l.size(); ++i) x[i] += 0.001 * (i + 1);
  const std::vector<BiasVector> b = l.Blocks(x);
  EXPECT_DOUBLE_EQ(b[0][kAzimuth] - b[0][kYaw], x[g]);
  EXPECT_DOUBLE_EQ(b[0][kYaw], 0.0);
  for (int r = 0; r < 2; ++r)
    for (int k = 0; k < kNumBiases; ++k) {
      const double predicted = l.Blocks(l.prior_mean())[r][k] + l.BlockJacobian(r).row(k).dot(x - l.prior_mean());
      EXPECT_NEAR(b[r][k], predicted, 1e-15);
    }
  // OBEM holds pitch and roll at their prior mean.
  const StateLayout o = StateLayout::ForMethod(FilterMethod::kObemKf, f.data, f.run.sensors);
  EXPECT_EQ(o.Blocks(o.prior_mean())[1][kPitch], 0.0);
  EXPECT_EQ(o.BlockJacobian(1).row(kRoll).norm(), 0.0);
}

TEST(StateLayout, FixedBiasesAreHeldAndNotStates) {
  const Fixture f;
  Sensors s = f.run.sensors;
  s.radars[1].fixed[kRangeGain] = true;
  s.radars[1].prior_mean[kRangeGain] = 0.01;
  const StateLayout l = StateLayout::ForMethod(FilterMethod::kAbcmSrukf, f.data, s);
  EXPECT_EQ(l.size(), 13);
  EXPECT_EQ(l.Find(1, kRangeGain), -1);
  EXPECT_DOUBLE_EQ(l.Blocks(l.prior_mean())[1][kRangeGain], 0.01);
}

TEST(StateLayout, InputErrors) {
  const Fixture f;
  Sensors no_prior = f.run.sensors;
  no_prior.source = "s.json";
  no_prior.radars[1].prior_std[kElevation].reset();
  try {
    StateLayout::ForMethod(FilterMethod::kAamKf, f.data, no_prior);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "s.json: radars[1].prior.std.elevation_deg: method aam-kf starts from the prior: an estimated "
                 "bias needs a prior std (give one, or fix the bias)");
  }
  Sensors clock = f.run.sensors;
  clock.source = "s.json";
  clock.radars[0].time_offset_estimated = true;
  EXPECT_THROW(StateLayout::ForMethod(FilterMethod::kAamKf, f.data, clock), InputError);
}

TEST(ScansOf, InstantsWithAndWithoutPairs) {
  Fixture f;
  EXPECT_EQ(ScansOf(f.data).size(), 200u);
  // Drop R2's plots at odd scans: those scans have a target seen by R1 only.
  PlotLog log = f.run.plots;
  log.plots.clear();
  for (const Plot& p : f.run.plots.plots) {
    const int k = static_cast<int>(std::lround(p.time_s / 5.0));
    if (f.run.plots.radar_ids[p.radar] == "R2" && k % 2 == 1) continue;
    log.plots.push_back(p);
  }
  const std::vector<Scan> scans = ScansOf(PrepareCalibrationData(log, f.run.sensors));
  ASSERT_EQ(scans.size(), 200u);
  for (size_t k = 0; k < scans.size(); ++k) {
    EXPECT_DOUBLE_EQ(scans[k].time_s, 5.0 * k);
    EXPECT_EQ(scans[k].groups.size(), k % 2 == 0 ? 1u : 0u);
    EXPECT_EQ(scans[k].single_radar_groups, k % 2 == 0 ? 0 : 1);
  }
}

// The ABCM leaves out the plots the batch leaves out: above 80° elevation.
TEST(ScansOf, AbcmExcludesSteepPlots) {
  Fixture f;
  PlotLog log = f.run.plots;
  log.plots[6].measured.elevation = DegToRad(85.0);  // scan 3, one radar's plot
  const CalibrationData data = PrepareCalibrationData(log, f.run.sensors);
  const std::vector<Scan> abcm = ScansOf(data, ModelKind::kAbcm);
  const std::vector<Scan> rotation = ScansOf(data, ModelKind::kRotation);
  EXPECT_EQ(abcm[3].groups.size(), 0u);
  EXPECT_EQ(abcm[3].abcm_excluded_plots, 1);
  EXPECT_EQ(abcm[3].single_radar_groups, 1);
  EXPECT_EQ(rotation[3].groups.size(), 1u);
  EXPECT_EQ(abcm[4].groups.size(), 1u);
}

// Noise-free plots at the true biases: the rotation model closes eq. 10
// exactly (to the rounding of ~1e5 m ECEF differences); the ABCM to its
// O(bias²) model error (1° attitude biases: ~3e-4 of the range per radar,
// ranges up to 170 km, the two radars' errors adding: 62 m measured; 100 m
// bound).
TEST(ScanMeasurement, ClosesTheRegistrationEquationAtTheTruth) {
  const Fixture f(/*noise=*/false);
  const std::vector<Scan> scans = ScansOf(f.data);
  double worst_rotation = 0.0, worst_abcm = 0.0;
  for (const Scan& s : scans) {
    const ScanMeasurement m(f.data, s);
    ASSERT_EQ(m.size(), 3);
    ASSERT_EQ(m.noise_size(), 6);
    Eigen::VectorXd h;
    m.Predict<RotationModel>(f.Truth(), Eigen::VectorXd(), &h);
    worst_rotation = std::max(worst_rotation, (m.z() - h).norm());
    m.Predict<AbcmAboutZeroModel>(f.Truth(), Eigen::VectorXd(), &h);
    worst_abcm = std::max(worst_abcm, (m.z() - h).norm());
  }
  EXPECT_LT(worst_rotation, 1e-6);
  RecordProperty("worst_abcm_m", std::to_string(worst_abcm));
  EXPECT_LT(worst_abcm, 100.0);
  EXPECT_GT(worst_abcm, 1.0);  // the ABCM is not exact: the check is not vacuous
}

// The noise sample enters as the paper writes it: the model's inverse at
// (r − δr, θ − δθ, ε − δε), the ABCM's equivalent errors and gain term at
// the measured point (eq. 6); h = T_0 x_0 − T_1 x_1 (eq. 10).
TEST(ScanMeasurement, NoiseEntersThroughTheModelsInverse) {
  const Fixture f;
  const Scan s = ScansOf(f.data)[17];
  const ScanMeasurement m(f.data, s);
  const std::vector<BiasVector> b = f.Truth();
  Eigen::VectorXd w(6);
  w << 40.0, 0.004, -0.006, -25.0, -0.003, 0.002;
  const PlotGeometry& g0 = m.groups()[0][0];
  const PlotGeometry& g1 = m.groups()[0][1];
  auto corrected = [&](const PlotGeometry& g, int o) {
    return Polar<double>{g.measured.range - w[o], g.measured.azimuth - w[o + 1], g.measured.elevation - w[o + 2]};
  };
  Eigen::VectorXd h;
  m.Predict<RotationModel>(b, w, &h);
  const Eigen::Vector3d rotation = g0.ecef_from_enu * EnuFromMeasurementRotation(corrected(g0, 0), b[0].data(), g0.attitude) -
                                   g1.ecef_from_enu * EnuFromMeasurementRotation(corrected(g1, 3), b[1].data(), g1.attitude);
  EXPECT_LT((h - rotation).norm(), 1e-8);
  m.Predict<AbcmAboutZeroModel>(b, w, &h);
  const Eigen::Vector3d abcm = g0.ecef_from_enu * EnuFromMeasurementAbcm(corrected(g0, 0), b[0].data(), g0.abcm) -
                               g1.ecef_from_enu * EnuFromMeasurementAbcm(corrected(g1, 3), b[1].data(), g1.abcm);
  EXPECT_LT((h - abcm).norm(), 1e-8);
}

// ∂h/∂β by automatic differentiation against central differences of h, and
// C R Cᵀ against the covariance propagated by central differences in w.
template <class Model>
void CheckLinearization(const ScanMeasurement& m, const std::vector<BiasVector>& b) {
  const auto lin = m.Linearize<Model>(b);
  Eigen::VectorXd h0;
  m.Predict<Model>(b, Eigen::VectorXd(), &h0);
  EXPECT_LT((lin.h - h0).norm(), 1e-9);
  for (int r = 0; r < 2; ++r) {
    for (int k = 0; k < kNumBiases; ++k) {
      // Steps: 1e-3 m, 1e-7 (gain), 1e-7 rad; truncation ~step², rounding
      // ~1e-11 m / step; both far below 1e-6 relative of columns ~1e5.
      const double step = k == kRange ? 1e-3 : 1e-7;
      std::vector<BiasVector> hi = b, lo = b;
      hi[r][k] += step;
      lo[r][k] -= step;
      Eigen::VectorXd zh, zl;
      m.Predict<Model>(hi, Eigen::VectorXd(), &zh);
      m.Predict<Model>(lo, Eigen::VectorXd(), &zl);
      const Eigen::VectorXd numeric = (zh - zl) / (2 * step);
      const Eigen::VectorXd ad = lin.block_jacobian[r].col(k);
      EXPECT_LT((numeric - ad).norm(), 1e-6 * std::max(1.0, ad.norm())) << r << " " << k;
    }
  }
  Eigen::MatrixXd g(m.size(), m.noise_size());
  for (int j = 0; j < m.noise_size(); ++j) {
    const double step = 1e-4 * m.noise_std()[j];
    Eigen::VectorXd wp = Eigen::VectorXd::Zero(m.noise_size()), wm = wp;
    wp[j] = step;
    wm[j] = -step;
    Eigen::VectorXd zp, zm;
    m.Predict<Model>(b, wp, &zp);
    m.Predict<Model>(b, wm, &zm);
    g.col(j) = (zp - zm) / (2 * step);
  }
  const Eigen::MatrixXd numeric = g * m.noise_std().cwiseAbs2().asDiagonal() * g.transpose();
  EXPECT_LT((numeric - lin.noise_covariance).norm(), 1e-6 * lin.noise_covariance.norm());
}

TEST(ScanMeasurement, LinearizationMatchesCentralDifferences) {
  const Fixture f;
  const ScanMeasurement m(f.data, ScansOf(f.data)[60]);
  CheckLinearization<RotationModel>(m, f.Truth());
  // The ABCM's own noise Jacobian differs from the rotation model's (which
  // C R Cᵀ uses) at O(bias): check its ∂h/∂β only.
  const auto lin = m.Linearize<AbcmAboutZeroModel>(f.Truth());
  const auto rot = m.Linearize<RotationModel>(f.Truth());
  EXPECT_LT((lin.noise_covariance - rot.noise_covariance).norm(), 1e-12 * rot.noise_covariance.norm());
  for (int r = 0; r < 2; ++r) {
    for (int k = 0; k < kNumBiases; ++k) {
      const double step = k == kRange ? 1e-3 : 1e-7;
      std::vector<BiasVector> hi = f.Truth(), lo = f.Truth();
      hi[r][k] += step;
      lo[r][k] -= step;
      Eigen::VectorXd zh, zl;
      m.Predict<AbcmAboutZeroModel>(hi, Eigen::VectorXd(), &zh);
      m.Predict<AbcmAboutZeroModel>(lo, Eigen::VectorXd(), &zl);
      const Eigen::VectorXd ad = lin.block_jacobian[r].col(k);
      EXPECT_LT(((zh - zl) / (2 * step) - ad).norm(), 1e-6 * std::max(1.0, ad.norm())) << r << " " << k;
    }
  }
}

// Three radars seeing the target at once: two stacked differences against
// the first radar, which share its noise.
TEST(ScanMeasurement, ThreeRadarsStackAgainstTheFirst) {
  Problem p = Chen2012();
  ProblemRadar third = p.radars[1];
  third.sensor.id = "R3";
  third.platform.initial_position.lat_deg = 39.8;
  p.radars.push_back(third);
  const SimulatedRun run = Simulate(p, 0, {});
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  const ScanMeasurement m(data, ScansOf(data)[5]);
  ASSERT_EQ(m.size(), 6);
  ASSERT_EQ(m.noise_size(), 9);
  std::vector<BiasVector> b;
  for (const auto& r : p.radars) b.push_back(r.bias);
  const auto lin = m.Linearize<RotationModel>(b);
  const auto& g = m.groups()[0];
  const Eigen::Matrix3d c0 = PlotEcefCovariance(g[0], b[0].data());
  EXPECT_LT((lin.noise_covariance.block<3, 3>(0, 3) - c0).norm(), 1e-9 * c0.norm());
  EXPECT_LT((lin.noise_covariance.block<3, 3>(3, 3) - c0 - PlotEcefCovariance(g[2], b[2].data())).norm(),
            1e-9 * c0.norm());
  EXPECT_LT((m.z().segment<3>(3) - (g[2].radar_ecef - g[0].radar_ecef)).norm(), 1e-9);
  CheckLinearization<RotationModel>(m, b);
}

// The fused geometry: every plot, re-measured from the fused target, implies
// that same target (the rotation model is the exact inverse of
// MeasureFromEnu); noise-free at the truth the plots are unchanged.
TEST(ScanMeasurement, FusedGeometryImpliesTheFusedTarget) {
  {
    const Fixture f;
    const ScanMeasurement m(f.data, ScansOf(f.data)[30]);
    const ScanMeasurement fused = m.FusedGeometry<RotationModel>(f.Truth());
    const auto& g = fused.groups()[0];
    const Eigen::Vector3d a = PlotEcefRelative<RotationModel>(g[0], f.Truth()[0].data(), g[0].radar_ecef);
    const Eigen::Vector3d b = PlotEcefRelative<RotationModel>(g[1], f.Truth()[1].data(), g[0].radar_ecef);
    EXPECT_LT((a - b).norm(), 1e-6);
    EXPECT_EQ(fused.z(), m.z());
    // With noise the fused plot differs from the measured one.
    EXPECT_GT(std::abs(g[0].measured.azimuth - m.groups()[0][0].measured.azimuth), 1e-6);
  }
  const Fixture clean(/*noise=*/false);
  const ScanMeasurement m(clean.data, ScansOf(clean.data)[30]);
  const ScanMeasurement fused = m.FusedGeometry<RotationModel>(clean.Truth());
  for (int j = 0; j < 2; ++j) {
    const PlotGeometry& a = m.groups()[0][j];
    const PlotGeometry& b = fused.groups()[0][j];
    EXPECT_NEAR(a.measured.range, b.measured.range, 1e-6);
    EXPECT_NEAR(a.measured.azimuth, b.measured.azimuth, 1e-11);
    EXPECT_NEAR(a.measured.elevation, b.measured.elevation, 1e-11);
  }
}

}  // namespace
}  // namespace radreg
