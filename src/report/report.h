// The calibration report (SPEC §5.4) as JSON, the readable table printed by
// `radreg calibrate`, and the rectified plots. Values in file units
// (metres, unitless gain, degrees). `std` is null for what nothing
// determines; never a huge finite number.
#ifndef RADREG_REPORT_REPORT_H_
#define RADREG_REPORT_REPORT_H_

#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "batch/calibrate.h"
#include "io/validation.h"
#include "data/plot.h"
#include "data/truth.h"
#include "report/limits.h"
#include "report/stability.h"

namespace radreg {

struct ReportContext {
  std::string plots_path;
  std::string sensors_path;
  std::optional<Truth> truth;  // --truth / --at
  std::optional<ValidationReport> data_checks;  // io/validation.h, when run
  // Why the result's formulation (SPEC §5.4 formulation_reason;
  // batch/formulation_choice.h); empty: "given by the caller".
  std::string formulation_reason;
  // SPEC §5.4's optional parts: --window_s (report/stability.h) and
  // --limits (report/limits.h).
  std::optional<Stability> stability;
  std::optional<LimitsFile> limits;
};

// The whole report; `observe` results (solved = false) carry no estimates.
nlohmann::json ReportToJson(const CalibrationResult& result, const ReportContext& context);

void WriteReport(const std::string& path, const nlohmann::json& report);  // atomic

// Estimate ± std per parameter (and truth, error in σ when given), the
// derived quantities and the observability summary.
std::string FormatReportTable(const CalibrationResult& result, const ReportContext& context);
std::string FormatObservabilitySummary(const CalibrationResult& result);

// The plots with the estimated biases removed: range/azimuth/elevation of
// the target in the radar's true local ENU frame (so rectified rows are
// stabilised: no heading/pitch/roll), plus the implied ECEF position in
// x_ecef_m,y_ecef_m,z_ecef_m. Same columns as SPEC §5.1 otherwise.
struct RectifiedPlot {
  size_t plot = 0;  // index into the log's plots
  int radar = -1;   // index into CalibrationData::radar_ids
  double range_m = 0, azimuth_deg = 0, elevation_deg = 0;  // in the radar's true local ENU frame
  Eigen::Vector3d ecef = Eigen::Vector3d::Zero();           // the implied target position
};
// One per plot the calibration used (CalibrationData::plots order).
std::vector<RectifiedPlot> RectifiedPlots(const PlotLog& log, const CalibrationData& data,
                                          const CalibrationResult& result);

void WriteRectifiedPlots(const std::string& path, const PlotLog& log, const CalibrationData& data,
                         const CalibrationResult& result);

}  // namespace radreg

#endif  // RADREG_REPORT_REPORT_H_
