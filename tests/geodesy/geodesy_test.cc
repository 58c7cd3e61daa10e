#include "geodesy/geodesy.h"

#include <cmath>
#include <random>

#include <ceres/jet.h>
#include <gtest/gtest.h>

#include "model/angles.h"

namespace radreg {
namespace {

TEST(Geodesy, RotationMatchesEquation8) {
  for (const Geodetic g : {Geodetic{40.0, 116.0, 10.0}, Geodetic{-33.9, 18.4, 0.0},
                           Geodetic{89.0, -170.0, 500.0}}) {
    const double L = DegToRad(g.lat_deg), l = DegToRad(g.lon_deg);
    Eigen::Matrix3d t;
    t << -std::sin(l), -std::sin(L) * std::cos(l), std::cos(L) * std::cos(l),  //
        std::cos(l), -std::sin(L) * std::sin(l), std::cos(L) * std::sin(l),    //
        0.0, std::cos(L), std::sin(L);
    EXPECT_LT((EcefFromEnuRotation(g) - t).cwiseAbs().maxCoeff(), 1e-15);
    // The templated one (the trajectory residual's, on Jets) is the same
    // matrix, its derivative that of the formula.
    EXPECT_LT((EcefFromEnuRotation(L, l) - EcefFromEnuRotation(g)).cwiseAbs().maxCoeff(), 1e-15);
    using J = ceres::Jet<double, 2>;
    const Eigen::Matrix<J, 3, 3> tj = EcefFromEnuRotation(J(L, 0), J(l, 1));
    EXPECT_EQ(tj(0, 2).a, std::cos(L) * std::cos(l));
    EXPECT_NEAR(tj(0, 2).v[0], -std::sin(L) * std::cos(l), 1e-15);
    EXPECT_NEAR(tj(0, 2).v[1], -std::cos(L) * std::sin(l), 1e-15);
    EXPECT_NEAR(tj(2, 2).v[0], std::cos(L), 1e-15);
  }
}

TEST(Geodesy, KnownEcefValues) {
  // WGS-84: a = 6378137 m on the equator at the prime meridian; the pole is
  // at b = 6356752.314245 m (GeographicLib's own constants, to 1e-6 m).
  const Eigen::Vector3d eq = EcefFromGeodetic({0.0, 0.0, 0.0});
  EXPECT_NEAR(eq.x(), 6378137.0, 1e-6);
  EXPECT_NEAR(eq.y(), 0.0, 1e-6);
  const Eigen::Vector3d pole = EcefFromGeodetic({90.0, 0.0, 0.0});
  EXPECT_NEAR(pole.z(), 6356752.314245, 1e-6);
}

TEST(Geodesy, GeodeticEcefRoundTrip) {
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> lat(-89.9, 89.9), lon(-180, 180), h(-100, 20000);
  for (int i = 0; i < 1000; ++i) {
    const Geodetic g{lat(rng), lon(rng), h(rng)};
    const Geodetic back = GeodeticFromEcef(EcefFromGeodetic(g));
    // GeographicLib's Reverse is accurate to ~5 nm; 1e-9 deg is 0.1 mm.
    EXPECT_NEAR(back.lat_deg, g.lat_deg, 1e-9);
    EXPECT_NEAR(back.lon_deg, g.lon_deg, 1e-9);
    EXPECT_NEAR(back.height_m, g.height_m, 1e-6);
  }
}

TEST(Geodesy, LocalEnuFrameIsARigidMap) {
  const LocalEnuFrame frame({40.0, 116.0, 10.0});
  const Eigen::Vector3d enu(60000.0, 50000.0, 5000.0);
  EXPECT_LT((frame.EnuFromEcef(frame.EcefFromEnu(enu)) - enu).norm(), 1e-8);
  EXPECT_LT(frame.EnuFromEcef(frame.origin_ecef()).norm(), 1e-9);
  // Up at the origin points away from the Earth's centre, roughly.
  EXPECT_GT(frame.ecef_from_enu().col(2).dot(frame.origin_ecef().normalized()), 0.99);
}

// The templated latitude/longitude of an ECEF point (the trajectory
// formulation's radar frame) agrees with GeographicLib to 1e-14 rad from a
// guess 1e-6 rad off (the interpolated latitude is closer), at every latitude including the poles' neighbourhood,
// and its Jet derivative is that of the exact conversion (checked against a
// central difference of GeographicLib in this test only).
TEST(Geodesy, TemplatedLatLonMatchesGeographicLib) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> lon_u(-180.0, 180.0), h_u(-100.0, 12000.0);
  for (double lat : {-90.0, -89.9999999, -60.0, 0.0, 1e-9, 40.0, 89.99, 89.9999999, 90.0}) {
    for (int k = 0; k < 5; ++k) {
      const Geodetic g{lat, lon_u(rng), h_u(rng)};
      const Eigen::Vector3d x = EcefFromGeodetic(g);
      const Geodetic back = GeodeticFromEcef(x);
      double l = 0, o = 0;
      LatLonFromEcef(x, DegToRad(back.lat_deg) + 1e-6, 0.0, &l, &o);
      EXPECT_NEAR(l, DegToRad(back.lat_deg), 1e-14) << lat;  // 6e-8 m
      if (std::abs(lat) < 90.0) {
        EXPECT_NEAR(std::remainder(o - DegToRad(back.lon_deg), 2 * kPi), 0.0, 1e-12 / std::cos(DegToRad(lat)))
            << lat;
      }
    }
  }
  using J = ceres::Jet<double, 3>;
  const Eigen::Vector3d x = EcefFromGeodetic({89.99, 30.0, 10.0});
  const Eigen::Matrix<J, 3, 1> xj(J(x[0], 0), J(x[1], 1), J(x[2], 2));
  J l, o;
  LatLonFromEcef(xj, J(DegToRad(89.99)), J(0.0), &l, &o);
  for (int c = 0; c < 3; ++c) {
    const double step = 1e-3;
    Eigen::Vector3d a = x, b = x;
    a[c] += step;
    b[c] -= step;
    const double dl = DegToRad(GeodeticFromEcef(a).lat_deg - GeodeticFromEcef(b).lat_deg) / (2 * step);
    EXPECT_NEAR(l.v[c], dl, 1e-12) << c;
  }
}

}  // namespace
}  // namespace radreg
