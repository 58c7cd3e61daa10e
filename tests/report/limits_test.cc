// Accuracy limits (report/limits.h, SPEC §5.4 limits): the file, its names
// and the verdict of each quantity from its 95 % interval.
#include "report/limits.h"

#include <functional>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "util/input_error.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using ::radreg::testing::SourcePath;
using ::radreg::testing::TempDir;
using ::radreg::testing::WriteText;
using ::testing::HasSubstr;

ReportedQuantity Q(const std::string& radar, const std::string& name, double value, std::optional<double> std,
                   const std::string& by = "data") {
  ReportedQuantity q;
  q.radar = radar;
  q.short_name = name;
  q.name = radar + "." + name;
  q.value = value;
  q.std = std;
  q.determined_by = by;
  return q;
}

std::string Error(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Limits, VerdictFromThe95PercentInterval) {
  LimitsFile l;
  l.limits = {{"range_m", 100.0}, {"R2.range_m", 10.0}, {"elevation_deg", 0.1}};
  const double z = kLimitsIntervalZ;
  const auto v = LimitVerdicts(
      l, {Q("R1", "range_m", 50.0, 50.0 / z - 1e-9),        // [0, 100): pass
          Q("R2", "range_m", 50.0, 1.0),                     // the full name's 10 m: fail
          Q("R1", "elevation_deg", 0.1, 0.01),               // straddles 0.1: cannot tell
          Q("R2", "elevation_deg", -0.2, 0.01),              // below -0.1: fail
          Q("R1", "pitch_deg", 5.0, 1.0),                    // no limit: no verdict
          Q("R3", "range_m", 0.0, std::nullopt, "nothing"),  // no std: cannot tell
          Q("R4", "range_m", 500.0, 0.0, "fixed")});
  ASSERT_EQ(v.size(), 6u);
  EXPECT_EQ(v[0].verdict, "pass");
  EXPECT_DOUBLE_EQ(v[0].limit, 100.0);
  EXPECT_EQ(v[1].verdict, "fail");
  EXPECT_DOUBLE_EQ(v[1].limit, 10.0);
  EXPECT_EQ(v[2].verdict, "cannot tell");
  EXPECT_EQ(v[3].verdict, "fail");
  EXPECT_EQ(v[4].name, "R3.range_m");
  EXPECT_EQ(v[4].verdict, "cannot tell");
  EXPECT_FALSE(v[4].low);
  EXPECT_EQ(v[5].verdict, "fixed");
  EXPECT_NEAR(*v[0].high, 100.0, 1e-6);
}

TEST(Limits, FileErrorsNameTheKey) {
  TempDir tmp;
  EXPECT_THAT(Error([&] { ReadLimits(WriteText(tmp, "a.json", R"({"range_m": -1})")); }),
              HasSubstr("a.json: range_m: must be a number > 0, got -1"));
  EXPECT_THAT(Error([&] { ReadLimits(WriteText(tmp, "b.json", R"({"range_m": 1, "range_m": 2})")); }),
              HasSubstr("range_m"));
  EXPECT_THAT(Error([&] { ReadLimits(WriteText(tmp, "c.json", R"({"description": "none"})")); }),
              HasSubstr("c.json: no limits"));
  EXPECT_THAT(Error([&] { ReadLimits(WriteText(tmp, "d.json", R"([1])")); }), HasSubstr("must be an object"));
  const LimitsFile l = ReadLimits(WriteText(tmp, "e.json", R"({"range_mm": 1, "R1.range_m": 2})"));
  EXPECT_THAT(Error([&] { CheckLimitNames(l, {"R1", "R2"}); }),
              HasSubstr("e.json: range_mm: unknown quantity \"range_mm\" (known: range_m, range_gain"));
  const LimitsFile m = ReadLimits(WriteText(tmp, "f.json", R"({"R9.range_m": 2, "R1.gross_range_m": 2})"));
  EXPECT_THAT(Error([&] { CheckLimitNames(m, {"R1", "R2"}); }),
              HasSubstr("f.json: R9.range_m: no radar \"R9\" among the calibrated radars (R1, R2)"));
  // Radar ids may hold '.'.
  const LimitsFile n = ReadLimits(WriteText(tmp, "g.json", R"({"ship.1.time_offset_s": 0.1})"));
  EXPECT_NO_THROW(CheckLimitNames(n, {"ship.1"}));
}

TEST(Limits, TheShippedExampleIsValid) {
  const LimitsFile l = ReadLimits(SourcePath("data/limits_eurocontrol.json"));
  EXPECT_NO_THROW(CheckLimitNames(l, {"R1", "R2"}));
  EXPECT_DOUBLE_EQ(l.limits.at("range_gain"), 0.00054);  // 1 m per NM of 1852 m
  EXPECT_EQ(l.limits.size(), 5u);
}

}  // namespace
}  // namespace radreg
