// Simulator truth files (SPEC §5.5, §6).
//
// truth.json holds the biases in file units (m, 1, degrees; SPEC §2) under
// their full names "<radar>.<bias>"; Truth holds them in internal units
// (model/bias.h). The JSON is read and written with nlohmann::ordered_json
// so that the radars keep the file's order.
#include "io/truth_io.h"

#include <climits>
#include <cmath>
#include <map>
#include <optional>
#include <ostream>
#include <set>

#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/csv_util.h"
#include "util/input_error.h"
#include "io/json_util.h"
#include "model/angles.h"
#include "model/bias.h"

namespace radreg {
namespace {

using nlohmann::ordered_json;

constexpr const char* kTimeOffsetName = "time_offset_s";  // SPEC §6
constexpr const char* kTruthTargetColumns[] = {"time_s", "target", "x_ecef_m", "y_ecef_m", "z_ecef_m"};
// The two more columns of the SPEC §6 form, appended in this order.
constexpr const char* kSection6Columns[] = {"radar", "true_time_s"};

[[noreturn]] void WriteError(const std::string& path, const std::string& field, const std::string& what) {
  throw InputError(InputErrorMessage(path, 0, field, "cannot write: " + what));
}

double FiniteForWrite(double x, const std::string& path, const std::string& field) {
  if (!std::isfinite(x)) WriteError(path, field, "not finite (" + FormatDouble(x) + ")");
  return x;
}

}  // namespace

void WriteTruth(const std::string& path, const Truth& truth) {
  if (truth.radar_ids.size() != truth.biases.size()) {
    WriteError(path, "biases", std::to_string(truth.radar_ids.size()) + " radar ids but " +
                                   std::to_string(truth.biases.size()) + " bias vectors");
  }
  const bool offsets = !truth.time_offsets_s.empty();
  if (offsets && truth.time_offsets_s.size() != truth.radar_ids.size()) {
    WriteError(path, "biases", std::to_string(truth.radar_ids.size()) + " radar ids but " +
                                   std::to_string(truth.time_offsets_s.size()) + " time offsets");
  }
  ordered_json j;
  j["problem"] = truth.problem;
  j["run"] = truth.run;
  j["seed"] = truth.seed;
  ordered_json biases = ordered_json::object();
  std::set<std::string> seen;
  for (size_t r = 0; r < truth.radar_ids.size(); ++r) {
    const std::string& id = truth.radar_ids[r];
    if (!IsIdentifier(id)) WriteError(path, "biases", "radar id is not an identifier " + Quoted(id));
    if (!seen.insert(id).second) WriteError(path, "biases", "radar id " + Quoted(id) + " appears twice");
    for (int i = 0; i < kNumBiases; ++i) {
      const std::string name = BiasFullName(id, i);
      const double internal = truth.biases[r][i];
      biases[name] = FiniteForWrite(i >= kAzimuth ? DegreesForFile(internal) : internal, path, "biases." + name);
    }
    if (offsets) {
      const std::string name = id + "." + kTimeOffsetName;
      biases[name] = FiniteForWrite(truth.time_offsets_s[r], path, "biases." + name);
    }
  }
  j["biases"] = biases;
  if (!truth.bias_changes.empty()) {
    if (truth.bias_changes.size() != truth.radar_ids.size()) {
      WriteError(path, "bias_change", std::to_string(truth.radar_ids.size()) + " radar ids but " +
                                          std::to_string(truth.bias_changes.size()) + " bias changes");
    }
    // SPEC §5.3: { "<radar>": { "at_s": ..., "biases": { "<radar>.<bias>": ... } } }, the changed ones.
    ordered_json changes = ordered_json::object();
    for (size_t r = 0; r < truth.radar_ids.size(); ++r) {
      const auto& step = truth.bias_changes[r];
      if (!step) continue;
      const std::string& id = truth.radar_ids[r];
      ordered_json after = ordered_json::object();
      for (int i = 0; i < kNumBiases; ++i) {
        if (!step->changed[i]) continue;
        const std::string name = BiasFullName(id, i);
        after[name] = FiniteForWrite(i >= kAzimuth ? DegreesForFile(step->after[i]) : step->after[i], path,
                                     "bias_change." + id + ".biases." + name);
      }
      changes[id] = {{"at_s", FiniteForWrite(step->at_s, path, "bias_change." + id + ".at_s")},
                     {"biases", after}};
    }
    j["bias_change"] = changes;
  }
  WriteFileAtomically(path, [&j](std::ostream& out) { out << j.dump(2) << "\n"; });
}

Truth ReadTruth(const std::string& path) {
  const ordered_json j = ParseJsonFile<ordered_json>(path);
  const OrderedJsonNode root(j, path, "");
  root.RequireObject();
  Truth truth;
  truth.source = path;
  truth.problem = root["problem"].String();
  const long long run = root["run"].Integer(0);
  if (run > INT_MAX) root["run"].FailGot("must be an integer in [0, " + std::to_string(INT_MAX) + "]");
  truth.run = static_cast<int>(run);
  truth.seed = root["seed"].Unsigned64();

  const OrderedJsonNode biases = root["biases"];
  biases.RequireObject();
  // Per radar (file order of first appearance): which of the seven biases
  // were given, and its clock offset if given (SPEC §6).
  std::vector<std::array<bool, kNumBiases>> given;
  std::vector<std::optional<double>> offsets;
  bool any_offset = false;
  for (auto it = biases.value().begin(); it != biases.value().end(); ++it) {
    const std::string& key = it.key();
    const OrderedJsonNode node = biases.Member(key, it.value());
    // Radar ids may contain '.', bias names do not: split at the last one.
    const size_t dot = key.rfind('.');
    const std::string radar = dot == std::string::npos ? std::string() : key.substr(0, dot);
    const std::string bias = dot == std::string::npos ? key : key.substr(dot + 1);
    if (!IsIdentifier(radar)) {
      node.Fail("not a full bias name \"<radar>.<bias>\" with a radar id [A-Za-z0-9_.-]+");
    }
    const double value = node.Number();
    const bool is_offset = bias == kTimeOffsetName;
    const int b = is_offset ? -1 : BiasIndexFromName(bias);
    if (!is_offset && b < 0) {
      std::string known;
      for (const char* n : kBiasNames) known += std::string(n) + ", ";
      node.Fail("unknown bias name " + Quoted(bias) + " (known: " + known + kTimeOffsetName + ")");
    }
    int r = truth.RadarIndex(radar);
    if (r < 0) {
      r = static_cast<int>(truth.radar_ids.size());
      truth.radar_ids.push_back(radar);
      truth.biases.push_back(BiasVector{});
      given.push_back({});
      offsets.emplace_back();
    }
    if (is_offset) {
      offsets[r] = value;
      any_offset = true;
    } else {
      truth.biases[r][b] = b >= kAzimuth ? DegToRad(value) : value;
      given[r][b] = true;
    }
  }
  if (truth.radar_ids.empty()) biases.Fail("no biases (every bias of every radar is required)");
  for (size_t r = 0; r < truth.radar_ids.size(); ++r) {
    for (int i = 0; i < kNumBiases; ++i) {
      if (given[r][i]) continue;
      throw InputError(InputErrorMessage(path, 0, "biases." + BiasFullName(truth.radar_ids[r], i),
                                         "missing required key (every bias of every radar is required)"));
    }
  }
  // SPEC §6: "absent from a file it is 0". A writer gives every radar's
  // (ours does); a reader takes a missing one as 0.
  if (any_offset) {
    for (size_t r = 0; r < truth.radar_ids.size(); ++r) truth.time_offsets_s.push_back(offsets[r].value_or(0.0));
  }
  if (const auto changes = root.Optional("bias_change")) {
    // SPEC §5.3: the step of each radar that has one; the others keep `biases`.
    changes->RequireObject();
    truth.bias_changes.assign(truth.radar_ids.size(), std::nullopt);
    for (auto it = changes->value().begin(); it != changes->value().end(); ++it) {
      const OrderedJsonNode change = changes->Member(it.key(), it.value());
      const int r = truth.RadarIndex(it.key());
      if (r < 0) change.Fail("radar " + Quoted(it.key()) + " has no biases in \"biases\"");
      change.RequireObject();
      change.OnlyKeys({"at_s", "biases"});
      BiasStep step;
      step.at_s = change["at_s"].Number();
      step.after = truth.biases[r];
      const OrderedJsonNode after = change["biases"];
      after.RequireObject();
      for (auto b = after.value().begin(); b != after.value().end(); ++b) {
        const OrderedJsonNode node = after.Member(b.key(), b.value());
        int i = -1;
        for (int k = 0; k < kNumBiases; ++k)
          if (b.key() == BiasFullName(it.key(), k)) i = k;
        if (i < 0) node.Fail("not a bias of " + it.key() + " (\"" + it.key() + ".<bias>\", SPEC §2)");
        const double value = node.Number();
        step.after[i] = i >= kAzimuth ? DegToRad(value) : value;
        step.changed[i] = true;
      }
      truth.bias_changes[r] = step;
    }
  }
  return truth;
}

void WriteTruthTargets(const std::string& path, const std::vector<TruthTarget>& rows) {
  // The form is the rows': all with a radar (SPEC §6) or none (§5.5).
  const bool section6 = !rows.empty() && !rows.front().radar.empty();
  for (size_t k = 0; k < rows.size(); ++k) {
    const TruthTarget& t = rows[k];
    const std::string row = "row " + std::to_string(k) + ": ";
    if (!IsTargetId(t.target)) WriteError(path, "target", row + "not an identifier " + Quoted(t.target));
    FiniteForWrite(t.time_s, path, "time_s");
    for (int a = 0; a < 3; ++a) FiniteForWrite(t.x_ecef[a], path, kTruthTargetColumns[2 + a]);
    if (section6) {
      if (!IsIdentifier(t.radar)) {
        WriteError(path, "radar", row + "not an identifier " + Quoted(t.radar) +
                                      " (the SPEC §6 form needs every row's radar)");
      }
      FiniteForWrite(t.true_time_s, path, "true_time_s");
    } else if (!t.radar.empty()) {
      WriteError(path, "radar", row + "has a radar but row 0 has none (one form per file)");
    }
  }
  WriteFileAtomically(path, [&rows, section6](std::ostream& out) {
    for (size_t i = 0; i < std::size(kTruthTargetColumns); ++i) out << (i ? "," : "") << kTruthTargetColumns[i];
    if (section6) {
      for (const char* c : kSection6Columns) out << ',' << c;
    }
    out << "\n";
    for (const TruthTarget& t : rows) {
      out << FormatDouble(t.time_s) << ',' << t.target << ',' << FormatDouble(t.x_ecef.x()) << ','
          << FormatDouble(t.x_ecef.y()) << ',' << FormatDouble(t.x_ecef.z());
      if (section6) out << ',' << t.radar << ',' << FormatDouble(t.true_time_s);
      out << '\n';
    }
  });
}

std::vector<TruthTarget> ReadTruthTargets(const std::string& path) {
  CsvReader csv(path);
  int c[std::size(kTruthTargetColumns)];
  for (size_t i = 0; i < std::size(kTruthTargetColumns); ++i) c[i] = csv.RequireColumn(kTruthTargetColumns[i]);
  // SPEC §6 form: both more columns, or neither.
  const int c_radar = csv.Column(kSection6Columns[0]);
  const int c_true_time = csv.Column(kSection6Columns[1]);
  if ((c_radar < 0) != (c_true_time < 0)) {
    const char* missing = c_radar < 0 ? kSection6Columns[0] : kSection6Columns[1];
    const char* present = c_radar < 0 ? kSection6Columns[1] : kSection6Columns[0];
    throw InputError(InputErrorMessage(path, csv.header_line(), missing,
                                       std::string("missing column (required with ") + present +
                                           ", SPEC §6)"));
  }
  std::vector<TruthTarget> rows;
  while (csv.NextRow()) {
    TruthTarget t;
    t.time_s = csv.Number(c[0]);
    t.target = csv.TargetId(c[1]);
    t.x_ecef = Eigen::Vector3d(csv.Number(c[2]), csv.Number(c[3]), csv.Number(c[4]));
    if (c_radar >= 0) {
      t.radar = csv.Identifier(c_radar);
      t.true_time_s = csv.Number(c_true_time);
    } else {
      t.true_time_s = t.time_s;
    }
    rows.push_back(t);
  }
  if (rows.empty()) {
    throw InputError(InputErrorMessage(path, csv.header_line(), "", "no rows (only a header line)"));
  }
  return rows;
}

}  // namespace radreg
