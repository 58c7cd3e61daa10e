#include "report/limits.h"

#include <cmath>

#include "analysis/parameter_space.h"
#include "io/csv_util.h"
#include "util/input_error.h"
#include "io/json_util.h"
#include "model/bias.h"

namespace radreg {
namespace {

// Short names a limit may carry: the biases of SPEC §2, the clock offset
// (§6) and the derived quantities of §5.4.
std::vector<std::string> ShortNames() {
  std::vector<std::string> names(kBiasNames.begin(), kBiasNames.end());
  names.push_back(kTimeOffsetFileName);
  names.push_back("azimuth_minus_yaw_deg");
  names.push_back("gross_range_m");
  return names;
}

bool IsShortName(const std::string& name) {
  for (const std::string& n : ShortNames())
    if (n == name) return true;
  return false;
}

}  // namespace

LimitsFile ReadLimits(const std::string& path) {
  const nlohmann::json j = ParseJsonFile(path);
  const JsonNode root(j, path, "");
  root.RequireObject();
  LimitsFile out;
  out.source = path;
  for (auto it = j.begin(); it != j.end(); ++it) {
    if (IsCommentKey(it.key())) continue;
    out.limits[it.key()] = root.Member(it.key(), it.value()).Positive();
  }
  if (out.limits.empty()) root.Fail("no limits (an object such as { \"range_m\": 100, \"azimuth_minus_yaw_deg\": 0.1 })");
  return out;
}

void CheckLimitNames(const LimitsFile& limits, const std::vector<std::string>& radar_ids) {
  for (const auto& [name, limit] : limits.limits) {
    if (IsShortName(name)) continue;
    // "<radar>.<name>": radar ids may hold '.', names do not.
    const size_t dot = name.rfind('.');
    const std::string radar = dot == std::string::npos ? std::string() : name.substr(0, dot);
    const std::string rest = dot == std::string::npos ? name : name.substr(dot + 1);
    bool known_radar = false;
    for (const std::string& id : radar_ids) known_radar = known_radar || id == radar;
    if (known_radar && IsShortName(rest)) continue;
    std::string names, radars;
    for (const std::string& n : ShortNames()) names += (names.empty() ? "" : ", ") + n;
    for (const std::string& id : radar_ids) radars += (radars.empty() ? "" : ", ") + id;
    const std::string what =
        !IsShortName(rest) ? "unknown quantity " + Quoted(rest) + " (known: " + names + ")"
                           : "no radar " + Quoted(radar) + " among the calibrated radars (" + radars + ")";
    throw InputError(InputErrorMessage(limits.source, 0, name, what));
  }
}

std::vector<LimitVerdict> LimitVerdicts(const LimitsFile& limits, const std::vector<ReportedQuantity>& quantities) {
  std::vector<LimitVerdict> out;
  for (const ReportedQuantity& q : quantities) {
    auto it = limits.limits.find(q.name);
    if (it == limits.limits.end()) it = limits.limits.find(q.short_name);
    if (it == limits.limits.end()) continue;
    LimitVerdict v;
    v.name = q.name;
    v.limit = it->second;
    v.value = q.value;
    if (q.determined_by == "fixed") {
      v.verdict = "fixed";
    } else if (!q.std) {
      v.verdict = "cannot tell";
    } else {
      v.low = q.value - kLimitsIntervalZ * *q.std;
      v.high = q.value + kLimitsIntervalZ * *q.std;
      if (*v.low >= -v.limit && *v.high <= v.limit) {
        v.verdict = "pass";
      } else if (*v.low > v.limit || *v.high < -v.limit) {
        v.verdict = "fail";
      } else {
        v.verdict = "cannot tell";
      }
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace radreg
