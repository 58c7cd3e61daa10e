// A plot log (SPEC §5.1) from columns in memory: the Python module's
// DataFrame or dict of numpy arrays. Every row gets the checks of a line of
// the CSV reader (io/plot_row.h, the same code) in the same order; an error
// names the table, the row (0-based, as a DataFrame's position) and the
// column instead of the file and the line:
//   plots: row 17: range_m: negative range "-3"
// A NaN is an empty field: an error in a required column, "no attitude" in
// heading_deg/pitch_deg/roll_deg. The numbers are read in place (strided
// float64; nothing is copied before the plots are built).
#ifndef RADREG_IO_PLOT_COLUMNS_H_
#define RADREG_IO_PLOT_COLUMNS_H_

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "data/plot.h"

namespace radreg {

// `rows` float64 values at data[i * stride] (stride in elements); data
// null: the column is absent.
struct NumberColumn {
  const double* data = nullptr;
  std::ptrdiff_t stride = 1;
};

// Identifiers by row: codes[i * stride] indexes `ids` (numbered by first
// appearance in the rows, as the CSV reader numbers them).
struct IdColumn {
  const int64_t* codes = nullptr;  // -1: empty (NaN, None)
  std::ptrdiff_t stride = 1;
  std::vector<std::string> ids;
};

struct PlotTable {
  std::string source = "plots";  // names the table in messages and the report
  size_t rows = 0;
  NumberColumn time_s, range_m, azimuth_deg, elevation_deg, lat_deg, lon_deg, height_m;
  IdColumn radar, target;
  std::array<NumberColumn, 3> attitude;  // heading_deg, pitch_deg, roll_deg; each may be absent
};

// "<source>: row <row>: <column>: <what>" (row < 0 omits it).
std::string RowErrorMessage(const std::string& source, long row, const std::string& column, const std::string& what);

// The plots of the table, Plot::line = row + 1. InputError for the first
// bad row (the CSV reader's checks and words), for an empty table, for a
// code outside its ids.
PlotLog PlotLogFromTable(const PlotTable& table);

}  // namespace radreg

#endif  // RADREG_IO_PLOT_COLUMNS_H_
