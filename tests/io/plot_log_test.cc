// Tests of io/plot_log (SPEC §5.1) and the number text of io/csv_util.
#include "io/plot_log.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/atomic_file.h"
#include "io/csv_util.h"
#include "util/input_error.h"
#include "support/test_support.h"
#include "model/angles.h"

namespace radreg {
namespace {

namespace fs = std::filesystem;
using ::radreg::testing::ReadAll;
using ::radreg::testing::TempDir;
using ::radreg::testing::ThrowsInputError;
using ::radreg::testing::WriteText;

const char kHeader[] = "time_s,radar,target,range_m,azimuth_deg,elevation_deg,lat_deg,lon_deg,height_m";
const char kRow[] = "0,R1,T1,78000.5,50.25,3.5,40,116,10";

// A valid one-plot log with `row` as its only data row (line 2).
std::string OneRow(const std::string& row) { return std::string(kHeader) + "\n" + row + "\n"; }

TEST(PlotLog, ReadsColumnsInAnyOrderWithCommentsAndExtraColumns) {
  TempDir dir;
  const std::string path = WriteText(dir,
                                     "plots.csv",
                                     "# simulated by hand\n"
                                     "radar,snr_db,target,time_s,elevation_deg,azimuth_deg,range_m,height_m,"
                                     "lon_deg,lat_deg\n"
                                     "R2,12,T1,5,2,90,60000,10,116,40\n"
                                     "# a comment between rows\n"
                                     "R1,x,T2,5,-1.5,180,70000,12.5,115.8,40.4\n"
                                     "R2,,T2,10,0,0,1,11,116.5,-40\n");
  const PlotLog log = ReadPlotLog(path);
  EXPECT_EQ(log.source, path);
  ASSERT_EQ(log.plots.size(), 3u);
  EXPECT_EQ(log.radar_ids, (std::vector<std::string>{"R2", "R1"}));  // order of first appearance
  EXPECT_EQ(log.target_ids, (std::vector<std::string>{"T1", "T2"}));

  const Plot& p = log.plots[0];
  EXPECT_EQ(p.line, 3);
  EXPECT_EQ(p.time_s, 5.0);
  EXPECT_EQ(p.radar, 0);
  EXPECT_EQ(p.target, 0);
  EXPECT_EQ(p.measured.range, 60000.0);
  EXPECT_EQ(p.measured.azimuth, DegToRad(90.0));
  EXPECT_EQ(p.measured.elevation, DegToRad(2.0));
  EXPECT_EQ(p.radar_position.lat_deg, 40.0);
  EXPECT_EQ(p.radar_position.lon_deg, 116.0);
  EXPECT_EQ(p.radar_position.height_m, 10.0);
  EXPECT_TRUE(p.attitude.stabilized);

  EXPECT_EQ(log.plots[1].line, 5);
  EXPECT_EQ(log.plots[1].radar, 1);
  EXPECT_EQ(log.plots[1].target, 1);
  EXPECT_EQ(log.plots[1].measured.elevation, DegToRad(-1.5));
  EXPECT_EQ(log.plots[1].radar_position.height_m, 12.5);
  EXPECT_EQ(log.plots[2].line, 6);
  EXPECT_EQ(log.plots[2].radar, 0);
  EXPECT_EQ(log.plots[2].measured.range, 1.0);  // the smallest range allowed (kMinPlotRangeM)
  EXPECT_EQ(log.plots[2].radar_position.lat_deg, -40.0);
}

TEST(PlotLog, WrapsAzimuthToZeroTwoPi) {
  TempDir dir;
  const std::string path = WriteText(dir, "plots.csv",
                                     std::string(kHeader) + "\n0,R1,T1,1000,-90,0,40,116,10\n" +
                                         "0,R1,T1,1000,360,0,40,116,10\n0,R1,T1,1000,725,0,40,116,10\n" +
                                         "0,R1,T1,1000,359.5,0,40,116,10\n");
  const PlotLog log = ReadPlotLog(path);
  ASSERT_EQ(log.plots.size(), 4u);
  EXPECT_NEAR(log.plots[0].measured.azimuth, 1.5 * kPi, 1e-15);
  EXPECT_EQ(log.plots[1].measured.azimuth, 0.0);
  EXPECT_NEAR(log.plots[2].measured.azimuth, DegToRad(5.0), 1e-14);
  EXPECT_EQ(log.plots[3].measured.azimuth, DegToRad(359.5));  // already in range: untouched
  for (const Plot& p : log.plots) {
    EXPECT_GE(p.measured.azimuth, 0.0);
    EXPECT_LT(p.measured.azimuth, 2.0 * kPi);
  }
}

TEST(PlotLog, ReadsUnstabilisedAttitudeInRadians) {
  TempDir dir;
  const std::string path = WriteText(dir, "plots.csv",
                                     std::string(kHeader) + ",heading_deg,pitch_deg,roll_deg\n" +
                                         kRow + ",45,-1.5,2\n" + kRow + ",,,\n" + kRow + ", , ,\t\n");
  const PlotLog log = ReadPlotLog(path);
  ASSERT_EQ(log.plots.size(), 3u);
  EXPECT_FALSE(log.plots[0].attitude.stabilized);
  EXPECT_EQ(log.plots[0].attitude.heading, DegToRad(45.0));
  EXPECT_EQ(log.plots[0].attitude.pitch, DegToRad(-1.5));
  EXPECT_EQ(log.plots[0].attitude.roll, DegToRad(2.0));
  EXPECT_TRUE(log.plots[1].attitude.stabilized);  // empty: stabilised
  EXPECT_TRUE(log.plots[2].attitude.stabilized);  // blanks are trimmed to empty
}

TEST(PlotLog, PartialAttitudeIsAnErrorNamingTheEmptyColumn) {
  TempDir dir;
  const std::string full = std::string(kHeader) + ",heading_deg,pitch_deg,roll_deg\n";
  std::string path = WriteText(dir, "a.csv", full + kRow + ",1,2,3\n" + kRow + ",1,2,\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ":3: roll_deg: empty while"}));
  path = WriteText(dir, "b.csv", full + kRow + ",,2,\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ":2: heading_deg: empty while"}));
  // Only a heading column in the header: pitch and roll count as empty.
  path = WriteText(dir, "c.csv", std::string(kHeader) + ",heading_deg\n" + kRow + ",10\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ":2: pitch_deg: column missing while"}));
  // ... but left empty it is a stabilised plot.
  path = WriteText(dir, "d.csv", std::string(kHeader) + ",heading_deg\n" + kRow + ",\n");
  EXPECT_TRUE(ReadPlotLog(path).plots[0].attitude.stabilized);
}

TEST(PlotLog, MissingRequiredColumnIsNamed) {
  TempDir dir;
  const std::vector<std::string> columns = {"time_s",        "radar",   "target",  "range_m", "azimuth_deg",
                                            "elevation_deg", "lat_deg", "lon_deg", "height_m"};
  const std::vector<std::string> values = {"0", "R1", "T1", "1000", "10", "1", "40", "116", "10"};
  for (size_t drop = 0; drop < columns.size(); ++drop) {
    std::string header, row;
    for (size_t i = 0; i < columns.size(); ++i) {
      if (i == drop) continue;
      header += (header.empty() ? "" : ",") + columns[i];
      row += (row.empty() ? "" : ",") + values[i];
    }
    // A comment first: the header is on line 2.
    const std::string path = WriteText(dir, "plots.csv", "# comment\n" + header + "\n" + row + "\n");
    EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); },
                                 {path + ":2: " + columns[drop] + ": missing required column"}));
  }
}

TEST(PlotLog, NonNumberNamesFileLineColumnAndValue) {
  TempDir dir;
  const std::string path =
      WriteText(dir, "plots.csv", std::string(kHeader) + "\n" + kRow + "\n0,R1,T1,78000,abc,3.5,40,116,10\n");
  try {
    ReadPlotLog(path);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + ":3: azimuth_deg: not a number \"abc\"");
  }
}

TEST(PlotLog, EveryNumericColumnIsStrict) {
  TempDir dir;
  // Column index in kRow -> name; each gets a bad value in turn.
  const std::vector<std::pair<int, std::string>> numeric = {
      {0, "time_s"},        {3, "range_m"}, {4, "azimuth_deg"}, {5, "elevation_deg"},
      {6, "lat_deg"},       {7, "lon_deg"}, {8, "height_m"}};
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"abc", "not a number \"abc\""}, {"", "not a number \"\""},       {"1.5x", "not a number \"1.5x\""},
      {"0x10", "not a number \"0x10\""}, {"1,5", ""},                   {"nan", "not finite \"nan\""},
      {"NaN", "not finite \"NaN\""},   {"inf", "not finite \"inf\""},   {"-inf", "not finite \"-inf\""},
      {"infinity", "not finite \"infinity\""}, {"1e999", "out of range \"1e999\""}};
  for (const auto& [index, name] : numeric) {
    for (const auto& [value, what] : bad) {
      std::vector<std::string> fields = {"0", "R1", "T1", "78000", "50", "3", "40", "116", "10"};
      fields[index] = value;
      std::string row;
      for (size_t i = 0; i < fields.size(); ++i) row += (i ? "," : "") + fields[i];
      const std::string path = WriteText(dir, "plots.csv", OneRow(row));
      if (what.empty()) {  // "1,5" splits into two fields: too many
        EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ":2: too many fields (10"}));
      } else {
        EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ":2: " + name + ": " + what}))
            << name << " = " << value;
      }
    }
  }
}

TEST(PlotLog, ElevationOutsideNinetyDegreesIsAnError) {
  TempDir dir;
  for (const std::string el : {"90.5", "-91", "180"}) {
    const std::string path = WriteText(dir, "plots.csv", OneRow("0,R1,T1,1000,10," + el + ",40,116,10"));
    EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); },
                                 {path + ":2: elevation_deg: elevation outside [-90, 90] degrees \"" + el + "\""}));
  }
  for (const std::string el : {"90", "-90"}) {
    const std::string path = WriteText(dir, "plots.csv", OneRow("0,R1,T1,1000,10," + el + ",40,116,10"));
    EXPECT_NO_THROW(ReadPlotLog(path)) << el;
  }
}

TEST(PlotLog, NegativeRangeIsAnError) {
  TempDir dir;
  const std::string path = WriteText(dir, "plots.csv", OneRow("0,R1,T1,-0.5,10,1,40,116,10"));
  EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ":2: range_m: negative range \"-0.5\""}));
}

// A range of 0, -0 or a subnormal number is not a measurement: with one such
// plot the calibration "converged" with estimates 176σ off.
TEST(PlotLog, RangeBelowOneMetreIsAnError) {
  TempDir dir;
  for (const std::string r : {"0", "-0", "1e-320", "0.999"}) {
    const std::string path = WriteText(dir, "plots.csv", std::string(kHeader) + "\n" + kRow + "\n0,R2,T1," + r +
                                                             ",10,1,40,116,10\n");
    EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); },
                                 {path + ":3: range_m: range below 1 m \"" + r + "\"",
                                  "inside its own antenna"}))
        << r;
  }
  const std::string path = WriteText(dir, "plots.csv", OneRow("0,R1,T1,1,10,1,40,116,10"));
  EXPECT_NO_THROW(ReadPlotLog(path));
}

TEST(PlotLog, WriterRefusesARangeBelowOneMetre) {
  TempDir dir;
  PlotLog log;
  log.radar_ids = {"R1"};
  log.target_ids = {"T1"};
  Plot p;
  p.radar = 0;
  p.target = 0;
  p.measured = {0.0, 0.1, 0.1};
  log.plots.push_back(p);
  const std::string path = dir.Sub("out.csv");
  EXPECT_TRUE(ThrowsInputError([&] { WritePlotLog(path, log); }, {"range_m", "range below 1 m (0)"}));
}

TEST(PlotLog, LatitudeOutsideNinetyDegreesIsAnError) {
  TempDir dir;
  for (const std::string lat : {"90.0001", "-100"}) {
    const std::string path = WriteText(dir, "plots.csv", OneRow("0,R1,T1,1000,10,1," + lat + ",116,10"));
    EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); },
                                 {path + ":2: lat_deg: latitude outside [-90, 90] degrees \"" + lat + "\""}));
  }
}

TEST(PlotLog, BadIdentifierIsAnError) {
  TempDir dir;
  for (const std::string id : {"R 1", "", "R#1", "R\"1\"", "Rö"}) {
    std::string path = WriteText(dir, "plots.csv", OneRow("0," + id + ",T1,1000,10,1,40,116,10"));
    EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); },
                                 {path + ":2: radar: not an identifier ([A-Za-z0-9_.-]+) \"" + id + "\""}))
        << id;
    path = WriteText(dir, "plots.csv", OneRow("0,R1," + id + ",1000,10,1,40,116,10"));
    EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ":2: target: not an identifier"})) << id;
  }
  const std::string path = WriteText(dir, "plots.csv", OneRow("0,Ship-1.radar_A,T.9,1000,10,1,40,116,10"));
  EXPECT_EQ(ReadPlotLog(path).radar_ids[0], "Ship-1.radar_A");
}

TEST(PlotLog, TooFewFieldsNamesTheFirstMissingColumn) {
  TempDir dir;
  const std::string path =
      WriteText(dir, "plots.csv", std::string(kHeader) + "\n" + kRow + "\n" + kRow + "\n0,R1,T1,1000,10,1,40\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ":4: lon_deg: too few fields (7, the header has 9)"}));
}

TEST(PlotLog, TooManyFieldsIsAnError) {
  TempDir dir;
  const std::string path = WriteText(dir, "plots.csv", OneRow(std::string(kRow) + ",5"));
  EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ":2: too many fields (10, the header has 9)"}));
}

TEST(PlotLog, EmptyFileAndHeaderOnlyHaveNoPlots) {
  TempDir dir;
  std::string path = WriteText(dir, "empty.csv", "");
  EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ": empty file"}));
  path = WriteText(dir, "comments.csv", "# nothing\n\n# here\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ": empty file"}));
  path = WriteText(dir, "header.csv", "# c\n" + std::string(kHeader) + "\n# only comments after\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ":2: no plots"}));
}

TEST(PlotLog, MissingFileIsAnInputError) {
  TempDir dir;
  const std::string path = dir.File("absent.csv");
  EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ": cannot open: No such file"}));
}

TEST(PlotLog, ColumnNamedTwiceIsAnError) {
  TempDir dir;
  const std::string path = WriteText(dir, "plots.csv", std::string(kHeader) + ",range_m\n" + kRow + ",1\n");
  EXPECT_TRUE(ThrowsInputError([&] { ReadPlotLog(path); }, {path + ":1: range_m: column named twice"}));
}

TEST(PlotLog, AcceptsCrlfBomBlankLinesAndBlanksAroundFields) {
  TempDir dir;
  const std::string path = WriteText(dir, "plots.csv",
                                     "\xEF\xBB\xBF" + std::string(kHeader) + "\r\n" + kRow + "\r\n\r\n" +
                                         " 5 , R2 ,T1, 1e3 ,+10, 1 ,40,116,10\r\n");
  const PlotLog log = ReadPlotLog(path);
  ASSERT_EQ(log.plots.size(), 2u);
  EXPECT_EQ(log.plots[0].measured.range, 78000.5);
  EXPECT_EQ(log.plots[0].radar_position.height_m, 10.0);  // no stray '\r'
  EXPECT_EQ(log.plots[1].line, 4);                        // the blank line 3 still counts
  EXPECT_EQ(log.radar_ids[1], "R2");
  EXPECT_EQ(log.plots[1].measured.range, 1000.0);
  EXPECT_EQ(log.plots[1].measured.azimuth, DegToRad(10.0));
}

// A log of `n` plots with values of the kind the reader produces
// (angles = DegToRad of a double), some plots unstabilised.
PlotLog RandomLog(int n, bool unstabilised, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PlotLog log;
  log.radar_ids = {"R1", "R2", "ship-3.radar"};
  log.target_ids = {"T1", "T2"};
  for (int k = 0; k < n; ++k) {
    Plot p;
    p.time_s = 5.0 * k + 1e-3 * u(rng);
    p.radar = k % 3;
    p.target = (k / 3) % 2;
    p.measured = {1e5 * u(rng), WrapTwoPi(DegToRad(360.0 * u(rng))), DegToRad(-90.0 + 180.0 * u(rng))};
    p.radar_position = {-90.0 + 180.0 * u(rng), -180.0 + 360.0 * u(rng), -50.0 + 100.0 * u(rng)};
    if (unstabilised && k % 2 == 1) {
      p.attitude.stabilized = false;
      p.attitude.heading = DegToRad(360.0 * u(rng));
      p.attitude.pitch = DegToRad(-10.0 + 20.0 * u(rng));
      p.attitude.roll = DegToRad(-10.0 + 20.0 * u(rng));
    }
    log.plots.push_back(p);
  }
  // Exact values too.
  log.plots[0].measured = {300.0, DegToRad(0.1), DegToRad(2.0)};
  log.plots[0].time_s = 0.0;
  return log;
}

void ExpectSamePlots(const PlotLog& a, const PlotLog& b) {
  ASSERT_EQ(a.plots.size(), b.plots.size());
  EXPECT_EQ(a.radar_ids, b.radar_ids);
  EXPECT_EQ(a.target_ids, b.target_ids);
  for (size_t k = 0; k < a.plots.size(); ++k) {
    const Plot& p = a.plots[k];
    const Plot& q = b.plots[k];
    SCOPED_TRACE("plot " + std::to_string(k));
    // Bit for bit (==), not within a tolerance.
    ASSERT_EQ(p.time_s, q.time_s);
    ASSERT_EQ(p.radar, q.radar);
    ASSERT_EQ(p.target, q.target);
    ASSERT_EQ(p.measured.range, q.measured.range);
    ASSERT_EQ(p.measured.azimuth, q.measured.azimuth);
    ASSERT_EQ(p.measured.elevation, q.measured.elevation);
    ASSERT_EQ(p.radar_position.lat_deg, q.radar_position.lat_deg);
    ASSERT_EQ(p.radar_position.lon_deg, q.radar_position.lon_deg);
    ASSERT_EQ(p.radar_position.height_m, q.radar_position.height_m);
    ASSERT_EQ(p.attitude.stabilized, q.attitude.stabilized);
    ASSERT_EQ(p.attitude.heading, q.attitude.heading);
    ASSERT_EQ(p.attitude.pitch, q.attitude.pitch);
    ASSERT_EQ(p.attitude.roll, q.attitude.roll);
  }
}

TEST(PlotLog, WriteThenReadIsExact) {
  TempDir dir;
  for (const bool unstabilised : {false, true}) {
    const PlotLog log = RandomLog(3000, unstabilised, unstabilised ? 7u : 8u);
    const std::string path = dir.File("plots.csv");
    WritePlotLog(path, log);
    const PlotLog back = ReadPlotLog(path);
    EXPECT_EQ(back.source, path);
    ExpectSamePlots(log, back);
    for (size_t k = 0; k < back.plots.size(); ++k) EXPECT_EQ(back.plots[k].line, static_cast<long>(k) + 2);
    // Writing what was read gives the same bytes.
    const std::string again = dir.File("again.csv");
    WritePlotLog(again, back);
    EXPECT_EQ(ReadAll(path), ReadAll(again));
  }
  for (const auto& e : fs::directory_iterator(dir.path())) {
    EXPECT_EQ(e.path().filename().string().find(".tmp."), std::string::npos) << e.path();
  }
}

TEST(PlotLog, WriterUsesShortestTextAndTheSpecHeader) {
  TempDir dir;
  PlotLog log;
  log.radar_ids = {"R1"};
  log.target_ids = {"T1"};
  Plot p;
  p.time_s = 5;
  p.radar = 0;
  p.target = 0;
  p.measured = {78000.5, DegToRad(-10.0), DegToRad(0.5)};  // azimuth written wrapped
  p.radar_position = {40.0, 116.0, 10.0};
  log.plots = {p};
  const std::string path = dir.File("plots.csv");
  WritePlotLog(path, log);
  EXPECT_EQ(ReadAll(path), std::string(kHeader) + "\n5,R1,T1,78000.5,350,0.5,40,116,10\n");

  log.plots.push_back(p);
  log.plots[1].attitude = {false, DegToRad(45.0), DegToRad(-1.5), DegToRad(2.0)};
  WritePlotLog(path, log);
  EXPECT_EQ(ReadAll(path), std::string(kHeader) +
                               ",heading_deg,pitch_deg,roll_deg\n"
                               "5,R1,T1,78000.5,350,0.5,40,116,10,,,\n"
                               "5,R1,T1,78000.5,350,0.5,40,116,10,45,-1.5,2\n");
}

TEST(PlotLog, WriteToMissingDirectoryThrowsAndLeavesNothing) {
  TempDir dir;
  const std::string path = dir.File("missing/plots.csv");
  EXPECT_TRUE(ThrowsInputError([&] { WritePlotLog(path, RandomLog(5, false, 1)); }, {path + ": cannot write"}));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

TEST(PlotLog, WriterRefusesWhatTheReaderWouldReject) {
  TempDir dir;
  const std::string path = dir.File("plots.csv");
  PlotLog log = RandomLog(5, false, 2);
  log.plots[3].measured.range = std::nan("");
  EXPECT_TRUE(ThrowsInputError([&] { WritePlotLog(path, log); }, {path + ": range_m: cannot write plot 3"}));
  log = RandomLog(5, false, 2);
  log.plots[1].measured.range = -1.0;
  EXPECT_TRUE(ThrowsInputError([&] { WritePlotLog(path, log); }, {path + ": range_m: cannot write plot 1"}));
  log = RandomLog(5, false, 2);
  log.plots[2].measured.elevation = 2.0;
  EXPECT_TRUE(ThrowsInputError([&] { WritePlotLog(path, log); }, {path + ": elevation_deg: cannot write plot 2"}));
  log = RandomLog(5, false, 2);
  log.radar_ids[1] = "R 2";
  EXPECT_TRUE(ThrowsInputError([&] { WritePlotLog(path, log); }, {path + ": radar: cannot write"}));
  EXPECT_TRUE(fs::is_empty(dir.path()));  // no file, no temporary
}

TEST(PlotLogNumbers, ParseNumberIsStrict) {
  double x = 0.0;
  EXPECT_EQ(ParseNumber("1.5", &x), NumberStatus::kOk);
  EXPECT_EQ(x, 1.5);
  EXPECT_EQ(ParseNumber("+2", &x), NumberStatus::kOk);
  EXPECT_EQ(x, 2.0);
  EXPECT_EQ(ParseNumber("-3e2", &x), NumberStatus::kOk);
  EXPECT_EQ(x, -300.0);
  EXPECT_EQ(ParseNumber(".5", &x), NumberStatus::kOk);
  EXPECT_EQ(x, 0.5);
  for (const char* s : {"", " 1", "1 ", "1.5x", "0x10", "--1", "+-1", "++1", "+", "-", "e5", "1e", "abc", "1,5"}) {
    EXPECT_EQ(ParseNumber(s, &x), NumberStatus::kNotANumber) << s;
  }
  for (const char* s : {"nan", "-nan", "inf", "-inf", "INF", "infinity"}) {
    EXPECT_EQ(ParseNumber(s, &x), NumberStatus::kNotFinite) << s;
  }
  EXPECT_EQ(ParseNumber("1e400", &x), NumberStatus::kOutOfRange);
  EXPECT_EQ(ParseNumber("-1e400", &x), NumberStatus::kOutOfRange);
}

TEST(PlotLogNumbers, DegreesForFileReadsBackExactly) {
  // Decimal degrees a person writes come back as the same text.
  for (const double d : {0.5, 2.0, 1.0, 45.0, 0.1, 359.9, -10.0, 90.0, 1e-3}) {
    EXPECT_EQ(DegreesForFile(DegToRad(d)), d) << d;
  }
  // Any radian value the reader can produce maps back to itself.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-720.0, 720.0);
  for (int k = 0; k < 100000; ++k) {
    const double rad = DegToRad(u(rng));
    ASSERT_EQ(DegToRad(DegreesForFile(rad)), rad) << rad;
  }
  // Arbitrary radians: exact where a double of degrees exists, else within
  // one ulp of the input; count how often it is exact.
  std::uniform_real_distribution<double> v(-7.0, 7.0);
  int exact = 0;
  for (int k = 0; k < 100000; ++k) {
    const double rad = v(rng);
    const double back = DegToRad(DegreesForFile(rad));
    exact += back == rad;
    ASSERT_LE(std::abs(back - rad), std::abs(std::nextafter(rad, 2 * rad) - rad) * 1.0000001) << rad;
  }
  EXPECT_GT(exact, 80000);
}

}  // namespace
}  // namespace radreg
