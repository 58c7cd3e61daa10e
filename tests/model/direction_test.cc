// The zenith fold and the direction residual (model/direction.h).
#include "model/direction.h"

#include <cmath>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "model/angles.h"
#include "model/polar.h"

namespace radreg {
namespace {

Vec3<double> UnitVector(double azimuth, double elevation) { return CartesianFromPolar(1.0, azimuth, elevation); }

// The fold is the same line of sight, with the elevation in [-90°, 90°].
TEST(FoldDirection, SameLineOfSightWithinNinetyDegrees) {
  for (double el_deg : {-270.0, -179.0, -91.0, -90.5, -90.0, -45.0, 0.0, 45.0, 89.99, 90.0, 90.01, 91.5, 135.0, 179.0,
                        181.0, 269.0}) {
    for (double az_deg : {0.0, 10.0, 200.0, 359.9}) {
      double az = DegToRad(az_deg), el = DegToRad(el_deg);
      FoldDirection(&az, &el);
      EXPECT_LE(std::abs(el), kPi / 2) << el_deg;
      EXPECT_LT((UnitVector(az, el) - UnitVector(DegToRad(az_deg), DegToRad(el_deg))).norm(), 1e-14)
          << az_deg << " " << el_deg;
    }
  }
  // Within [-90°, 90°] nothing changes.
  double az = 0.3, el = 1.2;
  FoldDirection(&az, &el);
  EXPECT_EQ(az, 0.3);
  EXPECT_EQ(el, 1.2);
}

// The residual of a raw measurement (prediction + d) that the radar folded
// or wrapped is d, as if it had not: continuous across the fold, the nadir
// and the azimuth wrap.
TEST(DirectionResidual, RecoversTheOffsetAcrossFoldAndWrap) {
  const double d_az = DegToRad(0.3), d_el = DegToRad(-0.2);
  for (double pred_el_deg : {-89.95, -89.8, -30.0, 0.0, 45.0, 89.5, 89.8, 89.95, 90.0, 90.1, 91.0}) {
    for (double pred_az_deg : {-0.1, 0.0, 0.1, 90.0, 179.9, 180.1, 359.9, 360.0, 540.2}) {
      for (double sign : {1.0, -1.0}) {
        const double pa = DegToRad(pred_az_deg), pe = DegToRad(pred_el_deg);
        double ma = pa + sign * d_az, me = pe + sign * d_el;
        FoldDirection(&ma, &me);
        ma = WrapTwoPi(ma);
        double ra = 0, re = 0;
        DirectionResidual(ma, me, pa, pe, &ra, &re);
        EXPECT_NEAR(ra, sign * d_az, 1e-12) << pred_az_deg << " " << pred_el_deg;
        EXPECT_NEAR(re, sign * d_el, 1e-12) << pred_az_deg << " " << pred_el_deg;
      }
    }
  }
}

// Away from the zenith, the nadir and the wrap it is the plain difference,
// bit for bit in elevation.
TEST(DirectionResidual, PlainDifferenceAwayFromFoldAndWrap) {
  for (double me : {-1.2, -0.3, 0.0, 0.4, 1.3}) {
    for (double ma : {0.5, 2.0, 4.0}) {
      for (double d : {-0.01, 0.0, 0.02}) {
        const double pa = ma - 2 * d, pe = me + d;
        double ra = 0, re = 0;
        DirectionResidual(ma, me, pa, pe, &ra, &re);
        EXPECT_EQ(re, me - pe);
        EXPECT_NEAR(ra, ma - pa, 1e-15);
      }
    }
  }
}

// A sweep of the raw measurement through the zenith (and through the
// azimuth wrap): the residual against a fixed prediction is continuous,
// consecutive values differing by the step, and its derivative with respect
// to the prediction is -1 on every branch.
TEST(DirectionResidual, ContinuousSweepAndUnitDerivative) {
  using J = ceres::Jet<double, 2>;
  const double pa = DegToRad(359.95), pe = DegToRad(89.9);
  const double step = DegToRad(0.001);
  double last_ra = 0, last_re = 0;
  for (int k = -400; k <= 400; ++k) {
    // Raw direction: elevation from 89.5° to 90.3° (folded past 90°),
    // azimuth across 360°.
    double ma = pa + k * step * 0.5, me = pe + k * step;
    FoldDirection(&ma, &me);
    ma = WrapTwoPi(ma);
    double ra = 0, re = 0;
    DirectionResidual(ma, me, pa, pe, &ra, &re);
    if (k > -400) {
      EXPECT_NEAR(ra - last_ra, 0.5 * step, 1e-12) << k;
      EXPECT_NEAR(re - last_re, step, 1e-12) << k;
    }
    last_ra = ra;
    last_re = re;
    J a, e;
    DirectionResidual(J(ma), J(me), J(pa, 0), J(pe, 1), &a, &e);
    EXPECT_EQ(a.a, ra);
    EXPECT_EQ(e.a, re);
    EXPECT_EQ(a.v[0], -1.0);
    EXPECT_EQ(a.v[1], 0.0);
    EXPECT_EQ(e.v[0], 0.0);
    EXPECT_EQ(e.v[1], -1.0);
  }
}

}  // namespace
}  // namespace radreg
