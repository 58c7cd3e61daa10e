#include "model/polar.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "model/angles.h"

namespace radreg {
namespace {

TEST(Polar, ConventionIsClockwiseFromNorth) {
  const Vec3<double> east = CartesianFromPolar(1000.0, kPi / 2, 0.0);
  EXPECT_NEAR(east.x(), 1000.0, 1e-9);
  EXPECT_NEAR(east.y(), 0.0, 1e-9);
  const Vec3<double> north_up = CartesianFromPolar(1000.0, 0.0, kPi / 6);
  EXPECT_NEAR(north_up.y(), 1000.0 * std::cos(kPi / 6), 1e-9);
  EXPECT_NEAR(north_up.z(), 500.0, 1e-9);
}

TEST(Polar, RoundTripAcrossAzimuthZero) {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> az(-0.01, 0.01), el(-1.5, 1.5), r(10.0, 2e5);
  for (int i = 0; i < 1000; ++i) {
    const double a = WrapTwoPi(az(rng)), e = el(rng), range = r(rng);
    const Polar<double> p = PolarFromCartesian(CartesianFromPolar(range, a, e));
    EXPECT_NEAR(p.range, range, 1e-9 * range);
    // Azimuth comes back in (-pi, pi]; compare on the circle.
    EXPECT_NEAR(WrapPi(p.azimuth - a), 0.0, 1e-12);
    EXPECT_NEAR(p.elevation, e, 1e-12);
  }
}

TEST(Polar, WrapsToTheDocumentedRanges) {
  EXPECT_DOUBLE_EQ(WrapPi(3 * kPi / 2), -kPi / 2);
  EXPECT_DOUBLE_EQ(WrapPi(kPi), kPi);
  EXPECT_DOUBLE_EQ(WrapPi(-kPi), kPi);
  EXPECT_DOUBLE_EQ(WrapTwoPi(-kPi / 2), 3 * kPi / 2);
  EXPECT_DOUBLE_EQ(WrapTwoPi(2 * kPi), 0.0);
  // The derivative of a wrapped Jet is that of the unwrapped angle.
  const ceres::Jet<double, 1> a(5.0, 0);
  EXPECT_DOUBLE_EQ(WrapPi(a).v[0], 1.0);
  EXPECT_NEAR(WrapPi(a).a, 5.0 - 2 * kPi, 1e-15);
}

// The fast path's eq. 6a from direction cosines and the difference
// identities equals eq. 6a at the differences, to rounding.
TEST(Polar, ShiftedDirectionMatchesTheAngles) {
  for (double az : {-3.1, -1.2, 0.0, 0.4, 2.9})
    for (double el : {-0.3, 0.0, 0.2, 1.4})
      for (double daz : {-0.05, 0.0, 0.035})
        for (double del : {-0.035, 0.01}) {
          const Vec3<double> direct = CartesianFromPolar(1e5, az - daz, el - del);
          const Vec3<double> shifted =
              CartesianFromDirection(1e5, Shifted(DirectionCosinesOf(az, el), DirectionCosinesOf(daz, del)));
          EXPECT_LT((shifted - direct).norm(), 4e-16 * 1e5) << az << " " << el << " " << daz << " " << del;
        }
}

// The azimuth coverage's largest gap (O(n) buckets) against sorting.
TEST(Angles, LargestCircularGapMatchesSorting) {
  std::mt19937_64 rng(7);
  for (int n : {1, 2, 3, 10, 1000}) {
    for (double spread : {1.0, 90.0, 359.0}) {
      std::uniform_real_distribution<double> u(100.0, 100.0 + spread);
      std::vector<double> a;
      for (int k = 0; k < n; ++k) a.push_back(std::fmod(u(rng), 360.0));
      if (n > 3) a[1] = a[0];  // a repeated angle
      std::vector<double> sorted = a;
      std::sort(sorted.begin(), sorted.end());
      double gap = 360.0 - (sorted.back() - sorted.front());
      for (size_t k = 1; k < sorted.size(); ++k) gap = std::max(gap, sorted[k] - sorted[k - 1]);
      EXPECT_EQ(LargestCircularGapDeg(a), gap) << n << " " << spread;
    }
  }
  EXPECT_EQ(LargestCircularGapDeg({10.0, 10.0, 10.0}), 360.0);
  EXPECT_EQ(LargestCircularGapDeg({0.0, 90.0, 180.0, 270.0}), 90.0);
}

TEST(Polar, OverheadIsFinite) {
  using J = ceres::Jet<double, 3>;
  const Vec3<J> up(J(0.0, 0), J(0.0, 1), J(5000.0, 2));
  const Polar<J> p = PolarFromCartesian(up);
  EXPECT_DOUBLE_EQ(p.range.a, 5000.0);
  EXPECT_DOUBLE_EQ(p.elevation.a, kPi / 2);
  for (int k = 0; k < 3; ++k) EXPECT_TRUE(std::isfinite(p.azimuth.v[k]));
}

}  // namespace
}  // namespace radreg
