#include <iostream>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "cli/command.h"
#include "cli/common_flags.h"
#include "cli/filter.h"
#include "report/compare.h"
#include "io/history.h"

DEFINE_bool(fail_beyond_sigma, false,
            "Exit 1 when a filter estimate lies beyond 3 batch σ (default: print the flags, exit 0).");

namespace radreg {

void CompareOptions::Check() const {
  RequireFlag("report", report_path);
  RequireFlag("history", history_path);
}

int CompareImpl(const CompareOptions& options, std::ostream& out) {
  options.Check();
  const BatchEstimates batch = ReadBatchEstimates(options.report_path);
  const History history = ReadHistory(options.history_path);
  const Comparison c = CompareWithBatch(batch, history);
  out << FormatComparison(c);
  if (c.flagged > 0) {
    LOG(WARNING) << c.flagged << " filter estimate(s) beyond 3 batch σ";
    if (options.fail_beyond_sigma) {
      LOG(ERROR) << "--fail_beyond_sigma: " << c.flagged << " parameter(s) beyond 3 batch σ";
      return 1;
    }
  }
  return 0;
}

int RunCompare(int argc, char** argv) {
  if (!ParseCommandFlags("compare", __FILE__, {"report", "history"}, &argc, &argv)) return 0;
  CompareOptions o;
  o.report_path = FLAGS_report;
  o.history_path = FLAGS_history;
  o.fail_beyond_sigma = FLAGS_fail_beyond_sigma;
  return CompareImpl(o, std::cout);
}

}  // namespace radreg
