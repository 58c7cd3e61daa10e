// Where a calibration's per-solve lines go (the solver's brief report, the
// coverage and data warnings of one result): glog INFO / WARNING in a
// standalone run (`radreg calibrate`, `observe`, `filter`), VLOG(1) inside
// a study that solves thousands of times (the Monte Carlo,
// montecarlo/montecarlo.h), where they would bury its progress bar; the
// warnings stay in each result either way (CalibrationResult::warnings).
#ifndef RADREG_UTIL_SOLVE_LOG_H_
#define RADREG_UTIL_SOLVE_LOG_H_

#include <string>

#include <glog/logging.h>

namespace radreg {

enum class SolveLogLevel { kInfo, kWarning };

// loud: LOG(INFO) / LOG(WARNING) by level; else VLOG(1).
inline void SolveLog(bool loud, SolveLogLevel level, const std::string& message) {
  if (!loud) {
    VLOG(1) << message;
  } else if (level == SolveLogLevel::kWarning) {
    LOG(WARNING) << message;
  } else {
    LOG(INFO) << message;
  }
}

}  // namespace radreg

#endif  // RADREG_UTIL_SOLVE_LOG_H_
