// The HTML calibration report: `radreg calibrate ... --html R.html` and
// `radreg render REPORT.json --plots P --sensors S --html R.html`.
//
// C++ computes every number a figure shows (FigureData, with the one
// measurement model of src/model/ through the ML functor of
// residuals/ml_residual.h); tools/render_report.py (installed into
// share/radreg/) only draws them with matplotlib and lays out the page.
// The page is one self-contained file: figures are PNGs embedded as data:
// URLs, there is no script, and a Content-Security-Policy forbids any fetch.
//
// Residuals: per (target, instant) group seen by two or more radars, the
// target position that minimises the group's whitened ML cost at the given
// biases (the ML formulation's eliminated target position), and each plot's
// whitened residual (r, θ, ε each over its σ) against it. "Before" is at
// the sensors file's prior mean (the biases held without calibration),
// "after" at the report's estimates. A group seen by one radar fits its own
// plot exactly and is counted, not shown.
#ifndef RADREG_REPORT_HTML_REPORT_H_
#define RADREG_REPORT_HTML_REPORT_H_

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "batch/batch_problem.h"
#include "data/plot_geometry.h"
#include "data/plot.h"
#include "data/sensors.h"
#include "model/bias.h"

namespace radreg {

struct ResidualStats {
  long n = 0;
  double mean = 0.0, std = 0.0;  // whitened (units of σ); std the sample std
};

struct RadarResiduals {
  std::string radar;
  std::vector<int> plots;                      // indices into CalibrationData::plots
  std::vector<std::array<double, 3>> before;   // whitened r, θ, ε per plot
  std::vector<std::array<double, 3>> after;
  std::array<ResidualStats, 3> Stats(bool after) const;
};

struct FigureData {
  ModelKind model = ModelKind::kRotation;
  std::vector<RadarResiduals> residuals;  // per radar of CalibrationData
  std::vector<int> groups;                // the multi-radar groups used (CalibrationData::groups)
  std::vector<Eigen::Vector3d> fused_before, fused_after;  // ECEF per used group
  long single_radar_groups = 0;           // counted, not shown
  long plots_excluded_abcm = 0;           // ABCM: above kDefaultAbcmMaxElevationDeg
  long groups_not_converged = 0;          // the fused position's Gauss-Newton (never expected)
};

// Residuals and fused positions at `before` and `after` (one bias block per
// radar of `data`, internal units).
FigureData ComputeFigureData(const CalibrationData& data, ModelKind model, const std::vector<BiasVector>& before,
                             const std::vector<BiasVector>& after);

// A report (SPEC §5.4) as read by render: the parsed JSON and what the
// figures need of it.
struct HtmlReportInput {
  std::string source;              // the report's path (or how calibrate names it)
  nlohmann::ordered_json report;
  ModelKind model = ModelKind::kRotation;
  // Per radar of the data: the report's estimates (file units converted to
  // internal), a bias missing from the report held at the prior mean and
  // named in `held`.
  std::vector<BiasVector> estimates;
  std::vector<std::string> held;
};

// Reads `report` (InputError naming the file and key for malformed JSON,
// no estimates, a model other than abcm or rotation, or estimates of radars
// other than the sensors file's / the plots' ones).
HtmlReportInput ReadReportForHtml(const std::string& path, const CalibrationData& data, const Sensors& sensors);
HtmlReportInput ReportForHtml(const nlohmann::ordered_json& report, const std::string& source,
                              const CalibrationData& data, const Sensors& sensors);

// The JSON the script draws from: the report, the residuals, the map and
// the correlation matrix.
nlohmann::ordered_json FigureDataToJson(const HtmlReportInput& input, const PlotLog& log, const Sensors& sensors,
                                        const CalibrationData& data, const FigureData& figures);

// The installed or build-tree tools/render_report.py, in radreg's data
// directory (io/data_files.h: ../share/radreg/ of the executable's directory
// when installed, share/radreg/ beside it in the build tree). InputError
// listing the places looked in when neither has it.
std::string FindRenderScript();

// Debian's interpreter (the one with python3-matplotlib); a pyenv shim
// first on PATH may lack it.
inline constexpr const char* kHtmlPython = "/usr/bin/python3";

// Computes the figures, runs the script on them in a temporary directory
// and writes its page to `html_path` atomically. A script that fails is an
// error quoting its last lines of stderr; nothing is written then.
void WriteHtmlReport(const std::string& html_path, const HtmlReportInput& input, const PlotLog& log,
                     const Sensors& sensors, const CalibrationData& data);

}  // namespace radreg

#endif  // RADREG_REPORT_HTML_REPORT_H_
