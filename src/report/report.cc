#include "report/report.h"

#include <cmath>
#include <map>
#include <cstdio>
#include <sstream>

#include "io/atomic_file.h"
#include "report/quantities.h"
#include "model/angles.h"
#include "residuals/plot_models.h"

namespace radreg {
namespace {

using nlohmann::json;

json Number(std::optional<double> v) { return v ? json(*v) : json(nullptr); }

std::optional<double> ParameterStd(const CalibrationResult& r, int radar, int bias) {
  const int i = r.space.Find(radar, bias);
  if (i < 0) return 0.0;  // fixed: held, no uncertainty from the data
  const auto s = r.posterior.Std(i);
  if (!s) return std::nullopt;
  return *s * r.space.FileScale(i);
}

std::optional<double> TruthValue(const ReportContext& c, const std::string& radar, int bias) {
  if (!c.truth) return std::nullopt;
  const int t = c.truth->RadarIndex(radar);
  if (t < 0) return std::nullopt;
  if (bias == kTimeOffset) return c.truth->TimeOffset(t);
  return c.truth->biases[t][bias] * BiasFileScale(bias);
}

json DirectionJson(const NamedDirection& d) {
  json combo = json::object(), file = json::object();
  for (const auto& [name, v] : d.combination) combo[name] = v;
  for (const auto& [name, v] : d.combination_file_units) file[name] = v;
  return {{"singular_value", d.singular_value},
          {"relative", d.relative},
          {"combination", combo},
          {"combination_file_units", file},
          {"explanation", d.explanation}};
}

std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string FormatValue(double v, int bias) {
  if (bias == kRangeGain) return Fmt("%.6f", v);
  if (bias == kRange) return Fmt("%.3f", v);
  return Fmt("%.5f", v);
}

}  // namespace

json ReportToJson(const CalibrationResult& r, const ReportContext& c) {
  json j;
  j["model"] = ModelName(r.options.model);
  if (IsAbcm(r.options.model)) j["abcm_linearization"] = AbcmLinearizationName(r.options.model);
  j["formulation"] = FormulationName(r.options.formulation);
  j["formulation_reason"] = c.formulation_reason.empty() ? "given by the caller" : c.formulation_reason;
  j["plots"] = c.plots_path;
  j["sensors"] = c.sensors_path;
  j["solved"] = r.solved;
  if (r.solved) {
    j["converged"] = r.converged;
    j["termination"] = r.termination;
    j["cost"] = r.cost;
    j["iterations"] = r.iterations;
  } else {
    j["evaluated_at"] = c.truth ? "truth" : "prior_mean";
  }
  {
    const GoodnessOfFit& f = r.fit;
    json fit = {{"cost", r.solved ? json(f.cost) : json(nullptr)},
                {"dof", f.dof},
                {"normalised", r.solved && f.dof > 0 ? json(f.normalised) : json(nullptr)},
                {"residuals", f.residuals},
                {"parameters", f.parameters},
                {"eliminated_target_parameters", f.eliminated},
                {"checked", f.checked}};
    if (f.checked) {
      fit["interval"] = {f.lower, f.upper};
      fit["false_alarm"] = kFitFalseAlarm;
      fit["relative_slack"] = kFitRelativeSlack;
      fit["fits"] = f.fits;
    } else {
      fit["not_checked_because"] = f.not_checked_because;
    }
    j["goodness_of_fit"] = fit;
  }
  j["plots_total"] = r.plots_total;
  j["plots_used"] = r.plots_used;
  j["groups_multi_radar"] = r.multi_radar_groups;
  j["groups_single_radar"] = r.single_radar_groups;
  j["groups_single_radar_note"] =
      "a target seen by one radar only at an instant adds no information about the biases and "
      "is not used";
  j["radars_without_plots"] = r.sensors_without_plots;
  j["seconds"] = r.seconds;
  j["plots_excluded_abcm_near_zenith"] = r.plots_excluded_abcm;
  j["groups_excluded_zenith_undecidable"] = r.zenith_undecidable_groups;
  j["loss"] = {{"type", LossName(r.options.loss)}, {"scale", r.options.loss_scale}};
  json dw = json::array();
  for (const DownWeighted& d : r.down_weighted) {
    dw.push_back({{"lines", d.lines},
                  {"radars", d.radars},
                  {"target", d.target},
                  {"time_s", d.time_s},
                  {"weight", d.weight},
                  {"whitened_residual", d.residual}});
  }
  j["down_weighted"] = dw;

  // Estimates (calibrate only): every bias of every radar.
  if (r.solved) {
    json est = json::object();
    for (size_t k = 0; k < r.radar_ids.size(); ++k) {
      for (int b = 0; b < kNumBiases; ++b) {
        const int i = r.space.Find(k, b);
        json e = {{"value", r.biases[k][b] * BiasFileScale(b)},
                  {"std", Number(ParameterStd(r, k, b))}};
        e["determined_by"] = i < 0 ? "fixed" : DeterminedByName(r.determined_by[i]);
        if (const auto& ps = r.sensors[k].prior_std[b]; ps && i >= 0) e["prior_std"] = *ps * BiasFileScale(b);
        if (const auto t = TruthValue(c, r.radar_ids[k], b)) {
          e["truth"] = *t;
          if (const auto s = ParameterStd(r, k, b); s && *s > 0)
            e["error_sigma"] = (e["value"].get<double>() - *t) / *s;
        }
        est[BiasFullName(r.radar_ids[k], b)] = e;
      }
      // The clock offset (SPEC §6), where it is estimated or held off zero.
      const int i = r.space.Find(k, kTimeOffset);
      const double dt = k < r.time_offsets_s.size() ? r.time_offsets_s[k] : 0.0;
      if (i >= 0 || dt != 0.0) {
        json e = {{"value", dt}, {"std", Number(ParameterStd(r, k, kTimeOffset))}};
        e["determined_by"] = i < 0 ? "fixed" : DeterminedByName(r.determined_by[i]);
        if (const auto& ps = r.sensors[k].time_offset_prior_std_s; ps && i >= 0) e["prior_std"] = *ps;
        if (const auto t = TruthValue(c, r.radar_ids[k], kTimeOffset)) {
          e["truth"] = *t;
          if (const auto sd = ParameterStd(r, k, kTimeOffset); sd && *sd > 0) e["error_sigma"] = (dt - *t) / *sd;
        }
        est[r.radar_ids[k] + "." + kTimeOffsetFileName] = e;
      }
    }
    j["estimates"] = est;
    json der = json::object();
    for (const DerivedQuantity& d : DerivedQuantities(r)) {
      json e = {{"value", d.value}, {"std", Number(d.Std(r.posterior))}};
      if (d.at_range_m) e["at_range_m"] = *d.at_range_m;
      der[d.name] = e;
    }
    j["derived"] = der;
    if (c.limits) {
      json lim = json::object();
      for (const LimitVerdict& v : LimitVerdicts(*c.limits, ReportedQuantities(r))) {
        json e = {{"limit", v.limit}, {"verdict", v.verdict}, {"value", v.value}};
        if (v.low) e["interval_95"] = {*v.low, *v.high};
        lim[v.name] = e;
      }
      j["limits"] = lim;
    }
  }
  if (c.stability) {
    const Stability& st = *c.stability;
    json windows = json::array();
    for (const StabilityWindow& w : st.windows) {
      json e = {{"start_s", w.start_s}, {"end_s", w.end_s}, {"plots", w.plots}, {"plots_used", w.plots_used},
                {"solved", w.solved}};
      if (!w.note.empty()) e["note"] = w.note;
      json est = json::object();
      for (const ReportedQuantity& q : w.quantities) {
        est[q.name] = {{"value", q.value}, {"std", Number(q.std)}, {"determined_by", q.determined_by}};
      }
      e["estimates"] = est;
      windows.push_back(e);
    }
    json tests = json::object();
    for (const StabilityTest& t : st.tests) {
      tests[t.name] = {{"chi2", t.chi2}, {"dof", t.dof}, {"p_value", t.p_value}, {"mean", t.mean}};
    }
    j["stability"] = {{"window_s", st.window_s}, {"windows", windows}, {"tests", tests}};
  }

  if (r.trajectory) {
    const auto& t = *r.trajectory;
    j["trajectory"] = {
        {"model", "constant velocity with white acceleration held constant on intervals [t0 + kT, t0 + (k+1)T) of true time, fusion-centre ENU"},
        {"interval_s", t.interval_s},
        {"origin_s", t.origin_s},
        {"intervals", t.intervals},
        {"frame_origin", {{"lat_deg", t.frame_origin.lat_deg}, {"lon_deg", t.frame_origin.lon_deg},
                          {"height_m", t.frame_origin.height_m}}},
        {"targets", t.targets},
        {"targets_seen_by_two_radars", t.targets_multi_radar},
        {"targets_skipped", t.targets_skipped},
        {"reference_reports_used", t.references_used},
        {"reference_reports_excluded", t.references_excluded}};
  }
  j["parameters"] = r.space.names;
  json cov = json::array();
  for (int i = 0; i < r.space.size(); ++i) {
    json row = json::array();
    const bool di = r.posterior.Determined(i);
    for (int k = 0; k < r.space.size(); ++k) {
      if (!di || !r.posterior.Determined(k)) {
        row.push_back(nullptr);
      } else {
        row.push_back(r.posterior.matrix()(i, k) * r.space.FileScale(i) * r.space.FileScale(k));
      }
    }
    cov.push_back(row);
  }
  j["covariance"] = cov;

  const Observability& o = r.observability;
  json obs = {{"parameters", o.parameters},
              {"rank", o.rank},
              {"scaling", o.scaling},
              {"singular_values", o.singular_values},
              {"parameter_names", o.parameter_names}};
  obs["null_space"] = json::array();
  for (const auto& d : o.null_space) obs["null_space"].push_back(DirectionJson(d));
  obs["weak"] = json::array();
  for (const auto& d : o.weak) obs["weak"].push_back(DirectionJson(d));
  obs["posterior_null_dimension"] = r.posterior.null_dimension();
  json by = json::object();
  for (int i = 0; i < r.space.size(); ++i) by[r.space.names[i]] = DeterminedByName(r.determined_by[i]);
  obs["determined_by"] = by;
  j["observability"] = obs;

  json cov_json = json::object();
  for (size_t k = 0; k < r.radar_ids.size(); ++k) {
    const RadarCoverage& v = r.coverage[k];
    cov_json[r.radar_ids[k]] = {{"plots", v.plots},
                                {"azimuth_span_deg", v.azimuth_span_deg},
                                {"elevation_min_deg", v.elevation_min_deg},
                                {"elevation_max_deg", v.elevation_max_deg},
                                {"range_min_m", v.range_min_m},
                                {"range_max_m", v.range_max_m},
                                {"range_mean_m", v.range_mean_m}};
  }
  j["coverage"] = cov_json;
  if (r.model_error) {
    const ModelError& e = *r.model_error;
    json me;
    me["plots"] = e.plots;
    me["plot_max_sigma"] = e.max_sigma;
    me["plot_rms_sigma"] = e.rms_sigma;
    me["plot_note"] =
        "|exact rotation model's prediction - measurement| for the ABCM's position of each plot at the "
        "solution, whitened by the plot's noise sigma";
    if (e.shift_computed) {
      json shift;
      for (int i = 0; i < r.space.size(); ++i)
        shift[r.space.names[i]] = e.shift_determined[i] ? json(e.shift_sigma[i]) : json(nullptr);
      me["shift_sigma"] = shift;
      me["max_shift_sigma"] = e.max_shift_sigma;
      me["max_shift_parameter"] = e.max_shift_parameter >= 0 ? json(r.space.names[e.max_shift_parameter]) : json(nullptr);
      me["shift_note"] =
          "one Gauss-Newton step of the exact rotation model from the ABCM solution, in the ABCM's reported "
          "std; a warning above " + Fmt("%.1f", kModelErrorWarningSigma) + " sigma";
    } else {
      me["shift_sigma"] = nullptr;
      me["shift_note"] = e.shift_note;
    }
    j["model_error"] = me;
  }
  j["warnings"] = r.warnings;
  if (c.data_checks) {
    const ValidationReport& v = *c.data_checks;
    nlohmann::json checks;
    checks["plots"] = v.plots;
    checks["radars"] = v.radars;
    checks["targets"] = v.targets;
    checks["plots_per_radar"] = v.plots_per_radar;
    checks["groups"] = v.groups;
    checks["simultaneous_groups"] = v.simultaneous_groups;
    checks["plots_unpaired"] = v.plots_unpaired;
    checks["groups_by_radars"] = v.groups_by_radars;
    checks["radars_without_plots"] = v.radars_without_plots;
    checks["messages"] = v.messages;
    j["data_checks"] = checks;
  }
  return j;
}

void WriteReport(const std::string& path, const json& report) {
  WriteFileAtomically(path, [&](std::ostream& os) { os << report.dump(2) << "\n"; });
}

std::string FormatReportTable(const CalibrationResult& r, const ReportContext& c) {
  std::ostringstream o;
  const bool truth = c.truth.has_value();
  char line[256];
  std::snprintf(line, sizeof line, "%-26s %14s %12s %-10s", "parameter", "estimate", "± std", "known by");
  o << line << (truth ? "        truth  error/σ" : "") << (c.limits ? "  limit: verdict" : "") << "\n";
  std::map<std::string, LimitVerdict> verdicts;
  if (c.limits && r.solved)
    for (LimitVerdict& v : LimitVerdicts(*c.limits, ReportedQuantities(r))) verdicts[v.name] = v;
  const auto verdict = [&](const std::string& name) -> std::string {
    const auto it = verdicts.find(name);
    if (it == verdicts.end()) return "";
    return Fmt("  limit %g: ", it->second.limit) + it->second.verdict;
  };
  for (size_t k = 0; k < r.radar_ids.size(); ++k) {
    for (int b = 0; b < kNumBiases; ++b) {
      const int i = r.space.Find(k, b);
      const double v = r.biases[k][b] * BiasFileScale(b);
      const auto s = ParameterStd(r, k, b);
      std::snprintf(line, sizeof line, "%-26s %14s %12s %-10s", BiasFullName(r.radar_ids[k], b).c_str(),
                    FormatValue(v, b).c_str(), s ? FormatValue(*s, b).c_str() : "undetermined",
                    i < 0 ? "fixed" : DeterminedByName(r.determined_by[i]));
      o << line;
      if (const auto t = TruthValue(c, r.radar_ids[k], b)) {
        std::snprintf(line, sizeof line, " %12s", FormatValue(*t, b).c_str());
        o << line;
        if (s && *s > 0) o << Fmt(" %+8.2f", (v - *t) / *s);
      }
      if (r.model_error && r.model_error->shift_computed && i >= 0 && r.model_error->shift_determined[i])
        o << Fmt("  model shift %+.2fσ", r.model_error->shift_sigma[i]);
      o << verdict(BiasFullName(r.radar_ids[k], b)) << "\n";
    }
    const int i = r.space.Find(k, kTimeOffset);
    const double dt = k < r.time_offsets_s.size() ? r.time_offsets_s[k] : 0.0;
    if (i >= 0 || dt != 0.0) {
      const auto s = ParameterStd(r, k, kTimeOffset);
      std::snprintf(line, sizeof line, "%-26s %14s %12s %-10s",
                    (r.radar_ids[k] + "." + kTimeOffsetFileName).c_str(), Fmt("%.6f", dt).c_str(),
                    s ? Fmt("%.6f", *s).c_str() : "undetermined",
                    i < 0 ? "fixed" : DeterminedByName(r.determined_by[i]));
      o << line;
      if (const auto t = TruthValue(c, r.radar_ids[k], kTimeOffset)) {
        std::snprintf(line, sizeof line, " %12s", Fmt("%.6f", *t).c_str());
        o << line;
        if (s && *s > 0) o << Fmt(" %+8.2f", (dt - *t) / *s);
      }
      o << verdict(r.radar_ids[k] + "." + kTimeOffsetFileName) << "\n";
    }
  }
  for (const DerivedQuantity& d : DerivedQuantities(r)) {
    const auto s = d.Std(r.posterior);
    const bool gross = d.at_range_m.has_value();
    std::snprintf(line, sizeof line, "%-26s %14s %12s", d.name.c_str(),
                  gross ? Fmt("%.3f", d.value).c_str() : Fmt("%.5f", d.value).c_str(),
                  s ? (gross ? Fmt("%.3f", *s) : Fmt("%.5f", *s)).c_str() : "undetermined");
    o << line;
    if (gross) o << Fmt("  at r̄ = %.0f m", *d.at_range_m);
    o << verdict(d.name) << "\n";
  }
  if (r.fit.checked) {
    o << Fmt("goodness of fit: 2·cost/dof = %.4g", r.fit.normalised) << " over " << r.fit.dof
      << Fmt(" degrees of freedom (a fit with the stated noise: [%.4g, ", r.fit.lower) << Fmt("%.4g])", r.fit.upper)
      << (r.fit.fits ? "" : ": DOES NOT FIT, the std are not to be trusted (warning below)") << "\n";
  } else if (r.solved) {
    o << "goodness of fit: not checked (" << r.fit.not_checked_because << ")\n";
  }
  if (c.stability) {
    const Stability& st = *c.stability;
    int solved = 0;
    for (const StabilityWindow& w : st.windows) solved += w.solved;
    o << "stability: " << st.windows.size() << " windows of " << Fmt("%g", st.window_s) << " s, " << solved
      << " solved; constant-bias test per quantity (χ² of the window estimates about their weighted mean):\n";
    for (const StabilityTest& t : st.tests) {
      std::snprintf(line, sizeof line, "  %-28s χ² = %8.3f over %d dof, p = %.3g", t.name.c_str(), t.chi2, t.dof,
                    t.p_value);
      o << line << (t.p_value < kStabilityRejectP ? "  NOT CONSTANT" : "") << "\n";
    }
    if (st.tests.empty()) o << "  nothing the data determine in two or more windows\n";
  }
  if (r.model_error) {
    const ModelError& e = *r.model_error;
    o << "ABCM model error at the solution (" << AbcmLinearizationName(r.options.model) << " linearisation): "
      << e.plots << " plots, exact model vs ABCM max " << Fmt("%.3g", e.max_sigma) << "σ, RMS "
      << Fmt("%.3g", e.rms_sigma) << "σ";
    if (e.shift_computed && e.max_shift_parameter >= 0) {
      o << "; exact-model shift max " << Fmt("%.3g", e.max_shift_sigma) << "σ ("
        << r.space.names[e.max_shift_parameter] << ")";
    } else if (!e.shift_computed) {
      o << "; shift " << e.shift_note;
    }
    o << "\n";
  }
  return o.str();
}

std::string FormatObservabilitySummary(const CalibrationResult& r) {
  const Observability& ob = r.observability;
  std::ostringstream o;
  o << "observability (data alone): rank " << ob.rank << " of " << ob.parameters << " free parameters";
  if (!ob.singular_values.empty())
    o << Fmt(", singular values %.3g", ob.singular_values.front())
      << Fmt(" .. %.3g", ob.singular_values.back());
  o << "\n";
  for (const auto& d : ob.null_space) {
    o << "  not determined: ";
    for (size_t k = 0; k < d.combination.size() && k < 6; ++k)
      o << (k ? " " : "") << Fmt("%+.3f", d.combination[k].second) << "·" << d.combination[k].first;
    o << "\n    " << d.explanation << "\n";
  }
  for (const auto& d : ob.weak) {
    o << Fmt("  weak (σ/σmax = %.1e): ", d.relative);
    for (size_t k = 0; k < d.combination.size() && k < 6; ++k)
      o << (k ? " " : "") << Fmt("%+.3f", d.combination[k].second) << "·" << d.combination[k].first;
    o << "\n    " << d.explanation << "\n";
  }
  if (!r.down_weighted.empty()) {
    o << "  " << r.down_weighted.size() << " residual blocks down-weighted by the " << LossName(r.options.loss)
      << " loss (listed in the report); worst:";
    for (size_t k = 0; k < r.down_weighted.size() && k < 5; ++k) {
      const DownWeighted& d = r.down_weighted[k];
      o << (k ? "," : "") << " line";
      for (long l : d.lines) o << " " << l;
      o << Fmt(" (w %.2g)", d.weight);
    }
    o << "\n";
  }
  for (const auto& w : r.warnings) o << "  warning: " << w << "\n";
  return o.str();
}

std::vector<RectifiedPlot> RectifiedPlots(const PlotLog& log, const CalibrationData& data,
                                          const CalibrationResult& r) {
  std::vector<RectifiedPlot> out;
  out.reserve(data.plots.size());
  for (const PlotGeometry& g : data.plots) {
    const double* b = r.biases[g.radar].data();
    const Eigen::Vector3d x_enu = r.options.model == ModelKind::kRotation
                                      ? RotationModel::EnuFromPlot<double>(g, b)
                                      : r.options.model == ModelKind::kAbcmAboutZero
                                            ? AbcmAboutZeroModel::EnuFromPlot<double>(g, b)
                                            : AbcmModel::EnuFromPlot<double>(g, b);
    const Polar<double> q = PolarFromCartesian(x_enu);
    RectifiedPlot rp;
    rp.plot = static_cast<size_t>(g.plot);
    rp.radar = g.radar;
    rp.range_m = q.range;
    rp.azimuth_deg = RadToDeg(WrapTwoPi(q.azimuth));
    rp.elevation_deg = RadToDeg(q.elevation);
    rp.ecef = g.radar_ecef + g.ecef_from_enu * x_enu;
    out.push_back(rp);
  }
  return out;
}

void WriteRectifiedPlots(const std::string& path, const PlotLog& log, const CalibrationData& data,
                         const CalibrationResult& r) {
  const std::vector<RectifiedPlot> rows = RectifiedPlots(log, data, r);
  WriteFileAtomically(path, [&](std::ostream& os) {
    os << "# plots of " << log.source << " rectified by the " << ModelName(r.options.model)
       << " model's estimates: range/azimuth/elevation in the radar's local ENU frame\n";
    os << "time_s,radar,target,range_m,azimuth_deg,elevation_deg,lat_deg,lon_deg,height_m,"
          "x_ecef_m,y_ecef_m,z_ecef_m\n";
    for (const RectifiedPlot& q : rows) {
      const Plot& p = log.plots[q.plot];
      os << FormatDouble(p.time_s) << "," << data.radar_ids[q.radar] << "," << log.target_ids[p.target] << ","
         << FormatDouble(q.range_m) << "," << FormatDouble(q.azimuth_deg) << "," << FormatDouble(q.elevation_deg)
         << "," << FormatDouble(p.radar_position.lat_deg) << "," << FormatDouble(p.radar_position.lon_deg) << ","
         << FormatDouble(p.radar_position.height_m) << "," << FormatDouble(q.ecef.x()) << ","
         << FormatDouble(q.ecef.y()) << "," << FormatDouble(q.ecef.z()) << "\n";
    }
  });
}

}  // namespace radreg
