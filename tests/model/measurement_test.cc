#include "model/measurement.h"

#include <random>

#include <ceres/jet.h>
#include <gtest/gtest.h>

namespace radreg {
namespace {

struct Case {
  Vec3<double> x_enu;
  BiasVector bias;
  ReportedAttitude att;
};

// Random geometry: ranges 20-150 km, elevations -10..60 deg; biases of the
// paper's size (Δr up to 500 m, kr up to 0.02, angles up to 3 deg).
Case RandomCase(std::mt19937_64& rng, bool stabilized, double bias_scale = 1.0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double range = 85e3 + 65e3 * u(rng);
  const double az = kPi * u(rng), el = DegToRad(25.0 + 35.0 * u(rng));
  Case c;
  c.x_enu = CartesianFromPolar(range, az, el);
  c.bias = {500 * u(rng), 0.02 * u(rng), DegToRad(3 * u(rng)), DegToRad(3 * u(rng)),
            DegToRad(2 * u(rng)), DegToRad(2 * u(rng)), DegToRad(2 * u(rng))};
  for (double& b : c.bias) b *= bias_scale;
  if (!stabilized) {
    c.att = {false, DegToRad(180 * u(rng)), DegToRad(5 * u(rng)), DegToRad(5 * u(rng))};
  }
  return c;
}

class MeasurementTest : public ::testing::TestWithParam<bool> {};

TEST_P(MeasurementTest, RotationModelInvertsForwardModel) {
  std::mt19937_64 rng(2012);
  for (int i = 0; i < 2000; ++i) {
    const Case c = RandomCase(rng, GetParam());
    const Polar<double> m = MeasureFromEnu(c.x_enu, c.bias.data(), c.att);
    const Vec3<double> back = EnuFromMeasurementRotation(m, c.bias.data(), c.att);
    // The issue asks for 1e-6 m at 150 km; double rounding gives ~1e-10 m.
    EXPECT_LT((back - c.x_enu).norm(), 1e-6) << i;
  }
}

TEST_P(MeasurementTest, AbcmForwardAndInverseAreExactInverses) {
  std::mt19937_64 rng(99);
  for (int i = 0; i < 500; ++i) {
    const Case c = RandomCase(rng, GetParam());
    const Polar<double> m = MeasureFromEnu(c.x_enu, c.bias.data(), c.att);
    const AbcmFrame f = MakeAbcmFrame(m, c.att);
    const Vec3<double> x_abcm = EnuFromMeasurementAbcm(m, c.bias.data(), f);
    const Polar<double> again = MeasureFromEnuAbcm(x_abcm, c.bias.data(), f);
    EXPECT_NEAR(again.range, m.range, 1e-7);
    EXPECT_NEAR(WrapPi(again.azimuth - m.azimuth), 0.0, 1e-12);
    EXPECT_NEAR(again.elevation, m.elevation, 1e-12);
  }
}

// Appendix A: the ABCM and the rotation model agree to first order, so
// their gap is O(bias^2): halving every bias divides it by 4 (± 10%).
TEST_P(MeasurementTest, AbcmGapIsSecondOrderInTheBiases) {
  std::mt19937_64 rng(4);
  int checked = 0;
  for (int i = 0; i < 200; ++i) {
    const Case c = RandomCase(rng, GetParam(), 0.5);
    double gaps[2];
    for (int h = 0; h < 2; ++h) {
      BiasVector b = c.bias;
      for (double& v : b) v *= (h == 0 ? 1.0 : 0.5);
      const Polar<double> m = MeasureFromEnu(c.x_enu, b.data(), c.att);
      const AbcmFrame f = MakeAbcmFrame(m, c.att);
      gaps[h] = (EnuFromMeasurementAbcm(m, b.data(), f) -
                 EnuFromMeasurementRotation(m, b.data(), c.att)).norm();
    }
    if (gaps[1] < 1e-3) continue;  // too small to measure a ratio reliably
    ++checked;
    EXPECT_NEAR(gaps[0] / gaps[1], 4.0, 0.4) << "case " << i << " gaps " << gaps[0] << " " << gaps[1];
  }
  EXPECT_GT(checked, 150);
}

TEST_P(MeasurementTest, AbcmWithZeroAttitudeBiasIsExact) {
  // With no attitude bias the ABCM differs from the exact model only through
  // the gain's r_t ≈ r_m: with kr = 0 the two are identical.
  std::mt19937_64 rng(5);
  for (int i = 0; i < 200; ++i) {
    Case c = RandomCase(rng, GetParam());
    c.bias[kRangeGain] = c.bias[kYaw] = c.bias[kPitch] = c.bias[kRoll] = 0.0;
    const Polar<double> m = MeasureFromEnu(c.x_enu, c.bias.data(), c.att);
    const AbcmFrame f = MakeAbcmFrame(m, c.att);
    EXPECT_LT((EnuFromMeasurementAbcm(m, c.bias.data(), f) - c.x_enu).norm(), 1e-6);
  }
}

// The conversion linearised about an estimate â of the attitude biases:
// at â = β the ABCM is the exact model (forward at the target and inverse,
// to rounding); away from it the gap is second order in the remaining error
// β_att − â, not in β_att: halving β_att − â divides it by 4 (± 10%) while
// β_att stays 2° large.
ReportedAttitude AttitudeAt(const ReportedAttitude& att, const double* a) {
  ReportedAttitude lin;
  lin.stabilized = false;
  lin.heading = (att.stabilized ? 0.0 : att.heading) + a[0];
  lin.pitch = (att.stabilized ? 0.0 : att.pitch) + a[1];
  lin.roll = (att.stabilized ? 0.0 : att.roll) + a[2];
  return lin;
}

AbcmConversion<double> ConversionAt(const double* bias, const ReportedAttitude& att, const double* at) {
  AbcmConversion<double> c;
  c.identity = false;
  const Mat3<double> j = AttitudeBiasJacobian(AttitudeAt(att, at), &c.enu_from_frame);
  AbcmSmallRotation(j, false, bias, at, c.w);
  return c;
}

TEST_P(MeasurementTest, AbcmAboutTheEstimateIsExactThereAndSecondOrderInTheRemainingError) {
  std::mt19937_64 rng(14);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int i = 0; i < 200; ++i) {
    const Case c = RandomCase(rng, GetParam());
    const Polar<double> m = MeasureFromEnu(c.x_enu, c.bias.data(), c.att);
    const AbcmFrame f = MakeAbcmFrame(m, c.att);
    // At the estimate itself: the exact model.
    const AbcmConversion<double> exact_here =
        MakeAbcmConversion(AbcmLinearization::kAboutEstimate, c.bias.data(), c.att, f);
    const Polar<double> p = MeasureFromEnuAbcmAtTargetWith(c.x_enu, c.bias.data(), exact_here);
    EXPECT_NEAR(p.range, m.range, 1e-7);
    EXPECT_NEAR(WrapPi(p.azimuth - m.azimuth), 0.0, 1e-12);
    EXPECT_NEAR(p.elevation, m.elevation, 1e-12);
    const Vec3<double> back = EnuFromMeasurementAbcmWith(m, c.bias.data(), f, exact_here,
                                                         AbcmLinearization::kAboutEstimate);
    EXPECT_LT((back - c.x_enu).norm(), 1e-6);
    // Linearised at â = β_att - δ: the gap for δ and δ / 2.
    const double delta[3] = {DegToRad(0.5 * u(rng)), DegToRad(0.5 * u(rng)), DegToRad(0.5 * u(rng))};
    double gaps[2];
    for (int h = 0; h < 2; ++h) {
      const double s = h == 0 ? 1.0 : 0.5;
      const double at[3] = {c.bias[kYaw] - s * delta[0], c.bias[kPitch] - s * delta[1], c.bias[kRoll] - s * delta[2]};
      const AbcmConversion<double> conv = ConversionAt(c.bias.data(), c.att, at);
      gaps[h] = (EnuFromMeasurementAbcmWith(m, c.bias.data(), f, conv, AbcmLinearization::kAboutEstimate) -
                 c.x_enu).norm();
    }
    // Below 0.1 m (typically δ² r ≈ 8 m) the second-order term nearly
    // cancels and the third order sets the ratio.
    if (gaps[1] < 0.1) continue;
    ++checked;
    EXPECT_NEAR(gaps[0] / gaps[1], 4.0, 0.4) << "case " << i << " gaps " << gaps[0] << " " << gaps[1];
  }
  EXPECT_GT(checked, 100);
}

INSTANTIATE_TEST_SUITE_P(Platforms, MeasurementTest, ::testing::Values(true, false),
                         [](const auto& info) { return info.param ? "Stabilised" : "Unstabilised"; });

TEST(AttitudeBiasJacobian, IsIdentityAtZeroAndMatchesTheSkewOfTheRotation) {
  EXPECT_LT((AttitudeBiasJacobian({false, 0, 0, 0}) - Mat3<double>::Identity()).norm(), 1e-15);
  // At a large attitude: T(a)^T T(a + d) - I ≈ Ω(J d) for small d.
  const ReportedAttitude att{false, 1.1, 0.2, -0.3};
  const Mat3<double> j = AttitudeBiasJacobian(att);
  const Vec3<double> d(1e-6, -2e-6, 1.5e-6);
  const Mat3<double> m = EnuFromPlatform(att.heading, att.pitch, att.roll).transpose() *
                         EnuFromPlatform(att.heading + d[0], att.pitch + d[1], att.roll + d[2]);
  const Vec3<double> w = j * d;
  EXPECT_NEAR(m(0, 1), w[0], 1e-11);
  EXPECT_NEAR(m(2, 1), w[1], 1e-11);
  EXPECT_NEAR(m(2, 0), w[2], 1e-11);
  EXPECT_NEAR(m(1, 0), -w[0], 1e-11);
}

TEST(Measurement, GoesThroughJets) {
  using J = ceres::Jet<double, kNumBiases>;
  std::mt19937_64 rng(3);
  const Case c = RandomCase(rng, true);
  J b[kNumBiases];
  for (int i = 0; i < kNumBiases; ++i) b[i] = J(c.bias[i], i);
  const Polar<J> m = MeasureFromEnu(Vec3<J>(c.x_enu.cast<J>()), b, c.att);
  // d(range)/d(Δr) = 1, d(azimuth)/d(Δθ) = 1, d(elevation)/d(Δε) = 1.
  EXPECT_DOUBLE_EQ(m.range.v[kRange], 1.0);
  EXPECT_DOUBLE_EQ(m.azimuth.v[kAzimuth], 1.0);
  EXPECT_DOUBLE_EQ(m.elevation.v[kElevation], 1.0);
}

}  // namespace
}  // namespace radreg
