// radreg render REPORT.json --plots P --sensors S --html R.html: the HTML
// page of an existing report (report/html_report.h). It needs only the
// report's SPEC §5.4 fields, the plot log and the sensors file, so a report
// of an older radreg or a hand-written one renders too.
#include <iostream>
#include <string>
#include <vector>

#include <gflags/gflags.h>

#include "data/plot_geometry.h"
#include "cli/command.h"
#include "cli/common_flags.h"
#include "io/output_paths.h"
#include "io/plot_log.h"
#include "io/sensors_io.h"
#include "report/html_report.h"

namespace radreg {

int RunRender(int argc, char** argv) {
  std::vector<std::string> positional;
  if (!ParseCommandFlags("render", __FILE__, {"plots", "sensors", "html"}, &argc, &argv, &positional)) return 0;
  if (positional.size() != 1)
    throw UsageError("expected one report file: radreg render REPORT.json --plots P --sensors S --html R.html");
  const std::string report_path = positional[0];
  RequireFlag("plots", FLAGS_plots);
  RequireFlag("sensors", FLAGS_sensors);
  RequireFlag("html", FLAGS_html);
  if (FLAGS_html == "-") throw UsageError("--html needs a file name (the page is written atomically)");
  CheckOutputPaths({{"REPORT", report_path}, {"--plots", FLAGS_plots}, {"--sensors", FLAGS_sensors}},
                   {{"--html", FLAGS_html}});
  const PlotLog log = ReadPlotLog(FLAGS_plots);
  const Sensors sensors = ReadSensors(FLAGS_sensors);
  const CalibrationData data = PrepareCalibrationData(log, sensors);
  const HtmlReportInput input = ReadReportForHtml(report_path, data, sensors);
  WriteHtmlReport(FLAGS_html, input, log, sensors, data);
  std::cout << "HTML report of " << report_path << " written to " << FLAGS_html << "\n";
  return 0;
}

}  // namespace radreg
