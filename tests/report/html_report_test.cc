// The figure data of the HTML report (report/html_report.h): residuals of
// the reference run before correction (prior mean) and after (estimates),
// computed with the estimators' ML functor.
#include "report/html_report.h"

#include <cmath>

#include <gtest/gtest.h>

#include "batch/calibrate.h"
#include "data/plot_geometry.h"
#include "io/plot_log.h"
#include "io/sensors_io.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using ::radreg::testing::SourcePath;

const char* const kCoordinate[3] = {"range", "azimuth", "elevation"};

CalibrationResult Solve(const CalibrationData& data, const Sensors& sensors, ModelKind model) {
  BatchOptions o;
  o.ml_bias_correction = false;  // the residuals at the minimiser of the reported cost (docs/ml_bias.md)
  o.formulation = Formulation::kMl;
  o.model = model;
  o.threads = 1;
  o.log_per_solve = false;
  return RunBatch(data, sensors, o, true, PriorMeans(data, sensors));
}

// The criterion: after correction each radar's mean residual per
// coordinate lies within 3σ/√n of zero (σ the residuals' spread, n the
// plots), before correction it does not: the biases' pattern is there
// before and gone after.
void ExpectPatternGoneAfterCorrection(const FigureData& f) {
  for (const RadarResiduals& r : f.residuals) {
    const auto before = r.Stats(false), after = r.Stats(true);
    for (int c = 0; c < 3; ++c) {
      SCOPED_TRACE(r.radar + " " + kCoordinate[c]);
      ASSERT_GT(after[c].n, 100);
      const double bound_after = 3.0 * after[c].std / std::sqrt(static_cast<double>(after[c].n));
      const double bound_before = 3.0 * before[c].std / std::sqrt(static_cast<double>(before[c].n));
      EXPECT_LE(std::abs(after[c].mean), bound_after);
      EXPECT_GT(std::abs(before[c].mean), bound_before);
      // Whitened residuals of a fit with the stated noise: spread at most
      // about 1 (less: the fused position absorbs 3 of each group's 6).
      EXPECT_LT(after[c].std, 1.2);
    }
  }
}

TEST(HtmlReportFigures, ReferenceRunResidualsShowTheBiasesBeforeAndNoneAfter) {
  const PlotLog log = ReadPlotLog(SourcePath("data/chen2012_run0/plots.csv"));
  const Sensors sensors = ReadSensors(SourcePath("data/chen2012_run0/sensors.json"));
  const CalibrationData data = PrepareCalibrationData(log, sensors);
  const CalibrationResult result = Solve(data, sensors, ModelKind::kRotation);
  ASSERT_TRUE(result.converged);
  const FigureData f = ComputeFigureData(data, ModelKind::kRotation, PriorMeans(data, sensors), result.biases);
  ASSERT_EQ(f.residuals.size(), 2u);
  EXPECT_EQ(f.groups.size(), data.groups.size());  // every instant is seen by both radars
  EXPECT_EQ(f.single_radar_groups, 0);
  EXPECT_EQ(f.groups_not_converged, 0);
  ExpectPatternGoneAfterCorrection(f);

  // They are the ML formulation's residuals at its solution: half their
  // sum of squares plus the prior's term is the solver's cost (the fused
  // position is the eliminated target position; both converged far below
  // the cost's last digits).
  double data_cost = 0.0;
  for (const RadarResiduals& r : f.residuals)
    for (const auto& e : r.after) data_cost += 0.5 * (e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
  double prior_cost = 0.0;
  for (size_t k = 0; k < data.radar_ids.size(); ++k) {
    const RadarSensor& s = sensors.radars[data.sensor_index[k]];
    for (int i = 0; i < kNumBiases; ++i) {
      if (s.fixed[i] || !s.prior_std[i]) continue;
      const double z = (result.biases[k][i] - s.prior_mean[i]) / *s.prior_std[i];
      prior_cost += 0.5 * z * z;
    }
  }
  EXPECT_NEAR(data_cost + prior_cost, result.cost, 1e-8 * result.cost);
}

TEST(HtmlReportFigures, AbcmModelResidualsVanishAfterCorrectionToo) {
  const PlotLog log = ReadPlotLog(SourcePath("data/chen2012_run0/plots.csv"));
  const Sensors sensors = ReadSensors(SourcePath("data/chen2012_run0/sensors.json"));
  const CalibrationData data = PrepareCalibrationData(log, sensors);
  const CalibrationResult result = Solve(data, sensors, ModelKind::kAbcm);
  ASSERT_TRUE(result.converged);
  ExpectPatternGoneAfterCorrection(
      ComputeFigureData(data, ModelKind::kAbcm, PriorMeans(data, sensors), result.biases));
}

TEST(HtmlReportFigures, NoiseFreeRunFitsExactlyAtTheTrueBiases) {
  SimulationOptions exact;
  exact.measurement_noise = false;
  exact.process_noise = false;
  const SimulatedRun run = Simulate(ReadProblem(SourcePath("problems/chen2012.json")), 0, exact);
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  std::vector<BiasVector> truth;
  for (const std::string& id : data.radar_ids) truth.push_back(run.truth.biases[run.truth.RadarIndex(id)]);
  const FigureData f = ComputeFigureData(data, ModelKind::kRotation, PriorMeans(data, run.sensors), truth);
  double largest_after = 0.0, largest_before = 0.0;
  for (const RadarResiduals& r : f.residuals) {
    for (size_t k = 0; k < r.after.size(); ++k)
      for (int c = 0; c < 3; ++c) {
        largest_after = std::max(largest_after, std::abs(r.after[k][c]));
        largest_before = std::max(largest_before, std::abs(r.before[k][c]));
      }
  }
  // Exact plots at the exact biases: every residual is rounding (σ units;
  // 1e-7 σ is 5 µm of range, 1e-8 deg of angle).
  EXPECT_LT(largest_after, 1e-7);
  EXPECT_GT(largest_before, 1.0);  // the biases of 300 m, 2°, 1° are many σ
  // The fused positions are the true ones.
  ASSERT_EQ(f.groups.size(), run.truth_targets.size());
  for (size_t k = 0; k < f.groups.size(); ++k) {
    const PlotGroup& g = data.groups[f.groups[k]];
    double best = 1e300;
    for (const TruthTarget& t : run.truth_targets)
      if (std::abs(t.time_s - g.time_s) < 1e-6) best = std::min(best, (t.x_ecef - f.fused_after[k]).norm());
    EXPECT_LT(best, 1e-5) << "group at " << g.time_s;
  }
}

}  // namespace
}  // namespace radreg
