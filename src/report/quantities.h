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

// In report order: per radar its seven biases and its clock offset (where
// estimated or held off zero), then the derived quantities of every radar.
std::vector<ReportedQuantity> ReportedQuantities(const CalibrationResult& result);

}  // namespace radreg

#endif  // RADREG_REPORT_QUANTITIES_H_
