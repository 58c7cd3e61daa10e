// `compare`'s logic (report/compare.h): reading any report of the SPEC §5.4
// shape, the table against a history's last scan, and the 3σ flags.
#include "report/compare.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "batch/calibrate.h"
#include "filters/filter_runner.h"
#include "util/input_error.h"
#include "io/sensors_io.h"
#include "report/report.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using ::radreg::testing::TempDir;
using ::radreg::testing::WriteText;
using ::testing::HasSubstr;

History MakeHistory(const std::vector<HistoryRow>& last, long scan = 7) {
  History h;
  h.source = "h.csv";
  h.rows.push_back({0, 0.0, "R1.range_m", 0.0, 500.0, 2});  // an earlier scan: ignored
  for (HistoryRow r : last) {
    r.scan = scan;
    r.time_s = 35.0;
    h.rows.push_back(r);
  }
  return h;
}

BatchEstimates MakeBatch() {
  BatchEstimates b;
  b.source = "r.json";
  b.entries = {{"R1.range_m", 300.0, 10.0},   {"R1.range_gain", 0.01, 0.001}, {"R1.azimuth_deg", 2.0, std::nullopt},
               {"R1.pitch_deg", 1.0, 0.0},    {"R1.roll_deg", 1.0, 0.5},      {"R1.gross_range_m", 1000.0, 100.0}};
  return b;
}

TEST(Compare, DifferencesInBatchSigmaAndFlags) {
  const History h = MakeHistory({{0, 0, "R1.range_m", 330.0, 12.0, 0},          // +3.0 σ: not beyond
                                 {0, 0, "R1.range_gain", 0.01301, 0.0009, 0},   // +3.01 σ: beyond
                                 {0, 0, "R1.azimuth_deg", 2.5, 0.1, 0},          // batch std null
                                 {0, 0, "R1.pitch_deg", 1.2, 0.3, 0},            // batch std 0: fixed
                                 {0, 0, "R1.gross_range_m", 700.0, 90.0, 0},     // −3.0 σ: not beyond
                                 {0, 0, "R1.azimuth_minus_yaw_deg", 1.0, 0.1, 0}});  // not in the report
  const Comparison c = CompareWithBatch(MakeBatch(), h);
  EXPECT_EQ(c.final_scan, 7);
  EXPECT_EQ(c.final_time_s, 35.0);
  ASSERT_EQ(c.rows.size(), 7u);
  EXPECT_EQ(c.rows[0].parameter, "R1.range_m");
  EXPECT_DOUBLE_EQ(*c.rows[0].difference_sigma, 3.0);
  EXPECT_FALSE(c.rows[0].beyond);
  EXPECT_DOUBLE_EQ(*c.rows[0].std_ratio, 1.2);
  EXPECT_TRUE(c.rows[1].beyond);
  EXPECT_EQ(c.rows[1].note, "BEYOND 3σ");
  EXPECT_FALSE(c.rows[2].difference_sigma.has_value());
  EXPECT_EQ(c.rows[2].note, "undetermined in batch");
  EXPECT_EQ(c.rows[3].note, "fixed in batch");
  EXPECT_EQ(c.rows[4].parameter, "R1.roll_deg");
  EXPECT_EQ(c.rows[4].note, "not in the history");
  EXPECT_FALSE(c.rows[5].beyond);
  EXPECT_EQ(c.rows[6].parameter, "R1.azimuth_minus_yaw_deg");
  EXPECT_EQ(c.rows[6].note, "not in the report");
  EXPECT_EQ(c.compared, 3);
  EXPECT_EQ(c.flagged, 1);
  const std::string table = FormatComparison(c);
  EXPECT_THAT(table, HasSubstr("last scan 7, t = 35 s"));
  EXPECT_THAT(table, HasSubstr("(f-b)/σb"));
  EXPECT_THAT(table, HasSubstr("+3.01"));
  EXPECT_THAT(table, HasSubstr("BEYOND 3σ"));
  EXPECT_THAT(table, HasSubstr("3 parameters compared, 1 beyond 3 batch σ: R1.range_gain\n"));
}

TEST(Compare, NothingInCommonIsAnError) {
  const History h = MakeHistory({{0, 0, "R9.range_m", 1.0, 1.0, 0}});
  try {
    CompareWithBatch(MakeBatch(), h);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("h.csv: no parameter of its last scan (7) is in r.json"));
  }
}

// The message must start with the file name and `message` (the JSON
// parser's own wording after it is nlohmann's).
void ExpectReportError(const std::string& text, const std::string& message) {
  TempDir tmp;
  const std::string path = tmp.Sub("r.json");
  WriteText(path, text);
  try {
    ReadBatchEstimates(path);
    FAIL() << text;
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).substr(0, path.size() + message.size()), path + message);
  }
}

TEST(Compare, StrictReportReader) {
  ExpectReportError(R"({"model": "rotation", "observability": {}})",
                    ": missing required key \"estimates\" (an observe report has none: run radreg calibrate)");
  ExpectReportError(R"({"estimates": {"R1.range_m": {"value": 1, "std": "x"}}})",
                    ": estimates.R1.range_m.std: must be a number >= 0, got \"x\"");
  ExpectReportError(R"({"estimates": {"R1.range_m": {"std": 1}}})",
                    ": estimates.R1.range_m.value: missing required key");
  ExpectReportError(R"({"estimates": {"R1.range_m": {"value": 1, "std": -1}}})",
                    ": estimates.R1.range_m.std: must be a number >= 0, got -1");
  ExpectReportError(R"({"estimates": {"R1.range_m": {"value": 1, "std": 1}}, "derived": {"R1.range_m": {"value": 1, "std": 1}}})",
                    ": derived.R1.range_m: named in both \"estimates\" and \"derived\"");
  ExpectReportError("{\"estimates\": ", ":1: invalid JSON at byte 15: ");
}

// A real report and a real history: the filter (fused geometry) and the
// batch agree on chen2012 run 0, nothing beyond 3 batch σ.
TEST(Compare, FilterAgainstBatchOnChen2012) {
  const Problem p = ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json");
  const SimulatedRun sim = Simulate(p, 0, {});
  const CalibrationData data = PrepareCalibrationData(sim.plots, sim.sensors);
  TempDir tmp;
  const std::string report = tmp.Sub("r.json");
  WriteReport(report, ReportToJson(RunBatch(data, sim.sensors, BatchOptions{}, true, PriorMeans(data, sim.sensors)),
                                   ReportContext{}));
  const BatchEstimates b = ReadBatchEstimates(report);
  EXPECT_EQ(b.entries.size(), 14u + 4u);  // every bias, then the derived quantities
  FilterOptions o;
  o.method = FilterMethod::kAbcmSrukf;
  History h;
  h.source = "mem";
  h.rows = RunFilter(data, sim.sensors, o).history;
  const Comparison c = CompareWithBatch(b, h);
  EXPECT_EQ(c.final_scan, 199);
  EXPECT_EQ(c.compared, 18);
  EXPECT_EQ(c.flagged, 0) << FormatComparison(c);
}

}  // namespace
}  // namespace radreg
