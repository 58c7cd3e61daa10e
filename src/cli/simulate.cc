#include "cli/simulate.h"

#include <algorithm>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <vector>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "cli/command.h"
#include "cli/common_flags.h"
#include "io/output_paths.h"
#include "io/sensors_io.h"
#include "model/angles.h"

DEFINE_int32(run, 0, "Monte Carlo run index k >= 0; the run folder is a pure function of "
                     "(problem file, k).");
DEFINE_bool(measurement_noise, true, "Add range/azimuth/elevation noise (false: exact model "
                                     "predictions; the trajectories are unchanged).");
DEFINE_bool(process_noise, true, "Add white-acceleration process noise to ships and targets "
                                 "(false: exactly constant velocity).");

DEFINE_double(max_plots, radreg::kDefaultMaxPlots,
              "The most plots (also ship track samples, reference reports) a simulation may make; a problem "
              "beyond it is refused before anything is allocated.");

namespace radreg {
namespace {

// "lo .. hi" with fixed decimals.
std::string Span(double lo, double hi, int decimals) {
  std::ostringstream s;
  s << std::fixed << std::setprecision(decimals) << lo << " .. " << hi;
  return s.str();
}

// The shortest clockwise arc holding every azimuth (degrees in [0, 360)),
// printed "from .. to", with "through north" when it crosses 0.
std::string AzimuthSpan(std::vector<double> deg) {
  std::sort(deg.begin(), deg.end());
  // The largest gap between neighbours, the wrap-around gap included; the
  // arc is its complement.
  size_t after = deg.size() - 1;  // gap from deg[after] to deg[after + 1] (mod n)
  double largest = deg.front() + 360.0 - deg.back();
  for (size_t i = 0; i + 1 < deg.size(); ++i) {
    if (deg[i + 1] - deg[i] > largest) {
      largest = deg[i + 1] - deg[i];
      after = i;
    }
  }
  const double from = deg[(after + 1) % deg.size()];
  const double to = deg[after];
  return Span(from, to, 2) + (from > to ? " (through north)" : "");
}

}  // namespace

void SimulateOptions::Check() const {
  RequireFlag("problem", problem_path);
  RequireFlag("out", out_dir);
  CheckOutputPaths({{"--problem", problem_path}}, RunFolderOutputs(out_dir));
  if (run < 0) throw UsageError("--run must be >= 0, got " + std::to_string(run));
}

std::string SimulationSummary(const Problem& problem, const SimulateOptions& options,
                              const SimulatedRun& run) {
  std::ostringstream s;
  const double last_s = (problem.scans - 1) * problem.scan_interval_s;
  s << "problem " << problem.name << " (" << options.problem_path << "), run " << options.run
    << ", seed " << run.truth.seed << "\n";
  s << "  " << problem.scans << " scans every " << problem.scan_interval_s << " s, t = "
    << Span(0.0, last_s, 1) << " s; measurement noise "
    << (options.simulation.measurement_noise ? "on" : "off") << ", process noise "
    << (options.simulation.process_noise ? "on" : "off") << "\n";
  for (size_t i = 0; i < run.plots.radar_ids.size(); ++i) {
    double r_lo = std::numeric_limits<double>::infinity(), r_hi = -r_lo;
    double e_lo = r_lo, e_hi = r_hi;
    std::vector<double> azimuth_deg;
    for (const Plot& p : run.plots.plots) {
      if (p.radar != static_cast<int>(i)) continue;
      r_lo = std::min(r_lo, p.measured.range);
      r_hi = std::max(r_hi, p.measured.range);
      e_lo = std::min(e_lo, p.measured.elevation);
      e_hi = std::max(e_hi, p.measured.elevation);
      azimuth_deg.push_back(RadToDeg(p.measured.azimuth));
    }
    s << "  " << run.plots.radar_ids[i] << ": " << azimuth_deg.size() << " plots";
    const ProblemRadar& radar = problem.radars[i];
    if (problem.HasSection6Features()) {
      const double interval = radar.scan_interval_s > 0.0 ? radar.scan_interval_s : problem.scan_interval_s;
      s << " (scans every " << interval << " s from " << radar.scan_phase_s << " s, clock offset "
        << radar.time_offset_s << " s";
      if (radar.max_range_m) {
        s << ", " << run.dropped_beyond_max_range[i] << " dropped beyond " << *radar.max_range_m / 1000.0
          << " km";
      }
      s << ")";
    }
    if (!azimuth_deg.empty()) {
      s << ", range " << Span(r_lo / 1000.0, r_hi / 1000.0, 3) << " km, azimuth "
        << AzimuthSpan(azimuth_deg) << " deg, elevation "
        << Span(RadToDeg(e_lo), RadToDeg(e_hi), 2) << " deg";
    }
    s << "\n";
  }
  s << "wrote " << options.out_dir << ": plots.csv (" << run.plots.plots.size()
    << " plots), sensors.json, truth.json, truth_targets.csv (" << run.truth_targets.size()
    << " rows)";
  if (!run.reference.reports.empty()) {
    s << ", reference.csv (" << run.reference.reports.size() << " reports)";
  }
  s << "\n";
  return s.str();
}

void SimulateImpl(const SimulateOptions& options, std::ostream& summary) {
  options.Check();
  const Problem problem = ReadProblem(options.problem_path);
  LOG(INFO) << "simulating " << problem.name << " run " << options.run << ": "
            << problem.radars.size() << " radars, " << problem.targets.size() << " targets, "
            << problem.scans << " scans";
  const SimulatedRun run = Simulate(problem, options.run, options.simulation);
  WriteRunFolder(options.out_dir, run);
  for (size_t i = 0; i < problem.radars.size(); ++i) {
    if (!problem.radars[i].max_range_m) continue;
    LOG(INFO) << problem.radars[i].sensor.id << ": " << run.dropped_beyond_max_range[i]
              << " plots beyond max_range_m " << *problem.radars[i].max_range_m << " m dropped";
  }
  LOG(INFO) << "wrote " << run.plots.plots.size() << " plots to " << options.out_dir;
  summary << SimulationSummary(problem, options, run);
}

int RunSimulate(int argc, char** argv) {
  if (!ParseCommandFlags("simulate", __FILE__, {"problem", "out"}, &argc, &argv)) return 0;
  SimulateOptions options;
  options.problem_path = FLAGS_problem;
  options.run = FLAGS_run;
  options.out_dir = FLAGS_out;
  options.simulation.measurement_noise = FLAGS_measurement_noise;
  options.simulation.process_noise = FLAGS_process_noise;
  if (!(FLAGS_max_plots >= 1)) throw UsageError("--max_plots must be >= 1");
  options.simulation.max_plots = FLAGS_max_plots;
  SimulateImpl(options, std::cout);
  return 0;
}

}  // namespace radreg
