// Tests of io/validation: every semantic check of a plot log against a
// sensors file, with the message it gives, and the counts of a good log.
#include "io/validation.h"

#include <cmath>
#include <initializer_list>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "util/input_error.h"
#include "io/plot_log.h"
#include "io/sensors_io.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using testing::SourcePath;
using testing::TempDir;
using testing::ThrowsInputError;
using testing::WriteText;

const char kHeader[] = "time_s,radar,target,range_m,azimuth_deg,elevation_deg,lat_deg,lon_deg,height_m\n";

// A plot row of `radar` at its fixed position (R1 at 40N 116E, R2 at
// 40.4N 115.8E, R3 at 40.2N 116.3E), or at the given position.
std::string Row(double t, const std::string& radar, const std::string& target, double lat = 0, double lon = 0) {
  if (lat == 0) {
    lat = radar == "R1" ? 40.0 : radar == "R2" ? 40.4 : 40.2;
    lon = radar == "R1" ? 116.0 : radar == "R2" ? 115.8 : 116.3;
  }
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "%.17g,%s,%s,78000,50,4,%.17g,%.17g,10\n", t, radar.c_str(), target.c_str(),
                lat, lon);
  return buffer;
}

// Header on line 1, the rows from line 2 on.
PlotLog Log(const TempDir& tmp, const std::vector<std::string>& rows) {
  std::string text = kHeader;
  for (const std::string& r : rows) text += r;
  WriteText(tmp.Sub("plots.csv"), text);
  return ReadPlotLog(tmp.Sub("plots.csv"));
}

Sensors SensorsFor(const TempDir& tmp, std::initializer_list<const char*> ids) {
  nlohmann::json radars = nlohmann::json::array();
  for (const char* id : ids) {
    radars.push_back({{"id", id}, {"noise", {{"range_m", 50}, {"azimuth_deg", 0.5}, {"elevation_deg", 0.5}}}});
  }
  return SensorsFromJson({{"radars", radars}}, tmp.Sub("sensors.json"));
}

// Two radars seeing T1 together at t = 0, 5, 10.
std::vector<std::string> GoodRows() {
  std::vector<std::string> rows;
  for (const double t : {0.0, 5.0, 10.0}) {
    rows.push_back(Row(t, "R1", "T1"));
    rows.push_back(Row(t, "R2", "T1"));
  }
  return rows;
}

TEST(ValidatePlotLog, CountsTheReferenceRun) {
  const PlotLog log = ReadPlotLog(SourcePath("data/chen2012_run0/plots.csv"));
  const Sensors sensors = ReadSensors(SourcePath("data/chen2012_run0/sensors.json"));
  const ValidationReport r = ValidatePlotLog(log, sensors);
  EXPECT_EQ(r.plots, 400);
  EXPECT_EQ(r.radars, 2);
  EXPECT_EQ(r.targets, 1);
  EXPECT_EQ(r.groups, 200);
  EXPECT_EQ(r.simultaneous_groups, 200);
  EXPECT_EQ(r.plots_unpaired, 0);
  EXPECT_EQ(r.groups_by_radars, (std::vector<long>{0, 0, 200}));
  EXPECT_EQ(r.plots_per_radar.at("R1"), 200);
  EXPECT_EQ(r.plots_per_radar.at("R2"), 200);
  EXPECT_TRUE(r.radars_without_plots.empty());
  EXPECT_TRUE(r.messages.empty());
}

TEST(ValidatePlotLog, CountsGroupsByNumberOfRadars) {
  TempDir tmp;
  // t=0: all three see T1; t=5: R1 and R2; t=10: R3 alone; T2 at t=0 by R1 alone.
  const PlotLog log = Log(tmp, {Row(0, "R1", "T1"), Row(0.0004, "R2", "T1"), Row(0, "R3", "T1"),
                                Row(5, "R1", "T1"), Row(5, "R2", "T1"), Row(10, "R3", "T1"), Row(0, "R1", "T2")});
  const ValidationReport r = ValidatePlotLog(log, SensorsFor(tmp, {"R1", "R2", "R3"}));
  EXPECT_EQ(r.plots, 7);
  EXPECT_EQ(r.radars, 3);
  EXPECT_EQ(r.targets, 2);
  EXPECT_EQ(r.groups, 4);
  EXPECT_EQ(r.groups_by_radars, (std::vector<long>{0, 2, 1, 1}));
  EXPECT_EQ(r.simultaneous_groups, 2);
  EXPECT_EQ(r.plots_unpaired, 2);
  ASSERT_EQ(r.messages.size(), 1u);
  EXPECT_NE(r.messages[0].find("2 of 7 plots are of a target no other radar saw"), std::string::npos);
}

TEST(ValidatePlotLog, RejectsARadarTheSensorsFileLacks) {
  TempDir tmp;
  std::vector<std::string> rows = GoodRows();
  rows.push_back(Row(15, "R1", "T1"));
  rows.push_back(Row(15, "R9", "T1"));  // line 9
  rows.push_back(Row(20, "R9", "T1"));
  const PlotLog log = Log(tmp, rows);
  EXPECT_TRUE(ThrowsInputError([&] { ValidatePlotLog(log, SensorsFor(tmp, {"R1", "R2"})); },
                               {tmp.Sub("plots.csv") + ":9: radar: radar \"R9\" is not in the sensors file " +
                                    tmp.Sub("sensors.json"),
                                "(its radars: R1, R2)"}));
}

TEST(ValidatePlotLog, RejectsASensorsRadarWithoutPlots) {
  TempDir tmp;
  const PlotLog log = Log(tmp, GoodRows());
  EXPECT_TRUE(ThrowsInputError([&] { ValidatePlotLog(log, SensorsFor(tmp, {"R1", "R3", "R2"})); },
                               {tmp.Sub("sensors.json") + ": radars[1].id: radar R3 has no plots in " +
                                    tmp.Sub("plots.csv"),
                                "its biases cannot be estimated"}));
}

TEST(ValidatePlotLog, AllowsASensorsRadarWithoutPlotsWhenAsked) {
  TempDir tmp;
  const PlotLog log = Log(tmp, GoodRows());
  const ValidationReport r =
      ValidatePlotLog(log, SensorsFor(tmp, {"R1", "R3", "R2"}), {/*allow_radars_without_plots=*/true});
  EXPECT_EQ(r.radars_without_plots, (std::vector<std::string>{"R3"}));
  EXPECT_EQ(r.radars, 2);
  ASSERT_EQ(r.messages.size(), 1u);
  EXPECT_NE(r.messages[0].find("radar R3 has no plots"), std::string::npos) << r.messages[0];
}

TEST(ValidatePlotLog, RejectsASingleRadar) {
  TempDir tmp;
  const PlotLog log = Log(tmp, {Row(0, "R1", "T1"), Row(5, "R1", "T1")});
  EXPECT_TRUE(ThrowsInputError([&] { ValidatePlotLog(log, SensorsFor(tmp, {"R1"})); },
                               {tmp.Sub("plots.csv") + ": radar: only radar R1 has plots: "
                                                       "registration needs at least two radars"}));
  // The other radar of the sensors file is allowed to lack plots: still one radar.
  EXPECT_TRUE(ThrowsInputError([&] { ValidatePlotLog(log, SensorsFor(tmp, {"R1", "R2"}), {true}); },
                               {"registration needs at least two radars"}));
}

TEST(ValidatePlotLog, RejectsADuplicatePlotNamingBothLines) {
  TempDir tmp;
  std::vector<std::string> rows = GoodRows();  // lines 2-7
  rows.push_back(Row(5.0005, "R2", "T1"));      // line 8: R2 saw T1 at 5 on line 5
  const PlotLog log = Log(tmp, rows);
  EXPECT_TRUE(ThrowsInputError([&] { ValidatePlotLog(log, SensorsFor(tmp, {"R1", "R2"})); },
                               {tmp.Sub("plots.csv") + ":8: time_s: radar R2 has two plots of target T1 at the "
                                                       "same time (lines 5 and 8, time_s 5 and 5.0005"}));
}

TEST(ValidatePlotLog, ReportsTheEarliestDuplicateAndCountsTheOthers) {
  TempDir tmp;
  std::vector<std::string> rows = GoodRows();  // lines 2-7
  rows.push_back(Row(10, "R1", "T1"));          // line 8, duplicates line 6
  rows.push_back(Row(0, "R2", "T1"));           // line 9, duplicates line 3
  const PlotLog log = Log(tmp, rows);
  EXPECT_TRUE(ThrowsInputError([&] { ValidatePlotLog(log, SensorsFor(tmp, {"R1", "R2"})); },
                               {":8: time_s: radar R1", "(lines 6 and 8", "(and 1 more such pairs)"}));
}

TEST(ValidatePlotLog, FindsDuplicatesAcrossAGroupBoundary) {
  // R2 at 0 opens a group that R1 at 0.0008 joins; R1 at 0.0016 starts the
  // next group, yet it is within 1 ms of R1's plot at 0.0008.
  TempDir tmp;
  std::vector<std::string> rows = GoodRows();
  rows.push_back(Row(20, "R2", "T1"));       // line 8
  rows.push_back(Row(20.0008, "R1", "T1"));  // line 9
  rows.push_back(Row(20.0016, "R1", "T1"));  // line 10
  const PlotLog log = Log(tmp, rows);
  EXPECT_TRUE(ThrowsInputError([&] { ValidatePlotLog(log, SensorsFor(tmp, {"R1", "R2"})); },
                               {":10: time_s: radar R1 has two plots of target T1", "(lines 9 and 10"}));
}

TEST(ValidatePlotLog, AcceptsOneRadarSeeingTwoTargetsAtOnceAndPlotsJustOutsideTheWindow) {
  TempDir tmp;
  std::vector<std::string> rows = GoodRows();
  rows.push_back(Row(5, "R1", "T2"));
  rows.push_back(Row(5.0011, "R1", "T1"));  // 1.1 ms after line 4: a new instant
  const ValidationReport r = ValidatePlotLog(Log(tmp, rows), SensorsFor(tmp, {"R1", "R2"}));
  EXPECT_EQ(r.plots, 8);
  EXPECT_EQ(r.simultaneous_groups, 3);
  EXPECT_EQ(r.plots_unpaired, 2);
}

TEST(ValidatePlotLog, RejectsAnImpossiblePlatformJump) {
  TempDir tmp;
  std::vector<std::string> rows = GoodRows();     // R1 at 40N 116E on lines 2, 4, 6
  rows.push_back(Row(15, "R1", "T1", 40.1, 116));  // line 8: 11.1 km north in 5 s
  rows.push_back(Row(15, "R2", "T1"));
  const PlotLog log = Log(tmp, rows);
  EXPECT_TRUE(ThrowsInputError([&] { ValidatePlotLog(log, SensorsFor(tmp, {"R1", "R2"})); },
                               {tmp.Sub("plots.csv") + ":8: lat_deg/lon_deg/height_m: radar R1's platform moves ",
                                " m in 5 s (lines 6 and 8, time_s 10 and 15), 222", " m/s, faster than any radar "
                                                                                    "platform (limit 1500 m/s)"}));
}

TEST(ValidatePlotLog, AcceptsAFastAircraft) {
  // R1 flies east at about 1000 m/s: 5 km per 5 s scan, i.e. 0.0586° of
  // longitude at 40° N (1° of longitude there is 85.4 km).
  TempDir tmp;
  std::vector<std::string> rows;
  for (int k = 0; k < 4; ++k) {
    rows.push_back(Row(5.0 * k, "R1", "T1", 40.0, 116.0 + k * 0.0586));
    rows.push_back(Row(5.0 * k, "R2", "T1"));
  }
  const ValidationReport r = ValidatePlotLog(Log(tmp, rows), SensorsFor(tmp, {"R1", "R2"}));
  EXPECT_EQ(r.simultaneous_groups, 4);
}

TEST(ValidatePlotLog, RejectsTwoPositionsOfOneRadarAtTheSameTime) {
  TempDir tmp;
  std::vector<std::string> rows = GoodRows();
  rows.push_back(Row(10, "R1", "T2", 40.0005, 116.0));  // line 8: 55 m north of line 6, same time
  const PlotLog log = Log(tmp, rows);
  EXPECT_TRUE(ThrowsInputError(
      [&] { ValidatePlotLog(log, SensorsFor(tmp, {"R1", "R2"})); },
      {":8: lat_deg/lon_deg/height_m: radar R1 is at two positions 56 m apart at the same time (lines 6 and 8, "
       "time_s 10 and 10)"}));
}

TEST(ValidatePlotLog, AcceptsSubMetreJitterOfOnePositionAtTheSameTime) {
  TempDir tmp;
  std::vector<std::string> rows = GoodRows();
  rows.push_back(Row(10, "R1", "T2", 40.000005, 116.0));  // 0.56 m north of line 6
  EXPECT_NO_THROW(ValidatePlotLog(Log(tmp, rows), SensorsFor(tmp, {"R1", "R2"})));
}

TEST(ValidatePlotLog, RejectsALogWithoutACommonInstant) {
  TempDir tmp;
  // The radars see T1, but 2.5 s apart.
  const PlotLog staggered = Log(tmp, {Row(0, "R1", "T1"), Row(2.5, "R2", "T1"), Row(5, "R1", "T1"),
                                      Row(7.5, "R2", "T1")});
  EXPECT_TRUE(ThrowsInputError(
      [&] { ValidatePlotLog(staggered, SensorsFor(tmp, {"R1", "R2"})); },
      {tmp.Sub("plots.csv") + ": time_s: no pair of radars saw a common target at the same time: registration "
                              "is impossible with simultaneous plots (4 plots of 1 targets by 2 radars; the radars share "
                              "target ids but never with time_s within 1 ms",
       "use the trajectory formulation"}));
  // A formulation modelling trajectories in time takes them.
  ValidationOptions asynchronous;
  asynchronous.require_simultaneous = false;
  const ValidationReport r = ValidatePlotLog(staggered, SensorsFor(tmp, {"R1", "R2"}), asynchronous);
  EXPECT_EQ(r.simultaneous_groups, 0);
  EXPECT_EQ(r.radars, 2);
  EXPECT_TRUE(r.messages.empty());
  // Same times, different targets.
  const PlotLog disjoint = Log(tmp, {Row(0, "R1", "T1"), Row(0, "R2", "T2"), Row(5, "R1", "T1"), Row(5, "R2", "T2")});
  EXPECT_TRUE(ThrowsInputError([&] { ValidatePlotLog(disjoint, SensorsFor(tmp, {"R1", "R2"})); },
                               {tmp.Sub("plots.csv") + ": target: no target is seen by more than one radar: registration "
                                                       "is impossible (4 plots of 2 targets by 2 radars)"}));
  EXPECT_TRUE(ThrowsInputError([&] { ValidatePlotLog(disjoint, SensorsFor(tmp, {"R1", "R2"}), asynchronous); },
                               {"no target is seen by more than one radar"}));
}

TEST(ValidatePlotLog, ChecksInTheDocumentedOrder) {
  // A log with an unknown radar and a duplicate fails on the unknown radar;
  // one with a duplicate and no common instant fails on the duplicate.
  TempDir tmp;
  const PlotLog log = Log(tmp, {Row(0, "R1", "T1"), Row(0, "R1", "T1"), Row(3, "R2", "T1"), Row(6, "R9", "T1")});
  EXPECT_TRUE(ThrowsInputError([&] { ValidatePlotLog(log, SensorsFor(tmp, {"R1", "R2"})); }, {"\"R9\" is not in"}));
  EXPECT_TRUE(ThrowsInputError([&] { ValidatePlotLog(log, SensorsFor(tmp, {"R1", "R2", "R9"})); },
                               {":3: time_s: radar R1 has two plots"}));
}

TEST(ValidatePlotLog, RejectsANonFiniteTimeOfALogBuiltInMemory) {
  TempDir tmp;
  PlotLog log = Log(tmp, GoodRows());
  log.plots[2].time_s = std::nan("");
  EXPECT_TRUE(ThrowsInputError([&] { ValidatePlotLog(log, SensorsFor(tmp, {"R1", "R2"})); },
                               {tmp.Sub("plots.csv") + ":4: time_s: not finite"}));
}

}  // namespace
}  // namespace radreg
