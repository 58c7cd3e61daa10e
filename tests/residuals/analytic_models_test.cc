// The fast path's hand-derived Jacobians against Ceres' automatic
// differentiation of the templated model (the reference functors of
// ml_residual.h and pairwise_residual.h, which residuals_test.cc checks
// against numeric differences), and the aggregated cost functions of
// batch/ against sums over those reference functors.
//
// Tolerances: the two are the same derivatives computed in a different
// order, so they agree to rounding; 1e-11 of the largest entry of the
// residual row in that block (structurally zero entries — range against
// yaw — are rounding on both sides), 1e-12 on the whitened residuals.
#include <cmath>
#include <memory>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "support/plot_scene.h"
#include "batch/reduced/ml_normal_equations.h"
#include "batch/reduced/normal_equations.h"
#include "batch/reduced/pairwise_linearisation.h"
#include "batch/reduced/pairwise_normal_equations.h"
#include "data/plot_geometry.h"
#include "geodesy/geodesy.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "residuals/attitude_rotation.h"
#include "residuals/hessian_jet.h"
#include "residuals/ml_residual.h"
#include "residuals/ml_residual_analytic.h"
#include "residuals/pairwise_residual.h"
#include "residuals/pairwise_residual_analytic.h"
#include "sim/simulator.h"

namespace radreg {
namespace {

constexpr double kJacobianTolerance = 1e-11;
constexpr double kResidualTolerance = 1e-12;

using ::radreg::testing::MakePlot;
using ::radreg::testing::MakeScene;
using ::radreg::testing::Scene;

// Evaluates both cost functions at `params` and compares residuals and
// every Jacobian block.
void ExpectSameEvaluation(const ceres::CostFunction& reference, const ceres::CostFunction& analytic,
                          const std::vector<const double*>& params) {
  ASSERT_EQ(reference.num_residuals(), analytic.num_residuals());
  ASSERT_EQ(reference.parameter_block_sizes(), analytic.parameter_block_sizes());
  const int m = reference.num_residuals();
  const auto& sizes = reference.parameter_block_sizes();
  std::vector<double> ra(m), rb(m), rc(m);
  std::vector<std::vector<double>> ja, jb;
  std::vector<double*> pa, pb;
  for (int size : sizes) {
    ja.emplace_back(m * size);
    jb.emplace_back(m * size);
  }
  for (size_t k = 0; k < sizes.size(); ++k) {
    pa.push_back(ja[k].data());
    pb.push_back(jb[k].data());
  }
  ASSERT_TRUE(reference.Evaluate(params.data(), ra.data(), pa.data()));
  ASSERT_TRUE(analytic.Evaluate(params.data(), rb.data(), pb.data()));
  ASSERT_TRUE(analytic.Evaluate(params.data(), rc.data(), nullptr));  // residuals alone
  for (int i = 0; i < m; ++i) {
    EXPECT_NEAR(rb[i], ra[i], kResidualTolerance) << "residual " << i;
    EXPECT_EQ(rc[i], rb[i]) << "residual " << i << " without Jacobians";
  }
  for (size_t k = 0; k < sizes.size(); ++k)
    for (int r = 0; r < m; ++r) {
      double scale = 1e-300;
      for (int c = 0; c < sizes[k]; ++c) scale = std::max(scale, std::abs(ja[k][r * sizes[k] + c]));
      for (int c = 0; c < sizes[k]; ++c)
        EXPECT_NEAR(jb[k][r * sizes[k] + c], ja[k][r * sizes[k] + c], kJacobianTolerance * scale)
            << "block " << k << " row " << r << " col " << c;
    }
}

// The bias points to compare at: the scene's, and off it.
std::vector<BiasVector> BiasPoints(const BiasVector& b) {
  BiasVector off = b;
  off[kRange] -= 60.0;
  off[kRangeGain] += 0.003;
  off[kAzimuth] += DegToRad(0.4);
  off[kElevation] -= DegToRad(0.3);
  off[kYaw] -= DegToRad(0.5);
  off[kPitch] += DegToRad(0.6);
  off[kRoll] -= DegToRad(0.8);
  return {b, off, BiasVector{}};
}

class AnalyticModels : public ::testing::TestWithParam<bool> {};  // stabilised?

TEST_P(AnalyticModels, RotationMatchesEnuFromPlatformBiased) {
  const Scene s = MakeScene(GetParam(), /*off_model=*/true);
  for (const BiasVector& b : BiasPoints(s.bias_a)) {
    const AttitudeRotation r = AttitudeRotationAt(b.data(), s.a.attitude);
    const Mat3<double> t = EnuFromPlatformBiased(b.data(), s.a.attitude);
    EXPECT_EQ((r.t - t).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_TRUE(r.IsFor(b.data()));
    BiasVector other = b;
    other[kPitch] += 1e-9;
    EXPECT_FALSE(r.IsFor(other.data()));
  }
}

// The fast path's pair weights: the plot's noise through the analytic
// Jacobian equals it through automatic differentiation (to rounding: both
// are the same products in another order), with and without a current
// cached rotation.
TEST_P(AnalyticModels, PlotCovarianceMatchesAutomaticDifferentiation) {
  const Scene s = MakeScene(GetParam(), /*off_model=*/true);
  for (const PlotGeometry* g : {&s.a, &s.b, &s.c}) {
    for (const BiasVector& b : BiasPoints(s.bias_a)) {
      const Eigen::Matrix3d reference = PlotEcefCovariance(*g, b.data());
      const AttitudeRotation cached = AttitudeRotationAt(b.data(), ReportedAttitude{});
      for (const AttitudeRotation* c : {static_cast<const AttitudeRotation*>(nullptr), &cached}) {
        const Eigen::Matrix3d fast = PlotEcefCovarianceAnalytic(*g, b.data(), c);
        EXPECT_LT((fast - reference).cwiseAbs().maxCoeff(), 1e-12 * reference.cwiseAbs().maxCoeff());
      }
    }
  }
}

TEST_P(AnalyticModels, MlJacobiansMatchAutomaticDifferentiation) {
  const Scene s = MakeScene(GetParam(), /*off_model=*/true);
  InstantPosition pos;
  pos.anchor_ecef = s.target + Eigen::Vector3d(30, -20, 10);
  const double offsets[2][3] = {{-25, 15, -8}, {400, -300, 120}};
  for (const BiasVector& b : BiasPoints(s.bias_a)) {
    // With the radar's rotation cached at these biases, stale, and absent.
    const AttitudeRotation current = AttitudeRotationAt(b.data(), ReportedAttitude{});
    const AttitudeRotation stale = AttitudeRotationAt(s.bias_b.data(), ReportedAttitude{});
    for (const AttitudeRotation* cached : {&current, &stale, static_cast<const AttitudeRotation*>(nullptr)})
      for (const auto& offset : offsets) {
        std::unique_ptr<ceres::CostFunction> ref(MlResidual<RotationModel>::Create(s.a, pos));
        const MlAnalyticResidual<RotationAnalytic> fast(s.a, pos, cached);
        ExpectSameEvaluation(*ref, fast, {b.data(), offset});
        std::unique_ptr<ceres::CostFunction> ref_abcm(MlResidual<AbcmModel>::Create(s.a, pos));
        const MlAnalyticResidual<AbcmAnalytic> fast_abcm(s.a, pos, cached);
        ExpectSameEvaluation(*ref_abcm, fast_abcm, {b.data(), offset});
        std::unique_ptr<ceres::CostFunction> ref_zero(MlResidual<AbcmAboutZeroModel>::Create(s.a, pos));
        const MlAnalyticResidual<AbcmAboutZeroAnalytic> fast_zero(s.a, pos, cached);
        ExpectSameEvaluation(*ref_zero, fast_zero, {b.data(), offset});
      }
  }
}

TEST_P(AnalyticModels, PairwiseJacobiansMatchAutomaticDifferentiation) {
  const Scene s = MakeScene(GetParam(), /*off_model=*/true);
  const Eigen::Matrix3d w =
      WhiteningFromCovariance(PlotEcefCovariance(s.a, s.bias_a.data()) + PlotEcefCovariance(s.b, s.bias_b.data()));
  Eigen::MatrixXd c6 = Eigen::MatrixXd::Identity(6, 6) * 1e4;
  c6(0, 3) = c6(3, 0) = 3e3;
  const Eigen::MatrixXd w6 = WhiteningFromCovariance(c6);
  const auto pa = BiasPoints(s.bias_a), pb = BiasPoints(s.bias_b), pc = BiasPoints(s.bias_c);
  for (size_t k = 0; k < pa.size(); ++k) {
    const AttitudeRotation ra = AttitudeRotationAt(pa[k].data(), ReportedAttitude{});
    const AttitudeRotation rb = AttitudeRotationAt(pb[k].data(), ReportedAttitude{});
    const AttitudeRotation rc = AttitudeRotationAt(pc[k].data(), ReportedAttitude{});
    {
      std::unique_ptr<ceres::CostFunction> ref(PairwiseResidual<RotationModel>::Create(s.a, s.b, w));
      const PairwiseAnalyticResidual<RotationAnalytic> fast(s.a, s.b, w, &ra, &rb);
      ExpectSameEvaluation(*ref, fast, {pa[k].data(), pb[k].data()});
      const PairwiseAnalyticResidual<RotationAnalytic> uncached(s.a, s.b, w, nullptr, nullptr);
      ExpectSameEvaluation(*ref, uncached, {pa[k].data(), pb[k].data()});
    }
    {
      std::unique_ptr<ceres::CostFunction> ref(PairwiseResidual<AbcmModel>::Create(s.a, s.b, w));
      const PairwiseAnalyticResidual<AbcmAnalytic> fast(s.a, s.b, w, &ra, &rb);
      ExpectSameEvaluation(*ref, fast, {pa[k].data(), pb[k].data()});
      const PairwiseAnalyticResidual<AbcmAnalytic> uncached(s.a, s.b, w, nullptr, nullptr);
      ExpectSameEvaluation(*ref, uncached, {pa[k].data(), pb[k].data()});
      std::unique_ptr<ceres::CostFunction> ref_zero(PairwiseResidual<AbcmAboutZeroModel>::Create(s.a, s.b, w));
      const PairwiseAnalyticResidual<AbcmAboutZeroAnalytic> fast_zero(s.a, s.b, w, &ra, &rb);
      ExpectSameEvaluation(*ref_zero, fast_zero, {pa[k].data(), pb[k].data()});
    }
    {
      std::unique_ptr<ceres::CostFunction> ref(PairwiseGroupResidual<RotationModel>::Create({s.a, s.b, s.c}, w6));
      const PairwiseGroupAnalyticResidual<RotationAnalytic> fast({&s.a, &s.b, &s.c}, w6, {&ra, &rb, &rc});
      ExpectSameEvaluation(*ref, fast, {pa[k].data(), pb[k].data(), pc[k].data()});
      std::unique_ptr<ceres::CostFunction> ref_abcm(PairwiseGroupResidual<AbcmModel>::Create({s.a, s.b, s.c}, w6));
      const PairwiseGroupAnalyticResidual<AbcmAnalytic> fast_abcm({&s.a, &s.b, &s.c}, w6, {&ra, &rb, &rc});
      ExpectSameEvaluation(*ref_abcm, fast_abcm, {pa[k].data(), pb[k].data(), pc[k].data()});
    }
  }
}

// RotationAnalytic::PredictionHessians (the ML bias correction's curvature)
// against Ceres' nested Jets (HessianJet) through the templated rotation
// model, on both platforms, at the scene's biases and off them, with the
// radar's rotation cached, stale and absent, at targets in every quadrant
// of azimuth and up to 0.1° from the radar's vertical axis (where the
// angles' second derivatives grow as 1/cos² ε). Both are the same second
// derivatives in a different order: 1e-10 of the matrix's largest entry.
TEST_P(AnalyticModels, PredictionHessiansMatchNestedAutomaticDifferentiation) {
  const Scene s = MakeScene(GetParam(), /*off_model=*/true);
  for (const BiasVector& b : BiasPoints(s.bias_a)) {
    const AttitudeRotation current = AttitudeRotationAt(b.data(), ReportedAttitude{});
    const AttitudeRotation stale = AttitudeRotationAt(s.bias_b.data(), ReportedAttitude{});
    for (const AttitudeRotation* cached : {&current, &stale, static_cast<const AttitudeRotation*>(nullptr)})
      for (const double azimuth_deg : {30.0, 135.0, 225.0, 300.0})
        for (const double elevation_deg : {-5.0, 3.0, 45.0, 85.0, 89.9}) {
          const Eigen::Vector3d x_enu =
              CartesianFromPolar(70e3, DegToRad(azimuth_deg), DegToRad(elevation_deg));
          Eigen::Matrix3d analytic[3];
          RotationAnalytic::PredictionHessians(s.a, x_enu, b.data(), cached, analytic);
          Vec3<HessianJet> xj;
          for (int i = 0; i < 3; ++i) xj[i] = HessianJet::Seed(x_enu[i], i);
          HessianJet bj[kNumBiases];
          for (int k = 0; k < kNumBiases; ++k) bj[k] = HessianJet(b[k]);
          const Polar<HessianJet> p = RotationModel::Predict(s.a, xj, bj);
          const HessianJet* pc[3] = {&p.range, &p.azimuth, &p.elevation};
          for (int c = 0; c < 3; ++c) {
            Eigen::Matrix3d jet;
            for (int i = 0; i < 3; ++i)
              for (int k = 0; k < 3; ++k) jet(i, k) = pc[c]->Hessian(i, k);
            const double scale = jet.cwiseAbs().maxCoeff();
            ASSERT_GT(scale, 0.0);
            EXPECT_LT((analytic[c] - jet).cwiseAbs().maxCoeff(), 1e-10 * scale)
                << "coordinate " << c << " at azimuth " << azimuth_deg << "°, elevation " << elevation_deg
                << "°:\n" << analytic[c] << "\nagainst\n" << jet;
          }
        }
  }
}

INSTANTIATE_TEST_SUITE_P(Platforms, AnalyticModels, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "stabilized" : "swaying"; });

// The compressed residual reproduces H, g and s (batch/reduced/normal_equations.h),
// also for a singular H.
TEST(NormalEquations, CompressionReproducesTheNormalEquations) {
  for (bool singular : {false, true}) {
    Eigen::MatrixXd j = Eigen::MatrixXd::Random(40, 14);
    if (singular) j.col(4) = -j.col(2);  // azimuth against yaw
    const Eigen::VectorXd r = Eigen::VectorXd::Random(40);
    NormalEquations ne;
    ne.jtj = j.transpose() * j;
    ne.jtr = j.transpose() * r;
    ne.squared_norm = r.squaredNorm();
    std::vector<double> rho(15), j0(15 * 7), j1(15 * 7);
    double* jac[2] = {j0.data(), j1.data()};
    ASSERT_TRUE(CompressedResidual(ne, 2, rho.data(), jac));
    Eigen::MatrixXd jr(15, 14);
    for (int row = 0; row < 15; ++row)
      for (int c = 0; c < 7; ++c) {
        jr(row, c) = j0[row * 7 + c];
        jr(row, 7 + c) = j1[row * 7 + c];
      }
    const Eigen::Map<const Eigen::VectorXd> rv(rho.data(), 15);
    const double hs = ne.jtj.cwiseAbs().maxCoeff();
    EXPECT_LT((jr.transpose() * jr - ne.jtj).cwiseAbs().maxCoeff(), 1e-13 * hs);
    EXPECT_LT((jr.transpose() * rv - ne.jtr).cwiseAbs().maxCoeff(), 1e-12 * ne.jtr.cwiseAbs().maxCoeff());
    EXPECT_NEAR(rv.squaredNorm(), ne.squared_norm, 1e-13 * ne.squared_norm);
    // Any step: |ρ + ∂ρ δ|² = |r + J δ|².
    const Eigen::VectorXd d = Eigen::VectorXd::Random(14);
    EXPECT_NEAR((rv + jr * d).squaredNorm(), (r + j * d).squaredNorm(), 1e-11 * (r + j * d).squaredNorm());
    std::vector<double> cost_only(15);
    CostOnlyResidual(ne.squared_norm, 2, cost_only.data());
    EXPECT_NEAR(Eigen::Map<const Eigen::VectorXd>(cost_only.data(), 15).squaredNorm(), ne.squared_norm,
                1e-14 * ne.squared_norm);
  }
}

struct Chen2012Data {
  Sensors sensors;
  CalibrationData data;
  std::vector<BiasVector> at;
};

Chen2012Data LoadChen2012(const std::string& name) {
  const Problem p = ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/" + name);
  const SimulatedRun run = Simulate(p, 1, SimulationOptions{});
  Chen2012Data d{run.sensors, PrepareCalibrationData(run.plots, run.sensors), {}};
  for (const auto& r : p.radars) {
    BiasVector b = r.bias;
    b[kRange] -= 20.0;
    b[kPitch] += DegToRad(0.1);
    d.at.push_back(b);
  }
  return d;
}

class Aggregates : public ::testing::TestWithParam<const char*> {};

// PairwiseNormalEquations: H, g and s are the sums over the reference
// functors' Jacobians and residuals.
TEST_P(Aggregates, PairwiseSumsMatchTheReferenceFunctors) {
  const Chen2012Data d = LoadChen2012(GetParam());
  for (ModelKind model : {ModelKind::kRotation, ModelKind::kAbcm, ModelKind::kAbcmAboutZero}) {
    PairwiseNormalEquations all(d.data, model, 2, /*fused=*/false);
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(14, 14);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(14);
    double s = 0;
    for (const PlotGroup& group : d.data.groups) {
      if (group.members.size() != 2) continue;
      const PlotGeometry& a = d.data.plots[group.members[0]];
      const PlotGeometry& b = d.data.plots[group.members[1]];
      const Eigen::Matrix3d w = WhiteningFromCovariance(PlotEcefCovariance(a, d.at[a.radar].data()) +
                                                        PlotEcefCovariance(b, d.at[b.radar].data()));
      all.AddPair(group.members[0], group.members[1], w);
      std::unique_ptr<ceres::CostFunction> ref(model == ModelKind::kRotation
                                                   ? PairwiseResidual<RotationModel>::Create(a, b, w)
                                               : model == ModelKind::kAbcm
                                                   ? PairwiseResidual<AbcmModel>::Create(a, b, w)
                                                   : PairwiseResidual<AbcmAboutZeroModel>::Create(a, b, w));
      double r[3], ja[21], jb[21];
      double* jac[2] = {ja, jb};
      const double* params[2] = {d.at[a.radar].data(), d.at[b.radar].data()};
      ASSERT_TRUE(ref->Evaluate(params, r, jac));
      Eigen::Matrix<double, 3, 14> j;
      j.leftCols<7>() = Eigen::Map<Eigen::Matrix<double, 3, 7, Eigen::RowMajor>>(ja);
      j.rightCols<7>() = Eigen::Map<Eigen::Matrix<double, 3, 7, Eigen::RowMajor>>(jb);
      const Eigen::Map<Eigen::Vector3d> e(r);
      h += j.transpose() * j;
      g += j.transpose() * e;
      s += e.squaredNorm();
    }
    all.Finish();
    ASSERT_EQ(all.slot_radars(), (std::vector<int>{0, 1}));
    const double* b[2] = {d.at[0].data(), d.at[1].data()};
    const NormalEquations ne = all.Accumulate(b, true);
    for (int i = 0; i < 14; ++i)
      for (int k = 0; k < 14; ++k)
        EXPECT_NEAR(ne.jtj(i, k), h(i, k), 1e-11 * std::sqrt(h(i, i) * h(k, k))) << i << "," << k;
    for (int i = 0; i < 14; ++i) EXPECT_NEAR(ne.jtr[i], g[i], 1e-10 * std::sqrt(h(i, i) * s)) << i;
    EXPECT_NEAR(ne.squared_norm, s, 1e-12 * s);
    EXPECT_NEAR(all.Accumulate(b, false).squared_norm, s, 1e-12 * s);
  }
}

// MlNormalEquations: each target ends at its optimum for the biases (the
// reference functors' gradient in it vanishes), s is the reference cost
// there, and H is the reference Schur complement there.
TEST_P(Aggregates, MlSolvesTheTargetsAndEliminatesThem) {
  const Chen2012Data d = LoadChen2012(GetParam());
  for (ModelKind model : {ModelKind::kRotation, ModelKind::kAbcm, ModelKind::kAbcmAboutZero}) {
    MlNormalEquations all(d.data, model, 2);
    std::vector<std::vector<int>> groups;
    for (const PlotGroup& group : d.data.groups) {
      if (group.members.size() < 2) continue;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      for (int m : group.members) {
        const PlotGeometry& g = d.data.plots[m];
        sum += PlotEcefRelative<RotationModel>(g, d.at[g.radar].data(), Eigen::Vector3d::Zero());
      }
      all.AddGroup(group.members, sum / group.members.size() + Eigen::Vector3d(200, -100, 50));
      groups.push_back(group.members);
    }
    all.Finish();
    const double* b[2] = {d.at[0].data(), d.at[1].data()};
    const NormalEquations ne = all.Accumulate(b, true);
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(14, 14);
    double s = 0;
    for (size_t k = 0; k < groups.size(); ++k) {
      InstantPosition pos;
      pos.anchor_ecef = all.TargetEcef(static_cast<int>(k));
      const double zero[3] = {0, 0, 0};
      Eigen::Matrix3d hxx = Eigen::Matrix3d::Zero();
      Eigen::Matrix<double, 3, 14> hxb = Eigen::Matrix<double, 3, 14>::Zero();
      Eigen::Vector3d gx = Eigen::Vector3d::Zero();
      for (int m : groups[k]) {
        const PlotGeometry& g = d.data.plots[m];
        std::unique_ptr<ceres::CostFunction> ref(model == ModelKind::kRotation
                                                     ? MlResidual<RotationModel>::Create(g, pos)
                                                 : model == ModelKind::kAbcm
                                                     ? MlResidual<AbcmModel>::Create(g, pos)
                                                     : MlResidual<AbcmAboutZeroModel>::Create(g, pos));
        double r[3], jb[21], jx[9];
        double* jac[2] = {jb, jx};
        const double* params[2] = {d.at[g.radar].data(), zero};
        ASSERT_TRUE(ref->Evaluate(params, r, jac));
        Eigen::Matrix<double, 3, 14> jbias = Eigen::Matrix<double, 3, 14>::Zero();
        jbias.middleCols<7>(7 * g.radar) = Eigen::Map<Eigen::Matrix<double, 3, 7, Eigen::RowMajor>>(jb);
        const Eigen::Map<Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> jt(jx);
        const Eigen::Map<Eigen::Vector3d> e(r);
        h += jbias.transpose() * jbias;
        hxx += jt.transpose() * jt;
        hxb += jt.transpose() * jbias;
        gx += jt.transpose() * e;
        s += e.squaredNorm();
      }
      // At the optimum: the gradient in the target is ~0 against its scale.
      EXPECT_LT(gx.norm(), 1e-4 * std::sqrt(hxx.trace())) << "group " << k;
      h -= hxb.transpose() * hxx.inverse() * hxb;
    }
    EXPECT_NEAR(ne.squared_norm, s, 1e-10 * s);
    for (int i = 0; i < 14; ++i)
      for (int k = 0; k < 14; ++k)
        EXPECT_NEAR(ne.jtj(i, k), h(i, k), 1e-9 * std::sqrt(h(i, i) * h(k, k))) << i << "," << k;
    // The same point again (reused targets) gives the same bits.
    const NormalEquations again = all.Accumulate(b, true);
    EXPECT_EQ(again.squared_norm, ne.squared_norm);
    EXPECT_EQ((again.jtj - ne.jtj).cwiseAbs().maxCoeff(), 0.0);
  }
}

// The parallel accumulations give the same bits on 1, 2 and 3 threads (a
// problem of several chunks: chen2012 with 6 targets over 1,000 scans).
TEST(NormalEquations, ThreadsDoNotChangeTheBits) {
  Problem p = ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json");
  p.scans = 1000;
  p.scan_interval_s = 1.0;
  for (ProblemRadar& r : p.radars) r.scan_interval_s = 1.0;
  for (int k = 1; k < 6; ++k) {
    ProblemTarget t = p.targets[0];
    t.id = "T" + std::to_string(k + 1);
    t.enu_state[0] += 7000.0 * k;
    t.enu_state[2] -= 5000.0 * k;
    p.targets.push_back(t);
  }
  const SimulatedRun run = Simulate(p, 0, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  std::vector<BiasVector> at;
  for (const auto& r : p.radars) at.push_back(r.bias);
  const double* b[2] = {at[0].data(), at[1].data()};
  std::vector<NormalEquations> pairwise, fused, ml;
  for (int threads : {1, 2, 3}) {
    PairwiseNormalEquations pw(data, ModelKind::kRotation, threads, /*fused=*/false);
    // The fused geometry's re-linearisation pass, chunked the same way.
    PairwiseNormalEquations pf(data, ModelKind::kRotation, threads, /*fused=*/true);
    MlNormalEquations mle(data, ModelKind::kRotation, threads);
    for (const PlotGroup& g : data.groups) {
      if (g.members.size() != 2) continue;
      pw.AddPair(g.members[0], g.members[1], Eigen::Matrix3d::Identity() * 0.01);
      pf.AddPair(g.members[0], g.members[1], Eigen::Matrix3d::Identity());
      Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
      for (int m : g.members)
        anchor += PlotEcefRelative<RotationModel>(data.plots[m], at[0].data(), Eigen::Vector3d::Zero()) / 2;
      mle.AddGroup(g.members, anchor);
    }
    pw.Finish();
    pf.Finish();
    mle.Finish();
    ASSERT_GT(pw.num_pairs(), 4096);
    pairwise.push_back(pw.Accumulate(b, true));
    pf.Relinearise(b);
    fused.push_back(pf.Accumulate(b, true));
    ml.push_back(mle.Accumulate(b, true));
  }
  for (size_t k = 1; k < pairwise.size(); ++k) {
    EXPECT_EQ(pairwise[k].squared_norm, pairwise[0].squared_norm);
    EXPECT_TRUE(pairwise[k].jtj == pairwise[0].jtj);
    EXPECT_TRUE(pairwise[k].jtr == pairwise[0].jtr);
    EXPECT_EQ(fused[k].squared_norm, fused[0].squared_norm);
    EXPECT_TRUE(fused[k].jtj == fused[0].jtj);
    EXPECT_TRUE(fused[k].jtr == fused[0].jtr);
    EXPECT_EQ(ml[k].squared_norm, ml[0].squared_norm);
    EXPECT_TRUE(ml[k].jtj == ml[0].jtj);
    EXPECT_TRUE(ml[k].jtr == ml[0].jtr);
  }
}

// The fused geometry's pass (PairwiseNormalEquations::Relinearise: for the
// rotation model the pairs of two stabilised plots away from the zenith
// straight from the compact pair records, LinearisePairFusedRotation with
// the fixed-size whitening Cholesky3; the others, e.g. every swaying plot,
// through the plots) against the sums of the reference linearisation pair
// by pair (LineariseGroupReference: automatic differentiation of the
// templated model, the noise-free plot through Predict, Eigen's LLT,
// dynamic matrices), at two bias points, both models. The reference orders
// the difference the other way (X_b - X_a): e and J change sign, H, g and s
// do not. The two differ by rounding only: the whitening L⁻¹ of a pair's C
// (condition number ≲ (r σθ / σr)² ≈ 1e4 here) carries a relative error
// ~κ ε ≈ 2e-12 into each pair's rows, and the sums add positive terms
// (H's diagonal, s) or terms bounded by them (Cauchy-Schwarz: |g_i| ≤
// sqrt(H_ii s)): 1e-9 of those scales, a margin of ~500. A faster pass that
// changed the fixed point (a different C, J̃ or b) would move H, g or s by
// far more (the fixed point is where g + prior gradient vanishes).
TEST_P(Aggregates, FusedPairwiseSumsMatchTheReferenceLinearisation) {
  const Chen2012Data d = LoadChen2012(GetParam());
  std::vector<BiasVector> off = d.at;
  for (BiasVector& b : off) {
    b[kElevation] += DegToRad(0.05);
    b[kRangeGain] += 1e-3;
    b[kRoll] -= DegToRad(0.2);
  }
  for (ModelKind model : {ModelKind::kRotation, ModelKind::kAbcm}) {
    PairwiseNormalEquations fused(d.data, model, 2, /*fused=*/true);
    for (const PlotGroup& group : d.data.groups)
      if (group.members.size() == 2) fused.AddPair(group.members[0], group.members[1], Eigen::Matrix3d::Identity());
    fused.Finish();
    ASSERT_EQ(fused.slot_radars(), (std::vector<int>{0, 1}));
    ASSERT_GT(fused.num_pairs(), 100);
    for (const std::vector<BiasVector>& at : {d.at, off}) {
      Eigen::MatrixXd h = Eigen::MatrixXd::Zero(14, 14);
      Eigen::VectorXd g = Eigen::VectorXd::Zero(14);
      double s = 0;
      for (const PlotGroup& group : d.data.groups) {
        if (group.members.size() != 2) continue;
        const PlotGeometry& a = d.data.plots[group.members[0]];
        const PlotGeometry& b = d.data.plots[group.members[1]];
        const std::vector<const PlotGeometry*> members = {&a, &b};
        const std::vector<const double*> bias = {at[a.radar].data(), at[b.radar].data()};
        const GroupLinearisation lin = model == ModelKind::kRotation
                                           ? LineariseGroupReference<RotationModel>(members, bias)
                                           : LineariseGroupReference<AbcmModel>(members, bias);
        ASSERT_FALSE(lin.zenith_undecidable);
        Eigen::Matrix<double, 3, 14> j;
        j.leftCols<7>() = lin.jacobians[0];
        j.rightCols<7>() = lin.jacobians[1];
        h += j.transpose() * j;
        g += j.transpose() * lin.e;
        s += lin.e.squaredNorm();
      }
      const double* b[2] = {at[0].data(), at[1].data()};
      fused.Relinearise(b);
      const NormalEquations ne = fused.Accumulate(b, true);
      for (int i = 0; i < 14; ++i)
        for (int k = 0; k < 14; ++k)
          EXPECT_NEAR(ne.jtj(i, k), h(i, k), 1e-9 * std::sqrt(h(i, i) * h(k, k))) << i << "," << k;
      for (int i = 0; i < 14; ++i) EXPECT_NEAR(ne.jtr[i], g[i], 1e-9 * std::sqrt(h(i, i) * s)) << i;
      EXPECT_NEAR(ne.squared_norm, s, 1e-9 * s);
    }
  }
}

// The fixed-size whitening against Eigen's LLT on a badly scaled
// covariance (σr 10 m against 1 km of cross-range): L⁻¹B and C⁻¹b to
// κ ε (κ = 1e4 here) relative to their norms.
TEST(Cholesky3, MatchesEigenLlt) {
  Eigen::Matrix3d q = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  const Eigen::Matrix3d c = q * Eigen::Vector3d(100.0, 1e6, 2.5e5).asDiagonal() * q.transpose();
  const Eigen::LLT<Eigen::Matrix3d> llt(c);
  const Cholesky3 mine(c);
  Eigen::Matrix<double, 3, kNumBiases> rhs;
  for (int i = 0; i < rhs.size(); ++i) rhs(i) = std::sin(1.0 + i) * (1.0 + i);
  const Eigen::Matrix<double, 3, kNumBiases> expected = llt.matrixL().solve(rhs);
  EXPECT_LT((mine.SolveL<kNumBiases>(rhs) - expected).norm(), 1e-11 * expected.norm());
  const Eigen::Vector3d v(3.0, -2.0, 5.0);
  EXPECT_LT((mine.Solve(v) - llt.solve(v)).norm(), 1e-11 * llt.solve(v).norm());
}

INSTANTIATE_TEST_SUITE_P(Problems, Aggregates, ::testing::Values("chen2012.json", "chen2012_sway.json"),
                         [](const auto& info) {
                           return std::string(info.param).find("sway") != std::string::npos ? "sway" : "chen2012";
                         });

}  // namespace
}  // namespace radreg
