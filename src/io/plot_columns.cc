#include "io/plot_columns.h"

#include <cmath>
#include <string>

#include "io/atomic_file.h"
#include "io/csv_util.h"
#include "util/huge_pages.h"
#include "util/input_error.h"
#include "io/plot_row.h"

namespace radreg {

std::string RowErrorMessage(const std::string& source, long row, const std::string& column, const std::string& what) {
  std::string m = source;
  if (row >= 0) m += ": row " + std::to_string(row);
  m += ": ";
  if (!column.empty()) m += column + ": ";
  return m + what;
}

namespace {

// Column numbers of the table as PlotColumns uses them.
enum : int {
  kColumnTime, kColumnRadar, kColumnTarget, kColumnRange, kColumnAzimuth, kColumnElevation,
  kColumnLat, kColumnLon, kColumnHeight, kColumnHeading, kColumnPitch, kColumnRoll
};

// One row of the table, with CsvRow's interface for io/plot_row.h.
class TableRow {
 public:
  explicit TableRow(const PlotTable& table) : table_(table) {
    columns_ = {&table.time_s, nullptr,          nullptr,          &table.range_m,     &table.azimuth_deg,
                &table.elevation_deg, &table.lat_deg, &table.lon_deg, &table.height_m, &table.attitude[0],
                &table.attitude[1], &table.attitude[2]};
  }
  void Seek(size_t row) { row_ = row; }

  double Value(int column) const {
    const NumberColumn& c = *columns_[static_cast<size_t>(column)];
    return c.data[static_cast<std::ptrdiff_t>(row_) * c.stride];
  }
  bool Present(int column) const { return column >= 0 && columns_[static_cast<size_t>(column)]->data != nullptr; }
  // The value's text ("" for NaN or an absent column): what a CSV field holds.
  std::string Field(int column) const {
    if (!Present(column)) return std::string();
    const double x = Value(column);
    return std::isnan(x) ? std::string() : FormatDouble(x);
  }
  double Number(int column) const {
    if (!Present(column)) Fail(column, "missing required column");
    const double x = Value(column);
    if (std::isnan(x)) Fail(column, "empty (NaN): not a number");
    if (!std::isfinite(x)) Fail(column, "not finite " + Quoted(FormatDouble(x)));
    return x;
  }
  [[noreturn]] void Fail(int column, const std::string& what) const { Fail(Name(column), what); }
  [[noreturn]] void Fail(const std::string& name, const std::string& what) const {
    throw InputError(RowErrorMessage(table_.source, static_cast<long>(row_), name, what));
  }
  static std::string Name(int column) {
    if (column >= kColumnHeading) return kPlotAttitudeColumns[static_cast<size_t>(column - kColumnHeading)];
    return kPlotRequiredColumns[static_cast<size_t>(column)];
  }

 private:
  const PlotTable& table_;
  std::array<const NumberColumn*, 12> columns_;
  size_t row_ = 0;
};

// Per id: empty if it is an identifier, the CSV reader's complaint otherwise.
std::vector<std::string> IdComplaints(const IdColumn& c, bool target) {
  std::vector<std::string> out;
  for (const std::string& id : c.ids) {
    const bool ok = target ? IsTargetId(id) : IsIdentifier(id);
    out.push_back(ok ? std::string()
                     : std::string(target ? "not an identifier ([A-Za-z0-9_.:-]+) "
                                          : "not an identifier ([A-Za-z0-9_.-]+) ") +
                           Quoted(id));
  }
  return out;
}

}  // namespace

PlotLog PlotLogFromTable(const PlotTable& table) {
  for (const auto& [name, column] :
       {std::pair<const char*, const NumberColumn*>{"time_s", &table.time_s}, {"range_m", &table.range_m},
        {"azimuth_deg", &table.azimuth_deg}, {"elevation_deg", &table.elevation_deg}, {"lat_deg", &table.lat_deg},
        {"lon_deg", &table.lon_deg}, {"height_m", &table.height_m}}) {
    if (column->data == nullptr) throw InputError(RowErrorMessage(table.source, -1, name, "missing required column"));
  }
  if (table.radar.codes == nullptr) throw InputError(RowErrorMessage(table.source, -1, "radar", "missing required column"));
  if (table.target.codes == nullptr) throw InputError(RowErrorMessage(table.source, -1, "target", "missing required column"));
  if (table.rows == 0) throw InputError(RowErrorMessage(table.source, -1, "", "no plots (no rows)"));

  const PlotColumns c{kColumnTime,      kColumnRadar, kColumnTarget, kColumnRange,  kColumnAzimuth,
                      kColumnElevation, kColumnLat,   kColumnLon,    kColumnHeight, {kColumnHeading, kColumnPitch, kColumnRoll}};
  const std::vector<std::string> radar_complaints = IdComplaints(table.radar, false);
  const std::vector<std::string> target_complaints = IdComplaints(table.target, true);
  PlotLog log;
  log.source = table.source;
  log.radar_ids = table.radar.ids;
  log.target_ids = table.target.ids;
  log.plots.reserve(table.rows);  // no default construction: each plot is written once, below
  AdviseHugePages(log.plots.data(), table.rows * sizeof(Plot));
  TableRow row(table);
  const auto id = [&](const IdColumn& ids, const std::vector<std::string>& complaints, size_t i, int column) {
    const int64_t code = ids.codes[static_cast<std::ptrdiff_t>(i) * ids.stride];
    if (code == -1) row.Fail(column, std::string(column == kColumnTarget ? "not an identifier ([A-Za-z0-9_.:-]+) "
                                                                   : "not an identifier ([A-Za-z0-9_.-]+) ") +
                                         Quoted(""));
    if (code < 0 || static_cast<size_t>(code) >= ids.ids.size())
      row.Fail(column, "code " + std::to_string(code) + " outside its " + std::to_string(ids.ids.size()) + " ids");
    if (!complaints[static_cast<size_t>(code)].empty()) row.Fail(column, complaints[static_cast<size_t>(code)]);
    return static_cast<int>(code);
  };
  for (size_t i = 0; i < table.rows; ++i) {
    row.Seek(i);
    Plot p;
    p.line = static_cast<long>(i) + 1;  // io/plot_where.h: a table's first plot is on line 1
    p.time_s = row.Number(kColumnTime);
    p.radar = id(table.radar, radar_complaints, i, kColumnRadar);
    p.target = id(table.target, target_complaints, i, kColumnTarget);
    ParsePlotMeasurement(row, c, &p);
    log.plots.push_back(p);
  }
  return log;
}

}  // namespace radreg
