// The filter history (SPEC §5.6): what a recursive estimator knew after
// every scan, as CSV
//
//   scan,time_s,parameter,value,std
//
// one row per scan per parameter: `scan` the 0-based index of the scan (an
// integer), `time_s` its time (s), `parameter` a full name of SPEC §2
// ("R1.range_m", "R1.azimuth_minus_yaw_deg", "R1.gross_range_m"), `value`
// and `std` in file units (m, 1, degrees). radreg's filters always write a
// std; a reader accepts an empty std as "not determined" (the null of a
// report), so that an external estimator's history in this shape can be
// checked too.
//
// Reader: the CSV dialect of io/csv_util.h (columns in any order, extra
// columns ignored, '#' comments). InputError "<file>:<line>: <column>:
// <what>" for a missing column, a scan that is not an integer >= 0, a
// non-number or non-finite value, a negative std, a parameter that is not
// an identifier, one parameter twice in one scan, one scan with two times,
// and a file without rows.
#ifndef RADREG_IO_HISTORY_H_
#define RADREG_IO_HISTORY_H_

#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace radreg {

struct HistoryRow {
  long scan = 0;
  double time_s = 0.0;
  std::string parameter;
  double value = 0.0;
  std::optional<double> std;  // empty: not determined
  long line = 0;              // line in the source file (reader), 0 otherwise
};

struct History {
  std::string source;  // file path, for messages
  std::vector<HistoryRow> rows;
};

// Numbers in shortest round-trip form (io/atomic_file.h FormatDouble).
void WriteHistory(std::ostream& out, const std::vector<HistoryRow>& rows);
void WriteHistory(const std::string& path, const std::vector<HistoryRow>& rows);  // atomic

History ReadHistory(const std::string& path);

// The rows of the last scan (the largest scan number), in file order.
std::vector<HistoryRow> FinalScanRows(const History& history);

}  // namespace radreg

#endif  // RADREG_IO_HISTORY_H_
