#include "report/stability.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include <boost/math/distributions/chi_squared.hpp>
#include <glog/logging.h>

#include "io/atomic_file.h"
#include "util/input_error.h"

namespace radreg {

PlotLog WindowLog(const PlotLog& log, double start_s, double end_s) {
  PlotLog w;
  char buf[160];
  std::snprintf(buf, sizeof buf, "%s [%.9g, %.9g) s", log.source.c_str(), start_s, end_s);
  w.source = buf;
  std::vector<int> radar(log.radar_ids.size(), -1), target(log.target_ids.size(), -1);
  for (const Plot& p : log.plots) {
    if (!(p.time_s >= start_s && p.time_s < end_s)) continue;
    Plot q = p;
    int& r = radar[static_cast<size_t>(p.radar)];
    if (r < 0) {
      r = static_cast<int>(w.radar_ids.size());
      w.radar_ids.push_back(log.radar_ids[static_cast<size_t>(p.radar)]);
    }
    int& t = target[static_cast<size_t>(p.target)];
    if (t < 0) {
      t = static_cast<int>(w.target_ids.size());
      w.target_ids.push_back(log.target_ids[static_cast<size_t>(p.target)]);
    }
    q.radar = r;
    q.target = t;
    w.plots.push_back(q);
  }
  return w;
}

std::vector<StabilityTest> StabilityTests(const std::vector<StabilityWindow>& windows) {
  // name -> (x_k, s_k) over the windows where the data enter the estimate.
  std::map<std::string, std::vector<std::pair<double, double>>> samples;
  std::vector<std::string> order;
  for (const StabilityWindow& w : windows) {
    if (!w.solved) continue;
    for (const ReportedQuantity& q : w.quantities) {
      if (!q.IncludesData() || !q.std || !(*q.std > 0.0)) continue;
      auto [it, inserted] = samples.try_emplace(q.name);
      if (inserted) order.push_back(q.name);
      it->second.emplace_back(q.value, *q.std);
    }
  }
  std::vector<StabilityTest> tests;
  for (const std::string& name : order) {
    const auto& xs = samples[name];
    if (xs.size() < 2) continue;
    double sw = 0.0, swx = 0.0;
    for (const auto& [x, s] : xs) sw += 1.0 / (s * s), swx += x / (s * s);
    StabilityTest t;
    t.name = name;
    t.mean = swx / sw;
    for (const auto& [x, s] : xs) t.chi2 += (x - t.mean) * (x - t.mean) / (s * s);
    t.dof = static_cast<int>(xs.size()) - 1;
    const boost::math::chi_squared chi2(static_cast<double>(t.dof));
    t.p_value = boost::math::cdf(boost::math::complement(chi2, t.chi2));
    tests.push_back(t);
  }
  return tests;
}

Stability AnalyseStability(const PlotLog& log, double window_s,
                           const std::function<CalibrationResult(const PlotLog&)>& solve,
                           const std::map<std::string, double>& gross_range_at_m) {
  if (!(window_s > 0.0) || !std::isfinite(window_s))
    throw InputError("--window_s: must be a finite number of seconds > 0, got " + FormatDouble(window_s));
  Stability s;
  s.window_s = window_s;
  if (log.plots.empty()) return s;
  double t0 = log.plots.front().time_s, t1 = t0;
  for (const Plot& p : log.plots) t0 = std::min(t0, p.time_s), t1 = std::max(t1, p.time_s);
  const double count = std::floor((t1 - t0) / window_s) + 1.0;
  if (!(count <= kMaxStabilityWindows)) {
    throw InputError("--window_s: " + FormatDouble(window_s) + " s cuts the " + FormatDouble(t1 - t0) + " s of " +
                     log.source + " into " + FormatDouble(count) + " windows (at most " +
                     std::to_string(kMaxStabilityWindows) + ")");
  }
  const int windows = static_cast<int>(count);
  int not_solved = 0;
  for (int k = 0; k < windows; ++k) {
    StabilityWindow w;
    w.start_s = t0 + k * window_s;
    w.end_s = t0 + (k + 1) * window_s;
    const PlotLog sub = WindowLog(log, w.start_s, w.end_s);
    w.plots = static_cast<long>(sub.plots.size());
    if (sub.plots.empty()) {
      w.note = "no plots";
    } else {
      try {
        CalibrationResult r = solve(sub);
        for (size_t k = 0; k < r.radar_ids.size(); ++k) {
          const auto at = gross_range_at_m.find(r.radar_ids[k]);
          if (at != gross_range_at_m.end()) r.mean_range_m[k] = at->second;
        }
        w.plots_used = r.plots_used;
        if (!r.converged) {
          w.note = "did not converge (" + r.termination + ")";
        } else {
          w.solved = true;
          w.quantities = ReportedQuantities(r);
        }
      } catch (const InputError& e) {
        w.note = e.what();
      }
    }
    if (!w.solved) {
      ++not_solved;
      VLOG(1) << "stability window " << k << ": " << w.note;
    }
    s.windows.push_back(std::move(w));
  }
  s.tests = StabilityTests(s.windows);
  if (not_solved > 0) {
    char buf[200];
    std::snprintf(buf, sizeof buf, "stability: %d of %d windows of %.6g s not solved (each window's note says why)",
                  not_solved, windows, window_s);
    s.warnings.push_back(buf);
  }
  for (const StabilityTest& t : s.tests) {
    if (t.p_value >= kStabilityRejectP) continue;
    char buf[300];
    std::snprintf(buf, sizeof buf,
                  "%s is not constant over the sortie: its %d window estimates scatter by chi2 = %.4g over %d "
                  "degrees of freedom (p = %.3g < %.2g; %zu quantities tested)",
                  t.name.c_str(), t.dof + 1, t.chi2, t.dof, t.p_value, kStabilityRejectP, s.tests.size());
    s.warnings.push_back(buf);
  }
  return s;
}

}  // namespace radreg
