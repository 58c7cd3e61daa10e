#include "io/csv_util.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>
#include <thread>

#include "io/atomic_file.h"
#include "util/input_error.h"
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

// ---- CsvLines, CsvRow ----------------------------------------------------------

namespace {

constexpr const char kLineTooLong[] =
    "a line longer than 16 MiB: not a CSV file, or one without line ends (endless?)";

}  // namespace

bool CsvLines::NextRecord(std::string_view* line) {
  while (p_ != end_) {
    const size_t available = static_cast<size_t>(end_ - p_);
    // A '\n' among the first kMaxCsvLineBytes bytes, or the line is too long.
    const char* nl = static_cast<const char*>(std::memchr(p_, '\n', std::min(available, kMaxCsvLineBytes)));
    ++line_;
    const char* const begin = p_;
    size_t length;
    if (nl != nullptr) {
      length = static_cast<size_t>(nl - p_);
      p_ = nl + 1;
    } else {
      if (available >= kMaxCsvLineBytes) throw CsvLineError{line_, "", kLineTooLong};
      length = available;  // the last line, without a line end
      p_ = end_;
    }
    if (length > 0 && begin[length - 1] == '\r') --length;  // CRLF
    // A NUL byte ends the line's text (what a C-string line reader gives).
    if (const void* nul = std::memchr(begin, '\0', length)) length = static_cast<size_t>(static_cast<const char*>(nul) - begin);
    // A CR left inside a line is a CR-only line end (classic Mac OS), which
    // would run every line into one.
    if (std::memchr(begin, '\r', length) != nullptr) {
      throw CsvLineError{line_, "",
                         "a carriage return inside a line: CR-only line endings are not supported (convert the "
                         "file to LF or CRLF line ends)"};
    }
    size_t first = 0;
    while (first < length && (begin[first] == ' ' || begin[first] == '\t')) ++first;
    if (first == length || begin[first] == '#') continue;  // blank or a comment
    *line = std::string_view(begin, length);
    return true;
  }
  return false;
}

void CsvRow::Split(std::string_view text, long line) {
  line_ = line;
  fields_.clear();
  const char* p = text.data();
  const char* const end = text.data() + text.size();
  for (;;) {
    const char* comma = static_cast<const char*>(std::memchr(p, ',', static_cast<size_t>(end - p)));
    const char* field_end = comma == nullptr ? end : comma;
    fields_.push_back(Trim(std::string_view(p, static_cast<size_t>(field_end - p))));
    if (comma == nullptr) break;
    p = comma + 1;
  }
  const size_t columns = columns_->size();
  if (fields_.size() < columns) {
    Fail(static_cast<int>(fields_.size()), "too few fields (" + std::to_string(fields_.size()) +
                                               ", the header has " + std::to_string(columns) +
                                               "): this column and those after it are missing");
  }
  if (fields_.size() > columns) {
    throw CsvLineError{line_, "",
                       "too many fields (" + std::to_string(fields_.size()) + ", the header has " +
                           std::to_string(columns) + ")"};
  }
}

double CsvRow::Number(int column) const {
  const std::string_view text = Field(column);
  double x = 0.0;
  const NumberStatus status = ParseNumber(text, &x);
  if (status != NumberStatus::kOk) Fail(column, NumberStatusText(status) + " " + Quoted(text));
  return x;
}

std::string_view CsvRow::Identifier(int column) const {
  const std::string_view text = Field(column);
  if (!IsIdentifier(text)) Fail(column, "not an identifier ([A-Za-z0-9_.-]+) " + Quoted(text));
  return text;
}

std::string_view CsvRow::TargetId(int column) const {
  const std::string_view text = Field(column);
  if (!IsTargetId(text)) Fail(column, "not an identifier ([A-Za-z0-9_.:-]+) " + Quoted(text));
  return text;
}

std::string CsvRow::ColumnName(int column) const {
  const std::string name = column >= 0 && static_cast<size_t>(column) < columns_->size()
                               ? (*columns_)[static_cast<size_t>(column)]
                               : std::string();
  return name.empty() ? "column " + std::to_string(column + 1) : name;
}

void CsvRow::Fail(int column, const std::string& what) const { Fail(ColumnName(column), what); }

void CsvRow::Fail(const std::string& column_name, const std::string& what) const {
  throw CsvLineError{line_, column_name, what};
}

// ---- CsvReader ---------------------------------------------------------------

namespace {

// The block a CsvReader reads: four times the longest line, so that a
// block always holds a whole line (or shows that the line is too long).
constexpr size_t kBlockBytes = 4 * kMaxCsvLineBytes;
// The smallest buffer (a small regular file gets one its size).
constexpr size_t kMinBufferBytes = size_t{1} << 16;

// A read of at least this many bytes is split between two threads.
constexpr size_t kParallelReadBytes = size_t{1} << 23;

// Reads up to `size` bytes at `offset` (pread; -1: read at the current
// position) until `size` or the end of the file; sets *error to errno on
// failure.
size_t ReadAt(int fd, char* data, size_t size, off_t offset, int* error) {
  size_t done = 0;
  while (done < size) {
    const ssize_t n = offset < 0 ? ::read(fd, data + done, size - done)
                                 : ::pread(fd, data + done, size - done, offset + static_cast<off_t>(done));
    if (n < 0) {
      if (errno == EINTR) continue;
      *error = errno;
      break;
    }
    if (n == 0) break;
    done += static_cast<size_t>(n);
  }
  return done;
}

}  // namespace

CsvReader::CsvReader(const std::string& path, size_t block_bytes) : path_(path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(InputErrorMessage(path, 0, "", "cannot open: is a directory, not a CSV file"));
  }
  fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd_ < 0) {
    const int error = errno;
    throw InputError(InputErrorMessage(path, 0, "", std::string("cannot open: ") + std::strerror(error)));
  }
  // The destructor does not run when the constructor throws: the
  // descriptor is closed here then (an empty file or a bad header opened
  // and leaked one per call; the fuzzers ran out of descriptors).
  try {
    ReadHeader(block_bytes);
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
}

void CsvReader::ReadHeader(size_t block_bytes) {
  const std::string& path = path_;
  // A regular file gets a buffer of its size (when smaller than a block);
  // anything else (a pipe, a device) a whole block.
  capacity_ = kBlockBytes;
  struct stat st {};
  if (::fstat(fd_, &st) == 0 && S_ISREG(st.st_mode)) {
    seekable_ = true;
    if (static_cast<size_t>(st.st_size) < kBlockBytes) {
      capacity_ = std::max(kMinBufferBytes, static_cast<size_t>(st.st_size) + 1);
    }
  }
  if (block_bytes > 0) capacity_ = std::min(std::max(block_bytes, size_t{16}), kBlockBytes);
  buffer_.reset(new char[capacity_]);  // not zeroed: pages are touched only as they are read into
  std::string_view text;
  if (!ReadRecord(&text)) {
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

CsvReader::~CsvReader() {
  if (fd_ >= 0) ::close(fd_);
}

bool CsvReader::Fill() {
  char* const buffer = buffer_.get();
  if (begin_ > 0) {
    std::memmove(buffer, buffer + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
  }
  for (;;) {
    while (!eof_ && end_ < capacity_) {
      const size_t room = capacity_ - end_;
      int error = 0;
      size_t n;
      if (seekable_ && room >= kParallelReadBytes) {
        // Two threads copy the two halves of the room from the page cache.
        const size_t half = room / 2;
        size_t n2 = 0;
        int error2 = 0;
        std::thread second([&] { n2 = ReadAt(fd_, buffer + end_ + half, room - half, offset_ + half, &error2); });
        n = ReadAt(fd_, buffer + end_, half, offset_, &error);
        second.join();
        if (error == 0) error = error2;
        if (n == half) n += n2;  // else the file ended (or shrank) in the first half
      } else {
        n = ReadAt(fd_, buffer + end_, room, seekable_ ? offset_ : -1, &error);
      }
      if (error != 0) {
        throw InputError(InputErrorMessage(path_, 0, "", std::string("cannot read: ") + std::strerror(error)));
      }
      if (n == 0) eof_ = true;
      end_ += n;
      offset_ += static_cast<off_t>(n);
    }
    if (!started_) {  // a UTF-8 byte order mark is skipped
      started_ = true;
      if (end_ >= 3 && buffer[0] == '\xEF' && buffer[1] == '\xBB' && buffer[2] == '\xBF') begin_ = 3;
    }
    if (begin_ == end_) return false;
    if (eof_) {
      complete_ = end_;  // the last line may lack its line end
      return true;
    }
    if (const void* nl = ::memrchr(buffer + begin_, '\n', end_ - begin_)) {
      complete_ = static_cast<size_t>(static_cast<const char*>(nl) - buffer) + 1;
      return true;
    }
    // A full buffer without a line end.
    if (end_ - begin_ >= kMaxCsvLineBytes) {
      throw InputError(InputErrorMessage(path_, lines_before_ + 1, "", kLineTooLong));
    }
    // Only a buffer smaller than a block (a regular file that grew): grow it.
    std::unique_ptr<char[]> bigger(new char[kBlockBytes]);
    std::memcpy(bigger.get(), buffer + begin_, end_ - begin_);
    end_ -= begin_;
    begin_ = 0;
    buffer_ = std::move(bigger);
    capacity_ = kBlockBytes;
    return Fill();
  }
}

bool CsvReader::ReadRecord(std::string_view* text) {
  for (;;) {
    if (lines_ != nullptr) {
      try {
        if (lines_->NextRecord(text)) {
          line_ = lines_->line();
          return true;
        }
      } catch (const CsvLineError& e) {
        throw Error(e);
      }
      lines_before_ = lines_->line();
      line_ = lines_before_;
      lines_.reset();
      begin_ = complete_;
    }
    if (!Fill()) return false;
    lines_ = std::make_unique<CsvLines>(std::string_view(buffer_.get() + begin_, complete_ - begin_), lines_before_);
  }
}

void CsvReader::ParseRest(const std::function<long(std::string_view, long)>& parse) {
  for (;;) {
    size_t from;
    if (lines_ != nullptr) {  // the rest of the block the header was in
      from = static_cast<size_t>(lines_->position() - buffer_.get());
      lines_before_ = lines_->line();
      lines_.reset();
    } else {
      if (!Fill()) return;
      from = begin_;
    }
    if (from < complete_) {
      lines_before_ += parse(std::string_view(buffer_.get() + from, complete_ - from), lines_before_);
    }
    begin_ = complete_;
  }
}

InputError CsvReader::Error(const CsvLineError& e) const {
  return InputError(InputErrorMessage(path_, e.line, e.column, e.what));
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
  if (!ReadRecord(&text)) return false;
  try {
    row_.Split(text, line_);
  } catch (const CsvLineError& e) {
    throw Error(e);
  }
  return true;
}

double CsvReader::Number(int column) const {
  try {
    return row_.Number(column);
  } catch (const CsvLineError& e) {
    throw Error(e);
  }
}

std::string CsvReader::Identifier(int column) const {
  try {
    return std::string(row_.Identifier(column));
  } catch (const CsvLineError& e) {
    throw Error(e);
  }
}

std::string CsvReader::TargetId(int column) const {
  try {
    return std::string(row_.TargetId(column));
  } catch (const CsvLineError& e) {
    throw Error(e);
  }
}

void CsvReader::Fail(int column, const std::string& what) const { Fail(row_.ColumnName(column), what); }

void CsvReader::Fail(const std::string& column_name, const std::string& what) const {
  throw InputError(InputErrorMessage(path_, line_, column_name, what));
}

}  // namespace radreg
