// Plot log CSV (SPEC §5.1): reader with strict validation, and writer.
//
// Columns (any order, header line first, '#' lines are comments, extra
// columns ignored): time_s,radar,target,range_m,azimuth_deg,elevation_deg,
// lat_deg,lon_deg,height_m and optionally heading_deg,pitch_deg,roll_deg
// (all three present and non-empty on a row: unstabilised platform).
// Errors (InputError, "<file>:<line>: <column>: <what>"): a missing
// required column, a non-number, NaN or inf, elevation outside ±90°, a
// negative range or one below kMinPlotRangeM (0, -0, a subnormal number),
// a latitude outside ±90°, a bad identifier, an empty file
// (no plots), a row with too few fields.
#ifndef RADREG_IO_PLOT_LOG_H_
#define RADREG_IO_PLOT_LOG_H_

#include <cstddef>
#include <string>

#include "data/plot.h"

namespace radreg {

// The smallest range a plot may have. A radar cannot measure a target
// closer than its own antenna (a metre or more; the blind range of a pulse
// radar, c·τ/2, is 15 m for a 0.1 µs pulse), and the model's direction is
// undefined at range 0: a plot with r_m = 0 or a denormal range is not a
// measurement but a bad record, and one such plot moves every estimate.
inline constexpr double kMinPlotRangeM = 1.0;

// How ReadPlotLog goes about it; the result does not depend on it.
struct PlotLogReading {
  int threads = 0;            // threads that parse (0: the machine's cores, at most 8)
  size_t block_bytes = 0;     // bytes read at a time (0: 64 MiB; tests use small blocks)
  size_t min_part_bytes = 0;  // a block is split into parts of at least this (0: 1 MiB)
};

// Reads the file in blocks, each split at line ends into one part per
// thread, parsed in parallel and merged in file order: the plots, ids
// (numbered by first appearance), line numbers and the error reported
// (the first bad line's) are those of a sequential reading.
PlotLog ReadPlotLog(const std::string& path, const PlotLogReading& how = PlotLogReading());

// Writes all columns (heading/pitch/roll only if some plot is unstabilised,
// empty for stabilised plots), azimuth wrapped to [0, 360), numbers in
// shortest round-trip form. Atomic (io/atomic_file.h).
void WritePlotLog(const std::string& path, const PlotLog& log);

}  // namespace radreg

#endif  // RADREG_IO_PLOT_LOG_H_
