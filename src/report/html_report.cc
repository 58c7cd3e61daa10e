#include "report/html_report.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>
#include <sstream>

#include <ceres/autodiff_cost_function.h>
#include <Eigen/Cholesky>

#include "geodesy/geodesy.h"
#include "io/atomic_file.h"
#include "util/input_error.h"
#include "io/data_files.h"
#include "io/json_util.h"
#include "batch/calibrate.h"
#include "residuals/ml_residual.h"
#include "residuals/plot_models.h"

namespace radreg {
namespace {

using ordered_json = nlohmann::ordered_json;

// Gauss-Newton on the group's target position at fixed biases, Jacobians
// from Ceres' autodiff of the ML functor; converged when a step is below a
// micrometre. Two or more radars' plots make the 3x3 normal matrix regular.
constexpr int kFuseIterations = 50;
constexpr double kFuseStepM = 1e-6;

template <class Model>
bool FuseGroup(const CalibrationData& data, const std::vector<int>& members, const std::vector<BiasVector>& biases,
               Eigen::Vector3d* ecef, std::vector<std::array<double, 3>>* residuals) {
  InstantPosition position;
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
  for (int m : members) {
    const PlotGeometry& g = data.plots[m];
    anchor += PlotEcefRelative<Model, double>(g, biases[g.radar].data(), Eigen::Vector3d::Zero());
  }
  position.anchor_ecef = anchor / static_cast<double>(members.size());
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  for (int m : members) costs.emplace_back(MlResidual<Model>::Create(data.plots[m], position));
  double x[3] = {0.0, 0.0, 0.0};
  bool converged = false;
  for (int it = 0; it < kFuseIterations && !converged; ++it) {
    Eigen::Matrix3d h = Eigen::Matrix3d::Zero();
    Eigen::Vector3d b = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < members.size(); ++k) {
      const PlotGeometry& g = data.plots[members[k]];
      const double* params[2] = {biases[g.radar].data(), x};
      Eigen::Matrix<double, 3, 3, Eigen::RowMajor> j;
      double* jacobians[2] = {nullptr, j.data()};
      Eigen::Vector3d r;
      costs[k]->Evaluate(params, r.data(), jacobians);
      h += j.transpose() * j;
      b += j.transpose() * r;
    }
    const Eigen::Vector3d dx = -h.ldlt().solve(b);
    if (!dx.allFinite()) break;
    for (int i = 0; i < 3; ++i) x[i] += dx[i];
    converged = dx.norm() < kFuseStepM;
  }
  *ecef = position.anchor_ecef + Eigen::Vector3d(x[0], x[1], x[2]);
  residuals->clear();
  for (size_t k = 0; k < members.size(); ++k) {
    const PlotGeometry& g = data.plots[members[k]];
    const double* params[2] = {biases[g.radar].data(), x};
    std::array<double, 3> r;
    costs[k]->Evaluate(params, r.data(), nullptr);
    residuals->push_back(r);
  }
  return converged;
}

bool Fuse(ModelKind model, const CalibrationData& data, const std::vector<int>& members,
          const std::vector<BiasVector>& biases, Eigen::Vector3d* ecef, std::vector<std::array<double, 3>>* r) {
  switch (model) {
    case ModelKind::kRotation:
      return FuseGroup<RotationModel>(data, members, biases, ecef, r);
    case ModelKind::kAbcm:
      return FuseGroup<AbcmModel>(data, members, biases, ecef, r);
    case ModelKind::kAbcmAboutZero:
      return FuseGroup<AbcmAboutZeroModel>(data, members, biases, ecef, r);
  }
  return false;
}

std::string Join(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += (s.empty() ? "" : ", ") + x;
  return s;
}

// The radar and bias index of a full estimate name, or radar "" when the
// name ends in no bias of SPEC §2 (a clock offset, a name of a newer radreg).
std::pair<std::string, int> SplitBiasName(const std::string& name) {
  for (int i = 0; i < kNumBiases; ++i) {
    const std::string suffix = std::string(".") + kBiasNames[i];
    if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
      return {name.substr(0, name.size() - suffix.size()), i};
  }
  return {"", -1};
}

ordered_json Stats(const ResidualStats& s) { return {{"n", s.n}, {"mean", s.mean}, {"std", s.std}}; }

std::string LastLines(const std::string& text, int lines) {
  size_t pos = text.size();
  while (pos > 0 && (text[pos - 1] == '\n')) --pos;
  const size_t end = pos;
  for (int k = 0; k < lines && pos != std::string::npos && pos > 0; ++k) pos = text.rfind('\n', pos - 1);
  return text.substr(pos == std::string::npos ? 0 : pos + 1, end - (pos == std::string::npos ? 0 : pos + 1));
}

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs argv[0] (no shell) with stdout and stderr to files; the exit status.
// Everything the child needs is prepared before fork (no allocation after
// it: the process may have threads).
int RunProcess(const std::vector<std::string>& argv, const std::string& out_path, const std::string& err_path) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  static const char kCannotRun[] = "cannot run the interpreter (execv failed)\n";
  const pid_t pid = fork();
  if (pid < 0) throw InputError(std::string("cannot start ") + argv[0] + ": " + std::strerror(errno));
  if (pid == 0) {
    const int out = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int err = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    if (out < 0 || err < 0) _exit(127);
    dup2(out, 1);
    dup2(err, 2);
    execv(args[0], args.data());
    ssize_t ignored = write(2, kCannotRun, sizeof kCannotRun - 1);
    (void)ignored;
    _exit(127);
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw InputError(std::string("waiting for ") + argv[0] + ": " + std::strerror(errno));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// A temporary directory removed when it goes out of scope.
class TempDir {
 public:
  TempDir() {
    const char* base = std::getenv("TMPDIR");
    std::string t = std::string(base && *base ? base : "/tmp") + "/radreg-html.XXXXXX";
    if (!mkdtemp(t.data())) throw InputError("cannot make a temporary directory " + t + ": " + std::strerror(errno));
    path_ = t;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

std::array<ResidualStats, 3> RadarResiduals::Stats(bool use_after) const {
  const auto& v = use_after ? after : before;
  std::array<ResidualStats, 3> s;
  for (int c = 0; c < 3; ++c) {
    s[c].n = static_cast<long>(v.size());
    if (v.empty()) continue;
    double sum = 0.0;
    for (const auto& r : v) sum += r[c];
    s[c].mean = sum / v.size();
    double ss = 0.0;
    for (const auto& r : v) ss += (r[c] - s[c].mean) * (r[c] - s[c].mean);
    s[c].std = v.size() > 1 ? std::sqrt(ss / (v.size() - 1)) : 0.0;
  }
  return s;
}

FigureData ComputeFigureData(const CalibrationData& data, ModelKind model, const std::vector<BiasVector>& before,
                             const std::vector<BiasVector>& after) {
  FigureData f;
  f.model = model;
  f.residuals.resize(data.radar_ids.size());
  for (size_t r = 0; r < data.radar_ids.size(); ++r) f.residuals[r].radar = data.radar_ids[r];
  const double max_elevation = DegToRad(kDefaultAbcmMaxElevationDeg);
  std::vector<std::array<double, 3>> rb, ra;
  for (size_t gi = 0; gi < data.groups.size(); ++gi) {
    std::vector<int> members;
    for (int m : data.groups[gi].members) {
      if (IsAbcm(model) && !AbcmUsable(data.plots[m].abcm, max_elevation)) {
        ++f.plots_excluded_abcm;
        continue;
      }
      members.push_back(m);
    }
    if (members.size() < 2) {
      ++f.single_radar_groups;
      continue;
    }
    Eigen::Vector3d xb, xa;
    const bool ok_b = Fuse(model, data, members, before, &xb, &rb);
    const bool ok_a = Fuse(model, data, members, after, &xa, &ra);
    if (!ok_b || !ok_a) ++f.groups_not_converged;
    f.groups.push_back(static_cast<int>(gi));
    f.fused_before.push_back(xb);
    f.fused_after.push_back(xa);
    for (size_t k = 0; k < members.size(); ++k) {
      RadarResiduals& out = f.residuals[data.plots[members[k]].radar];
      out.plots.push_back(members[k]);
      out.before.push_back(rb[k]);
      out.after.push_back(ra[k]);
    }
  }
  return f;
}

HtmlReportInput ReportForHtml(const ordered_json& report, const std::string& source, const CalibrationData& data,
                              const Sensors& sensors) {
  HtmlReportInput in;
  in.source = source;
  in.report = report;
  const OrderedJsonNode root(in.report, source, "");
  root.RequireObject();
  if (!root.Has("estimates"))
    root.Fail("missing required key \"estimates\" (an observe report has none: run radreg calibrate)");
  const std::string model = root["model"].String();
  if (model != "abcm" && model != "rotation") root["model"].FailGot("must be \"abcm\" or \"rotation\"");
  std::string linearization = "estimate";
  if (const auto l = root.Optional("abcm_linearization"); l && model == "abcm") linearization = l->String();
  try {
    in.model = ParseAbcmLinearization(ParseModel(model), linearization);
  } catch (const InputError& e) {
    root["abcm_linearization"].Fail(e.what());
  }
  // The estimates, as compare reads them (finite values, std null or >= 0).
  const OrderedJsonNode estimates = root["estimates"];
  estimates.RequireObject();
  std::map<std::string, std::map<int, double>> values;  // radar -> bias -> file units
  std::set<std::string> report_radars;
  for (auto it = estimates.value().begin(); it != estimates.value().end(); ++it) {
    const OrderedJsonNode e = estimates.Member(it.key(), it.value());
    e.RequireObject();
    const double v = e["value"].Number();
    if (const auto s = e.Optional("std"); s && !s->IsNull()) s->NonNegative();
    const auto [radar, index] = SplitBiasName(it.key());
    if (radar.empty()) {
      const std::string suffix = ".time_offset_s";
      if (it.key().size() > suffix.size() &&
          it.key().compare(it.key().size() - suffix.size(), suffix.size(), suffix) == 0)
        report_radars.insert(it.key().substr(0, it.key().size() - suffix.size()));
      continue;  // a clock offset: not part of an instant's residual
    }
    report_radars.insert(radar);
    values[radar][index] = v;
  }
  std::vector<std::string> sensor_ids;
  for (const RadarSensor& s : sensors.radars) sensor_ids.push_back(s.id);
  for (const std::string& r : report_radars) {
    if (sensors.RadarIndex(r) < 0)
      estimates.Fail("radar " + r + " is not in " + sensors.source + " (its radars: " + Join(sensor_ids) +
                     "): the report is of other radars than the sensors file");
  }
  std::vector<std::string> missing;
  for (const std::string& r : data.radar_ids)
    if (!report_radars.count(r)) missing.push_back(r);
  if (!missing.empty())
    estimates.Fail("no estimates for radar" + std::string(missing.size() > 1 ? "s " : " ") + Join(missing) + " of " +
                   data.plots_source + ": the report is of other radars than the plot log");
  for (size_t r = 0; r < data.radar_ids.size(); ++r) {
    const RadarSensor& s = sensors.radars[data.sensor_index[r]];
    BiasVector b = s.prior_mean;
    for (int i = 0; i < kNumBiases; ++i) {
      const auto& m = values[data.radar_ids[r]];
      const auto it = m.find(i);
      if (it == m.end()) {
        in.held.push_back(BiasFullName(data.radar_ids[r], i));
      } else {
        b[i] = it->second / BiasFileScale(i);
      }
    }
    in.estimates.push_back(b);
  }
  return in;
}

HtmlReportInput ReadReportForHtml(const std::string& path, const CalibrationData& data, const Sensors& sensors) {
  return ReportForHtml(ParseJsonFile<ordered_json>(path), path, data, sensors);
}

ordered_json FigureDataToJson(const HtmlReportInput& input, const PlotLog& log, const Sensors& sensors,
                              const CalibrationData& data, const FigureData& f) {
  ordered_json j;
  j["report_source"] = input.source;
  j["plots_source"] = log.source;
  j["sensors_source"] = sensors.source;
  j["model"] = ModelName(f.model);
  j["held_at_prior_mean"] = input.held;
  j["report"] = input.report;
  // The map: ENU (km) at the first plot's radar position.
  const Geodetic origin = data.plots.empty() ? Geodetic{} : log.plots[data.plots.front().plot].radar_position;
  const Eigen::Vector3d o = EcefFromGeodetic(origin);
  const Eigen::Matrix3d enu_from_ecef = EcefFromEnuRotation(origin).transpose();
  const auto enu_km = [&](const Eigen::Vector3d& x) {
    const Eigen::Vector3d e = enu_from_ecef * (x - o) / 1000.0;
    return std::array<double, 3>{e.x(), e.y(), e.z()};
  };
  j["map_origin"] = {{"lat_deg", origin.lat_deg}, {"lon_deg", origin.lon_deg}, {"height_m", origin.height_m}};
  constexpr size_t kMaxShown = 20000;
  ordered_json radars = ordered_json::array();
  for (size_t r = 0; r < data.radar_ids.size(); ++r) {
    const RadarSensor& s = sensors.radars[data.sensor_index[r]];
    ordered_json jr;
    jr["id"] = data.radar_ids[r];
    jr["sigma"] = {s.sigma_range_m, RadToDeg(s.sigma_azimuth_rad), RadToDeg(s.sigma_elevation_rad)};
    // The ship's track and the radar's coverage (ground range of its plots).
    std::vector<int> mine;
    for (size_t p = 0; p < data.plots.size(); ++p)
      if (data.plots[p].radar == static_cast<int>(r)) mine.push_back(static_cast<int>(p));
    std::sort(mine.begin(), mine.end(),
              [&](int a, int b) { return data.plots[a].time_s < data.plots[b].time_s; });
    const size_t track_stride = std::max<size_t>(1, (mine.size() + 4999) / 5000);
    ordered_json east = ordered_json::array(), north = ordered_json::array();
    double ground_max = 0.0;
    Eigen::Vector3d mean_ecef = Eigen::Vector3d::Zero();
    for (size_t k = 0; k < mine.size(); ++k) {
      const PlotGeometry& g = data.plots[mine[k]];
      ground_max = std::max(ground_max, g.measured.range * std::cos(g.measured.elevation));
      mean_ecef += g.radar_ecef;
      if (k % track_stride == 0 || k + 1 == mine.size()) {
        const auto e = enu_km(g.radar_ecef);
        east.push_back(e[0]);
        north.push_back(e[1]);
      }
    }
    if (!mine.empty()) mean_ecef /= static_cast<double>(mine.size());
    const auto m = enu_km(mean_ecef);
    jr["track"] = {{"east_km", east}, {"north_km", north}};
    jr["mean_position_km"] = {m[0], m[1]};
    jr["ground_range_max_km"] = ground_max / 1000.0;
    // Residuals, every stride-th shown; the statistics over all.
    const RadarResiduals& res = f.residuals[r];
    const size_t stride = std::max<size_t>(1, (res.plots.size() + kMaxShown - 1) / kMaxShown);
    ordered_json x_range = ordered_json::array(), x_az = ordered_json::array(), x_t = ordered_json::array();
    std::array<ordered_json, 3> rb, ra;
    for (int c = 0; c < 3; ++c) rb[c] = ra[c] = ordered_json::array();
    for (size_t k = 0; k < res.plots.size(); k += stride) {
      const PlotGeometry& g = data.plots[res.plots[k]];
      x_range.push_back(g.measured.range / 1000.0);
      x_az.push_back(RadToDeg(WrapTwoPi(g.measured.azimuth)));
      x_t.push_back(g.time_s);
      for (int c = 0; c < 3; ++c) {
        rb[c].push_back(res.before[k][c]);
        ra[c].push_back(res.after[k][c]);
      }
    }
    const auto sb = res.Stats(false), sa = res.Stats(true);
    const char* names[3] = {"range", "azimuth", "elevation"};
    ordered_json jb, ja, stats_b, stats_a;
    for (int c = 0; c < 3; ++c) {
      jb[names[c]] = rb[c];
      ja[names[c]] = ra[c];
      stats_b[names[c]] = Stats(sb[c]);
      stats_a[names[c]] = Stats(sa[c]);
    }
    jr["residuals"] = {{"plots", res.plots.size()}, {"shown_every", stride}, {"range_km", x_range},
                       {"azimuth_deg", x_az}, {"time_s", x_t}, {"before", jb}, {"after", ja},
                       {"stats_before", stats_b}, {"stats_after", stats_a}};
    radars.push_back(jr);
  }
  j["radars"] = radars;
  j["residual_groups"] = {{"multi_radar", f.groups.size()},
                          {"single_radar", f.single_radar_groups},
                          {"plots_excluded_abcm_near_zenith", f.plots_excluded_abcm},
                          {"fused_not_converged", f.groups_not_converged}};
  // Fused targets per target id, after (and before) correction.
  std::map<int, std::array<std::array<ordered_json, 3>, 2>> targets;
  const size_t gstride = std::max<size_t>(1, (f.groups.size() + kMaxShown - 1) / kMaxShown);
  for (size_t k = 0; k < f.groups.size(); k += gstride) {
    auto& t = targets[data.groups[f.groups[k]].target];
    const auto a = enu_km(f.fused_after[k]), b = enu_km(f.fused_before[k]);
    for (int c = 0; c < 3; ++c) {
      t[0][c].push_back(a[c]);
      t[1][c].push_back(b[c]);
    }
  }
  ordered_json jt = ordered_json::array();
  for (auto& [target, t] : targets) {
    jt.push_back({{"id", log.target_ids[target]},
                  {"after", {{"east_km", t[0][0]}, {"north_km", t[0][1]}, {"up_km", t[0][2]}}},
                  {"before", {{"east_km", t[1][0]}, {"north_km", t[1][1]}, {"up_km", t[1][2]}}}});
  }
  j["targets"] = jt;
  j["targets_shown_every"] = gstride;
  // The correlation matrix of the estimates from the SPEC's covariance
  // (null where a std is null or 0).
  const ordered_json& rep = input.report;
  if (rep.contains("parameters") && rep.contains("covariance") && rep["parameters"].is_array() &&
      rep["covariance"].is_array() && rep["covariance"].size() == rep["parameters"].size()) {
    const size_t n = rep["parameters"].size();
    bool shape = true;
    for (const auto& row : rep["covariance"]) shape = shape && row.is_array() && row.size() == n;
    if (shape) {
      const auto c = [&](size_t a, size_t b) -> std::optional<double> {
        const auto& v = rep["covariance"][a][b];
        if (!v.is_number()) return std::nullopt;
        return v.get<double>();
      };
      ordered_json m = ordered_json::array();
      for (size_t a = 0; a < n; ++a) {
        ordered_json row = ordered_json::array();
        for (size_t b = 0; b < n; ++b) {
          const auto ab = c(a, b), aa = c(a, a), bb = c(b, b);
          if (ab && aa && bb && *aa > 0 && *bb > 0) {
            row.push_back(*ab / std::sqrt(*aa * *bb));
          } else {
            row.push_back(nullptr);
          }
        }
        m.push_back(row);
      }
      j["correlation"] = {{"parameters", rep["parameters"]}, {"matrix", m}};
    }
  }
  return j;
}

std::string FindRenderScript() { return FindDataFile("render_report.py", "the HTML report's script"); }

void WriteHtmlReport(const std::string& html_path, const HtmlReportInput& input, const PlotLog& log,
                     const Sensors& sensors, const CalibrationData& data) {
  const std::string script = FindRenderScript();
  const FigureData figures = ComputeFigureData(data, input.model, PriorMeans(data, sensors), input.estimates);
  const ordered_json j = FigureDataToJson(input, log, sensors, data, figures);
  TempDir tmp;
  const std::string data_path = tmp.path() + "/figures.json", page = tmp.path() + "/report.html";
  {
    std::ofstream out(data_path);
    out << j.dump();
    if (!out) throw InputError(data_path + ": cannot write the figure data");
  }
  const std::string out_log = tmp.path() + "/stdout.txt", err_log = tmp.path() + "/stderr.txt";
  const int status = RunProcess({kHtmlPython, script, data_path, page}, out_log, err_log);
  if (status != 0) {
    std::string why = LastLines(ReadAll(err_log), 6);
    if (why.find("No module named 'matplotlib'") != std::string::npos)
      why += " (apt-get install python3-matplotlib)";
    throw InputError("the HTML report for " + html_path + " was not written: " + std::string(kHtmlPython) + " " +
                     script + " failed (exit " + std::to_string(status) + "): " + why);
  }
  const std::string html = ReadAll(page);
  if (html.empty()) throw InputError(script + " wrote no page for " + html_path);
  WriteFileAtomically(html_path, [&](std::ostream& os) { os << html; });
}

}  // namespace radreg
