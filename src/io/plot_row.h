// One plot from one row of a plot log (SPEC §5.1), whatever holds the row:
// a line of a CSV file (io/plot_log.cc, CsvRow) or a row of columns in
// memory (io/plot_columns.cc, a DataFrame from Python). Every check of a
// row is here, once, in the order of the columns' use, so that both report
// the same first error of a row with the same words; they differ only in
// where (file:line, or row) and in how a field's text is shown.
//
// Row must provide: double Number(int column) (a finite number, or Fail),
// Field(int column) (its text; empty when absent or empty; column -1:
// absent), Fail(int column, what) and Fail(const std::string& name, what),
// both [[noreturn]].
#ifndef RADREG_IO_PLOT_ROW_H_
#define RADREG_IO_PLOT_ROW_H_

#include <array>
#include <cmath>
#include <string>

#include "data/plot.h"
#include "io/atomic_file.h"
#include "io/csv_util.h"
#include "io/plot_log.h"
#include "model/angles.h"

namespace radreg {

inline constexpr const char* kPlotRequiredColumns[] = {"time_s",        "radar",   "target",  "range_m", "azimuth_deg",
                                                       "elevation_deg", "lat_deg", "lon_deg", "height_m"};
inline constexpr std::array<const char*, 3> kPlotAttitudeColumns = {"heading_deg", "pitch_deg", "roll_deg"};

// The columns of a plot log (-1: absent).
struct PlotColumns {
  int time, radar, target, range, azimuth, elevation, lat, lon, height;
  std::array<int, 3> attitude;
};

inline std::string RangeBelowMinimum(const std::string& value) {
  return "range below " + FormatDouble(kMinPlotRangeM) + " m " + value +
         " (a radar cannot measure a target inside its own antenna)";
}

// The row's measurement, position and attitude into *plot (time, radar and
// target are the caller's: they come first in the order of checks).
template <typename Row>
void ParsePlotMeasurement(const Row& row, const PlotColumns& c, Plot* plot) {
  Plot& p = *plot;
  const double range_m = row.Number(c.range);
  if (range_m < 0.0) row.Fail(c.range, "negative range " + Quoted(row.Field(c.range)));
  if (!(range_m >= kMinPlotRangeM)) row.Fail(c.range, RangeBelowMinimum(Quoted(row.Field(c.range))));
  const double azimuth_deg = row.Number(c.azimuth);  // any finite value, wrapped below
  const double elevation_deg = row.Number(c.elevation);
  if (std::abs(elevation_deg) > 90.0) {
    row.Fail(c.elevation, "elevation outside [-90, 90] degrees " + Quoted(row.Field(c.elevation)));
  }
  p.measured = {range_m, WrapTwoPi(DegToRad(azimuth_deg)), DegToRad(elevation_deg)};

  p.radar_position.lat_deg = row.Number(c.lat);
  if (std::abs(p.radar_position.lat_deg) > 90.0) {
    row.Fail(c.lat, "latitude outside [-90, 90] degrees " + Quoted(row.Field(c.lat)));
  }
  p.radar_position.lon_deg = row.Number(c.lon);
  p.radar_position.height_m = row.Number(c.height);

  // Heading/pitch/roll: all three non-empty (unstabilised) or all empty
  // or absent (stabilised). A missing column counts as an empty field.
  int given = 0;
  for (const int a : c.attitude) given += row.Field(a).empty() ? 0 : 1;
  if (given == 3) {
    p.attitude.stabilized = false;
    p.attitude.heading = DegToRad(row.Number(c.attitude[0]));
    p.attitude.pitch = DegToRad(row.Number(c.attitude[1]));
    p.attitude.roll = DegToRad(row.Number(c.attitude[2]));
  } else if (given != 0) {
    for (size_t k = 0; k < kPlotAttitudeColumns.size(); ++k) {
      if (!row.Field(c.attitude[k]).empty()) continue;
      row.Fail(kPlotAttitudeColumns[k],
               std::string(c.attitude[k] < 0 ? "column missing" : "empty") +
                   " while other attitude fields are given (an unstabilised plot needs all of "
                   "heading_deg, pitch_deg, roll_deg; a stabilised one none)");
    }
  }
}

}  // namespace radreg

#endif  // RADREG_IO_PLOT_ROW_H_
