#include "cli/calibrate.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <string>

#include <gflags/gflags.h>
#include <glog/logging.h>

#include "batch/formulation_choice.h"
#include "io/validation.h"
#include "cli/command.h"
#include "cli/common_flags.h"
#include "io/output_paths.h"
#include "geodesy/geodesy.h"
#include "util/input_error.h"
#include "io/plot_log.h"
#include "io/reference_io.h"
#include "io/sensors_io.h"
#include "io/truth_io.h"
#include "report/html_report.h"
#include "report/limits.h"
#include "report/report.h"
#include "report/stability.h"

DEFINE_string(formulation, radreg::CalibrateSettings{}.formulation.c_str(),
              "auto (chosen from the data: trajectory when a --reference is given, when a clock "
              "offset is free, or when fewer than half of the plots are in simultaneous (1 ms) "
              "multi-radar groups; ml otherwise; the report says which and why), "
              "ml (every plot against a target position per instant; any number of radars), "
              "pairwise (the paper's registration equation between simultaneous plots) or "
              "trajectory (ML with each target's trajectory in time: radars that do not scan "
              "together, clock offsets time_offset_s, reference targets; SPEC §6).");
DEFINE_string(pairwise_geometry, radreg::CalibrateSettings{}.pairwise_geometry.c_str(),
              "pairwise: where each pair's weights and Jacobian are evaluated. fused (default, "
              "consistent): at the noise-free measurement of the pair's minimum-variance fused target "
              "under the current biases, re-evaluated to the fixed point. measured: the paper's "
              "variant, at the measured plots with the weights fixed at the start biases; biased "
              "toward the start and overconfident in pitch and roll (docs/pairwise.md).");
DEFINE_double(trajectory_interval_s, radreg::CalibrateSettings{}.trajectory_interval_s,
              "trajectory: T, the interval on which each target's white acceleration is held "
              "constant (s). 0: the smallest radar scan interval of the log (per radar the median "
              "spacing of its stamps). A simulated problem's scan_interval_s makes the model exact. "
              "At most 4 intervals per distinct plot time (and 1e6): shorter is refused.");
DEFINE_string(reference, "",
              "trajectory: reference.csv (SPEC §6) of reference targets (ADS-B, AIS, GNSS): each "
              "report ties its target's trajectory at that true time to the reported position. "
              "Reports farther in time from their target's plots than the clock-offset margin plus "
              "one interval are excluded and counted; a file with none left is refused.");
DEFINE_string(fusion_center, "",
              "trajectory: lat_deg,lon_deg,height_m of the ENU frame the targets' motion noise is "
              "stated in (SPEC §5.2). Default: the first radar's position at its first plot.");
DEFINE_bool(estimate_common_clock_offset, false,
            "trajectory: without --reference and with every radar's time_offset_s free, estimate "
            "the offset common to all radars from the data anyway (default: held at the mean of "
            "the prior means, no data information on it: it is not separable from the targets' "
            "unknown motion, and what the model sees of it comes from its acceleration grid).");
DEFINE_string(truth, "", "calibrate: truth.json of a simulated run, to print truth and error in σ.");
DEFINE_string(at, "", "observe: evaluate at the biases of this truth.json instead of the prior mean.");
DEFINE_string(rectified, "", "calibrate: write the plots rectified by the estimates to this CSV.");
DEFINE_double(window_s, radreg::CalibrateSettings{}.window_s,
              "calibrate: also re-estimate the biases on consecutive windows [t0 + kW, t0 + (k+1)W) of the "
              "plots' time_s (each solved like the whole log: same prior, same formulation) and test per "
              "quantity \"constant over the sortie\" (χ² of the window estimates, p-value; SPEC §5.4 "
              "stability); a p-value below 0.01 is warned about. 0: no windows. At most 1000 windows.");
DEFINE_string(limits, "",
              "calibrate: limits.json, a maximum |value| per bias (SPEC §2 name, for every radar, or a full "
              "name such as R2.range_gain for one) or derived quantity, in file units; each gets pass "
              "(its 95 % interval inside ±limit), fail (outside), cannot tell (straddling, or no std) or "
              "fixed, in the table and the report (SPEC §5.4 limits).");
DEFINE_bool(ml_cross_check, true,
            "ML formulation, no robust loss: also solve the pairwise formulation on the same plots and warn "
            "where the two differ by more than 0.5 ML std (at many plots the per-instant ML's own O(σ²) bias "
            "is comparable to its std; docs/pairwise.md). false: skip it (saves the pairwise solve).");
DEFINE_bool(ml_bias_correction, true,
            "ML formulation, no robust loss: remove the per-instant ML's incidental-parameter bias (O(σ²) per "
            "target position, comparable to its std at many plots) by one step from the ML estimate "
            "(docs/ml_bias.md). false: report the plain maximum-likelihood estimate.");
DEFINE_bool(allow_radars_without_plots, false,
            "Accept a sensors file naming radars that have no plots in the log (their biases are not "
            "estimated and the report lists them) instead of refusing it.");
DEFINE_int32(max_iterations, radreg::CalibrateSettings{}.max_iterations, "Maximum Levenberg-Marquardt iterations.");
DEFINE_string(loss, radreg::CalibrateSettings{}.loss.c_str(),
              "Robust loss on the data residuals: none, huber or cauchy (Ceres' losses); ml and "
              "pairwise only (with auto, an error where the data call for the trajectory formulation).");
DEFINE_double(loss_scale, radreg::CalibrateSettings{}.loss_scale,
              "Scale of the robust loss in whitened units: a plot (ML) or pair (pairwise) whose "
              "whitened residual norm exceeds it is down-weighted; the report lists the (target, instant) "
              "groups whose weight fell below 0.5 (Cauchy: norm beyond the scale, Huber: beyond twice it).");
DEFINE_double(abcm_max_elevation_deg, radreg::CalibrateSettings{}.abcm_max_elevation_deg,
              "ABCM only: plots above this elevation are excluded (the ABCM fails near the zenith) "
              "and counted in the report.");

namespace radreg {

namespace {

// InputError unless `truth` has the biases of every radar in `radar_ids`:
// a truth file for other radars is a user's mistake, not a blank column.
void RequireTruthFor(const Truth& truth, const std::vector<std::string>& radar_ids) {
  std::vector<std::string> missing;
  for (const std::string& id : radar_ids)
    if (truth.RadarIndex(id) < 0) missing.push_back(id);
  if (missing.empty()) return;
  std::string m, have;
  for (const std::string& id : missing) m += (m.empty() ? "" : ", ") + id;
  for (const std::string& id : truth.radar_ids) have += (have.empty() ? "" : ", ") + id;
  throw InputError(InputErrorMessage(truth.source, 0, "biases",
                                     "no truth for radar" + std::string(missing.size() > 1 ? "s " : " ") + m +
                                         " (it holds " + have + "): a truth file must cover the calibrated radars"));
}

}  // namespace

void CalibrateOptions::Check() const {
  RequireFlag("plots", plots_path);
  RequireFlag("sensors", sensors_path);
  if (observe) RequireFlag("report", report_path);
  CheckOutputPaths({{"--plots", plots_path},
                    {"--sensors", sensors_path},
                    {observe ? "--at" : "--truth", truth_path},
                    {"--reference", reference_path},
                    {"--limits", limits_path}},
                   {{"--report", report_path}, {"--rectified", rectified_path}, {"--html", html_path}});
  if (html_path == "-") throw UsageError("--html needs a file name (the page is written atomically)");
  CheckValues();
}

void CalibrateOptions::CheckValues() const {
  if (!(window_s >= 0.0) || !std::isfinite(window_s))
    throw UsageError("--window_s must be a finite number of seconds >= 0 (0: no stability windows)");
  if (observe && (window_s != 0.0 || !limits_path.empty()))
    throw UsageError("--window_s and --limits are flags of 'radreg calibrate'");
  if (batch.max_iterations < 0) throw UsageError("--max_iterations must be >= 0");
  if (batch.threads < 1 || batch.threads > kMaxThreads)
    throw UsageError("--threads must be in [1, " + std::to_string(kMaxThreads) + "], got " +
                     std::to_string(batch.threads));
  if (!(batch.loss_scale > 0)) throw UsageError("--loss_scale must be > 0");
  if (!(batch.abcm_max_elevation_deg > 0 && batch.abcm_max_elevation_deg <= 90))
    throw UsageError("--abcm_max_elevation_deg must be in (0, 90]");
  if (!(batch.trajectory.interval_s >= 0 && std::isfinite(batch.trajectory.interval_s)))
    throw UsageError("--trajectory_interval_s must be >= 0 (0: derived from the log)");
  // Beyond ~1e6 s (11.6 days) an interval is one constant velocity over any
  // sortie, and the trajectory basis's T² terms leave double range near
  // 1e154 s.
  if (batch.trajectory.interval_s > 1e6)
    throw UsageError("--trajectory_interval_s must be at most 1e6 s (a longer one is a constant velocity "
                     "over any log)");
  if (auto_formulation) return;  // the rest once the formulation is chosen (CheckFormulation)
  if (!reference_path.empty() && batch.formulation != Formulation::kTrajectory)
    throw UsageError("--reference needs --formulation trajectory");
  CheckFormulation(ExplicitFormulation(batch.formulation));
}

void CalibrateOptions::CheckFormulation(const FormulationChoice& choice) const {
  const bool trajectory = choice.formulation == Formulation::kTrajectory;
  const std::string chosen =
      auto_formulation ? " (the formulation chosen from the data is " + std::string(FormulationName(choice.formulation)) +
                             ": " + choice.reason + ")"
                       : "";
  if (trajectory && batch.loss != LossKind::kNone) {
    throw UsageError(
        auto_formulation
            ? "--loss is not supported by the trajectory formulation yet, and these data call for it" + chosen +
                  ": drop --loss, or pass --formulation ml or pairwise to use the plots of simultaneous groups "
                  "with a robust loss"
            : "--loss is not supported with --formulation trajectory yet");
  }
  if (!trajectory && trajectory_flags)
    throw UsageError(
        "--trajectory_interval_s, --fusion_center and --estimate_common_clock_offset need --formulation "
        "trajectory" +
        chosen);
}

CalibrationRun RunCalibration(const CalibrateOptions& given, const PlotLog& log, const Sensors& sensors) {
  given.CheckValues();
  ValidationOptions checks;
  checks.allow_radars_without_plots = given.allow_radars_without_plots;
  checks.require_simultaneous = !given.auto_formulation && given.batch.formulation != Formulation::kTrajectory;
  auto stage = std::chrono::steady_clock::now();
  // How long a stage of loading took, for the log (GLOG_minloglevel=0).
  const auto log_stage = [&stage](const char* what) {
    const auto now = std::chrono::steady_clock::now();
    LOG(INFO) << what << ": " << std::chrono::duration<double>(now - stage).count() << " s";
    stage = now;
  };
  ValidationReport validation = ValidatePlotLog(log, sensors, checks);
  log_stage("checking the plot log");
  // The formulation: given, or chosen from the data's counts.
  CalibrationRun run;
  CalibrateOptions& options = run.options;
  options = given;
  FormulationChoice& choice = run.choice;
  choice = given.auto_formulation ? ChooseFormulation(validation, sensors, !given.reference_path.empty())
                                  : ExplicitFormulation(given.batch.formulation);
  if (given.auto_formulation) {
    given.CheckFormulation(choice);
    options.batch.formulation = choice.formulation;
    if (choice.formulation != Formulation::kTrajectory) RequireSimultaneous(log.source, &validation);
  }
  LOG(INFO) << FormulationName(choice.formulation) << " formulation, " << choice.reason;
  ReportContext& context = run.context;
  context.plots_path = options.plots_path;
  context.sensors_path = options.sensors_path;
  context.data_checks = std::move(validation);
  context.formulation_reason = choice.reason;
  if (!options.truth_path.empty()) context.truth = ReadTruth(options.truth_path);
  run.data = PrepareCalibrationData(log, sensors, std::move(context.data_checks->group_order));
  context.data_checks->group_order = {};
  log_stage("preparing the plots");
  const CalibrationData& data = run.data;
  if (context.truth && !options.observe) RequireTruthFor(*context.truth, data.radar_ids);
  if (!options.limits_path.empty()) {
    context.limits = ReadLimits(options.limits_path);
    CheckLimitNames(*context.limits, data.radar_ids);
  }
  CalibrateOptions with_reference;
  const BatchOptions* batch = &options.batch;
  std::map<std::string, int> references_without_plots;  // target id -> reports
  std::optional<ReferenceLog> reference;
  if (!options.reference_path.empty()) {
    reference = ReadReferenceLog(options.reference_path);
    with_reference = options;
    with_reference.batch.trajectory.reference = ReferencePoints(*reference, data, &references_without_plots);
    batch = &with_reference.batch;
  }
  std::string without_plots_warning;
  if (!references_without_plots.empty()) {
    int reports = 0;
    std::string ids;
    for (const auto& [id, n] : references_without_plots) {
      reports += n;
      if (ids.size() < 200) ids += (ids.empty() ? "" : ", ") + id;
    }
    without_plots_warning = options.reference_path + ": " + std::to_string(reports) + " reference reports of " +
                            std::to_string(references_without_plots.size()) +
                            " targets without plots in " + options.plots_path + " skipped (" + ids +
                            (ids.size() >= 200 ? ", ..." : "") + "): they tie no trajectory";
    LOG(WARNING) << without_plots_warning;
  }
  LOG(INFO) << data.plots.size() << " plots of " << data.radar_ids.size() << " radars, "
            << data.groups.size() << " (target, instant) groups";

  std::vector<BiasVector> start = PriorMeans(data, sensors);
  std::vector<double> start_time_offsets;
  if (options.observe && context.truth) {
    for (size_t r = 0; r < data.radar_ids.size(); ++r) {
      const int t = context.truth->RadarIndex(data.radar_ids[r]);
      if (t < 0)
        throw InputError(InputErrorMessage(options.truth_path, 0, "biases",
                                           "no biases for radar " + data.radar_ids[r]));
      start[r] = context.truth->biases[t];
      start_time_offsets.push_back(context.truth->TimeOffset(t));
    }
  }
  CalibrationResult& result = run.result;
  result = RunBatch(data, sensors, *batch, !options.observe, start, start_time_offsets);
  if (!without_plots_warning.empty()) result.warnings.push_back(without_plots_warning);
  if (options.window_s > 0.0 && !options.observe) {
    // Each window solved like the whole log: same sensors (prior), same
    // formulation and options; the trajectory formulation's interval and
    // frame pinned to the whole log's so that every window has one model.
    BatchOptions window_batch = *batch;
    window_batch.log_per_solve = false;
    window_batch.ml_cross_check = false;  // the whole log's is the one reported
    if (result.trajectory) {
      window_batch.trajectory.interval_s = result.trajectory->interval_s;
      window_batch.trajectory.frame_origin = result.trajectory->frame_origin;
    }
    const auto solve = [&](const PlotLog& window) {
      ValidationOptions window_checks;
      window_checks.allow_radars_without_plots = true;
      window_checks.require_simultaneous = false;
      ValidationReport v = ValidatePlotLog(window, sensors, window_checks);
      if (window_batch.formulation != Formulation::kTrajectory) RequireSimultaneous(window.source, &v);
      const CalibrationData window_data = PrepareCalibrationData(window, sensors, std::move(v.group_order));
      BatchOptions b = window_batch;
      if (reference) b.trajectory.reference = ReferencePoints(*reference, window_data);
      return RunBatch(window_data, sensors, b, true, PriorMeans(window_data, sensors));
    };
    std::map<std::string, double> gross_range_at_m;  // the whole log's r̄: one gross range in every window
    for (size_t k = 0; k < result.radar_ids.size(); ++k) gross_range_at_m[result.radar_ids[k]] = result.mean_range_m[k];
    context.stability = AnalyseStability(log, options.window_s, solve, gross_range_at_m);
    for (const std::string& w : context.stability->warnings) {
      LOG(WARNING) << w;
      result.warnings.push_back(w);
    }
  }
  run.report = ReportToJson(result, context);
  return run;
}

int CalibrateImpl(const CalibrateOptions& given, std::ostream& out) {
  given.Check();
  const auto start = std::chrono::steady_clock::now();
  const PlotLog log = ReadPlotLog(given.plots_path);
  LOG(INFO) << "reading " << given.plots_path << ": "
            << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() << " s";
  const Sensors sensors = ReadSensors(given.sensors_path);
  const CalibrationRun run = RunCalibration(given, log, sensors);
  const CalibrateOptions& options = run.options;
  const FormulationChoice& choice = run.choice;
  const ReportContext& context = run.context;
  const CalibrationData& data = run.data;
  const CalibrationResult& result = run.result;
  const nlohmann::json& report = run.report;
  if (options.report_path == "-") {
    out << report.dump(2) << "\n";
  } else if (!options.report_path.empty()) {
    WriteReport(options.report_path, report);
  }
  std::ostream& human = options.report_path == "-" ? std::cerr : out;
  if (!options.observe) {
    human << "radreg calibrate: " << ModelName(options.batch.model) << " model, "
          << FormulationName(options.batch.formulation) << " formulation, " << result.plots_used
          << " of " << result.plots_total << " plots used, "
          << (result.converged ? "converged" : "DID NOT CONVERGE") << " in " << result.iterations
          << " iterations (cost " << result.cost << ")\n";
    human << "formulation " << FormulationName(options.batch.formulation) << ": " << choice.reason << "\n";
    if (result.ml_bias_correction) {
      const MlBiasCorrection& c = *result.ml_bias_correction;
      if (c.applied) {
        double largest = 0.0;
        int at = -1;
        for (size_t i = 0; i < c.shift_sigma.size(); ++i)
          if (std::abs(c.shift_sigma[i]) > std::abs(largest)) largest = c.shift_sigma[i], at = static_cast<int>(i);
        char sigma[32];
        std::snprintf(sigma, sizeof sigma, "%+.2f", largest);
        human << "ML bias correction: largest shift " << sigma << " std"
              << (at >= 0 ? " (" + result.space.names[at] + ")" : std::string()) << " (docs/ml_bias.md)\n";
      } else {
        human << "ML bias correction: not applied, " << c.note << "\n";
      }
    }
    if (result.ml_cross_check) {
      const MlCrossCheck& c = *result.ml_cross_check;
      char sigma[32];
      std::snprintf(sigma, sizeof sigma, "%.2f", c.max_sigma);
      if (c.computed)
        human << "cross-check: the pairwise formulation is within " << sigma << " ML std of ML ("
              << c.max_quantity << (c.max_sigma > kMlCrossCheckSigmas ? "; see the warning" : "") << ")\n";
      else
        human << "cross-check: not made, " << c.note << "\n";
    }
    human << "\n" << FormatReportTable(result, context) << "\n";
  } else {
    human << "radreg observe: " << ModelName(options.batch.model) << " model, "
          << FormulationName(options.batch.formulation) << " formulation, at "
          << (context.truth ? "the truth of " + options.truth_path : std::string("the prior mean"))
          << ", " << result.plots_used << " of " << result.plots_total << " plots\n";
    human << "formulation " << FormulationName(options.batch.formulation) << ": " << choice.reason << "\n";
  }
  human << FormatObservabilitySummary(result);
  if (!options.report_path.empty() && options.report_path != "-")
    human << "report written to " << options.report_path << "\n";
  if (!options.observe && !options.rectified_path.empty()) {
    if (!result.converged) {
      LOG(ERROR) << "not writing " << options.rectified_path << ": the solver did not converge";
    } else {
      WriteRectifiedPlots(options.rectified_path, log, data, result);
      human << "rectified plots written to " << options.rectified_path << "\n";
    }
  }
  if (!options.observe && !options.html_path.empty()) {
    if (!result.converged) {
      LOG(ERROR) << "not writing " << options.html_path << ": the solver did not converge";
    } else {
      const std::string source = options.report_path.empty() || options.report_path == "-"
                                     ? std::string("radreg calibrate --plots ") + options.plots_path
                                     : options.report_path;
      WriteHtmlReport(options.html_path, ReportForHtml(nlohmann::ordered_json(report), source, data, sensors), log,
                      sensors, data);
      human << "HTML report written to " << options.html_path << "\n";
    }
  }
  if (!options.observe && !result.converged) {
    LOG(ERROR) << "the solver did not converge (" << result.termination
               << "): the estimates are not to be used";
    return 1;
  }
  return 0;
}

CalibrateOptions CalibrateOptionsFrom(const CalibrateSettings& s, bool observe) {
  CalibrateOptions o;
  o.observe = observe;
  o.plots_path = s.plots;
  o.sensors_path = s.sensors;
  o.report_path = s.report;
  o.truth_path = s.truth;
  o.rectified_path = s.rectified;
  o.reference_path = s.reference;
  o.limits_path = s.limits;
  o.html_path = s.html;
  o.window_s = s.window_s;
  try {
    o.batch.model = ParseAbcmLinearization(ParseModel(s.model), s.abcm_linearization);
    o.auto_formulation = s.formulation == "auto";
    try {
      if (!o.auto_formulation) o.batch.formulation = ParseFormulation(s.formulation);
    } catch (const InputError& e) {
      throw UsageError(std::string(e.what()) + ", or auto (chosen from the data, the default)");
    }
    o.batch.loss = ParseLoss(s.loss);
    o.batch.pairwise_geometry = ParsePairwiseGeometry(s.pairwise_geometry);
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
  o.allow_radars_without_plots = s.allow_radars_without_plots;
  o.batch.max_iterations = s.max_iterations;
  o.batch.threads = s.threads;
  o.batch.ml_cross_check = s.ml_cross_check && !observe;
  o.batch.ml_bias_correction = s.ml_bias_correction;
  o.batch.loss_scale = s.loss_scale;
  o.batch.abcm_max_elevation_deg = s.abcm_max_elevation_deg;
  o.batch.trajectory.interval_s = s.trajectory_interval_s;
  o.batch.trajectory.estimate_common_offset = s.estimate_common_clock_offset;
  if (!s.fusion_center.empty()) {
    Geodetic g;
    char extra = 0;
    if (std::sscanf(s.fusion_center.c_str(), "%lf,%lf,%lf%c", &g.lat_deg, &g.lon_deg, &g.height_m, &extra) != 3 ||
        !std::isfinite(g.lat_deg) || !std::isfinite(g.lon_deg) || !std::isfinite(g.height_m) ||
        std::abs(g.lat_deg) > 90.0 || std::abs(g.lon_deg) > 360.0 || std::abs(g.height_m) > 1e7)
      throw UsageError("--fusion_center: expected lat_deg,lon_deg,height_m (|lat| <= 90, |lon| <= 360, "
                       "|height| <= 1e7 m), got \"" + s.fusion_center + "\"");
    o.batch.trajectory.frame_origin = g;
  }
  o.trajectory_flags = s.trajectory_interval_s != 0.0 || !s.fusion_center.empty() || s.estimate_common_clock_offset;
  if (o.batch.pairwise_geometry != PairwiseGeometry::kFused &&
      (o.auto_formulation || o.batch.formulation != Formulation::kPairwise))
    throw UsageError("--pairwise_geometry needs --formulation pairwise");
  return o;
}

namespace {

CalibrateOptions FromFlags(bool observe) {
  CalibrateSettings s;
  s.plots = FLAGS_plots;
  s.sensors = FLAGS_sensors;
  s.report = FLAGS_report;
  s.truth = observe ? FLAGS_at : FLAGS_truth;
  s.rectified = FLAGS_rectified;
  s.reference = FLAGS_reference;
  s.limits = FLAGS_limits;
  s.html = FLAGS_html;
  s.ml_cross_check = FLAGS_ml_cross_check;
  s.ml_bias_correction = FLAGS_ml_bias_correction;
  s.window_s = FLAGS_window_s;
  s.model = FLAGS_model;
  s.abcm_linearization = FLAGS_abcm_linearization;
  s.formulation = FLAGS_formulation;
  s.loss = FLAGS_loss;
  s.pairwise_geometry = FLAGS_pairwise_geometry;
  s.allow_radars_without_plots = FLAGS_allow_radars_without_plots;
  s.max_iterations = FLAGS_max_iterations;
  s.threads = FLAGS_threads;
  s.loss_scale = FLAGS_loss_scale;
  s.abcm_max_elevation_deg = FLAGS_abcm_max_elevation_deg;
  s.trajectory_interval_s = FLAGS_trajectory_interval_s;
  s.estimate_common_clock_offset = FLAGS_estimate_common_clock_offset;
  s.fusion_center = FLAGS_fusion_center;
  return CalibrateOptionsFrom(s, observe);
}

}  // namespace

int RunCalibrate(int argc, char** argv) {
  if (!ParseCommandFlags("calibrate", __FILE__, {"plots", "sensors", "report", "model", "abcm_linearization", "threads", "html"}, &argc, &argv))
    return 0;
  if (!FLAGS_at.empty()) throw UsageError("--at is a flag of 'radreg observe' (calibrate takes --truth)");
  return CalibrateImpl(FromFlags(false), std::cout);
}

int RunObserve(int argc, char** argv) {
  if (!ParseCommandFlags("observe", __FILE__, {"plots", "sensors", "report", "model", "abcm_linearization", "threads"}, &argc, &argv))
    return 0;
  if (!FLAGS_truth.empty()) throw UsageError("--truth is a flag of 'radreg calibrate' (observe takes --at)");
  if (!FLAGS_rectified.empty()) throw UsageError("--rectified is a flag of 'radreg calibrate'");
  return CalibrateImpl(FromFlags(true), std::cout);
}

}  // namespace radreg
