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
#include "io/validation.h"
#include "data/plot.h"
#include "data/reference.h"
#include "data/reference_geometry.h"
#include "data/sensors.h"
#include "report/report.h"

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

  void Check() const;  // UsageError for missing required flags, an output replacing an input, CheckValues
  void CheckValues() const;  // UsageError for values out of range (all but the paths)
  // UsageError for flags the formulation (given or chosen) does not take:
  // --loss with the trajectory formulation, the trajectory flags without it.
  void CheckFormulation(const FormulationChoice& choice) const;
};

// The settings of `radreg calibrate` and `radreg observe` as text and
// numbers, the way the flags give them: the flags' defaults are these, and
// the Python module (python/) fills them from its keyword arguments, so
// that both parse them with CalibrateOptionsFrom into the same options and
// the same UsageErrors.
struct CalibrateSettings {
  std::string plots, sensors, report, truth, rectified, reference, limits;  // truth: --truth, or observe's --at
  std::string html;  // calibrate --html
  std::string model = "rotation";
  std::string abcm_linearization = "estimate";
  std::string formulation = "auto";
  std::string pairwise_geometry = "fused";
  std::string loss = "none";
  std::string fusion_center;  // "lat,lon,h" or empty
  double window_s = 0.0;
  double trajectory_interval_s = 0.0;
  double loss_scale = 3.0;
  double abcm_max_elevation_deg = kDefaultAbcmMaxElevationDeg;
  bool estimate_common_clock_offset = false;
  bool allow_radars_without_plots = false;
  bool ml_cross_check = true;  // calibrate only (observe does not solve)
  bool ml_bias_correction = true;  // BatchOptions::ml_bias_correction
  int max_iterations = 500;
  int threads = 2;
};

// UsageError for a setting that does not parse (model, formulation, loss,
// --fusion_center, --pairwise_geometry without pairwise).
CalibrateOptions CalibrateOptionsFrom(const CalibrateSettings& settings, bool observe);

// What a calibration (or observe) run computed: everything the command
// writes and prints is made from it.
struct CalibrationRun {
  CalibrateOptions options;  // as given, with batch.formulation the one used
  FormulationChoice choice;
  ReportContext context;
  CalibrationData data;
  CalibrationResult result;
  nlohmann::json report;  // SPEC §5.4, as --report writes it
};

// The calibration of plots and sensors already in memory (read by
// ReadPlotLog/ReadSensors, or built from columns: io/plot_columns.h):
// validation (io/validation.h), the formulation's choice, the truth,
// limits and reference read from options' paths, the solve, the stability
// windows, the report. options.plots_path and sensors_path name the inputs
// in messages and in the report. InputError / UsageError as the command's.
CalibrationRun RunCalibration(const CalibrateOptions& options, const PlotLog& log, const Sensors& sensors);

// Runs the command; prints the human-readable output to `out`, or with
// report_path "-" the JSON report to `out` and the human-readable output to
// standard error. Returns the process exit code (0, or 1 when the solver did
// not converge).
int CalibrateImpl(const CalibrateOptions& options, std::ostream& out);

}  // namespace radreg

#endif  // RADREG_CLI_CALIBRATE_H_
