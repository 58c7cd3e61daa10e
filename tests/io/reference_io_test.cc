// Tests of io/reference_io: reference.csv (SPEC §6).
#include "io/reference_io.h"

#include <filesystem>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "util/input_error.h"
#include "support/test_support.h"

namespace radreg {
namespace {

namespace fs = std::filesystem;
using ::radreg::testing::ReadAll;
using ::radreg::testing::TempDir;
using ::radreg::testing::ThrowsInputError;
using ::radreg::testing::WriteText;

const char kHeader[] = "time_s,target,lat_deg,lon_deg,height_m,sigma_horizontal_m,sigma_vertical_m\n";

bool NoTemporaries(const std::string& dir) {
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp.") != std::string::npos) return false;
  }
  return true;
}

ReferenceLog ExampleLog() {
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> lat(-89.9, 89.9), lon(-180.0, 180.0), h(-100.0, 12000.0);
  ReferenceLog log;
  for (int k = 0; k < 300; ++k) {
    ReferenceReport r;
    r.time_s = 0.1 * k + 1e-7 * (k % 3);  // not round: the writer must keep every bit
    r.target = k % 2 ? "ADSB.4ca7b1" : "T1";
    r.position = Geodetic{lat(rng), lon(rng), h(rng)};
    r.sigma_horizontal_m = 10.0 + 0.3 * (k % 5);
    r.sigma_vertical_m = 20.0 / 3.0;
    log.reports.push_back(r);
  }
  log.reports[0].position = Geodetic{40.25, 116.5, 8000};
  log.reports[0].sigma_horizontal_m = 10;
  log.reports[0].sigma_vertical_m = 20;
  return log;
}

TEST(ReferenceIo, WriteThenReadIsExact) {
  TempDir dir;
  const ReferenceLog log = ExampleLog();
  const std::string path = dir.File("reference.csv");
  WriteReferenceLog(path, log);
  EXPECT_TRUE(NoTemporaries(dir.path()));
  const std::string text = ReadAll(path);
  EXPECT_EQ(text.substr(0, text.find('\n') + 1), kHeader);
  EXPECT_NE(text.find("\n0,T1,40.25,116.5,8000,10,20\n"), std::string::npos) << text.substr(0, 200);
  const ReferenceLog back = ReadReferenceLog(path);
  EXPECT_EQ(back.source, path);
  ASSERT_EQ(back.reports.size(), log.reports.size());
  for (size_t k = 0; k < log.reports.size(); ++k) {
    const ReferenceReport& a = log.reports[k];
    const ReferenceReport& b = back.reports[k];
    ASSERT_EQ(b.time_s, a.time_s) << k;  // bit for bit
    ASSERT_EQ(b.target, a.target) << k;
    ASSERT_EQ(b.position.lat_deg, a.position.lat_deg) << k;
    ASSERT_EQ(b.position.lon_deg, a.position.lon_deg) << k;
    ASSERT_EQ(b.position.height_m, a.position.height_m) << k;
    ASSERT_EQ(b.sigma_horizontal_m, a.sigma_horizontal_m) << k;
    ASSERT_EQ(b.sigma_vertical_m, a.sigma_vertical_m) << k;
    ASSERT_EQ(b.line, static_cast<long>(k) + 2) << k;
  }
}

TEST(ReferenceIo, ReadsColumnsInAnyOrderWithCommentsAndExtraColumns) {
  TempDir dir;
  const std::string path = WriteText(dir, "r.csv",
                                     "# ADS-B, true time\n"
                                     "target,sigma_vertical_m,time_s,extra,height_m,lon_deg,lat_deg,sigma_horizontal_m\r\n"
                                     "\n"
                                     "A1, 20 ,1.5,x,9000,-3.25,51.5,10\r\n"
                                     "# a comment between rows\n"
                                     "A1,20,2.5,y,9001,-3.5,51.25,+12\n");
  const ReferenceLog log = ReadReferenceLog(path);
  ASSERT_EQ(log.reports.size(), 2u);
  EXPECT_EQ(log.reports[0].target, "A1");
  EXPECT_EQ(log.reports[0].time_s, 1.5);
  EXPECT_EQ(log.reports[0].position.lat_deg, 51.5);
  EXPECT_EQ(log.reports[0].position.lon_deg, -3.25);
  EXPECT_EQ(log.reports[0].position.height_m, 9000);
  EXPECT_EQ(log.reports[0].sigma_horizontal_m, 10);
  EXPECT_EQ(log.reports[0].sigma_vertical_m, 20);
  EXPECT_EQ(log.reports[0].line, 4);
  EXPECT_EQ(log.reports[1].sigma_horizontal_m, 12);
  EXPECT_EQ(log.reports[1].line, 6);
}

TEST(ReferenceIo, ErrorsNameFileLineAndColumn) {
  TempDir dir;
  const std::string h = kHeader;
  struct Case {
    std::string text;
    std::string expected;  // after "<path>"
  };
  const std::vector<Case> cases = {
      {"time_s,target,lat_deg,lon_deg,height_m,sigma_horizontal_m\n1,T1,1,2,3,4\n",
       ":1: sigma_vertical_m: missing required column"},
      {"target,lat_deg,lon_deg,height_m,sigma_horizontal_m,sigma_vertical_m\n", ":1: time_s: missing required column"},
      {h + "0,T1,40,116,10,10,20\n1,T1,abc,116,10,10,20\n", ":3: lat_deg: not a number \"abc\""},
      {h + "0,T1,40,116,nan,10,20\n", ":2: height_m: not finite \"nan\""},
      {h + "inf,T1,40,116,10,10,20\n", ":2: time_s: not finite \"inf\""},
      {h + "0,T 1,40,116,10,10,20\n", ":2: target: not an identifier"},
      {h + "0,,40,116,10,10,20\n", ":2: target: "},
      {h + "0,T1,90.5,116,10,10,20\n", ":2: lat_deg: latitude outside [-90, 90] degrees (90.5)"},
      {h + "0,T1,40,116,10,0,20\n", ":2: sigma_horizontal_m: must be > 0, got 0"},
      {h + "0,T1,40,116,10,10,-1\n", ":2: sigma_vertical_m: must be > 0, got -1"},
      {h + "0,T1,40,116,10,1e-300,20\n", ":2: sigma_horizontal_m: must be in [1e-06, 1e+07] m (a position's σ"},
      {h + "0,T1,40,116,10,10,1e300\n", ":2: sigma_vertical_m: must be in [1e-06, 1e+07] m"},
      {h + "0,T1,40,116,10,10\n", ":2: sigma_vertical_m: too few fields"},
      {h + "0,T1,40,116,10,10,20,7\n", ":2: "},
      {h, ":1: no reports"},
      {"", ": empty file"},
      {"# only a comment\n", ": empty file"},
  };
  int n = 0;
  for (const Case& c : cases) {
    const std::string path = WriteText(dir, "bad" + std::to_string(n++) + ".csv", c.text);
    EXPECT_TRUE(ThrowsInputError([&] { ReadReferenceLog(path); }, {path + c.expected})) << c.expected;
  }
  const std::string absent = dir.File("absent.csv");
  EXPECT_TRUE(ThrowsInputError([&] { ReadReferenceLog(absent); }, {absent + ": cannot open"}));
}

TEST(ReferenceIo, WriteRefusesWhatTheReaderRejectsAndLeavesNothing) {
  TempDir dir;
  const std::string path = dir.File("reference.csv");
  ReferenceLog log = ExampleLog();
  log.reports[3].position.height_m = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(ThrowsInputError([&] { WriteReferenceLog(path, log); },
                               {path + ": height_m: cannot write report 3: not finite"}));
  log = ExampleLog();
  log.reports[5].target = "a,b";
  EXPECT_TRUE(ThrowsInputError([&] { WriteReferenceLog(path, log); },
                               {path + ": target: cannot write report 5: not an identifier"}));
  log = ExampleLog();
  log.reports[7].sigma_vertical_m = 0.0;
  EXPECT_TRUE(ThrowsInputError([&] { WriteReferenceLog(path, log); },
                               {path + ": sigma_vertical_m: cannot write report 7: must be > 0"}));
  log = ExampleLog();
  log.reports[1].position.lat_deg = -91;
  EXPECT_TRUE(ThrowsInputError([&] { WriteReferenceLog(path, log); },
                               {path + ": lat_deg: cannot write report 1: latitude outside"}));
  EXPECT_TRUE(fs::is_empty(dir.path()));
  const std::string missing = dir.File("no/reference.csv");
  EXPECT_TRUE(ThrowsInputError([&] { WriteReferenceLog(missing, ExampleLog()); }, {missing + ": cannot write"}));
  EXPECT_TRUE(fs::is_empty(dir.path()));
}

}  // namespace
}  // namespace radreg
