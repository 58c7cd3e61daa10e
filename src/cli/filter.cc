#include "cli/filter.h"

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <stdexcept>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "io/validation.h"
#include "cli/command.h"
#include "cli/common_flags.h"
#include "io/output_paths.h"
#include "io/plot_log.h"
#include "io/sensors_io.h"
#include "io/history.h"

DEFINE_string(method, "",
              "filter: abcm-srukf | aam-srukf | aam-kf | abcm-kf | obem-kf (the paper's Table 1; required).");
DEFINE_string(geometry, "fused",
              "filter: where the model's sensitivities are evaluated: fused (the plots of the target "
              "fused from the scan, default) or measured (the measured plots, as the paper does; its "
              "estimates are biased and overconfident, see filters/filter_runner.h).");

namespace radreg {

void FilterCommandOptions::Check() const {
  RequireFlag("plots", plots_path);
  RequireFlag("sensors", sensors_path);
  RequireFlag("history", history_path);
  CheckOutputPaths({{"--plots", plots_path}, {"--sensors", sensors_path}}, {{"--history", history_path}});
}

namespace {

std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

const char* ModelDescription(ModelKind m) {
  return m == ModelKind::kAbcm ? "ABCM model (eq. 6)" : "rotation model (eqs. 12-15)";
}

}  // namespace

FilterResult FilterPlots(const PlotLog& log, const Sensors& sensors, const FilterOptions& options) {
  // Throws InputError for what no filter can use.
  ValidationReport checks = ValidatePlotLog(log, sensors);
  const CalibrationData data = PrepareCalibrationData(log, sensors, std::move(checks.group_order));
  return RunFilter(data, sensors, options);
}

FilterOptions FilterOptionsFrom(const std::string& method_name, const std::string& geometry_name) {
  FilterOptions o;
  RequireFlag("method", method_name);
  const auto method = FilterMethodFromName(method_name);
  if (!method) throw UsageError("--method must be one of " + FilterMethodNames() + ", got '" + method_name + "'");
  o.method = *method;
  const auto geometry = GeometryFromName(geometry_name);
  if (!geometry) throw UsageError("--geometry must be fused or measured, got '" + geometry_name + "'");
  o.geometry = *geometry;
  return o;
}

int FilterImpl(const FilterCommandOptions& options, std::ostream& out) {
  options.Check();
  const PlotLog log = ReadPlotLog(options.plots_path);
  const Sensors sensors = ReadSensors(options.sensors_path);
  const FilterResult result = FilterPlots(log, sensors, options.filter);
  const FilterMethodTraits traits = TraitsOf(options.filter.method);

  std::ostream& human = options.history_path == "-" ? std::cerr : out;
  if (options.history_path == "-") {
    WriteHistory(std::cout, result.history);
    std::cout.flush();
    if (!std::cout) throw std::runtime_error("cannot write the history to stdout");
  } else {
    WriteHistory(options.history_path, result.history);
  }
  human << "radreg filter: " << FilterMethodName(options.filter.method) << " ("
        << (traits.unscented ? "SRUKF" : "Kalman filter") << ", " << ModelDescription(traits.model) << ", "
        << result.layout.size() << " states, " << traits.state_equation << ", "
        << GeometryName(options.filter.geometry) << " geometry), " << result.scans << " scans, "
        << result.updates << " with a measurement (" << result.groups_used << " targets seen by two or more radars, "
        << result.single_radar_groups << " by one only";
  if (result.abcm_excluded_plots) human << ", " << result.abcm_excluded_plots << " plots the ABCM cannot use";
  if (result.zenith_undecidable_groups)
    human << ", " << result.zenith_undecidable_groups << " groups left out at the zenith (branch undecidable)";
  human << "), " << Fmt("%.3f", result.seconds) << " s\n\n";
  const HistoryRow& last = result.history.back();
  human << "final estimates (scan " << last.scan << ", t = " << Fmt("%.6g", last.time_s) << " s):\n";
  for (const HistoryRow& r : result.history) {
    if (r.scan != last.scan) continue;
    std::string name = r.parameter;
    name.resize(std::max<size_t>(name.size() + 1, 32), ' ');
    human << "  " << name << Fmt("%14.7g", r.value) << " ± " << Fmt("%.4g", r.std.value_or(0.0)) << "\n";
  }
  if (options.history_path != "-")
    human << "\nhistory written to " << options.history_path << " (" << result.history.size() << " rows)\n";
  return 0;
}

int RunFilter(int argc, char** argv) {
  if (!ParseCommandFlags("filter", __FILE__, {"plots", "sensors", "history"}, &argc, &argv)) return 0;
  FilterCommandOptions o;
  o.plots_path = FLAGS_plots;
  o.sensors_path = FLAGS_sensors;
  o.history_path = FLAGS_history;
  o.filter = FilterOptionsFrom(FLAGS_method, FLAGS_geometry);
  return FilterImpl(o, std::cout);
}

}  // namespace radreg
