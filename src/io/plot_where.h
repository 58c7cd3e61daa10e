// Where a plot is, in messages: "<file>:<line>" for a plot log read from a
// file, "<source>: row <row>" for one built from a table in memory
// (io/plot_columns.h, a DataFrame from Python). A table's plots are on
// lines row + 1, so its first plot is on line 1, which a CSV's never is
// (line 1 is its header): that tells them apart.
#ifndef RADREG_IO_PLOT_WHERE_H_
#define RADREG_IO_PLOT_WHERE_H_

#include <string>

#include "data/plot.h"
#include "util/input_error.h"

namespace radreg {

inline bool FromTable(const PlotLog& log) { return !log.plots.empty() && log.plots.front().line == 1; }

// InputErrorMessage at a plot's line (line <= 0 omits it).
inline std::string PlotWhere(const PlotLog& log, const std::string& source, long line, const std::string& field,
                             const std::string& what) {
  if (!FromTable(log) || line <= 0) return InputErrorMessage(source, line, field, what);
  std::string m = source + ": row " + std::to_string(line - 1) + ": ";
  if (!field.empty()) m += field + ": ";
  return m + what;
}

// "lines 5 and 6" (a file) or "rows 4 and 5" (a table), in increasing order.
inline std::string PlotLines(const PlotLog& log, long a, long b) {
  const long lo = a < b ? a : b, hi = a < b ? b : a;
  if (FromTable(log)) return "rows " + std::to_string(lo - 1) + " and " + std::to_string(hi - 1);
  return "lines " + std::to_string(lo) + " and " + std::to_string(hi);
}

}  // namespace radreg

#endif  // RADREG_IO_PLOT_WHERE_H_
