// The quantities a calibration report states (SPEC §5.4): every bias of
// every radar, each estimated or held clock offset, and the derived
// quantities (azimuth − yaw, gross range), in file units, with their std
// and how each is known. One list for the report, the stability windows
// (report/stability.h) and the limits (report/limits.h).
#ifndef RADREG_REPORT_QUANTITIES_H_
#define RADREG_REPORT_QUANTITIES_H_

#include <optional>
#include <string>
#include <vector>

#include "batch/calibrate.h"

namespace radreg {

struct ReportedQuantity {
  std::string name;            // full name, e.g. "R1.range_m", "R1.gross_range_m"
  std::string short_name;      // "range_m", "gross_range_m" (SPEC §2 / `derived`)
  std::string radar;
  double value = 0.0;          // file units
  std::optional<double> std;   // file units; 0 when held; empty when undetermined
  // SPEC §5.4 determined_by for an estimate; for a derived quantity
  // "fixed" when nothing of it is free, "data" when the data alone
  // determine it, "prior" otherwise.
  std::string determined_by;
  bool derived = false;

  // Whether the data enter its value (the stability test's condition).
  bool IncludesData() const { return determined_by == "data" || determined_by == "data+prior"; }
};

// A derived quantity (SPEC §5.4 `derived`) as a linear combination of the
// free parameters: value (file units) and coefficients c (internal units ->
// file units folded in), so that its std is that of cᵀx; the held parts
// are constants.
struct DerivedQuantity {
  std::string name;        // "R1.gross_range_m"
  std::string short_name;  // "gross_range_m"
  std::string radar;
  double value = 0.0;
  Eigen::VectorXd c;
  std::optional<double> at_range_m;  // the gross range's r̄
  bool any_free = false;

  std::optional<double> Std(const PosteriorCovariance& p) const {
    if (!any_free) return 0.0;
    return p.Std(c);
  }
};

// Per radar: azimuth_minus_yaw_deg, then gross_range_m at its mean range.
std::vector<DerivedQuantity> DerivedQuantities(const CalibrationResult& result);

// In report order: per radar its seven biases and its clock offset (where
// estimated or held off zero), then the derived quantities of every radar.
std::vector<ReportedQuantity> ReportedQuantities(const CalibrationResult& result);

}  // namespace radreg

#endif  // RADREG_REPORT_QUANTITIES_H_
