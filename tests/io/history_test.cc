// The filter history CSV (SPEC §5.6): exact round trip and strict reading.
#include "io/history.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "util/input_error.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using ::radreg::testing::TempDir;
using ::radreg::testing::WriteText;
using ::testing::HasSubstr;

std::vector<HistoryRow> Rows() {
  std::vector<HistoryRow> rows;
  for (long scan = 0; scan < 3; ++scan) {
    rows.push_back({scan, 5.0 * scan, "R1.range_m", 300.0 + 0.1 / 3.0 * scan, 12.5 / (scan + 1), 0});
    rows.push_back({scan, 5.0 * scan, "R1.azimuth_minus_yaw_deg", 0.1 + 1e-17 * scan, 0.3, 0});
    rows.push_back({scan, 5.0 * scan, "R2.gross_range_m", -1.0 / 7.0, std::nullopt, 0});
  }
  return rows;
}

TEST(History, RoundTripsExactly) {
  TempDir tmp;
  const std::string path = tmp.Sub("h.csv");
  WriteHistory(path, Rows());
  const History h = ReadHistory(path);
  ASSERT_EQ(h.rows.size(), 9u);
  const std::vector<HistoryRow> written = Rows();
  for (size_t i = 0; i < 9; ++i) {
    const HistoryRow& a = written[i];
    const HistoryRow& b = h.rows[i];
    EXPECT_EQ(a.scan, b.scan);
    EXPECT_EQ(a.time_s, b.time_s);  // bit for bit (shortest round-trip text)
    EXPECT_EQ(a.parameter, b.parameter);
    EXPECT_EQ(a.value, b.value);
    EXPECT_EQ(a.std, b.std);
    EXPECT_EQ(b.line, static_cast<long>(i) + 2);
  }
  const std::vector<HistoryRow> last = FinalScanRows(h);
  ASSERT_EQ(last.size(), 3u);
  EXPECT_EQ(last[0].scan, 2);
}

TEST(History, ColumnsInAnyOrderAndCommentsAreRead) {
  TempDir tmp;
  const std::string path = tmp.Sub("h.csv");
  WriteText(path, "# an external filter\nparameter,std,value,time_s,scan,extra\nR1.range_m,1,2,0,0,x\n");
  const History h = ReadHistory(path);
  ASSERT_EQ(h.rows.size(), 1u);
  EXPECT_EQ(h.rows[0].value, 2.0);
  EXPECT_EQ(*h.rows[0].std, 1.0);
}

void ExpectError(const std::string& text, const std::string& message) {
  TempDir tmp;
  const std::string path = tmp.Sub("h.csv");
  WriteText(path, text);
  try {
    ReadHistory(path);
    FAIL() << "no error for " << text;
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), path + message);
  }
}

TEST(History, StrictReader) {
  const std::string header = "scan,time_s,parameter,value,std\n";
  ExpectError("scan,time_s,parameter,value\n0,0,R1.range_m,1\n", ":1: std: missing required column");
  ExpectError(header + "0,0,R1.range_m,abc,1\n", ":2: value: not a number \"abc\"");
  ExpectError(header + "0,0,R1.range_m,nan,1\n", ":2: value: not finite \"nan\"");
  ExpectError(header + "1.5,0,R1.range_m,1,1\n", ":2: scan: must be an integer >= 0, got \"1.5\"");
  ExpectError(header + "-1,0,R1.range_m,1,1\n", ":2: scan: must be an integer >= 0, got \"-1\"");
  ExpectError(header + "0,0,R1.range_m,1,-2\n", ":2: std: must be >= 0 (or empty: not determined), got \"-2\"");
  ExpectError(header + "0,0,R1 range,1,1\n", ":2: parameter: not an identifier ([A-Za-z0-9_.-]+) \"R1 range\"");
  ExpectError(header + "0,0,R1.range_m,1,1\n0,0,R1.range_m,2,1\n",
              ":3: parameter: R1.range_m appears twice in scan 0 (line 2 too)");
  ExpectError(header + "0,0,R1.range_m,1,1\n0,5,R1.range_gain,2,1\n",
              ":3: time_s: scan 0 has time 0 at line 2 and 5 here");
  ExpectError(header + "0,0,R1.range_m,1\n",
              ":2: std: too few fields (4, the header has 5): this column and those after it are missing");
  ExpectError(header, ": no rows: the history is empty");
  ExpectError("", ": empty file: no header line (and no plots or rows)");
}

}  // namespace
}  // namespace radreg
