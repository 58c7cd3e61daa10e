// `radreg calibrate` and `radreg observe`: the batch calibrator's commands.
//
//   radreg calibrate --plots P --sensors S [--model rotation|abcm]
//                    [--formulation auto|ml|pairwise|trajectory] [--report R.json|-]
//                    [--trajectory_interval_s T] [--fusion_center lat,lon,h]
//                    [--reference reference.csv]
//                    [--truth truth.json] [--rectified out.csv]
//                    [--window_s W] [--limits limits.json]
//   radreg observe   --plots P --sensors S --report R.json [--at truth.json]
//                    [--model ...] [--formulation ...]
//
// calibrate writes the report of SPEC §5.4 and prints the estimate table and
// the observability summary; it exits 1 (report still written, with
// "converged": false) when the solver did not converge. observe writes the
// same report without solving: observability and coverage evaluated at the
// prior mean (or at --at's biases), no estimates.
#ifndef RADREG_CLI_CALIBRATE_H_
#define RADREG_CLI_CALIBRATE_H_

#include <map>
#include <ostream>
#include <string>

#include "batch/batch_problem.h"
#include "batch/calibrate.h"
#include "batch/formulation_choice.h"
#include "data/reference.h"

namespace radreg {

struct CalibrateOptions {
  std::string plots_path;
  std::string sensors_path;
  std::string report_path;     // "-" for stdout; empty: no report file
  std::string truth_path;      // calibrate: --truth; observe: --at
  std::string rectified_path;  // calibrate only
  std::string reference_path;  // --reference (trajectory formulation)
  std::string limits_path;     // calibrate: --limits (SPEC §5.4 limits)
  std::string html_path;       // calibrate: --html (report/html_report.h)
  double window_s = 0.0;       // calibrate: --window_s (SPEC §5.4 stability); 0: none
  BatchOptions batch;
  // --formulation auto (the default): batch.formulation is chosen from the
  // data (batch/formulation_choice.h) once they are read.
  bool auto_formulation = false;
  // A flag of the trajectory formulation only was given (--trajectory_interval_s,
  // --fusion_center, --estimate_common_clock_offset).
  bool trajectory_flags = false;
  bool observe = false;
  // A radar of the sensors file without plots: refused (false) or listed
  // in the report with its biases not estimated (true).
  bool allow_radars_without_plots = false;

  void Check() const;  // UsageError for missing required flags
  // UsageError for flags the formulation (given or chosen) does not take:
  // --loss with the trajectory formulation, the trajectory flags without it.
  void CheckFormulation(const FormulationChoice& choice) const;
};

// Runs the command; prints the human-readable output to `out`. Returns the
// process exit code (0, or 1 when the solver did not converge).
int CalibrateImpl(const CalibrateOptions& options, std::ostream& out);

// The reports of a reference log as the trajectory formulation uses them
// (ECEF, ENU rotation at the reported position). Reports of a target the
// plot log has no plots of (ADS-B of an aircraft no radar saw) tie nothing:
// they are skipped and counted per target id in *without_plots (when given).
std::vector<ReferencePoint> ReferencePoints(const ReferenceLog& log, const CalibrationData& data,
                                            std::map<std::string, int>* without_plots = nullptr);

}  // namespace radreg

#endif  // RADREG_CLI_CALIBRATE_H_
