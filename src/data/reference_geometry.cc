#include "data/reference_geometry.h"

#include <utility>

#include "geodesy/geodesy.h"
#include "util/input_error.h"

namespace radreg {

std::vector<ReferencePoint> ReferencePoints(const ReferenceLog& log, const CalibrationData& data,
                                            std::map<std::string, int>* without_plots) {
  std::vector<ReferencePoint> out;
  std::map<std::string, int> skipped;
  for (const ReferenceReport& r : log.reports) {
    ReferencePoint p;
    p.target = -1;
    for (size_t t = 0; t < data.target_ids.size(); ++t)
      if (data.target_ids[t] == r.target) p.target = static_cast<int>(t);
    if (p.target < 0) {
      ++skipped[r.target];
      continue;
    }
    p.time_s = r.time_s;
    p.ecef = EcefFromGeodetic(r.position);
    p.ecef_from_enu = EcefFromEnuRotation(r.position);
    p.sigma_horizontal_m = r.sigma_horizontal_m;
    p.sigma_vertical_m = r.sigma_vertical_m;
    p.line = r.line;
    out.push_back(p);
  }
  if (!log.reports.empty() && out.empty()) {
    throw InputError(InputErrorMessage(log.source, 0, "target",
                                       "none of the " + std::to_string(log.reports.size()) +
                                           " reference reports is of a target with plots in " + data.plots_source +
                                           " (reference targets: " + skipped.begin()->first +
                                           (skipped.size() > 1 ? ", ..." : "") + ")"));
  }
  if (without_plots) *without_plots = std::move(skipped);
  return out;
}

}  // namespace radreg
