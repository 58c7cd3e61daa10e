// Every residual functor's automatic Jacobian against a numeric one
// (ceres::GradientChecker, central differences), and the residuals'
// values against the model they are built on.
#include <random>

#include <ceres/gradient_checker.h>
#include <gtest/gtest.h>

#include "support/plot_scene.h"
#include "data/plot_geometry.h"
#include "geodesy/geodesy.h"
#include "model/angles.h"
#include "residuals/ml_residual.h"
#include "residuals/pairwise_residual.h"

namespace radreg {
namespace {

using ::radreg::testing::MakePlot;
using ::radreg::testing::MakeScene;
using ::radreg::testing::Scene;

// Central differences of these smooth functions agree with the exact
// derivative to ~1e-8 of the entries' scale (step ~1e-6 relative,
// truncation O(step²), rounding O(eps/step)). Entries are compared against
// the largest entry of their residual row in that block, not one by one:
// structurally zero entries (range against yaw) are rounding noise on
// both sides, and their ratio means nothing.
constexpr double kGradientTolerance = 1e-6;

void ExpectGradientsOk(ceres::CostFunction* cost, const std::vector<const double*>& params) {
  ceres::NumericDiffOptions numeric;
  const std::vector<const ceres::Manifold*>* no_manifolds = nullptr;
  ceres::GradientChecker checker(cost, no_manifolds, numeric);
  ceres::GradientChecker::ProbeResults results;
  checker.Probe(params.data(), kGradientTolerance, &results);
  ASSERT_EQ(results.jacobians.size(), params.size());
  for (size_t b = 0; b < params.size(); ++b) {
    const ceres::Matrix& j = results.jacobians[b];
    const ceres::Matrix& n = results.numeric_jacobians[b];
    for (int r = 0; r < j.rows(); ++r) {
      const double scale = std::max(n.row(r).cwiseAbs().maxCoeff(), 1e-12);
      for (int c = 0; c < j.cols(); ++c) {
        EXPECT_LE(std::abs(j(r, c) - n(r, c)), kGradientTolerance * scale)
            << "block " << b << " row " << r << " col " << c << ": " << j(r, c) << " vs " << n(r, c);
      }
    }
  }
  delete cost;
}

class Residuals : public ::testing::TestWithParam<bool> {};

TEST_P(Residuals, MlJacobiansMatchNumeric) {
  Scene s = MakeScene(GetParam());
  InstantPosition pos;
  pos.anchor_ecef = s.target + Eigen::Vector3d(30, -20, 10);
  const double offset[3] = {-25, 15, -8};  // near, not at, the truth
  const BiasVector start = {250, 0.008, DegToRad(1.5), DegToRad(1.7), DegToRad(0.8), DegToRad(0.7), DegToRad(1.3)};
  ExpectGradientsOk(MlResidual<RotationModel>::Create(s.a, pos), {start.data(), offset});
  ExpectGradientsOk(MlResidual<AbcmModel>::Create(s.a, pos), {start.data(), offset});
  ExpectGradientsOk(MlResidual<AbcmAboutZeroModel>::Create(s.a, pos), {start.data(), offset});
}

TEST_P(Residuals, PairwiseJacobiansMatchNumeric) {
  Scene s = MakeScene(GetParam());
  const Eigen::Matrix3d w =
      WhiteningFromCovariance(PlotEcefCovariance(s.a, s.bias_a.data()) + PlotEcefCovariance(s.b, s.bias_b.data()));
  ExpectGradientsOk(PairwiseResidual<RotationModel>::Create(s.a, s.b, w), {s.bias_a.data(), s.bias_b.data()});
  ExpectGradientsOk(PairwiseResidual<AbcmModel>::Create(s.a, s.b, w), {s.bias_a.data(), s.bias_b.data()});
  ExpectGradientsOk(PairwiseResidual<AbcmAboutZeroModel>::Create(s.a, s.b, w), {s.bias_a.data(), s.bias_b.data()});
  Eigen::MatrixXd c = Eigen::MatrixXd::Identity(6, 6) * 1e4;
  ExpectGradientsOk(PairwiseGroupResidual<RotationModel>::Create({s.a, s.b, s.c}, WhiteningFromCovariance(c)),
                    {s.bias_a.data(), s.bias_b.data(), s.bias_c.data()});
}

// At the true biases and the true target the residuals vanish: the
// functors are consistent with the model that made the plots.
TEST_P(Residuals, VanishAtTheTruth) {
  Scene s = MakeScene(GetParam());
  InstantPosition pos;
  pos.anchor_ecef = s.target;
  const double zero[3] = {0, 0, 0};
  double r[6];
  {
    MlResidual<RotationModel> f(s.a, pos);
    ASSERT_TRUE(f(s.bias_a.data(), zero, r));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(r[i], 0.0, 1e-9);
  }
  {
    PairwiseResidual<RotationModel> f(s.a, s.b, Eigen::Matrix3d::Identity());
    ASSERT_TRUE(f(s.bias_a.data(), s.bias_b.data(), r));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(r[i], 0.0, 1e-6);  // metres
  }
  {
    PairwiseGroupResidual<RotationModel> f({s.a, s.b, s.c}, Eigen::MatrixXd::Identity(6, 6));
    const double* b[3] = {s.bias_a.data(), s.bias_b.data(), s.bias_c.data()};
    ASSERT_TRUE(f(b, r));
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(r[i], 0.0, 1e-6);
  }
  {
    // The paper's ABCM (about zero) is first order: its residual at the
    // truth is the O(bias²) model error — metres in ECEF at 80 km, not
    // zero, not kilometres.
    PairwiseResidual<AbcmAboutZeroModel> f(s.a, s.b, Eigen::Matrix3d::Identity());
    ASSERT_TRUE(f(s.bias_a.data(), s.bias_b.data(), r));
    const double gap = Eigen::Map<Eigen::Vector3d>(r).norm();
    EXPECT_GT(gap, 1e-3);
    EXPECT_LT(gap, 200.0);
  }
  {
    // Linearised about the estimate, evaluated at the truth itself: exact.
    PairwiseResidual<AbcmModel> f(s.a, s.b, Eigen::Matrix3d::Identity());
    ASSERT_TRUE(f(s.bias_a.data(), s.bias_b.data(), r));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(r[i], 0.0, 1e-6);
  }
}

// The whitening makes the pairwise residual's covariance the identity:
// W (C_a + C_b) Wᵀ = I.
TEST(Residuals, WhiteningIsTheInverseCholeskyFactor) {
  Scene s = MakeScene(true);
  const Eigen::Matrix3d c = PlotEcefCovariance(s.a, s.bias_a.data()) + PlotEcefCovariance(s.b, s.bias_b.data());
  const Eigen::Matrix3d w = WhiteningFromCovariance(c);
  EXPECT_LT((w * c * w.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-10);
  // The range direction of plot a carries σr² = 2500 m² in C_a.
  const Eigen::Vector3d u =
      (s.a.ecef_from_enu * EnuFromMeasurementRotation(s.a.measured, s.bias_a.data(), s.a.attitude)).normalized();
  // (the gain 1/(1 + kr) scales it: 2500 / 1.01² = 2450.7 m²).
  EXPECT_NEAR(u.dot(PlotEcefCovariance(s.a, s.bias_a.data()) * u), 2500.0 / (1.01 * 1.01), 1.0);
}

INSTANTIATE_TEST_SUITE_P(Platforms, Residuals, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "Stabilised" : "Unstabilised"; });

}  // namespace
}  // namespace radreg
