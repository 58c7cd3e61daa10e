// Cross-check of a recursive estimator against a batch calibration:
// `radreg compare --report R.json --history H.csv`.
//
// Inputs: any report of the shape of SPEC §5.4 ("estimates" and optionally
// "derived", each {name: {"value": v, "std": s | null}}; other keys are
// ignored) and any history of the shape of SPEC §5.6 (io/history.h),
// of which the last scan is taken. Per parameter, in the report's order and
// then the history's:
//
//   batch v_b ± σ_b,  filter v_f ± σ_f,  d = (v_f − v_b) / σ_b,  σ_f / σ_b
//
// flagged "BEYOND 3σ" when |d| > kBeyondSigma. d is not formed when σ_b is
// null ("undetermined in batch") or 0 ("fixed in batch"); a parameter on one
// side only is listed as "not in the history" / "not in the report". σ_f
// below σ_b means the filter claims to know more than all the data and the
// prior together (overconfidence), which the ratio column shows.
#ifndef RADREG_REPORT_COMPARE_H_
#define RADREG_REPORT_COMPARE_H_

#include <optional>
#include <string>
#include <vector>

#include "io/history.h"

namespace radreg {

inline constexpr double kBeyondSigma = 3.0;

struct ReportEntry {
  std::string name;
  double value = 0.0;
  std::optional<double> std;  // null in the report: not determined
};

struct BatchEstimates {
  std::string source;
  std::vector<ReportEntry> entries;  // "estimates" then "derived", file order
};

// InputError "<file>: <key path>: <what>" for a file that is not JSON, has
// no "estimates" object (an observe report has none), an entry without a
// finite "value" or with a "std" that is neither null nor a number >= 0,
// a name that is not an identifier, or a name in both objects.
BatchEstimates ReadBatchEstimates(const std::string& path);

struct ComparisonRow {
  std::string parameter;
  std::optional<double> batch_value, batch_std;    // batch_std empty: null (or absent)
  std::optional<double> filter_value, filter_std;  // filter_std empty: not given
  bool in_batch = false, in_filter = false;
  std::optional<double> difference_sigma;          // (v_f − v_b) / σ_b
  std::optional<double> std_ratio;                 // σ_f / σ_b
  bool beyond = false;                             // |difference_sigma| > kBeyondSigma
  std::string note;
};

struct Comparison {
  std::string report_source, history_source;
  long final_scan = 0;
  double final_time_s = 0.0;
  std::vector<ComparisonRow> rows;
  int compared = 0;  // rows with a difference in σ
  int flagged = 0;   // of which beyond kBeyondSigma
};

// InputError (naming both files) when they share no parameter.
Comparison CompareWithBatch(const BatchEstimates& batch, const History& history);

// The table printed by `radreg compare`, with a closing line naming the
// flagged parameters.
std::string FormatComparison(const Comparison& comparison);

}  // namespace radreg

#endif  // RADREG_REPORT_COMPARE_H_
