// What the calibrator keeps of each reference report (SPEC §6): the
// reported position in ECEF with the ENU rotation there, tied to a target
// of the plot log; the counterpart of data/plot_geometry.h for reference.csv.
#ifndef RADREG_DATA_REFERENCE_GEOMETRY_H_
#define RADREG_DATA_REFERENCE_GEOMETRY_H_

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "data/plot_geometry.h"
#include "data/reference.h"

namespace radreg {

// One reference report (SPEC §6) as the calibrator uses it.
struct ReferencePoint {
  int target = -1;      // index into CalibrationData::target_ids
  double time_s = 0.0;  // true time
  Eigen::Vector3d ecef = Eigen::Vector3d::Zero();                // reported position
  Eigen::Matrix3d ecef_from_enu = Eigen::Matrix3d::Identity();  // ENU at the reported position
  double sigma_horizontal_m = 0.0, sigma_vertical_m = 0.0;
  long line = 0;  // in reference.csv, 0 if none
};

// The reports of a reference log as the trajectory formulation uses them
// (ECEF, ENU rotation at the reported position). Reports of a target the
// plot log has no plots of (ADS-B of an aircraft no radar saw) tie nothing:
// they are skipped and counted per target id in *without_plots (when given).
std::vector<ReferencePoint> ReferencePoints(const ReferenceLog& log, const CalibrationData& data,
                                            std::map<std::string, int>* without_plots = nullptr);

}  // namespace radreg

#endif  // RADREG_DATA_REFERENCE_GEOMETRY_H_
