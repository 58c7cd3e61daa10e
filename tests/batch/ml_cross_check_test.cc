// The ML cross-check (BatchOptions::ml_cross_check, batch/calibrate.h): the
// per-instant ML's own O(σ²) bias grows, in units of its std, as σ√N
// (BENCHMARKS.md, BM_AgainstTruth: +1.0σ and +1.3σ on the range gains at
// 10⁵ plots of chen2012's noise, where the pairwise formulation is within
// sampling error of the truth). The cross-check solves the pairwise
// formulation too and warns where the two differ by more than 0.5 ML std.
#include <cmath>
#include <cstdio>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "batch/calibrate.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "sim/simulator.h"
#include "sim/straight_aircraft.h"

namespace radreg {
namespace {

Problem Chen2012() { return ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json"); }

bool HasCrossCheckWarning(const CalibrationResult& r) {
  for (const std::string& w : r.warnings)
    if (w.find("and the pairwise formulation differ by") != std::string::npos) return true;
  return false;
}

// chen2012 (400 plots): ML's bias is ~0.07σ there (√N scaling from 1.2σ at
// 10⁵); the check must stay well inside its 0.5σ threshold: half of it.
TEST(MlCrossCheck, AgreesOnTheReferenceProblem) {
  const Problem p = Chen2012();
  const SimulatedRun run = Simulate(p, 0, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  BatchOptions o;
  o.formulation = Formulation::kMl;
  const CalibrationResult plain = RunBatch(data, run.sensors, o, true, PriorMeans(data, run.sensors));
  EXPECT_FALSE(plain.ml_cross_check.has_value()) << "off unless asked for";
  o.ml_cross_check = true;
  const CalibrationResult r = RunBatch(data, run.sensors, o, true, PriorMeans(data, run.sensors));
  ASSERT_TRUE(r.ml_cross_check.has_value());
  ASSERT_TRUE(r.ml_cross_check->computed) << r.ml_cross_check->note;
  EXPECT_LT(r.ml_cross_check->max_sigma, 0.5 * kMlCrossCheckSigmas) << r.ml_cross_check->max_quantity;
  EXPECT_FALSE(HasCrossCheckWarning(r));
  // The cross-check moves only ML's start (to the pairwise estimate): the
  // same minimum, each run's polish within ~1.4e-8 σ of it (a predicted
  // decrease below kPolishDecrease), so within 1e-7 of a posterior std.
  for (int i = 0; i < r.space.size(); ++i) {
    const double sd = *r.Std(i);
    const int k = r.space.radar[i], b = r.space.bias[i];
    EXPECT_NEAR(r.biases[k][b], plain.biases[k][b], 1e-7 * sd) << r.space.names[i];
  }
  // With a robust loss it is not made, and says so.
  o.loss = LossKind::kCauchy;
  const CalibrationResult robust = RunBatch(data, run.sensors, o, true, PriorMeans(data, run.sensors));
  ASSERT_TRUE(robust.ml_cross_check.has_value());
  EXPECT_FALSE(robust.ml_cross_check->computed);
  EXPECT_NE(robust.ml_cross_check->note.find("robust loss"), std::string::npos);
  o.loss = LossKind::kNone;
  // Not for the other formulations.
  o.formulation = Formulation::kPairwise;
  EXPECT_FALSE(RunBatch(data, run.sensors, o, true, PriorMeans(data, run.sensors)).ml_cross_check.has_value());
}

// chen2012's ships with 100 straight-flying aircraft × 200 scans (4·10⁴
// plots) and 4× its noise: σ√N is 2.5 times that of the 10⁵-plot study,
// where the plain ML's bias was 1.0-1.3 of its std, so that bias is well
// beyond the 0.5σ threshold (this run: 1.2σ, on R1's range offset): with
// the bias correction off (BatchOptions::ml_bias_correction = false, the
// plain ML estimate) the warning must be given.
TEST(MlCrossCheck, WarnsWhenMlsOwnBiasReachesItsStd) {
  Problem p = Chen2012();
  p.scans = 200;
  p.scan_interval_s = 5.0;
  for (auto& r : p.radars) {
    r.sensor.sigma_range_m *= 4.0;
    r.sensor.sigma_azimuth_rad *= 4.0;
    r.sensor.sigma_elevation_rad *= 4.0;
  }
  p.targets = StraightAircraft(100, 20120406);
  const SimulatedRun run = Simulate(p, 0, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  BatchOptions o;
  o.formulation = Formulation::kMl;
  o.ml_cross_check = true;
  o.ml_bias_correction = false;
  const CalibrationResult r = RunBatch(data, run.sensors, o, true, PriorMeans(data, run.sensors));
  ASSERT_TRUE(r.converged) << r.termination;
  ASSERT_TRUE(r.ml_cross_check.has_value());
  ASSERT_TRUE(r.ml_cross_check->computed) << r.ml_cross_check->note;
  EXPECT_GT(r.ml_cross_check->max_sigma, 0.5) << r.ml_cross_check->max_quantity;
  EXPECT_TRUE(HasCrossCheckWarning(r));
  std::printf("%zu plots: ML and pairwise %.2f ML std apart on %s\n", data.plots.size(),
              r.ml_cross_check->max_sigma, r.ml_cross_check->max_quantity.c_str());
}

}  // namespace
}  // namespace radreg
