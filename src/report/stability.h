// Bias stability over a sortie (SPEC §5.4 `stability`, `calibrate
// --window_s W`): the plots cut into consecutive windows
// [t0 + kW, t0 + (k+1)W) of their time_s (t0 the first plot's), each window
// solved like the whole sortie (the caller's solve: same prior, same
// formulation), and per quantity whose estimate includes the data in at
// least two windows the χ² of the window estimates about their
// inverse-variance mean, with K − 1 degrees of freedom and the p-value of
// "the bias is constant over the sortie".
#ifndef RADREG_REPORT_STABILITY_H_
#define RADREG_REPORT_STABILITY_H_

#include <functional>
#include <map>
#include <string>
#include <vector>

#include "batch/calibrate.h"
#include "data/plot.h"
#include "report/quantities.h"

namespace radreg {

inline constexpr int kMaxStabilityWindows = 1000;
inline constexpr double kStabilityRejectP = 0.01;  // warned about below this p-value

struct StabilityWindow {
  double start_s = 0.0, end_s = 0.0;
  long plots = 0;             // of the log in the window
  int plots_used = 0;         // by its solve
  bool solved = false;        // a solve ran and converged
  std::string note;           // why not, when not solved
  std::vector<ReportedQuantity> quantities;  // when solved
};

struct StabilityTest {
  std::string name;
  double mean = 0.0;  // inverse-variance mean of the window estimates (file units)
  double chi2 = 0.0;
  int dof = 0;
  double p_value = 1.0;
};

struct Stability {
  double window_s = 0.0;
  std::vector<StabilityWindow> windows;
  std::vector<StabilityTest> tests;
  std::vector<std::string> warnings;  // a constant bias rejected; windows not solved
};

// The windows' log of plots: the plots of [start, end) with the radar and
// target ids renumbered in order of first appearance, as a file of them.
PlotLog WindowLog(const PlotLog& log, double start_s, double end_s);

// Throws InputError (flag --window_s) for W <= 0, non-finite, or a W that
// makes more than kMaxStabilityWindows windows of the log.
// `solve(window_log)` returns the window's result or throws InputError
// when the window cannot be solved (its message becomes the window's
// note); a result that did not converge is noted too. A window's gross
// range (Δr + kr·r̄) is taken at `gross_range_at_m[radar id]` when given
// (the whole sortie's r̄: one quantity in every window), else at the
// window's own mean range.
Stability AnalyseStability(const PlotLog& log, double window_s,
                           const std::function<CalibrationResult(const PlotLog&)>& solve,
                           const std::map<std::string, double>& gross_range_at_m = {});

// The χ² tests over solved windows (exposed for tests).
std::vector<StabilityTest> StabilityTests(const std::vector<StabilityWindow>& windows);

}  // namespace radreg

#endif  // RADREG_REPORT_STABILITY_H_
