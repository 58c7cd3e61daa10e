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

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace io {
class LineReader;  // fast-cpp-csv-parser, <libfccp/csv.h>
}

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

// Reads one CSV file line by line with fast-cpp-csv-parser's io::LineReader
// (which handles the BOM, CRLF and buffering) and splits the fields itself:
// io::CSVReader fixes the column count at compile time, which does not fit
// columns in any order, optional columns and ignored extra columns.
class CsvReader {
 public:
  // Opens `path` and reads its header (the first line that is neither a
  // comment nor blank). InputError if the file cannot be opened, has no
  // header line ("empty file"), or names a column twice.
  explicit CsvReader(const std::string& path);
  ~CsvReader();
  CsvReader(const CsvReader&) = delete;
  CsvReader& operator=(const CsvReader&) = delete;

  const std::string& path() const { return path_; }
  long header_line() const { return header_line_; }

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

  // The trimmed text of a column of the current row ("" for column -1,
  // i.e. an optional column that the header lacks).
  std::string_view Field(int column) const;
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
  bool ReadLine(std::string_view* text);  // next non-comment, non-blank line

  std::string path_;
  std::unique_ptr<io::LineReader> reader_;
  std::vector<std::string> columns_;
  std::map<std::string, int> index_;
  long header_line_ = 0;
  long line_ = 0;
  std::vector<std::string_view> fields_;  // point into the reader's buffer
};

}  // namespace radreg

#endif  // RADREG_IO_CSV_UTIL_H_
