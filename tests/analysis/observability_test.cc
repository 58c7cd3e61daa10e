// The observability analysis on information matrices whose null space and
// weak directions are known by construction.
#include "analysis/observability.h"

#include <cmath>

#include <Eigen/LU>
#include <gtest/gtest.h>

#include "analysis/covariance.h"
#include "model/angles.h"

namespace radreg {
namespace {

ParameterSpace OneRadar(std::vector<std::array<bool, kNumBiases>> fixed = {{}}) {
  return ParameterSpace::Free({"R1"}, fixed);
}

// J: random rows, the yaw column minus the azimuth column, so that the data
// see only Δθ − Δϕ, as a stabilised radar's do: null direction (1, 1)/√2.
Eigen::MatrixXd JacobianSeeingAzimuthMinusYaw(int rows, unsigned seed) {
  std::srand(seed);
  Eigen::MatrixXd j = Eigen::MatrixXd::Random(rows, kNumBiases);
  j.col(kYaw) = -j.col(kAzimuth);
  // Units: angles' columns in radians are large against metres.
  j.col(kRange) *= 1e-2;
  j.col(kAzimuth) *= 1e3;
  j.col(kYaw) *= 1e3;
  return j;
}

TEST(Observability, FindsTheAzimuthYawNullSpaceByConstruction) {
  const Eigen::MatrixXd j = JacobianSeeingAzimuthMinusYaw(50, 3);
  const Eigen::MatrixXd h = j.transpose() * j;
  const Observability o = AnalyzeObservability(h, OneRadar(), {RadarContext{}});
  EXPECT_EQ(o.parameters, 7);
  EXPECT_EQ(o.rank, 6);
  ASSERT_EQ(o.null_space.size(), 1u);
  const NamedDirection& d = o.null_space[0];
  ASSERT_EQ(d.combination.size(), 2u);
  EXPECT_NEAR(d.combination[0].second, std::sqrt(0.5), 1e-9);
  EXPECT_NEAR(d.combination[1].second, std::sqrt(0.5), 1e-9);
  EXPECT_LT(d.relative, 1e-6);
  EXPECT_NE(d.explanation.find("R1.azimuth_minus_yaw_deg"), std::string::npos);

  // The covariance leaves both undetermined but determines their difference
  // and everything else.
  const PosteriorCovariance p(h);
  EXPECT_EQ(p.null_dimension(), 1);
  EXPECT_FALSE(p.Std(kAzimuth).has_value());
  EXPECT_FALSE(p.Std(kYaw).has_value());
  Eigen::VectorXd c = Eigen::VectorXd::Zero(7);
  c[kAzimuth] = 1;
  c[kYaw] = -1;
  ASSERT_TRUE(p.Std(c).has_value());
  // The variance of the estimable Δθ − Δϕ equals that of a reparametrised
  // full-rank problem in which the pair is one parameter.
  Eigen::MatrixXd j2 = j;
  j2.col(kYaw).setZero();  // Δθ carries Δθ − Δϕ; yaw is gone
  Eigen::MatrixXd h2 = (j2.transpose() * j2);
  h2(kYaw, kYaw) = 1.0;  // a decoupled dummy
  const Eigen::MatrixXd cov2 = h2.inverse();
  EXPECT_NEAR(*p.Std(c), std::sqrt(cov2(kAzimuth, kAzimuth)), 1e-9 * std::sqrt(cov2(kAzimuth, kAzimuth)));
  for (int b : {kRange, kRangeGain, kElevation, kPitch, kRoll})
    EXPECT_NEAR(*p.Std(b), std::sqrt(cov2(b, b)), 1e-9 * std::sqrt(cov2(b, b))) << b;
}

TEST(Observability, AParameterTheDataDoNotTouchIsNamed) {
  Eigen::MatrixXd j = Eigen::MatrixXd::Random(40, kNumBiases);
  j.col(kRoll).setZero();
  const Observability o = AnalyzeObservability(j.transpose() * j, OneRadar(), {RadarContext{}});
  EXPECT_EQ(o.rank, 6);
  ASSERT_EQ(o.null_space.size(), 1u);
  EXPECT_EQ(o.null_space[0].combination.size(), 1u);
  EXPECT_EQ(o.null_space[0].combination[0].first, "R1.roll_deg");
  EXPECT_NE(o.null_space[0].explanation.find("no effect"), std::string::npos);
}

TEST(Observability, WeakDirectionIsReportedButCountedInTheRank) {
  Eigen::MatrixXd j = Eigen::MatrixXd::Random(40, kNumBiases);
  // Elevation almost equal to a mix of pitch and roll: σ ratio ~1e-4.
  j.col(kElevation) = 0.6 * j.col(kPitch) + 0.8 * j.col(kRoll) + 1e-4 * Eigen::VectorXd::Random(40);
  const Observability o = AnalyzeObservability(j.transpose() * j, OneRadar(), {RadarContext{}});
  EXPECT_EQ(o.rank, 7);
  EXPECT_TRUE(o.null_space.empty());
  ASSERT_EQ(o.weak.size(), 1u);
  EXPECT_LT(o.weak[0].relative, 1e-2);
  EXPECT_GT(o.weak[0].relative, 1e-6);
  EXPECT_NE(o.weak[0].explanation.find("tilt"), std::string::npos) << o.weak[0].explanation;
}

TEST(Observability, DoesNotDependOnUnits) {
  // Rescaling a parameter (metres -> kilometres) changes H by D H D and must
  // not change the singular values or the rank.
  const Eigen::MatrixXd j = JacobianSeeingAzimuthMinusYaw(50, 9);
  Eigen::MatrixXd j2 = j;
  j2.col(kRange) *= 1000.0;
  const Observability a = AnalyzeObservability(j.transpose() * j, OneRadar(), {RadarContext{}});
  const Observability b = AnalyzeObservability(j2.transpose() * j2, OneRadar(), {RadarContext{}});
  ASSERT_EQ(a.singular_values.size(), b.singular_values.size());
  for (size_t k = 0; k + 1 < a.singular_values.size(); ++k)
    EXPECT_NEAR(a.singular_values[k], b.singular_values[k], 1e-9 * a.singular_values[0]);
  EXPECT_EQ(a.rank, b.rank);
}

TEST(Observability, FixedParametersAreNotInTheSpace) {
  std::array<bool, kNumBiases> fixed{};
  fixed[kYaw] = true;
  const ParameterSpace s = OneRadar({fixed});
  EXPECT_EQ(s.size(), 6);
  EXPECT_EQ(s.Find(0, kYaw), -1);
  const Eigen::MatrixXd j = JacobianSeeingAzimuthMinusYaw(50, 4);
  Eigen::MatrixXd h = (j.transpose() * j);
  const Observability o = AnalyzeObservability(s.Restrict(h), s, {RadarContext{}});
  EXPECT_EQ(o.rank, 6);  // yaw held: azimuth determined
  EXPECT_TRUE(o.null_space.empty());
}

// A rigid rotation common to three radars (every pitch alike: the same
// small turn about East, the ENU frames taken equal to ECEF) is explained
// against every baseline, not only the first two radars'.
std::string CommonRotationExplanation(const std::vector<Eigen::Vector3d>& positions) {
  const ParameterSpace s = ParameterSpace::Free({"R1", "R2", "R3"}, {{}, {}, {}});
  std::srand(7);
  Eigen::MatrixXd j = Eigen::MatrixXd::Random(120, s.size());
  Eigen::VectorXd v = Eigen::VectorXd::Zero(s.size());
  for (int r = 0; r < 3; ++r) v[s.Find(r, kPitch)] = 1.0;
  v.normalize();
  j -= (j * v) * v.transpose();  // the data do not see v
  std::vector<RadarContext> radars(3);
  for (int r = 0; r < 3; ++r) radars[r].mean_ecef = positions[r];
  const Observability o = AnalyzeObservability(j.transpose() * j, s, radars);
  EXPECT_EQ(o.rank, s.size() - 1);
  if (o.null_space.size() != 1u) {
    ADD_FAILURE() << o.null_space.size() << " null directions";
    return "";
  }
  return o.null_space[0].explanation;
}

TEST(Observability, CommonRotationOfThreeRadarsUsesEveryBaseline) {
  // R3 off the R1-R2 line along the axis: that pair alone would call it the
  // rotation about the line through the radars.
  const std::string off = CommonRotationExplanation(
      {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(20e3, 0, 0), Eigen::Vector3d(0, 20e3, 0)});
  EXPECT_NE(off.find("common rotation"), std::string::npos) << off;
  EXPECT_NE(off.find("the axis is 0.0° from the baseline R1-R2, 90.0° from the baseline R1-R3, 45.0° from the "
                     "baseline R2-R3"),
            std::string::npos)
      << off;
  EXPECT_NE(off.find("the radars off that line break the symmetry"), std::string::npos) << off;
  EXPECT_EQ(off.find("the line through the radars leaves every line of sight"), std::string::npos) << off;

  // All three on one line along the axis: the symmetry holds for every pair.
  const std::string on = CommonRotationExplanation(
      {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(20e3, 0, 0), Eigen::Vector3d(-15e3, 0, 0)});
  EXPECT_NE(on.find("0.0° from the baseline R1-R2, 0.0° from the baseline R1-R3, 0.0° from the baseline R2-R3 "
                    "(a rotation about the line through the radars leaves every line of sight"),
            std::string::npos)
      << on;
}

}  // namespace
}  // namespace radreg
