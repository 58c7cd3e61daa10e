#include "io/history.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <utility>

#include "io/atomic_file.h"
#include "io/csv_util.h"
#include "util/input_error.h"

namespace radreg {

void WriteHistory(std::ostream& out, const std::vector<HistoryRow>& rows) {
  out << "scan,time_s,parameter,value,std\n";
  for (const HistoryRow& r : rows) {
    out << r.scan << ',' << FormatDouble(r.time_s) << ',' << r.parameter << ',' << FormatDouble(r.value) << ','
        << (r.std ? FormatDouble(*r.std) : std::string()) << '\n';
  }
}

void WriteHistory(const std::string& path, const std::vector<HistoryRow>& rows) {
  WriteFileAtomically(path, [&](std::ostream& out) { WriteHistory(out, rows); });
}

History ReadHistory(const std::string& path) {
  CsvReader csv(path);
  const int c_scan = csv.RequireColumn("scan");
  const int c_time = csv.RequireColumn("time_s");
  const int c_parameter = csv.RequireColumn("parameter");
  const int c_value = csv.RequireColumn("value");
  const int c_std = csv.RequireColumn("std");
  History h;
  h.source = path;
  std::map<std::pair<long, std::string>, long> seen;   // (scan, parameter) -> line
  std::map<long, std::pair<double, long>> scan_time;   // scan -> (time, line)
  while (csv.NextRow()) {
    HistoryRow r;
    r.line = csv.line();
    const double scan = csv.Number(c_scan);
    if (!(scan >= 0.0) || std::floor(scan) != scan || scan > 9.0e15)
      csv.Fail(c_scan, "must be an integer >= 0, got " + Quoted(csv.Field(c_scan)));
    r.scan = static_cast<long>(scan);
    r.time_s = csv.Number(c_time);
    r.parameter = csv.Identifier(c_parameter);
    r.value = csv.Number(c_value);
    if (!csv.Field(c_std).empty()) {
      r.std = csv.Number(c_std);
      if (!(*r.std >= 0.0)) csv.Fail(c_std, "must be >= 0 (or empty: not determined), got " + Quoted(csv.Field(c_std)));
    }
    const auto [it, inserted] = seen.emplace(std::make_pair(r.scan, r.parameter), r.line);
    if (!inserted) {
      csv.Fail(c_parameter, r.parameter + " appears twice in scan " + std::to_string(r.scan) + " (line " +
                                std::to_string(it->second) + " too)");
    }
    const auto [t, first] = scan_time.emplace(r.scan, std::make_pair(r.time_s, r.line));
    if (!first && t->second.first != r.time_s) {
      csv.Fail(c_time, "scan " + std::to_string(r.scan) + " has time " + FormatDouble(t->second.first) +
                           " at line " + std::to_string(t->second.second) + " and " + FormatDouble(r.time_s) +
                           " here");
    }
    h.rows.push_back(std::move(r));
  }
  if (h.rows.empty()) throw InputError(InputErrorMessage(path, 0, "", "no rows: the history is empty"));
  return h;
}

std::vector<HistoryRow> FinalScanRows(const History& history) {
  long last = -1;
  for (const HistoryRow& r : history.rows) last = std::max(last, r.scan);
  std::vector<HistoryRow> out;
  for (const HistoryRow& r : history.rows)
    if (r.scan == last) out.push_back(r);
  return out;
}

}  // namespace radreg
