// Accuracy limits (SPEC §5.4 `limits`, `calibrate --limits L.json`): per
// bias name of SPEC §2 or derived quantity (for every radar), or per full
// name (one radar; a full name beats a short one), a maximum |value| in
// file units; each quantity it applies to gets a verdict from its 95 %
// interval value ± 1.96·std: "pass" inside ±limit, "fail" outside,
// "cannot tell" when it straddles the limit or the std is null, "fixed" for
// a quantity held fixed.
#ifndef RADREG_REPORT_LIMITS_H_
#define RADREG_REPORT_LIMITS_H_

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "report/quantities.h"

namespace radreg {

inline constexpr double kLimitsIntervalZ = 1.959963984540054;  // two-sided 95 %

struct LimitsFile {
  std::string source;
  std::map<std::string, double> limits;  // name as in the file -> limit (file units, > 0)
};

// Reads L.json: an object of positive finite numbers. Throws InputError
// naming the file and key for anything else (a duplicate key too).
LimitsFile ReadLimits(const std::string& path);

// Throws InputError naming the file and key for a name that is neither a
// short name of SPEC §2 / `derived` nor "<radar>.<name>" of one of
// `radar_ids`.
void CheckLimitNames(const LimitsFile& limits, const std::vector<std::string>& radar_ids);

struct LimitVerdict {
  std::string name;  // full name of the quantity
  double limit = 0.0;
  std::string verdict;  // pass, fail, cannot tell, fixed
  double value = 0.0;
  std::optional<double> low, high;  // the 95 % interval (empty: no std)
};

// A verdict per quantity of `quantities` that a limit applies to, in their order.
std::vector<LimitVerdict> LimitVerdicts(const LimitsFile& limits, const std::vector<ReportedQuantity>& quantities);

}  // namespace radreg

#endif  // RADREG_REPORT_LIMITS_H_
