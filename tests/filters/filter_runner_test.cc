// The five recursive methods on simulated chen2012 runs (SPEC §4), against
// the truth and against the batch calibrator on the same plots, on the
// quantities of the paper's Figure 7: the gross range bias Δr + kr r̄,
// Δθ − Δϕ and Δε, of both radars.
//
// Three checks, each with a negative control showing that it can fail:
//  1. consistency per run (runs 0..4): |estimate − truth| <= 4 σ_filter;
//  2. no overconfidence per run: σ_filter >= 0.75 σ_batch, the batch being
//     the maximum-likelihood calibration (BatchOptions{}) of all the plots
//     with the same prior. Not 0.98: on this problem each estimator's σ
//     depends on where its model is linearised, and the two are
//     linearised at different points (the batch at its own final estimate,
//     the filter along its running estimates). The weak directions of
//     chen2012 (the common rotation of both radars, σ/σmax ≈ 1e-3, and the
//     range-scale and tilt trades, σ/σmax ≈ 6e-3 and 9e-3) take their
//     information from second-order geometry, so that the batch's own σ of
//     R2's Δθ − Δϕ varies threefold over runs 0..4 (0.043° to 0.131°). For
//     correct filters the ratio spans 0.82 to 1.28 here (0.84 to 1.19 with
//     the batch evaluated at the filter's estimate, so it is not only the
//     point); 0.75 keeps a margin below that and still fails a filter whose
//     σ is too small by √2 or more: the control below, told noise half as
//     large as it is, sits at ~0.5;
//  3. consistency over 40 runs (0..39): RMS error / RMS σ of each quantity
//     in [0.55, 1.45] (for N(0, σ²) errors 1 ± 1/√80 = ± 0.11, a band of
//     about ±4 of those; the batch test uses the same band). Measured: 0.91
//     to 1.32 for the four methods, 0.90 to 1.30 for the batch itself (its
//     Δθ − Δϕ is the 1.2-1.3). This is the sharp test of overconfidence: the
//     paper's own geometry (GeometryKind::kMeasured) fails it, 1.49 to 2.04
//     (estimates of the gross range bias and Δε pulled by ~1 σ, σ too
//     small), which is why radreg's default is kFused.
#include "filters/filter_runner.h"

#include <cmath>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "batch/calibrate.h"
#include "util/input_error.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "report/report.h"
#include "sim/simulator.h"

namespace radreg {
namespace {

Problem Chen2012() { return ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json"); }

std::string TestName(FilterMethod m) {
  std::string n = FilterMethodName(m);
  for (char& c : n)
    if (c == '-') c = '_';
  return n;
}

// The Figure 7 quantities of every radar, file units.
std::map<std::string, double> FigureSevenTruth(const Problem& p, const CalibrationData& data) {
  std::map<std::string, double> t;
  for (size_t r = 0; r < data.radar_ids.size(); ++r) {
    const BiasVector& b = p.radars[data.sensor_index[r]].bias;
    const std::string& id = data.radar_ids[r];
    t[id + ".gross_range_m"] = b[kRange] + b[kRangeGain] * data.mean_range_m[r];
    t[id + ".azimuth_minus_yaw_deg"] = RadToDeg(b[kAzimuth] - b[kYaw]);
    t[id + ".elevation_deg"] = RadToDeg(b[kElevation]);
  }
  return t;
}

struct Estimate {
  double value = 0.0;
  double std = 0.0;
};

std::map<std::string, Estimate> FinalRows(const FilterResult& r) {
  std::map<std::string, Estimate> m;
  for (const HistoryRow& h : r.history)
    if (h.scan == r.history.back().scan) m[h.parameter] = {h.value, *h.std};
  return m;
}

// The batch's value and std of every estimate and derived quantity, as its
// report gives them.
std::map<std::string, Estimate> BatchRows(const CalibrationData& data, const Sensors& sensors) {
  const CalibrationResult r = RunBatch(data, sensors, BatchOptions{}, true, PriorMeans(data, sensors));
  EXPECT_TRUE(r.converged) << r.termination;
  const nlohmann::json j = ReportToJson(r, ReportContext{});
  std::map<std::string, Estimate> m;
  for (const char* key : {"estimates", "derived"})
    for (auto it = j[key].begin(); it != j[key].end(); ++it)
      if (it.value()["std"].is_number()) m[it.key()] = {it.value()["value"], it.value()["std"]};
  return m;
}

constexpr double kConsistencySigma = 4.0;  // check 1
constexpr double kStdMargin = 0.75;        // check 2, see the file comment

FilterResult RunMethod(const CalibrationData& data, const Sensors& sensors, FilterMethod method,
                 GeometryKind geometry = GeometryKind::kFused) {
  FilterOptions o;
  o.method = method;
  o.geometry = geometry;
  return RunFilter(data, sensors, o);
}

// Checks 1 and 2 on runs 0..4. `batch_sensors`: what the batch is told
// (the filter always gets the run's own sensors file); `filter_noise_scale`
// scales the noise the filter is told (1: the truth).
struct RunCheck {
  int consistency_failures = 0;
  int overconfident = 0;
  double smallest_std_ratio = 1e300;
};

RunCheck CheckRuns(FilterMethod method, const Problem& problem, const Sensors& batch_sensors,
                   double filter_noise_scale = 1.0, bool expect_pass = true) {
  RunCheck c;
  for (int run = 0; run < 5; ++run) {
    const SimulatedRun sim = Simulate(problem, run, {});
    Sensors told = sim.sensors;
    for (RadarSensor& r : told.radars) {
      r.sigma_range_m *= filter_noise_scale;
      r.sigma_azimuth_rad *= filter_noise_scale;
      r.sigma_elevation_rad *= filter_noise_scale;
    }
    const CalibrationData data = PrepareCalibrationData(sim.plots, told);
    const auto rows = FinalRows(RunMethod(data, told, method));
    const auto batch = BatchRows(PrepareCalibrationData(sim.plots, batch_sensors), batch_sensors);
    for (const auto& [name, truth] : FigureSevenTruth(problem, data)) {
      SCOPED_TRACE(std::string(FilterMethodName(method)) + " run " + std::to_string(run) + " " + name);
      EXPECT_TRUE(rows.count(name) && batch.count(name));
      if (!rows.count(name) || !batch.count(name)) continue;
      const Estimate& e = rows.at(name);
      const Estimate& b = batch.at(name);
      const bool consistent = std::abs(e.value - truth) <= kConsistencySigma * e.std;
      const bool confident = e.std >= kStdMargin * b.std;
      c.consistency_failures += !consistent;
      c.overconfident += !confident;
      c.smallest_std_ratio = std::min(c.smallest_std_ratio, e.std / b.std);
      if (expect_pass) {
        EXPECT_TRUE(consistent) << "error " << e.value - truth << " σ " << e.std;
        EXPECT_TRUE(confident) << "σ_filter " << e.std << " σ_batch " << b.std;
      }
    }
  }
  return c;
}

// Check 3: sqrt(Σ e² / Σ σ²) over runs 0..39, per Figure 7 quantity.
std::map<std::string, double> ErrorToStdRatios(FilterMethod method, const Problem& problem, GeometryKind geometry) {
  std::map<std::string, double> se, ss;
  for (int run = 0; run < 40; ++run) {
    const SimulatedRun sim = Simulate(problem, run, {});
    const CalibrationData data = PrepareCalibrationData(sim.plots, sim.sensors);
    const auto rows = FinalRows(RunMethod(data, sim.sensors, method, geometry));
    for (const auto& [name, truth] : FigureSevenTruth(problem, data)) {
      const Estimate& e = rows.at(name);
      se[name] += (e.value - truth) * (e.value - truth);
      ss[name] += e.std * e.std;
    }
  }
  std::map<std::string, double> ratio;
  for (const auto& [name, s] : se) ratio[name] = std::sqrt(s / ss[name]);
  return ratio;
}

class AttitudeMethods : public ::testing::TestWithParam<FilterMethod> {};

TEST_P(AttitudeMethods, ConsistentAndNotOverconfidentOnChen2012Runs) {
  const Problem p = Chen2012();
  const RunCheck c = CheckRuns(GetParam(), p, p.ToSensors());
  EXPECT_EQ(c.consistency_failures, 0);
  EXPECT_EQ(c.overconfident, 0);
  RecordProperty("smallest_std_ratio", std::to_string(c.smallest_std_ratio));
}

TEST_P(AttitudeMethods, ErrorsMatchTheirStdOverFortyRuns) {
  for (const auto& [name, ratio] : ErrorToStdRatios(GetParam(), Chen2012(), GeometryKind::kFused)) {
    EXPECT_GT(ratio, 0.55) << name;
    EXPECT_LT(ratio, 1.45) << name;
  }
}

INSTANTIATE_TEST_SUITE_P(Chen2012, AttitudeMethods,
                         ::testing::Values(FilterMethod::kAbcmSrukf, FilterMethod::kAamSrukf,
                                           FilterMethod::kAamKf, FilterMethod::kAbcmKf),
                         [](const auto& info) { return TestName(info.param); });

// Negative control of check 2: a filter told the noise is half what it is
// claims σ about half the batch's and is caught.
TEST(FilterChecks, OverconfidentFilterIsCaught) {
  const Problem p = Chen2012();
  const RunCheck c = CheckRuns(FilterMethod::kAbcmSrukf, p, p.ToSensors(), 0.5, /*expect_pass=*/false);
  EXPECT_GT(c.overconfident, 15);  // of 30 quantities
  EXPECT_LT(c.smallest_std_ratio, 0.6);
}

// Negative control of check 3, and the reason for the default geometry:
// with the model's sensitivities taken at the measured plots (the paper's
// eqs. 6a, 16) the noise enters the regressors (errors in variables), the
// estimates of the gross range bias and of Δε are pulled by ~1 σ and their
// σ is too small: RMS error / RMS σ 1.71, 1.78, 1.84 for these three.
TEST(FilterChecks, PaperGeometryIsOverconfident) {
  const auto ratio = ErrorToStdRatios(FilterMethod::kAbcmSrukf, Chen2012(), GeometryKind::kMeasured);
  for (const char* name : {"R1.gross_range_m", "R1.elevation_deg", "R2.gross_range_m"}) {
    EXPECT_GT(ratio.at(name), 1.45) << name;
    RecordProperty(name, std::to_string(ratio.at(name)));
  }
}

// OBEM omits pitch and roll (holds them at 0). On a chen2012 whose true
// pitch and roll are zero its model is right, and it meets checks 1 and 2
// against the batch that makes the same assumption (pitch and roll fixed
// at 0): against the batch that estimates them it would be "overconfident"
// by construction, since it takes them as known.
TEST(Obem, MeetsTheChecksWhenPitchAndRollAreZero) {
  Problem p = Chen2012();
  for (ProblemRadar& r : p.radars) r.bias[kPitch] = r.bias[kRoll] = 0.0;
  Sensors same_assumption = p.ToSensors();
  for (RadarSensor& r : same_assumption.radars) {
    r.fixed[kPitch] = r.fixed[kRoll] = true;
    r.prior_mean[kPitch] = r.prior_mean[kRoll] = 0.0;
  }
  const RunCheck c = CheckRuns(FilterMethod::kObemKf, p, same_assumption);
  EXPECT_EQ(c.consistency_failures, 0);
  EXPECT_EQ(c.overconfident, 0);
}

// On chen2012 itself (pitch = roll = 1°) OBEM's elevation bias absorbs the
// omitted tilt and its σ does not know it: the error is reported here (test
// properties error_sigma_<run>_<name>), and it is large for R1's Δε.
TEST(Obem, Chen2012ErrorIsReported) {
  const Problem p = Chen2012();
  double worst = 0.0;
  for (int run = 0; run < 5; ++run) {
    const SimulatedRun sim = Simulate(p, run, {});
    const CalibrationData data = PrepareCalibrationData(sim.plots, sim.sensors);
    const FilterResult f = RunMethod(data, sim.sensors, FilterMethod::kObemKf);
    EXPECT_EQ(f.layout.size(), 8);
    const auto rows = FinalRows(f);
    EXPECT_EQ(rows.count("R1.pitch_deg") + rows.count("R1.roll_deg"), 0u);
    for (const auto& [name, truth] : FigureSevenTruth(p, data)) {
      const double z = (rows.at(name).value - truth) / rows.at(name).std;
      RecordProperty("error_sigma_" + std::to_string(run) + "_" + name, std::to_string(z));
      if (name == "R1.elevation_deg") worst = std::max(worst, std::abs(z));
    }
  }
  // 50 runs measured: R1's Δε error is 0.69° RMS against a claimed σ of
  // 0.19° (NEES 22); over five runs at least one is beyond 3 σ.
  EXPECT_GT(worst, 3.0);
}

// History rows: every scan, every state variable, and the Figure 7
// quantities of every radar, whatever the state vector.
TEST(FilterHistory, EveryScanCarriesTheFigureSevenQuantities) {
  const Problem p = Chen2012();
  const SimulatedRun sim = Simulate(p, 0, {});
  const CalibrationData data = PrepareCalibrationData(sim.plots, sim.sensors);
  for (const FilterMethod m : kFilterMethods) {
    SCOPED_TRACE(FilterMethodName(m));
    const FilterResult f = RunMethod(data, sim.sensors, m);
    EXPECT_EQ(f.scans, 200);
    EXPECT_EQ(f.updates, 200);
    const int derived = TraitsOf(m).azimuth_minus_yaw ? 1 : 2;  // per radar
    const int per_scan = f.layout.size() + 2 * derived;
    ASSERT_EQ(f.history.size(), 200u * per_scan);
    for (size_t i = 0; i < f.history.size(); ++i) {
      const HistoryRow& r = f.history[i];
      ASSERT_EQ(r.scan, static_cast<long>(i / per_scan));
      ASSERT_DOUBLE_EQ(r.time_s, 5.0 * r.scan);  // scan k at t = 5 k s (SPEC §5.3)
      ASSERT_TRUE(r.std.has_value());
      ASSERT_GT(*r.std, 0.0);
    }
    std::map<std::string, int> names;
    for (int i = 0; i < per_scan; ++i) ++names[f.history[i].parameter];
    for (const char* radar : {"R1", "R2"}) {
      for (const char* q : {".azimuth_minus_yaw_deg", ".elevation_deg", ".gross_range_m"})
        EXPECT_EQ(names[std::string(radar) + q], 1) << radar << q;
      const bool aam = TraitsOf(m).azimuth_minus_yaw;
      EXPECT_EQ(names[std::string(radar) + ".azimuth_deg"], aam ? 0 : 1);
      EXPECT_EQ(names[std::string(radar) + ".yaw_deg"], aam ? 0 : 1);
      EXPECT_EQ(names[std::string(radar) + ".pitch_deg"], TraitsOf(m).attitude ? 1 : 0);
    }
    // The first row is after the first update: smaller than the prior.
    EXPECT_LT(*f.history[0].std, 500.0);
    EXPECT_EQ(f.history[0].parameter, "R1.range_m");
  }
}

// Three radars: the differences against the first radar are stacked, and
// the filter stays consistent.
TEST(ThreeRadars, StackedDifferencesAreConsistent) {
  Problem p = Chen2012();
  ProblemRadar third = p.radars[1];
  third.sensor.id = "R3";
  third.platform.initial_position.lat_deg = 39.8;
  third.platform.initial_position.lon_deg = 116.4;
  third.bias[kRange] = -200.0;
  third.bias[kElevation] = DegToRad(-1.0);
  p.radars.push_back(third);
  const SimulatedRun sim = Simulate(p, 0, {});
  const CalibrationData data = PrepareCalibrationData(sim.plots, sim.sensors);
  for (const FilterMethod m : {FilterMethod::kAbcmSrukf, FilterMethod::kAamKf}) {
    SCOPED_TRACE(FilterMethodName(m));
    const FilterResult f = RunMethod(data, sim.sensors, m);
    const auto rows = FinalRows(f);
    for (const auto& [name, truth] : FigureSevenTruth(p, data)) {
      EXPECT_LE(std::abs(rows.at(name).value - truth), kConsistencySigma * rows.at(name).std) << name;
    }
  }
}

TEST(RunFilterErrors, NoTargetSeenByTwoRadars) {
  const Problem p = Chen2012();
  SimulatedRun sim = Simulate(p, 0, {});
  PlotLog only_r1 = sim.plots;
  only_r1.plots.clear();
  for (const Plot& pl : sim.plots.plots)
    if (sim.plots.radar_ids[pl.radar] == "R1") only_r1.plots.push_back(pl);
  only_r1.source = "only_r1.csv";
  const CalibrationData data = PrepareCalibrationData(only_r1, sim.sensors);
  try {
    RunMethod(data, sim.sensors, FilterMethod::kAamKf);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("only_r1.csv"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("two radars"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace radreg
