#include "io/reference_io.h"

#include <cmath>
#include <iterator>
#include <ostream>
#include <string>
#include <utility>

#include "io/atomic_file.h"
#include "io/csv_util.h"
#include "util/input_error.h"

namespace radreg {
namespace {

constexpr const char* kColumns[] = {"time_s",   "target",           "lat_deg",         "lon_deg",
                                    "height_m", "sigma_horizontal_m", "sigma_vertical_m"};
enum Column { kTime, kTarget, kLat, kLon, kHeight, kSigmaH, kSigmaV };

// Why a report is not valid, naming the column; empty if it is.
std::pair<int, std::string> Invalid(const ReferenceReport& r) {
  const double numbers[] = {r.time_s, r.position.lat_deg, r.position.lon_deg, r.position.height_m,
                            r.sigma_horizontal_m, r.sigma_vertical_m};
  const int columns[] = {kTime, kLat, kLon, kHeight, kSigmaH, kSigmaV};
  for (size_t i = 0; i < std::size(numbers); ++i) {
    if (!std::isfinite(numbers[i])) return {columns[i], "not finite (" + FormatDouble(numbers[i]) + ")"};
  }
  if (!IsTargetId(r.target)) return {kTarget, "not an identifier ([A-Za-z0-9_.:-]+) " + Quoted(r.target)};
  if (std::abs(r.position.lat_deg) > 90.0) {
    return {kLat, "latitude outside [-90, 90] degrees (" + FormatDouble(r.position.lat_deg) + ")"};
  }
  if (!(r.sigma_horizontal_m > 0.0)) return {kSigmaH, "must be > 0, got " + FormatDouble(r.sigma_horizontal_m)};
  if (!(r.sigma_vertical_m > 0.0)) return {kSigmaV, "must be > 0, got " + FormatDouble(r.sigma_vertical_m)};
  // As a radar's noise σ (io/sensors_io.cc): beyond these a σ in metres
  // means nothing, or its square leaves the solver's arithmetic (1e-300).
  const char* const why = " m (a position's σ beyond it means nothing, below it the solver divides by a square that "
                          "leaves its arithmetic), got ";
  const std::pair<int, double> sigmas[] = {{kSigmaH, r.sigma_horizontal_m}, {kSigmaV, r.sigma_vertical_m}};
  for (const auto& [column, sigma] : sigmas) {
    if (!(sigma >= 1e-6 && sigma <= 1e7)) return {column, "must be in [1e-06, 1e+07]" + (why + FormatDouble(sigma))};
  }
  return {-1, ""};
}

}  // namespace

ReferenceLog ReadReferenceLog(const std::string& path) {
  CsvReader csv(path);
  int c[std::size(kColumns)];
  for (size_t i = 0; i < std::size(kColumns); ++i) c[i] = csv.RequireColumn(kColumns[i]);
  ReferenceLog log;
  log.source = path;
  while (csv.NextRow()) {
    ReferenceReport r;
    r.time_s = csv.Number(c[kTime]);
    r.target = csv.TargetId(c[kTarget]);
    r.position.lat_deg = csv.Number(c[kLat]);
    r.position.lon_deg = csv.Number(c[kLon]);
    r.position.height_m = csv.Number(c[kHeight]);
    r.sigma_horizontal_m = csv.Number(c[kSigmaH]);
    r.sigma_vertical_m = csv.Number(c[kSigmaV]);
    r.line = csv.line();
    const auto [column, what] = Invalid(r);
    if (column >= 0) csv.Fail(c[column], what);
    log.reports.push_back(r);
  }
  if (log.reports.empty()) {
    throw InputError(InputErrorMessage(path, csv.header_line(), "", "no reports (only a header line)"));
  }
  return log;
}

void WriteReferenceLog(const std::string& path, const ReferenceLog& log) {
  for (size_t k = 0; k < log.reports.size(); ++k) {
    const auto [column, what] = Invalid(log.reports[k]);
    if (column >= 0) {
      throw InputError(InputErrorMessage(path, 0, kColumns[column],
                                         "cannot write report " + std::to_string(k) + ": " + what));
    }
  }
  WriteFileAtomically(path, [&log](std::ostream& out) {
    for (size_t i = 0; i < std::size(kColumns); ++i) out << (i ? "," : "") << kColumns[i];
    out << '\n';
    for (const ReferenceReport& r : log.reports) {
      out << FormatDouble(r.time_s) << ',' << r.target << ',' << FormatDouble(r.position.lat_deg) << ','
          << FormatDouble(r.position.lon_deg) << ',' << FormatDouble(r.position.height_m) << ','
          << FormatDouble(r.sigma_horizontal_m) << ',' << FormatDouble(r.sigma_vertical_m) << '\n';
    }
  });
}

}  // namespace radreg
