// The block-wise, multi-threaded plot log reader (io/plot_log.cc, CsvLines
// and CsvReader of io/csv_util) against straightforward references: the
// plots bit for bit against a line-by-line strtod parse, the line splitting
// against fast-cpp-csv-parser's io::LineReader (what radreg read with
// before), and the error reported against a sequential reading, whatever
// the threads, the block size and the part size.
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

// fast-cpp-csv-parser copies file names with strncpy into fixed buffers;
// GCC's -Wstringop-truncation flags that inside the library header.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wstringop-truncation"
#include <libfccp/csv.h>
#pragma GCC diagnostic pop

#include <gtest/gtest.h>

#include "io/csv_util.h"
#include "util/input_error.h"
#include "io/plot_log.h"
#include "model/angles.h"
#include "support/test_support.h"

namespace radreg {
namespace {

namespace fs = std::filesystem;
using ::radreg::testing::SourcePath;
using ::radreg::testing::TempDir;
using ::radreg::testing::WriteText;

// ---- The reference parse -------------------------------------------------------

std::string_view TrimBlanks(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

std::vector<std::string> SplitCommas(std::string_view line) {
  std::vector<std::string> fields;
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    fields.emplace_back(TrimBlanks(line.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) return fields;
    start = comma + 1;
  }
}

double Strtod(const std::string& text) {
  char* end = nullptr;
  const double x = std::strtod(text.c_str(), &end);  // glibc: correctly rounded
  EXPECT_EQ(end, text.c_str() + text.size()) << text;
  EXPECT_TRUE(std::isfinite(x)) << text;
  return x;
}

// A valid plot log (no error handling) read the plain way: the whole file,
// line by line, numbers by strtod.
PlotLog ReferenceParse(const std::string& path) {
  std::string text = testing::ReadBytes(path);
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);
  PlotLog log;
  log.source = path;
  std::map<std::string, int> column;
  std::map<std::string, int> radars, targets;
  std::istringstream in(text);
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string_view trimmed = TrimBlanks(line);
    if (trimmed.empty() || trimmed.front() == '#') continue;
    const std::vector<std::string> f = SplitCommas(line);
    if (column.empty()) {
      for (size_t i = 0; i < f.size(); ++i) column[f[i]] = static_cast<int>(i);
      continue;
    }
    const auto at = [&](const char* name) -> std::string {
      const auto it = column.find(name);
      return it == column.end() ? std::string() : f.at(static_cast<size_t>(it->second));
    };
    const auto id = [](const std::string& s, std::vector<std::string>* ids, std::map<std::string, int>* index) {
      const auto it = index->find(s);
      if (it != index->end()) return it->second;
      ids->push_back(s);
      return (*index)[s] = static_cast<int>(ids->size()) - 1;
    };
    Plot p;
    p.line = number;
    p.time_s = Strtod(at("time_s"));
    p.radar = id(at("radar"), &log.radar_ids, &radars);
    p.target = id(at("target"), &log.target_ids, &targets);
    p.measured = {Strtod(at("range_m")), WrapTwoPi(DegToRad(Strtod(at("azimuth_deg")))),
                  DegToRad(Strtod(at("elevation_deg")))};
    p.radar_position = {Strtod(at("lat_deg")), Strtod(at("lon_deg")), Strtod(at("height_m"))};
    if (!at("heading_deg").empty()) {
      p.attitude = {false, DegToRad(Strtod(at("heading_deg"))), DegToRad(Strtod(at("pitch_deg"))),
                    DegToRad(Strtod(at("roll_deg")))};
    }
    log.plots.push_back(p);
  }
  return log;
}

uint64_t Bits(double x) {
  uint64_t b;
  std::memcpy(&b, &x, sizeof b);
  return b;
}

// Equal bit for bit (-0 is not 0).
::testing::AssertionResult SamePlots(const PlotLog& a, const PlotLog& b) {
  if (a.radar_ids != b.radar_ids) return ::testing::AssertionFailure() << "radar ids differ";
  if (a.target_ids != b.target_ids) return ::testing::AssertionFailure() << "target ids differ";
  if (a.plots.size() != b.plots.size()) {
    return ::testing::AssertionFailure() << a.plots.size() << " plots against " << b.plots.size();
  }
  for (size_t k = 0; k < a.plots.size(); ++k) {
    const Plot &p = a.plots[k], &q = b.plots[k];
    const double x[] = {p.time_s, p.measured.range, p.measured.azimuth, p.measured.elevation,
                        p.radar_position.lat_deg, p.radar_position.lon_deg, p.radar_position.height_m,
                        p.attitude.heading, p.attitude.pitch, p.attitude.roll};
    const double y[] = {q.time_s, q.measured.range, q.measured.azimuth, q.measured.elevation,
                        q.radar_position.lat_deg, q.radar_position.lon_deg, q.radar_position.height_m,
                        q.attitude.heading, q.attitude.pitch, q.attitude.roll};
    for (size_t i = 0; i < std::size(x); ++i) {
      if (Bits(x[i]) != Bits(y[i])) {
        return ::testing::AssertionFailure() << "plot " << k << " (line " << p.line << ") value " << i << ": "
                                             << x[i] << " against " << y[i];
      }
    }
    if (p.radar != q.radar || p.target != q.target || p.line != q.line ||
        p.attitude.stabilized != q.attitude.stabilized) {
      return ::testing::AssertionFailure() << "plot " << k << " (line " << p.line << ") differs";
    }
  }
  return ::testing::AssertionSuccess();
}

// The ways of reading compared: threads, blocks and parts, from one
// sequential part per 64 MiB block to many small blocks in many parts.
std::vector<PlotLogReading> Readings() {
  std::vector<PlotLogReading> r;
  for (const int threads : {1, 2, 3, 8}) {
    r.push_back({threads, 0, 0});         // the defaults (parts of >= 1 MiB)
    r.push_back({threads, 0, 4096});      // many parts of one block
    r.push_back({threads, 100000, 1000}); // many blocks of many parts
  }
  r.push_back({2, 1000, 200});  // blocks that grow (a line longer than the block)
  r.push_back({0, 0, 0});       // ReadPlotLog's defaults
  return r;
}

// ---- Awkward numbers ---------------------------------------------------------

// Texts of a number in [lo, hi] in the forms people and programs write:
// exponents, many digits, subnormals, signed zeros, blanks around.
class AwkwardNumbers {
 public:
  explicit AwkwardNumbers(uint32_t seed) : rng_(seed) {}

  std::string Any(double lo, double hi) {
    const double u = unit_(rng_);
    const double x = lo * (1.0 - u) + hi * u;
    char buffer[512];
    switch (pick_(rng_) % 12) {
      case 0:
        std::snprintf(buffer, sizeof buffer, "%.17g", x);
        return buffer;
      case 1:
        std::snprintf(buffer, sizeof buffer, "%.6e", x);
        return buffer;
      case 2:
        std::snprintf(buffer, sizeof buffer, "%.3E", x);
        return buffer;
      case 3:  // more digits than a double holds: rounding from the full text
        std::snprintf(buffer, sizeof buffer, "%.30f", x);
        return buffer;
      case 4:
        std::snprintf(buffer, sizeof buffer, "%.0f.", x);  // "12."
        return buffer;
      case 5:
        std::snprintf(buffer, sizeof buffer, "%+.9g", x);  // a leading '+'
        return buffer;
      case 6:
        std::snprintf(buffer, sizeof buffer, " %.12g\t", x);  // blanks around
        return buffer;
      case 7: {  // a long mantissa written as an integer with a negative exponent
        std::snprintf(buffer, sizeof buffer, "%.25e", x);
        std::string s = buffer;
        const size_t e = s.find('e');
        std::string mantissa = s.substr(0, e);
        const int exponent = std::atoi(s.c_str() + e + 1) - 25;
        mantissa.erase(mantissa.find('.'), 1);
        return mantissa + "e" + std::to_string(exponent);
      }
      default: {
        std::snprintf(buffer, sizeof buffer, "%.15g", x);
        return buffer;
      }
    }
  }

  // A value of [lo, hi] (lo <= 0 <= hi) that is one of the hard cases.
  std::string Hard(double lo, double hi) {
    static const char* const kSmall[] = {"-0", "-0.0", "0", "+0", "4.9e-324", "-4.9e-324", "5e-324",
                                         "2.2250738585072011e-308", "2.2250738585072014e-308",
                                         "1e-320", "2.4703282292062328e-324", "-2.4703282292062328e-324",
                                         "0.000000000000000000000000000000000000001", ".5", "-.25",
                                         "00012.500", "1e+01", "1E1", "8.98846567431158e-308"};
    static const char* const kLarge[] = {"9007199254740993", "9007199254740992.5", "90.000000000000000000001",
                                         "89.9999999999999999999999", "-90", "90", "1.7976931348623157e308",
                                         "123456789012345678901234567890", "1e308", "-1.7976931348623157e+308",
                                         "0.1000000000000000055511151231257827021181583404541015625",
                                         "0.30000000000000004"};
    for (int tries = 0; tries < 100; ++tries) {
      const bool large = pick_(rng_) % 2 == 0;
      const std::string s = large ? kLarge[pick_(rng_) % std::size(kLarge)] : kSmall[pick_(rng_) % std::size(kSmall)];
      const double x = std::strtod(s.c_str(), nullptr);
      if (x >= lo && x <= hi) return s;
    }
    return "0";
  }

  std::string Number(double lo, double hi) { return pick_(rng_) % 4 == 0 ? Hard(lo, hi) : Any(lo, hi); }
  uint32_t Pick() { return pick_(rng_); }

 private:
  std::mt19937 rng_;
  std::uniform_real_distribution<double> unit_{0.0, 1.0};
  std::uniform_int_distribution<uint32_t> pick_;
};

// A valid plot log of `rows` plots with awkward numbers and ids (':' in
// target ids), CRLF and LF lines, comments, blank lines, extra and
// attitude columns in an unusual order, optionally a BOM and no final line end.
std::string AwkwardLog(int rows, uint32_t seed, bool bom, bool final_line_end) {
  AwkwardNumbers num(seed);
  const char* const radars[] = {"R1", "ship-2.radar_A", "R_3"};
  const char* const targets[] = {"S:4CA2B1", "A:0452", "R1:T17", "T.9", "T1", "x:y:z", "T-10"};
  std::string s = bom ? "\xEF\xBB\xBF" : "";
  s += "# an awkward plot log\n";
  s += "radar,target,snr_db,time_s,range_m,azimuth_deg,elevation_deg,heading_deg,pitch_deg,roll_deg,"
       "lat_deg,lon_deg,height_m\r\n";
  for (int k = 0; k < rows; ++k) {
    const uint32_t r = num.Pick();
    if (r % 97 == 0) s += "# comment " + std::to_string(k) + "\n";
    if (r % 89 == 0) s += (r % 2 ? "\n" : " \t \r\n");
    s += radars[num.Pick() % std::size(radars)];
    s += ",";
    s += targets[num.Pick() % std::size(targets)];
    s += "," + std::string(r % 5 == 0 ? "" : "12.5") + ",";
    s += num.Number(-1e7, 1e7) + ",";             // time_s
    s += num.Number(1.0, 4e5) + ",";              // range_m (>= 1)
    s += num.Number(-1e300, 1e300) + ",";         // azimuth_deg (any finite value)
    s += num.Number(-90.0, 90.0) + ",";           // elevation_deg
    if (r % 3 == 0) {                             // unstabilised
      s += num.Number(-720, 720) + "," + num.Number(-30, 30) + "," + num.Number(-30, 30) + ",";
    } else {
      s += r % 2 ? ",,," : " ,\t, ,";
    }
    s += num.Number(-90.0, 90.0) + ",";           // lat_deg
    s += num.Number(-1e308, 1e308) + ",";         // lon_deg
    s += num.Number(-1e4, 1e5);                   // height_m
    const bool last = k + 1 == rows;
    if (!last || final_line_end) s += r % 4 == 0 ? "\r\n" : "\n";
  }
  return s;
}

TEST(PlotLogParallel, AwkwardNumbersReadExactlyAsStrtodWhateverTheThreadsAndBlocks) {
  TempDir dir;
  int case_index = 0;
  for (const auto& [rows, bom, final_line_end] :
       std::vector<std::tuple<int, bool, bool>>{{30000, false, true}, {8000, true, false}, {3, false, false},
                                                {1, true, true}}) {
    const std::string path =
        WriteText(dir, "awkward" + std::to_string(case_index++) + ".csv",
                  AwkwardLog(rows, 1000u + static_cast<uint32_t>(rows), bom, final_line_end));
    const PlotLog reference = ReferenceParse(path);
    ASSERT_EQ(reference.plots.size(), static_cast<size_t>(rows));
    if (rows > 1000) {
      ASSERT_EQ(reference.target_ids.size(), 7u);
    }
    for (const PlotLogReading& how : Readings()) {
      EXPECT_TRUE(SamePlots(ReadPlotLog(path, how), reference))
          << path << " threads " << how.threads << " block " << how.block_bytes << " part " << how.min_part_bytes;
    }
  }
}

// The numbers of the awkward logs cover what they should: signed zeros,
// subnormals, values that need all their digits.
TEST(PlotLogParallel, AwkwardLogHoldsTheHardCases) {
  TempDir dir;
  const std::string path = WriteText(dir, "awkward.csv", AwkwardLog(20000, 7, false, true));
  const PlotLog log = ReadPlotLog(path);
  int negative_zero = 0, subnormal = 0, unstabilised = 0;
  for (const Plot& p : log.plots) {
    for (const double x : {p.time_s, p.radar_position.lat_deg, p.radar_position.lon_deg, p.radar_position.height_m}) {
      negative_zero += x == 0.0 && std::signbit(x);
      subnormal += std::fpclassify(x) == FP_SUBNORMAL;
    }
    unstabilised += !p.attitude.stabilized;
  }
  EXPECT_GT(negative_zero, 50);
  EXPECT_GT(subnormal, 50);
  EXPECT_GT(unstabilised, 5000);
  EXPECT_EQ(log.target_ids.size(), 7u);
}

TEST(PlotLogParallel, ShippedPlotLogsReadExactlyAsStrtod) {
  int logs = 0;
  for (const auto& e : fs::recursive_directory_iterator(SourcePath("data"))) {
    if (!e.is_regular_file() || e.path().extension() != ".csv") continue;
    const std::string head = testing::ReadBytes(e.path().string()).substr(0, 4096);
    if (head.find("time_s") == std::string::npos || head.find("range_m") == std::string::npos) continue;
    const PlotLog reference = ReferenceParse(e.path().string());
    ASSERT_FALSE(reference.plots.empty()) << e.path();
    for (const PlotLogReading& how : Readings()) {
      EXPECT_TRUE(SamePlots(ReadPlotLog(e.path().string(), how), reference)) << e.path() << " threads " << how.threads;
    }
    ++logs;
  }
  EXPECT_GE(logs, 1);
}

// ---- Errors: the first bad line, named as a sequential reading names it ----------

std::string ErrorOf(const std::string& path, const PlotLogReading& how) {
  try {
    ReadPlotLog(path, how);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// A valid log of `rows` rows, one line each (line k + 2 for row k).
std::vector<std::string> ValidLines(int rows) {
  std::vector<std::string> lines = {"time_s,radar,target,range_m,azimuth_deg,elevation_deg,lat_deg,lon_deg,height_m"};
  for (int k = 0; k < rows; ++k) {
    lines.push_back(std::to_string(k) + ".25,R" + std::to_string(k % 3) + ",A:" + std::to_string(k % 50) +
                    ",78000.5,50.25,3.5,40.125,116.0625," + std::to_string(k % 1000));
  }
  return lines;
}

std::string Join(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

TEST(PlotLogParallel, ErrorsNameTheFirstBadLineWhateverTheThreadsAndBlocks) {
  TempDir dir;
  const int rows = 25000;
  struct Case {
    std::vector<std::pair<int, std::string>> bad;  // (line, its text)
    std::string expected;                          // after "<path>:"
  };
  const std::string row = "1,R1,T1,1000,10,1,40,116,10";
  const std::vector<Case> cases = {
      {{{18001, "1,R1,T1,1000,abc,1,40,116,10"}}, "18001: azimuth_deg: not a number \"abc\""},
      // Two bad lines in different parts: the first is reported.
      {{{21000, "1,R1,T1,1000,10,1,40,116,1e999"}, {12345, "1,R1,T 1,1000,10,1,40,116,10"}},
       "12345: target: not an identifier ([A-Za-z0-9_.:-]+) \"T 1\""},
      {{{24999, "1,R1,T1,1000,10,91,40,116,10"}, {25001, "1,R1,T1"}},
       "24999: elevation_deg: elevation outside [-90, 90] degrees \"91\""},
      {{{25001, "1,R1,T1,1000,10,1,40"}}, "25001: lon_deg: too few fields (7, the header has 9)"},
      {{{20002, row + ",5"}}, "20002: too many fields (10, the header has 9)"},
      {{{15000, "1,R1,T1,0.5,10,1,40,116,10"}}, "15000: range_m: range below 1 m \"0.5\""},
      {{{15001, "1,R1,T1,-1,10,1,40,116,10"}}, "15001: range_m: negative range \"-1\""},
      {{{19000, "1,R1,T1,1000\r,10,1,40,116,10"}},
       "19000: a carriage return inside a line: CR-only line endings are not supported"},
      // A NUL ends a line's text, as it did: the rest of this row is gone.
      {{{15000, std::string("1,R1,T1,1000,10,1\0,40,116,10", 28)}},
       "15000: lat_deg: too few fields (6, the header has 9)"},
      {{{17000, "# a comment is no error, 1,2,3"}, {17003, "nan,R1,T1,1000,10,1,40,116,10"}},
       "17003: time_s: not finite \"nan\""},
      // A line of 16 MiB: "longer than 16 MiB" at its line.
      {{{16000, std::string(kMaxCsvLineBytes, 'x')}, {24000, "1,R1"}},
       "16000: a line longer than 16 MiB: not a CSV file, or one without line ends (endless?)"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> lines = ValidLines(rows);
    for (const auto& [line, text] : c.bad) lines.at(static_cast<size_t>(line - 1)) = text;
    const std::string path = WriteText(dir, "bad.csv", Join(lines));
    const std::string expected = path + ":" + c.expected;
    for (const PlotLogReading& how : Readings()) {
      const std::string message = ErrorOf(path, how);
      EXPECT_EQ(message.substr(0, std::min(message.size(), expected.size())), expected)
          << "threads " << how.threads << " block " << how.block_bytes << " part " << how.min_part_bytes;
    }
  }
  // A line of one byte less than 16 MiB is read (and then is a bad row).
  std::vector<std::string> lines = ValidLines(100);
  lines[50] = std::string(kMaxCsvLineBytes - 1, 'x');
  const std::string path = WriteText(dir, "long.csv", Join(lines));
  EXPECT_EQ(ErrorOf(path, {2, 0, 0}).rfind(path + ":51: radar: too few fields (1, the header has 9)", 0), 0u);
}

// The same valid log, bytes for bytes the same plots with any blocks and
// threads, from ids first seen in a later part (numbered in file order).
TEST(PlotLogParallel, IdsAreNumberedInOrderOfFirstAppearanceInTheFile) {
  TempDir dir;
  std::vector<std::string> lines = ValidLines(30000);
  // New ids only late in the file, and in the reverse order in a later part.
  lines[20000] = "1,Rlate,B:2,1000,10,1,40,116,10";
  lines[29000] = "1,Rlater,B:1,1000,10,1,40,116,10";
  lines[29500] = "1,Rlater,B:2,1000,10,1,40,116,10";
  const std::string path = WriteText(dir, "ids.csv", Join(lines));
  const PlotLog reference = ReferenceParse(path);
  EXPECT_EQ(reference.radar_ids.back(), "Rlater");
  EXPECT_EQ(reference.target_ids[reference.target_ids.size() - 2], "B:2");
  for (const PlotLogReading& how : Readings()) EXPECT_TRUE(SamePlots(ReadPlotLog(path, how), reference));
}

// ---- Line splitting against io::LineReader -----------------------------------------

// The records (line number, text) that radreg's reader before this one
// gave: io::LineReader's lines, a CR inside a line refused, blanks and
// comments passed over. -1 and the message on an error.
std::vector<std::pair<long, std::string>> LineReaderRecords(const std::string& text) {
  std::vector<std::pair<long, std::string>> records;
  io::LineReader reader("text", text.data(), text.data() + text.size());
  try {
    while (char* raw = reader.next_line()) {
      const std::string line(raw);
      const long number = static_cast<long>(reader.get_file_line());
      if (line.find('\r') != std::string::npos) {
        records.emplace_back(-number, "CR");
        return records;
      }
      const std::string_view trimmed = TrimBlanks(line);
      if (trimmed.empty() || trimmed.front() == '#') continue;
      records.emplace_back(number, line);
    }
  } catch (const io::error::line_length_limit_exceeded&) {
    records.emplace_back(-static_cast<long>(reader.get_file_line()), "long");
  }
  return records;
}

std::vector<std::pair<long, std::string>> CsvLinesRecords(const std::string& text) {
  std::vector<std::pair<long, std::string>> records;
  CsvLines lines(text, 0);
  try {
    std::string_view line;
    while (lines.NextRecord(&line)) records.emplace_back(lines.line(), std::string(line));
  } catch (const CsvLineError& e) {
    records.emplace_back(-e.line, e.what.find("carriage") != std::string::npos ? "CR" : "long");
  }
  return records;
}

TEST(PlotLogParallel, LinesSplitAsIoLineReaderSplitThem) {
  std::mt19937 rng(16);
  const char alphabet[] = {'a', 'b', ',', '\n', '\n', '\r', '\0', ' ', '\t', '#', '1'};
  for (int k = 0; k < 5000; ++k) {
    std::string text(rng() % 40, ' ');
    for (char& c : text) c = alphabet[rng() % std::size(alphabet)];
    ASSERT_EQ(CsvLinesRecords(text), LineReaderRecords(text)) << ::testing::PrintToString(text);
  }
  // At the 16 MiB bound, with and without a line end, with a CR.
  for (const size_t n : {kMaxCsvLineBytes - 2, kMaxCsvLineBytes - 1, kMaxCsvLineBytes, kMaxCsvLineBytes + 1}) {
    for (const char* end : {"", "\n", "\r\n", "\nab\n"}) {
      const std::string text = "h\n" + std::string(n, 'x') + end;
      ASSERT_EQ(CsvLinesRecords(text), LineReaderRecords(text)) << n << " " << std::strlen(end);
    }
  }
}

}  // namespace
}  // namespace radreg

namespace radreg {
namespace {

int OpenDescriptors() {
  int n = 0;
  for ([[maybe_unused]] const auto& e : std::filesystem::directory_iterator("/proc/self/fd")) ++n;
  return n;
}

// A file refused while its header is read (empty, a column named twice)
// leaves no descriptor open: the constructor that throws closes it (it
// leaked one per call, and the fuzzers ran out of descriptors).
TEST(CsvReaderDescriptors, RefusedFilesLeaveNoDescriptorOpen) {
  ::radreg::testing::TempDir tmp;
  const std::string empty = ::radreg::testing::WriteText(tmp, "empty.csv", "");
  const std::string twice = ::radreg::testing::WriteText(tmp, "twice.csv", "time_s,time_s\n1,2\n");
  const std::string bad_row = ::radreg::testing::WriteText(
      tmp, "bad.csv", "time_s,radar,target,range_m,azimuth_deg,elevation_deg,lat_deg,lon_deg,height_m\nx\n");
  const int before = OpenDescriptors();
  for (int i = 0; i < 50; ++i) {
    EXPECT_THROW(CsvReader r(empty), InputError);
    EXPECT_THROW(CsvReader r(twice), InputError);
    EXPECT_THROW(ReadPlotLog(empty), InputError);
    EXPECT_THROW(ReadPlotLog(bad_row), InputError);
  }
  EXPECT_EQ(OpenDescriptors(), before);
}

}  // namespace
}  // namespace radreg
