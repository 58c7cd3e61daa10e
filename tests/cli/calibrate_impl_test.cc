// CalibrateImpl writes what the command prints to its `out` stream: with
// --report - that is the JSON report (the human-readable text then goes to
// standard error), otherwise the text.
#include <sstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "cli/calibrate.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using ::radreg::testing::SourcePath;
using ::testing::HasSubstr;

CalibrateSettings Run0() {
  CalibrateSettings s;
  s.plots = SourcePath("data/chen2012_run0/plots.csv");
  s.sensors = SourcePath("data/chen2012_run0/sensors.json");
  s.threads = 1;
  return s;
}

TEST(CalibrateImpl, ReportToStdoutGoesToOut) {
  CalibrateSettings s = Run0();
  s.report = "-";
  std::ostringstream out;
  ASSERT_EQ(CalibrateImpl(CalibrateOptionsFrom(s, false), out), 0);
  const nlohmann::json report = nlohmann::json::parse(out.str());  // the whole of it is the report
  EXPECT_TRUE(report.contains("estimates")) << out.str();
  EXPECT_THAT(out.str(), ::testing::Not(HasSubstr("radreg calibrate:")));
}

TEST(CalibrateImpl, TextGoesToOut) {
  std::ostringstream out;
  ASSERT_EQ(CalibrateImpl(CalibrateOptionsFrom(Run0(), false), out), 0);
  EXPECT_THAT(out.str(), HasSubstr("radreg calibrate: rotation model, ml formulation, 400 of 400 plots used"));
}

}  // namespace
}  // namespace radreg
