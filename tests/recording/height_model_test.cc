// The 4/3-earth height model (SPEC §7): forward and inverse invert each
// other, agree with the geometry they stand for, and differentiate (Jet).
#include "recording/height_model.h"

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>

namespace radreg {
namespace {

TEST(HeightModel, InverseRecoversTheElevation) {
  for (const double r : {1000.0, 30000.0, 150000.0, 400000.0}) {
    for (const double e_deg : {-5.0, -0.5, 0.0, 0.3, 2.0, 10.0, 45.0, 89.0}) {
      for (const double h_a : {-20.0, 10.0, 500.0}) {
        const double e = e_deg * M_PI / 180.0;
        const double h = HeightFromElevation(r, e, h_a, 4.0 / 3.0);
        const double s = SinElevationFromHeight(r, h, h_a, 4.0 / 3.0);
        // sin e carries the rounding of h (ulp ~1e-9 m for R' ~ 8.5e6 m) over 2 r.
        EXPECT_NEAR(s, std::sin(e), 1e-8 / r + 1e-15) << r << " " << e_deg << " " << h_a;
      }
    }
  }
}

TEST(HeightModel, IsTheLawOfCosinesOnTheEffectiveEarth) {
  // The target at slant range r and elevation e from an antenna at R' + h_a
  // from the centre: its distance from the centre by the law of cosines
  // (the angle at the antenna between the centre and the target is 90° + e).
  const double k = 4.0 / 3.0, r_eff = k * 6371000.0;
  const double r = 100000.0, e = 0.05, h_a = 25.0;
  const double a = r_eff + h_a;
  const double centre_to_target = std::sqrt(a * a + r * r - 2.0 * a * r * std::cos(M_PI / 2 + e));
  EXPECT_NEAR(HeightFromElevation(r, e, h_a, k), centre_to_target - r_eff, 1e-8);
  // Over a flat patch the height gain is r sin e plus the curvature drop
  // r² cos² e / (2 (R' + h_a)) (to within r³/R'² ~ 2 m at 100 km).
  EXPECT_NEAR(HeightFromElevation(r, e, h_a, k) - h_a,
              r * std::sin(e) + r * r * std::cos(e) * std::cos(e) / (2.0 * a), 2.0);
}

TEST(HeightModel, DerivativesThroughJets) {
  using J = ceres::Jet<double, 1>;
  const double r = 80000.0, e = 0.1, h_a = 10.0;
  const J h = HeightFromElevation(J(r), J(e, 0), J(h_a), 4.0 / 3.0);
  // dh/de = r (R' + h_a) cos e / (R' + h).
  const double r_eff = 4.0 / 3.0 * 6371000.0;
  EXPECT_NEAR(h.v[0], r * (r_eff + h_a) * std::cos(e) / (r_eff + h.a), 1e-6);
}

}  // namespace
}  // namespace radreg
