// Reference target reports (SPEC §6): independent position reports of a
// cooperative target (ADS-B, AIS, a GNSS-tracked drone), as in
// reference.csv. Each report gives the target's position at a TRUE time
// (not a radar's stamp), with the standard deviations of its errors, which
// are independent and Gaussian in the local ENU frame at the target:
// sigma_horizontal_m on East and on North each, sigma_vertical_m on Up.
#ifndef RADREG_DATA_REFERENCE_H_
#define RADREG_DATA_REFERENCE_H_

#include <string>
#include <vector>

#include "geodesy/geodesy.h"

namespace radreg {

struct ReferenceReport {
  double time_s = 0.0;              // true time (s)
  std::string target;               // target id, [A-Za-z0-9_.:-]+
  Geodetic position;                // reported position (WGS-84)
  double sigma_horizontal_m = 0.0;  // > 0: East and North error std (m)
  double sigma_vertical_m = 0.0;    // > 0: Up error std (m)
  long line = 0;                    // line in the source file (1-based), 0 if none
};

struct ReferenceLog {
  std::string source;                    // file path, for messages
  std::vector<ReferenceReport> reports;  // in file order
};

}  // namespace radreg

#endif  // RADREG_DATA_REFERENCE_H_
