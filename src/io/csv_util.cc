#include "io/csv_util.h"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>

// fast-cpp-csv-parser copies file names with strncpy into fixed buffers;
// GCC's -Wstringop-truncation flags that inside the library header.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#include <libfccp/csv.h>
#pragma GCC diagnostic pop

#include "io/atomic_file.h"
#include "io/input_error.h"
#include "model/angles.h"

namespace radreg {
namespace {

std::string_view Trim(std::string_view s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t')) --e;
  return s.substr(b, e - b);
}

}  // namespace

NumberStatus ParseNumber(std::string_view text, double* value) {
  const char* begin = text.data();
  const char* end = text.data() + text.size();
  // std::from_chars accepts a leading '-' only; allow one '+' as strtod does.
  if (begin != end && *begin == '+') {
    ++begin;
    if (begin != end && (*begin == '-' || *begin == '+')) return NumberStatus::kNotANumber;
  }
  if (begin == end) return NumberStatus::kNotANumber;
  double x = 0.0;
  const std::from_chars_result r = std::from_chars(begin, end, x, std::chars_format::general);
  if (r.ec == std::errc::result_out_of_range) return NumberStatus::kOutOfRange;
  if (r.ec != std::errc() || r.ptr != end) return NumberStatus::kNotANumber;
  if (!std::isfinite(x)) return NumberStatus::kNotFinite;  // "nan", "inf", "infinity"
  *value = x;
  return NumberStatus::kOk;
}

std::string NumberStatusText(NumberStatus status) {
  switch (status) {
    case NumberStatus::kOk:
      return "";
    case NumberStatus::kNotANumber:
      return "not a number";
    case NumberStatus::kNotFinite:
      return "not finite";
    case NumberStatus::kOutOfRange:
      return "out of range";
  }
  return "not a number";
}

std::string Quoted(std::string_view text) {
  constexpr size_t kMax = 60;
  if (text.size() <= kMax) return "\"" + std::string(text) + "\"";
  return "\"" + std::string(text.substr(0, kMax)) + "...\"";
}

namespace {

bool IsIdText(std::string_view text, bool colon) {
  if (text.empty()) return false;
  for (const char c : text) {
    const bool ok = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '-' || (colon && c == ':');
    if (!ok) return false;
  }
  return true;
}

}  // namespace

bool IsIdentifier(std::string_view text) { return IsIdText(text, false); }

bool IsTargetId(std::string_view text) { return IsIdText(text, true); }

double DegreesForFile(double radians) {
  const double nearest = RadToDeg(radians);
  if (!std::isfinite(nearest)) return nearest;
  constexpr int kSteps = 4;
  double below[kSteps + 1], above[kSteps + 1];
  below[0] = above[0] = nearest;
  for (int k = 1; k <= kSteps; ++k) {
    below[k] = std::nextafter(below[k - 1], -std::numeric_limits<double>::infinity());
    above[k] = std::nextafter(above[k - 1], std::numeric_limits<double>::infinity());
  }
  double best = nearest;
  size_t best_length = std::numeric_limits<size_t>::max();
  // Nearest first, so that among equally short texts the nearest wins.
  for (int k = 0; k <= kSteps; ++k) {
    for (const double candidate : {below[k], above[k]}) {
      if (DegToRad(candidate) != radians) continue;
      const size_t length = FormatDouble(candidate).size();
      if (length < best_length) {
        best = candidate;
        best_length = length;
      }
    }
  }
  return best;
}

// ---- CsvReader ---------------------------------------------------------------

CsvReader::CsvReader(const std::string& path) : path_(path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(InputErrorMessage(path, 0, "", "cannot open: is a directory, not a CSV file"));
  }
  FILE* file = std::fopen(path.c_str(), "rb");
  if (file == nullptr) {
    const int error = errno;
    throw InputError(InputErrorMessage(path, 0, "", std::string("cannot open: ") + std::strerror(error)));
  }
  try {
    reader_ = std::make_unique<io::LineReader>(path, file);  // owns `file` from here on
  } catch (const std::exception& e) {
    throw InputError(InputErrorMessage(path, 0, "", std::string("cannot read: ") + e.what()));
  }
  std::string_view text;
  if (!ReadLine(&text)) {
    throw InputError(InputErrorMessage(path, 0, "", "empty file: no header line (and no plots or rows)"));
  }
  header_line_ = line_;
  size_t start = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    const std::string name(Trim(text.substr(start, comma == std::string_view::npos ? std::string_view::npos
                                                                                    : comma - start)));
    if (!name.empty()) {
      if (index_.count(name) != 0) Fail(name, "column named twice in the header");
      index_[name] = static_cast<int>(columns_.size());
    }
    columns_.push_back(name);
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

CsvReader::~CsvReader() = default;

bool CsvReader::ReadLine(std::string_view* text) {
  for (;;) {
    char* raw = nullptr;
    try {
      raw = reader_->next_line();
    } catch (const io::error::line_length_limit_exceeded&) {
      // fast-cpp-csv-parser holds a line in a 16 MiB block: memory stays
      // bounded on an endless file (/dev/zero) or one without line ends.
      throw InputError(InputErrorMessage(path_, static_cast<long>(reader_->get_file_line()), "",
                                         "a line longer than 16 MiB: not a CSV file, or one without line ends "
                                         "(endless?)"));
    } catch (const io::error::base& e) {
      throw InputError(InputErrorMessage(path_, static_cast<long>(reader_->get_file_line()), "",
                                         std::string("cannot read: ") + e.what()));
    }
    if (raw == nullptr) return false;
    line_ = static_cast<long>(reader_->get_file_line());
    const std::string_view line(raw);
    // LineReader splits at LF and drops a CR before it: a CR left inside a
    // line is a CR-only line end (classic Mac OS), which would run every
    // line into one.
    if (line.find('\r') != std::string_view::npos) {
      throw InputError(InputErrorMessage(path_, line_, "",
                                         "a carriage return inside a line: CR-only line endings are not "
                                         "supported (convert the file to LF or CRLF line ends)"));
    }
    const std::string_view trimmed = Trim(line);
    if (trimmed.empty() || trimmed.front() == '#') continue;
    *text = line;
    return true;
  }
}

int CsvReader::Column(const std::string& name) const {
  const auto it = index_.find(name);
  return it == index_.end() ? -1 : it->second;
}

int CsvReader::RequireColumn(const std::string& name) const {
  const int c = Column(name);
  if (c < 0) {
    throw InputError(InputErrorMessage(path_, header_line_, name, "missing required column"));
  }
  return c;
}

bool CsvReader::NextRow() {
  std::string_view text;
  if (!ReadLine(&text)) return false;
  fields_.clear();
  size_t start = 0;
  for (;;) {
    const size_t comma = text.find(',', start);
    fields_.push_back(
        Trim(text.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (fields_.size() < columns_.size()) {
    Fail(static_cast<int>(fields_.size()), "too few fields (" + std::to_string(fields_.size()) +
                                               ", the header has " + std::to_string(columns_.size()) +
                                               "): this column and those after it are missing");
  }
  if (fields_.size() > columns_.size()) {
    throw InputError(InputErrorMessage(path_, line_, "",
                                       "too many fields (" + std::to_string(fields_.size()) +
                                           ", the header has " + std::to_string(columns_.size()) + ")"));
  }
  return true;
}

std::string_view CsvReader::Field(int column) const {
  if (column < 0) return {};
  return fields_.at(static_cast<size_t>(column));
}

double CsvReader::Number(int column) const {
  const std::string_view text = Field(column);
  double x = 0.0;
  const NumberStatus status = ParseNumber(text, &x);
  if (status != NumberStatus::kOk) Fail(column, NumberStatusText(status) + " " + Quoted(text));
  return x;
}

std::string CsvReader::Identifier(int column) const {
  const std::string_view text = Field(column);
  if (!IsIdentifier(text)) Fail(column, "not an identifier ([A-Za-z0-9_.-]+) " + Quoted(text));
  return std::string(text);
}

std::string CsvReader::TargetId(int column) const {
  const std::string_view text = Field(column);
  if (!IsTargetId(text)) Fail(column, "not an identifier ([A-Za-z0-9_.:-]+) " + Quoted(text));
  return std::string(text);
}

void CsvReader::Fail(int column, const std::string& what) const {
  const std::string name = column >= 0 && static_cast<size_t>(column) < columns_.size()
                               ? columns_[static_cast<size_t>(column)]
                               : std::string();
  Fail(name.empty() ? "column " + std::to_string(column + 1) : name, what);
}

void CsvReader::Fail(const std::string& column_name, const std::string& what) const {
  throw InputError(InputErrorMessage(path_, line_, column_name, what));
}

}  // namespace radreg
