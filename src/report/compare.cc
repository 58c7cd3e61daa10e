#include "report/compare.h"

#include <cmath>
#include <cstdio>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "util/input_error.h"
#include "io/json_util.h"

namespace radreg {
namespace {

void ReadEntries(const OrderedJsonNode& object, std::set<std::string>* seen, std::vector<ReportEntry>* out) {
  object.RequireObject();
  for (auto it = object.value().begin(); it != object.value().end(); ++it) {
    const OrderedJsonNode e = object.Member(it.key(), it.value());
    if (!IsIdentifier(it.key())) e.Fail("a parameter name must be an identifier ([A-Za-z0-9_.-]+)");
    if (!seen->insert(it.key()).second) e.Fail("named in both \"estimates\" and \"derived\"");
    e.RequireObject();
    ReportEntry r;
    r.name = it.key();
    r.value = e["value"].Number();
    const OrderedJsonNode s = e["std"];
    if (!s.IsNull()) r.std = s.NonNegative();
    out->push_back(std::move(r));
  }
}

std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string ValueStd(const std::optional<double>& v, const std::optional<double>& s, bool present,
                     const char* undetermined) {
  if (!present) return "-";
  std::string t = Fmt("%.7g", *v);
  t += s ? " ± " + Fmt("%.4g", *s) : std::string(" ± ") + undetermined;
  return t;
}

std::string Pad(const std::string& s, size_t width) {
  // Width in characters, counting the multi-byte "±" and "σ" once.
  size_t chars = 0;
  for (const unsigned char c : s) chars += (c & 0xC0) != 0x80;
  return s + std::string(width > chars ? width - chars : 1, ' ');
}

}  // namespace

BatchEstimates ReadBatchEstimates(const std::string& path) {
  const nlohmann::ordered_json j = ParseJsonFile<nlohmann::ordered_json>(path);
  const OrderedJsonNode root(j, path, "");
  root.RequireObject();
  BatchEstimates b;
  b.source = path;
  std::set<std::string> seen;
  if (!root.Has("estimates")) {
    root.Fail("missing required key \"estimates\" (an observe report has none: run radreg calibrate)");
  }
  ReadEntries(root["estimates"], &seen, &b.entries);
  if (const auto derived = root.Optional("derived")) ReadEntries(*derived, &seen, &b.entries);
  return b;
}

Comparison CompareWithBatch(const BatchEstimates& batch, const History& history) {
  Comparison c;
  c.report_source = batch.source;
  c.history_source = history.source;
  const std::vector<HistoryRow> last = FinalScanRows(history);
  c.final_scan = last.front().scan;
  c.final_time_s = last.front().time_s;
  std::map<std::string, const HistoryRow*> filter;
  for (const HistoryRow& r : last) filter[r.parameter] = &r;

  int common = 0;
  std::set<std::string> done;
  for (const ReportEntry& e : batch.entries) {
    ComparisonRow row;
    row.parameter = e.name;
    row.in_batch = true;
    row.batch_value = e.value;
    row.batch_std = e.std;
    const auto it = filter.find(e.name);
    if (it != filter.end()) {
      ++common;
      row.in_filter = true;
      row.filter_value = it->second->value;
      row.filter_std = it->second->std;
      if (!e.std) {
        row.note = "undetermined in batch";
      } else if (*e.std == 0.0) {
        row.note = "fixed in batch";
      } else {
        row.difference_sigma = (*row.filter_value - e.value) / *e.std;
        if (row.filter_std) row.std_ratio = *row.filter_std / *e.std;
        ++c.compared;
        if (std::abs(*row.difference_sigma) > kBeyondSigma) {
          row.beyond = true;
          row.note = "BEYOND 3σ";
          ++c.flagged;
        }
      }
    } else {
      row.note = "not in the history";
    }
    done.insert(e.name);
    c.rows.push_back(std::move(row));
  }
  for (const HistoryRow& r : last) {
    if (done.count(r.parameter)) continue;
    ComparisonRow row;
    row.parameter = r.parameter;
    row.in_filter = true;
    row.filter_value = r.value;
    row.filter_std = r.std;
    row.note = "not in the report";
    c.rows.push_back(std::move(row));
  }
  if (common == 0) {
    throw InputError(history.source + ": no parameter of its last scan (" + std::to_string(c.final_scan) +
                     ") is in " + batch.source + ": not the same radars?");
  }
  return c;
}

std::string FormatComparison(const Comparison& c) {
  std::ostringstream s;
  s << "filter " << c.history_source << " (last scan " << c.final_scan << ", t = " << Fmt("%.6g", c.final_time_s)
    << " s) against batch " << c.report_source << "\n\n";
  constexpr size_t kName = 30, kValue = 28, kD = 10, kR = 8;
  s << Pad("parameter", kName) << Pad("batch", kValue) << Pad("filter", kValue) << Pad("(f-b)/σb", kD)
    << Pad("σf/σb", kR) << "\n";
  for (const ComparisonRow& r : c.rows) {
    s << Pad(r.parameter, kName) << Pad(ValueStd(r.batch_value, r.batch_std, r.in_batch, "null"), kValue)
      << Pad(ValueStd(r.filter_value, r.filter_std, r.in_filter, "?"), kValue)
      << Pad(r.difference_sigma ? Fmt("%+.2f", *r.difference_sigma) : "-", kD)
      << Pad(r.std_ratio ? Fmt("%.3f", *r.std_ratio) : "-", kR) << r.note << "\n";
  }
  s << "\n" << c.compared << " parameters compared, " << c.flagged << " beyond " << Fmt("%g", kBeyondSigma)
    << " batch σ";
  if (c.flagged) {
    s << ":";
    for (const ComparisonRow& r : c.rows)
      if (r.beyond) s << " " << r.parameter;
  }
  s << "\n";
  return s.str();
}

}  // namespace radreg
