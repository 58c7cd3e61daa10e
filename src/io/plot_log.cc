// Plot log CSV (SPEC §5.1).
//
// Why not io::CSVReader: fast-cpp-csv-parser's CSVReader<N> fixes the
// number of columns at compile time and wants every one of them named up
// front; SPEC §5.1 has columns in any order, three optional columns and
// extra columns that are ignored. So the file is read line by line with its
// io::LineReader (BOM, CRLF, buffering) and split by io/csv_util's
// CsvReader, which also owns the one strict number parser.
#include "io/plot_log.h"

#include <array>
#include <cmath>
#include <ostream>
#include <string>
#include <unordered_map>

#include "io/atomic_file.h"
#include "io/csv_util.h"
#include "io/input_error.h"
#include "model/angles.h"

namespace radreg {
namespace {

constexpr const char* kRequiredColumns[] = {"time_s",        "radar",   "target",  "range_m", "azimuth_deg",
                                            "elevation_deg", "lat_deg", "lon_deg", "height_m"};
constexpr std::array<const char*, 3> kAttitudeColumns = {"heading_deg", "pitch_deg", "roll_deg"};

// Index of `id` in `ids`, appending it on first appearance.
int IndexOf(const std::string& id, std::vector<std::string>* ids,
            std::unordered_map<std::string, int>* index) {
  const auto it = index->find(id);
  if (it != index->end()) return it->second;
  const int i = static_cast<int>(ids->size());
  ids->push_back(id);
  (*index)[id] = i;
  return i;
}

std::string RangeBelowMinimum(const std::string& value) {
  return "range below " + FormatDouble(kMinPlotRangeM) + " m " + value +
         " (a radar cannot measure a target inside its own antenna)";
}

// The azimuth to write, in degrees within [0, 360).
double AzimuthDegreesForFile(double azimuth_rad) {
  double deg = DegreesForFile(WrapTwoPi(azimuth_rad));
  if (deg >= 360.0) deg = std::nextafter(360.0, 0.0);  // the largest double < 2 pi
  if (deg < 0.0) deg = 0.0;                             // cannot happen; be safe
  return deg;
}

}  // namespace

PlotLog ReadPlotLog(const std::string& path) {
  CsvReader csv(path);
  const int c_time = csv.RequireColumn("time_s");
  const int c_radar = csv.RequireColumn("radar");
  const int c_target = csv.RequireColumn("target");
  const int c_range = csv.RequireColumn("range_m");
  const int c_azimuth = csv.RequireColumn("azimuth_deg");
  const int c_elevation = csv.RequireColumn("elevation_deg");
  const int c_lat = csv.RequireColumn("lat_deg");
  const int c_lon = csv.RequireColumn("lon_deg");
  const int c_height = csv.RequireColumn("height_m");
  std::array<int, 3> c_attitude;
  for (size_t k = 0; k < kAttitudeColumns.size(); ++k) c_attitude[k] = csv.Column(kAttitudeColumns[k]);

  PlotLog log;
  log.source = path;
  std::unordered_map<std::string, int> radar_index, target_index;
  while (csv.NextRow()) {
    Plot p;
    p.line = csv.line();
    p.time_s = csv.Number(c_time);
    p.radar = IndexOf(csv.Identifier(c_radar), &log.radar_ids, &radar_index);
    p.target = IndexOf(csv.TargetId(c_target), &log.target_ids, &target_index);

    const double range_m = csv.Number(c_range);
    if (range_m < 0.0) csv.Fail(c_range, "negative range " + Quoted(csv.Field(c_range)));
    if (!(range_m >= kMinPlotRangeM)) csv.Fail(c_range, RangeBelowMinimum(Quoted(csv.Field(c_range))));
    const double azimuth_deg = csv.Number(c_azimuth);  // any finite value, wrapped below
    const double elevation_deg = csv.Number(c_elevation);
    if (std::abs(elevation_deg) > 90.0) {
      csv.Fail(c_elevation, "elevation outside [-90, 90] degrees " + Quoted(csv.Field(c_elevation)));
    }
    p.measured = {range_m, WrapTwoPi(DegToRad(azimuth_deg)), DegToRad(elevation_deg)};

    p.radar_position.lat_deg = csv.Number(c_lat);
    if (std::abs(p.radar_position.lat_deg) > 90.0) {
      csv.Fail(c_lat, "latitude outside [-90, 90] degrees " + Quoted(csv.Field(c_lat)));
    }
    p.radar_position.lon_deg = csv.Number(c_lon);
    p.radar_position.height_m = csv.Number(c_height);

    // Heading/pitch/roll: all three non-empty (unstabilised) or all empty
    // or absent (stabilised). A missing column counts as an empty field.
    int given = 0;
    for (const int c : c_attitude) given += csv.Field(c).empty() ? 0 : 1;
    if (given == 3) {
      p.attitude.stabilized = false;
      p.attitude.heading = DegToRad(csv.Number(c_attitude[0]));
      p.attitude.pitch = DegToRad(csv.Number(c_attitude[1]));
      p.attitude.roll = DegToRad(csv.Number(c_attitude[2]));
    } else if (given != 0) {
      for (size_t k = 0; k < kAttitudeColumns.size(); ++k) {
        if (!csv.Field(c_attitude[k]).empty()) continue;
        csv.Fail(kAttitudeColumns[k],
                 std::string(c_attitude[k] < 0 ? "column missing" : "empty") +
                     " while other attitude fields are given (an unstabilised plot needs all of "
                     "heading_deg, pitch_deg, roll_deg; a stabilised one none)");
      }
    }
    log.plots.push_back(p);
  }
  if (log.plots.empty()) {
    throw InputError(InputErrorMessage(path, csv.header_line(), "", "no plots (only a header line)"));
  }
  return log;
}

void WritePlotLog(const std::string& path, const PlotLog& log) {
  bool any_unstabilised = false;
  for (const Plot& p : log.plots) any_unstabilised = any_unstabilised || !p.attitude.stabilized;
  const auto fail = [&path](long index, const std::string& field, const std::string& what) {
    throw InputError(InputErrorMessage(path, 0, field, "cannot write plot " + std::to_string(index) + ": " + what));
  };
  for (const std::vector<std::string>* ids : {&log.radar_ids, &log.target_ids}) {
    for (const std::string& id : *ids) {
      const bool radar = ids == &log.radar_ids;
      if (radar ? !IsIdentifier(id) : !IsTargetId(id)) {
        throw InputError(InputErrorMessage(path, 0, radar ? "radar" : "target",
                                           radar ? "cannot write: not an identifier ([A-Za-z0-9_.-]+) " + Quoted(id)
                                                 : "cannot write: not an identifier ([A-Za-z0-9_.:-]+) " + Quoted(id)));
      }
    }
  }
  WriteFileAtomically(path, [&](std::ostream& out) {
    for (size_t i = 0; i < std::size(kRequiredColumns); ++i) out << (i ? "," : "") << kRequiredColumns[i];
    if (any_unstabilised) {
      for (const char* c : kAttitudeColumns) out << "," << c;
    }
    out << "\n";
    long index = 0;
    for (const Plot& p : log.plots) {
      if (p.radar < 0 || static_cast<size_t>(p.radar) >= log.radar_ids.size()) {
        fail(index, "radar", "index " + std::to_string(p.radar) + " outside radar_ids");
      }
      if (p.target < 0 || static_cast<size_t>(p.target) >= log.target_ids.size()) {
        fail(index, "target", "index " + std::to_string(p.target) + " outside target_ids");
      }
      // Never write what ReadPlotLog would reject.
      if (p.measured.range < 0.0) fail(index, "range_m", "negative range " + FormatDouble(p.measured.range));
      if (!(p.measured.range >= kMinPlotRangeM)) {
        fail(index, "range_m", RangeBelowMinimum("(" + FormatDouble(p.measured.range) + ")"));
      }
      if (std::abs(p.measured.elevation) > DegToRad(90.0)) {
        fail(index, "elevation_deg", "elevation outside [-90, 90] degrees (" +
                                         FormatDouble(RadToDeg(p.measured.elevation)) + ")");
      }
      if (std::abs(p.radar_position.lat_deg) > 90.0) {
        fail(index, "lat_deg", "latitude outside [-90, 90] degrees (" + FormatDouble(p.radar_position.lat_deg) + ")");
      }
      const auto number = [&](double x, const char* field) {
        if (!std::isfinite(x)) fail(index, field, "not finite (" + FormatDouble(x) + ")");
        return FormatDouble(x);
      };
      out << number(p.time_s, "time_s") << ',' << log.radar_ids[p.radar] << ',' << log.target_ids[p.target]
          << ',' << number(p.measured.range, "range_m") << ','
          << number(std::isfinite(p.measured.azimuth) ? AzimuthDegreesForFile(p.measured.azimuth)
                                                      : p.measured.azimuth,
                    "azimuth_deg")
          << ',' << number(DegreesForFile(p.measured.elevation), "elevation_deg") << ','
          << number(p.radar_position.lat_deg, "lat_deg") << ',' << number(p.radar_position.lon_deg, "lon_deg")
          << ',' << number(p.radar_position.height_m, "height_m");
      if (any_unstabilised) {
        if (p.attitude.stabilized) {
          out << ",,,";
        } else {
          out << ',' << number(DegreesForFile(p.attitude.heading), "heading_deg") << ','
              << number(DegreesForFile(p.attitude.pitch), "pitch_deg") << ','
              << number(DegreesForFile(p.attitude.roll), "roll_deg");
        }
      }
      out << '\n';
      ++index;
    }
  });
}

}  // namespace radreg
