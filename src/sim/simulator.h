// The simulator: one Monte Carlo run of a problem (SPEC §5.3, §6) as the
// plot log, sensors file, truth and reference reports a calibrator would be
// given (SPEC §5.5, §6).
//
// Run k is a pure function of (problem, k): its random streams are seeded
// from (problem.seed, k, purpose, entity) as documented in sim/random.h, one
// for each ship's process noise, each target's process noise, each
// radar's measurement noise and each reference target's report errors.
// Switching the measurement noise off therefore
// leaves the ship and target trajectories unchanged, and switching the
// process noise off leaves the measurement noise draws unchanged.
//
// Scans. Radar i's scan k (k = 0, 1, ...) happens at true time
// t = scan_phase_s + k scan_interval_s (the radar's own, default the
// problem's interval and phase 0) for 0 <= t < scans * problem
// scan_interval_s (SPEC §6; scans with t < 0 are skipped). A synchronous
// problem (no SPEC §6 feature) thus has t_k = k scan_interval_s,
// k = 0 .. scans-1, for every radar. At every scan the radar sees every
// target once. For each such plot:
//  - the radar measures from its pose at the TRUE time t: its ship's track
//    at t (sim/motion.h, the ship's own initial ENU frame) converted to
//    WGS-84 geodetic, and its ECEF position and ENU rotation computed from
//    that geodetic position, as a calibrator reading the log does; its INS
//    attitude (unstabilised platform) at t;
//  - the target's ECEF position is its track at t (fusion-centre ENU);
//  - x_enu = EnuFromEcef(radar, target) and the measurement is
//    MeasureFromEnu(x_enu, true bias, attitude at t) (model/measurement.h)
//    plus independent N(0, sigma^2) noise on range (m), azimuth and
//    elevation (rad), drawn in that order; azimuth wrapped to [0, 2 pi);
//  - the plot is stamped time_s = t + Δt (the radar's time_offset_s: its
//    clock is ahead by Δt), and the log's lat/lon/height (and heading/
//    pitch/roll) are the INS record at true time = time_s, the stamp
//    (SPEC §6). Before t = 0 (Δt < 0) the ship is extrapolated at its
//    initial velocity; after the last interval (Δt > 0) its track has
//    whole intervals more (their accelerations drawn after the others);
//  - a plot whose measured range (the range_m column, after bias and
//    noise) exceeds the radar's max_range_m is dropped, and counted
//    (SimulatedRun::dropped_beyond_max_range and a VLOG(1) line; radreg
//    simulate logs and prints it). Its noise is drawn anyway, so the limit
//    changes no other plot.
// The motion of ships and targets is defined at every instant; the grid of
// its white acceleration is the problem's scan_interval_s (SPEC §5.3), for
// every radar whatever its own interval.
//
// Plot order: by time_s (the stamp), then radar (problem order), then
// target (problem order); for a synchronous problem: scan, radar, target.
//
// Truth: the problem name, the run, its seed (RunSeed), every radar's true
// biases. Truth targets, synchronous problem (SPEC §5.5): the true ECEF
// position of every target at every scan time (scan-major, targets in
// problem order), radar empty, true_time_s = time_s. Problem with SPEC §6
// features (Problem::HasSection6Features): truth.time_offsets_s holds every
// radar's Δt (0 included), and the truth targets are one row per plot in
// plot order: time_s the plot's stamp, the target at the plot's true time
// true_time_s, the plot's radar.
//
// Reference targets (SPEC §6, a target with `reference`): a report every
// interval_s of true time, t = m interval_s for 0 <= t < scans *
// scan_interval_s: the target's true position plus independent errors in
// the local ENU frame at the target, N(0, sigma_horizontal_m^2) on East and
// on North and N(0, sigma_vertical_m^2) on Up, drawn in that order from the
// target's own stream (NoisePurpose::kReference), so no other draw changes.
// measurement_noise = false makes them exact too. Reports are ordered by
// time, then target (problem order).
#ifndef RADREG_SIM_SIMULATOR_H_
#define RADREG_SIM_SIMULATOR_H_

#include <string>
#include <vector>

#include "data/plot.h"
#include "data/problem.h"
#include "data/reference.h"
#include "data/sensors.h"
#include "data/truth.h"
#include "sim/motion.h"

namespace radreg {

// The most plots (and, separately, track samples or reference reports) a
// simulation may make unless told otherwise: 10^7 plots take ~2 GB on the
// way to a run folder. A problem beyond it (a 1e-9 s scan interval, 10^9
// scans) is refused before anything is allocated.
inline constexpr double kDefaultMaxPlots = 1e7;

struct SimulationOptions {
  bool measurement_noise = true;  // false: plots (and reference reports) are exact
  bool process_noise = true;      // false: ships and targets at exactly constant velocity
  double max_plots = kDefaultMaxPlots;
};


struct SimulatedRun {
  PlotLog plots;                           // all plots, internal units
  Sensors sensors;                         // Problem::ToSensors(): no truth
  Truth truth;                             // true biases, run and seed
  std::vector<TruthTarget> truth_targets;  // see above: per scan and target, or per plot (§6)
  ReferenceLog reference;                  // reference reports (SPEC §6); empty: no reference target
  std::vector<long> dropped_beyond_max_range;  // per radar (problem order): plots dropped
};

// Simulates run `run` (>= 0) of `problem`. Throws InputError (naming
// problem.source and the key) for a problem with no radar, no target, no
// scan, a non-positive scan interval, a non-positive sway period of an
// unstabilised platform, a negative run, a non-finite clock offset or scan
// phase, a non-positive radar scan interval or max_range_m, or a reference
// target whose interval or sigmas are not > 0, or more plots, track samples
// or reference reports than options.max_plots (naming the key that makes
// them: a scan interval, scans, a clock offset); ReadProblem validates the
// rest.
SimulatedRun Simulate(const Problem& problem, int run, const SimulationOptions& options);

// The true motion of every target of run `run` (problem order, fusion-centre
// ENU), exactly as Simulate draws it: for the Cramér-Rao bound of the
// trajectory model at the true trajectories (montecarlo/montecarlo.h).
std::vector<WhiteAccelerationTrack> TargetTracks(const Problem& problem, int run, const SimulationOptions& options);

// Writes a run folder (SPEC §5.5): dir/plots.csv, dir/sensors.json,
// dir/truth.json, dir/truth_targets.csv, and dir/reference.csv (SPEC §6)
// when the run has reference reports, creating dir if missing. Each file
// is written atomically; the same run gives the same bytes.
void WriteRunFolder(const std::string& dir, const SimulatedRun& run);

}  // namespace radreg

#endif  // RADREG_SIM_SIMULATOR_H_
