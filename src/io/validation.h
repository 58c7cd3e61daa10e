// Semantic checks of a plot log against a sensors file, beyond what the
// readers can check line by line (SPEC §5.1, §5.2; issue 7: bad data never
// crashes radreg or makes it lie). Run it after reading both files and
// before building any problem: every failure is an InputError naming the
// file(s), the line(s) and the field,
//   plots.csv:14: time_s: radar R1 has two plots of target T1 at the same time (lines 12 and 14, ...)
// and, when the data pass, the returned counts go into the report.
//
// Checks, in this order (the first failure is thrown; within one check
// the finding with the earliest line):
//  0. time_s and the position are finite (the readers guarantee it; a log
//     built in memory might not);
//  1. every radar of the log is in the sensors file (names the radar's
//     first line in the log);
//  2. every radar of the sensors file has plots, unless
//     allow_radars_without_plots (then it is listed in the report: its
//     biases are not estimated);
//  3. at least two radars have plots ("registration needs at least two
//     radars");
//  4. no duplicate plots: one radar, one target, time_s within
//     kSimultaneousWindowS (1 ms) of each other (names both lines);
//  5. each radar's platform moves plausibly: between consecutive plots of
//     one radar (by time_s), the ECEF distance of the logged positions
//     over the time step is at most kMaxPlatformSpeedMps, and plots of one
//     radar within kSimultaneousWindowS of each other are within
//     kSameInstantPositionToleranceM of each other (names both lines, the
//     distance and the speed);
//  6. at least one (target, instant) is seen by two or more radars, with
//     instants grouped exactly as data/plot_geometry does (sort by
//     target and time_s, a group holds the stamps within 1 ms of its
//     first) — otherwise there is no registration equation at all. With
//     require_simultaneous = false (a formulation that models each target's
//     trajectory in time, so that plots of different radars at different
//     times constrain the same target) it is enough that one target is
//     seen by two radars at any times.
#ifndef RADREG_IO_VALIDATION_H_
#define RADREG_IO_VALIDATION_H_

#include <map>
#include <string>
#include <vector>

#include "data/plot.h"
#include "data/sensors.h"

namespace radreg {

// Fastest plausible radar platform (m/s): well above any ship, truck or
// radar-carrying aircraft (Mach 3 at altitude is about 900 m/s), so a
// faster apparent motion is a corrupted position or time stamp.
inline constexpr double kMaxPlatformSpeedMps = 1500.0;

// Two plots of one radar at the same instant (time_s within 1 ms) must log
// the same platform position to within this (m); it allows for the
// rounding of lat/lon in files written by other tools.
inline constexpr double kSameInstantPositionToleranceM = 1.0;

struct ValidationReport {
  long plots = 0;   // plots in the log
  int radars = 0;   // radars with plots
  int targets = 0;  // targets with plots
  std::map<std::string, long> plots_per_radar;  // radar id -> its plots
  // (target, instant) groups, as data/plot_geometry forms them:
  long groups = 0;               // all of them
  long simultaneous_groups = 0;  // seen by two or more radars: the usable ones
  long plots_unpaired = 0;       // plots in groups seen by one radar only
  // groups_by_radars[n]: groups seen by exactly n radars (index 0 unused;
  // size radars + 1).
  std::vector<long> groups_by_radars;
  // Radars of the sensors file without plots (only when allowed).
  std::vector<std::string> radars_without_plots;
  // Findings that do not stop the run, one sentence each, naming the file
  // (ValidatePlotLog also logs each as a warning).
  std::vector<std::string> messages;
  // The plots (indices into the log) in the order the groups are formed
  // in: by target, time_s and index. For PrepareCalibrationData, which
  // then need not sort them again; not part of any report.
  std::vector<int> group_order;
};

struct ValidationOptions {
  // Check 2: a radar of the sensors file without plots is listed in the
  // report (its biases not estimated) instead of refused.
  bool allow_radars_without_plots = false;
  // Check 6: the registration equations need simultaneous plots (the
  // per-instant formulations) or only a target common to two radars.
  bool require_simultaneous = true;
};

// Validates `log` against `sensors` (checks 1-6 above). Throws InputError
// for the first failing check; returns the counts otherwise.
ValidationReport ValidatePlotLog(const PlotLog& log, const Sensors& sensors,
                                 const ValidationOptions& options = {});

// Check 6's simultaneous part on a report made with require_simultaneous =
// false (a caller that chooses the formulation from the counts first,
// batch/formulation_choice.h): throws, or adds (and logs) the message on
// unpaired plots, as ValidatePlotLog with require_simultaneous = true does.
void RequireSimultaneous(const std::string& plots_file, ValidationReport* report);

}  // namespace radreg

#endif  // RADREG_IO_VALIDATION_H_
