#include "geodesy/geodesy.h"

#include <vector>

#include <GeographicLib/Geocentric.hpp>

namespace radreg {
namespace {

const GeographicLib::Geocentric& Wgs84() { return GeographicLib::Geocentric::WGS84(); }

}  // namespace

Eigen::Vector3d EcefFromGeodetic(const Geodetic& g) {
  Eigen::Vector3d x;
  Wgs84().Forward(g.lat_deg, g.lon_deg, g.height_m, x.x(), x.y(), x.z());
  return x;
}

Geodetic GeodeticFromEcef(const Eigen::Vector3d& ecef) {
  Geodetic g;
  Wgs84().Reverse(ecef.x(), ecef.y(), ecef.z(), g.lat_deg, g.lon_deg, g.height_m);
  return g;
}

Eigen::Matrix3d EcefFromEnuRotation(const Geodetic& g) {
  std::vector<double> m(9);
  double x, y, z;
  Wgs84().Forward(g.lat_deg, g.lon_deg, g.height_m, x, y, z, m);
  // GeographicLib stores M row-major with v_ecef = M v_enu.
  Eigen::Matrix3d t;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) t(r, c) = m[3 * r + c];
  return t;
}

LocalEnuFrame::LocalEnuFrame(const Geodetic& origin)
    : origin_(origin),
      origin_ecef_(EcefFromGeodetic(origin)),
      ecef_from_enu_(EcefFromEnuRotation(origin)) {}

Eigen::Vector3d LocalEnuFrame::EcefFromEnu(const Eigen::Vector3d& enu) const {
  return origin_ecef_ + ecef_from_enu_ * enu;
}

Eigen::Vector3d LocalEnuFrame::EnuFromEcef(const Eigen::Vector3d& ecef) const {
  return ecef_from_enu_.transpose() * (ecef - origin_ecef_);
}

Geodetic LocalEnuFrame::GeodeticFromEnu(const Eigen::Vector3d& enu) const {
  return GeodeticFromEcef(EcefFromEnu(enu));
}

double Wgs84SemiMajorAxis() { return Wgs84().EquatorialRadius(); }
double Wgs84EccentricitySquared() {
  const double f = Wgs84().Flattening();
  return f * (2.0 - f);
}

}  // namespace radreg
