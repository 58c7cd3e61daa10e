// What radreg's CSV readers share (SPEC §5.1, §5.5), and the number text of
// every io/ reader and writer.
//
// CSV dialect (SPEC §5.1): UTF-8 (a BOM is skipped), comma-separated, one
// header line naming the columns in any order, '#' as the first non-blank
// character of a line makes it a comment, LF or CRLF line ends (CR-only
// line ends are refused; a line is at most 16 MiB). Spaces and tabs around
// a field are trimmed. Quoting is not supported: no radreg field
// (identifiers [A-Za-z0-9_.-]+ and numbers) can contain a comma or a quote,
// so a quoted field fails its own check with a clear message. Lines that
// hold nothing but blanks carry no field and are passed over; every other
// line must have exactly as many fields as the header.
//
// Every error is an InputError "<file>:<line>: <column>: <what>" with the
// offending text quoted, e.g.  plots.csv:17: azimuth_deg: not a number "abc".
#ifndef RADREG_IO_CSV_UTIL_H_
#define RADREG_IO_CSV_UTIL_H_

#include <sys/types.h>

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "util/input_error.h"

namespace radreg {

// ---- Number text -----------------------------------------------------------

enum class NumberStatus { kOk, kNotANumber, kNotFinite, kOutOfRange };

// The one strict number parser of radreg's text readers: the whole of
// `text` must be a decimal floating-point number (std::from_chars, general
// format; an optional leading '+' is accepted), finite and within the range
// of a double. Leading/trailing blanks are NOT trimmed here.
NumberStatus ParseNumber(std::string_view text, double* value);

// "not a number", "not finite", "out of range" (empty for kOk).
std::string NumberStatusText(NumberStatus status);

// `text` in double quotes, shortened to 60 characters with "..." if longer,
// for error messages.
std::string Quoted(std::string_view text);

// True if `text` matches [A-Za-z0-9_.-]+ (SPEC §5.1 identifiers: radar ids,
// parameter names).
bool IsIdentifier(std::string_view text);
// True if `text` matches [A-Za-z0-9_.:-]+ (SPEC §5.1 target ids, which may
// carry the `:` of the ids that §7's import gives: S:4CA2B1, A:0452, R1:T17).
bool IsTargetId(std::string_view text);

// The degrees to write for an angle held in radians, chosen so that the
// reader's DegToRad (model/angles.h) gives back exactly `radians`: among
// the doubles within a few ulps of RadToDeg(radians) that map back exactly,
// the one with the shortest FormatDouble text (then the nearest). When no
// double maps back exactly (possible: the degree doubles are coarser than
// the radian doubles in parts of some binades) RadToDeg(radians) itself,
// which reads back within one ulp. Non-finite input is returned unchanged.
double DegreesForFile(double radians);

// ---- CSV reading -----------------------------------------------------------

// A line of a CSV file holds fewer bytes than this (its '\n' not counted,
// a CR before it counted): a longer one is refused, so that memory stays
// bounded on an endless file (/dev/zero) or one without line ends.
inline constexpr size_t kMaxCsvLineBytes = size_t{1} << 24;

// A bad line, before the file name is added: what CsvLines and CsvRow
// throw, so that a part of a file parsed on its own (on another thread,
// its lines counted from the part's start) can report it once the number
// of lines before the part is known. `line` is 1-based within the text
// given to CsvLines plus its `line_before`; `column` may be empty.
struct CsvLineError {
  long line = 0;
  std::string column;
  std::string what;
};

// The lines of a text in memory, as CsvReader reads them: split at '\n'
// (the last one may lack it), one '\r' before the '\n' dropped, the line
// cut at its first NUL byte. CsvLineError for a line of kMaxCsvLineBytes
// or more, and for a '\r' left inside a line (CR-only line ends).
class CsvLines {
 public:
  // `line_before`: the number of lines of the file before `text`.
  CsvLines(std::string_view text, long line_before)
      : p_(text.data()), end_(text.data() + text.size()), line_(line_before) {}

  // The next line that is neither blank nor a comment (see the dialect
  // above); false at the end of the text.
  bool NextRecord(std::string_view* line);
  // The line number of the last line read (every line counts, comments and
  // blank lines too); after the end, `line_before` + the lines of the text.
  long line() const { return line_; }
  const char* position() const { return p_; }  // the first byte not read

 private:
  const char* p_;
  const char* end_;
  long line_;
};

// The trimmed fields of one data row, checked against the header's column
// count; the field accessors of CsvReader below, throwing CsvLineError.
class CsvRow {
 public:
  // `columns`: the header's column names ("" for an unnamed column); must
  // outlive the row.
  explicit CsvRow(const std::vector<std::string>* columns) : columns_(columns) {}

  // Splits `text` (a record of CsvLines) into fields. CsvLineError if it
  // has too few fields (naming the first missing column) or too many.
  void Split(std::string_view text, long line);
  long line() const { return line_; }

  std::string_view Field(int column) const {
    return column < 0 ? std::string_view() : fields_[static_cast<size_t>(column)];
  }
  double Number(int column) const;
  std::string_view Identifier(int column) const;
  std::string_view TargetId(int column) const;

  // The header's name of `column`, or "column <n>" (1-based) if unnamed.
  std::string ColumnName(int column) const;
  [[noreturn]] void Fail(int column, const std::string& what) const;
  [[noreturn]] void Fail(const std::string& column_name, const std::string& what) const;

 private:
  const std::vector<std::string>* columns_;
  std::vector<std::string_view> fields_;
  long line_ = 0;
};

// Reads one CSV file in large blocks (64 MiB: memory stays bounded, also
// on a pipe or a device) and splits its lines and fields itself (CsvLines,
// CsvRow): columns come in any order, some are optional and extra ones are
// ignored. A directory is refused by name.
class CsvReader {
 public:
  // Opens `path` and reads its header (the first line that is neither a
  // comment nor blank). InputError if the file cannot be opened, has no
  // header line ("empty file"), or names a column twice.
  // `block_bytes` (0: 64 MiB, four times the longest line) is for tests of
  // the block joins; a block too small for a line grows to 64 MiB.
  explicit CsvReader(const std::string& path, size_t block_bytes = 0);
  ~CsvReader();
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;

  const std::string& path() const { return path_; }
  long header_line() const { return header_line_; }
  const std::vector<std::string>& columns() const { return columns_; }

  // Index of a column in the header, or -1.
  int Column(const std::string& name) const;
  // Index of a column that must be there; else InputError
  // "<file>:<header line>: <name>: missing required column".
  int RequireColumn(const std::string& name) const;

  // Advances to the next data row (skipping comments and blank lines).
  // False at the end of the file. InputError if the row has too few fields
  // (naming the first missing column) or more fields than the header.
  bool NextRow();
  long line() const { return line_; }  // 1-based line of the current row

  // The rest of the file, for a reader that parses it itself (in parts, in
  // parallel: io/plot_log.cc) with CsvLines and CsvRow instead of NextRow:
  // calls parse(text, line_before) for each block of the remaining whole
  // lines, in file order, with the number of the file's lines before it;
  // `parse` returns the number of lines of `text` (what CsvLines counted:
  // line() - line_before at its end). The text is valid during the call.
  // No NextRow after this. InputError for a line too long for a block.
  void ParseRest(const std::function<long(std::string_view text, long line_before)>& parse);

  // An InputError "<file>:<line>: <column>: <what>" from a CsvLineError
  // whose line is the file's.
  InputError Error(const CsvLineError& e) const;

  // The trimmed text of a column of the current row ("" for column -1,
  // i.e. an optional column that the header lacks).
  std::string_view Field(int column) const { return row_.Field(column); }
  // The column's value as a strict finite number (ParseNumber).
  double Number(int column) const;
  // The column's value, which must be an identifier ([A-Za-z0-9_.-]+).
  std::string Identifier(int column) const;
  // The column's value, which must be a target id ([A-Za-z0-9_.:-]+).
  std::string TargetId(int column) const;

  // Throws InputError "<file>:<current line>: <column name>: <what>".
  [[noreturn]] void Fail(int column, const std::string& what) const;
  [[noreturn]] void Fail(const std::string& column_name, const std::string& what) const;

 private:
  void ReadHeader(size_t block_bytes);  // the constructor's part after the open
  // Moves the unread bytes to the front of the buffer and reads on until
  // the buffer is full or the file ends; sets complete_ after the last
  // whole line. False when nothing is left.
  bool Fill();
  bool ReadRecord(std::string_view* text);  // next non-comment, non-blank line

  std::string path_;
  int fd_ = -1;
  std::unique_ptr<char[]> buffer_;
  size_t capacity_ = 0;
  size_t begin_ = 0;     // first unread byte
  size_t complete_ = 0;  // end of the whole lines in the buffer
  size_t end_ = 0;       // end of the bytes read
  bool eof_ = false;
  bool seekable_ = false;  // a regular file: read with pread at offset_
  off_t offset_ = 0;
  bool started_ = false;  // the first block was read (BOM handled)
  long lines_before_ = 0;  // lines of the file before begin_
  std::unique_ptr<CsvLines> lines_;  // over [begin_, complete_)
  std::vector<std::string> columns_;
  std::map<std::string, int> index_;
  long header_line_ = 0;
  long line_ = 0;
  CsvRow row_{&columns_};
};

}  // namespace radreg

#endif  // RADREG_IO_CSV_UTIL_H_
