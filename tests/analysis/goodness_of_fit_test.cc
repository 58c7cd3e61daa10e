// The goodness of fit of every formulation (analysis/goodness_of_fit.h):
//  - the χ² interval against independent values (Wilson-Hilferty);
//  - the degrees of freedom of chen2012 counted by hand: 400 plots in 200
//    groups, 14 biases with a prior: ML 1200 + 14 residuals, 600 + 14
//    parameters; pairwise 600 + 14 residuals, 14 parameters: 600 both;
//  - clean data fit: ML and pairwise on chen2012 runs, and the trajectory
//    formulation on chen2012_async with its exact interval, normalised
//    inside the interval, no warning; over 20 runs ML's mean normalised
//    cost within 3 of its std sqrt(2 / (20 dof)) of 1;
//  - what does not fit warns: the trajectory formulation with a 1000 s
//    interval on chen2012_async (its targets manoeuvre), and sensors whose
//    noise sigmas are half the true ones (normalised ≈ 4); sigmas twice
//    the true ones (≈ 1/4) warn the other way;
//  - a robust loss is not checked (its cost is not a sum of squares).
#include "analysis/goodness_of_fit.h"

#include <cmath>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "batch/calibrate.h"
#include "io/sensors_io.h"
#include "sim/simulator.h"

namespace radreg {
namespace {

using ::testing::HasSubstr;

Problem Load(const std::string& name) { return ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/" + name); }

bool HasFitWarning(const CalibrationResult& r) {
  for (const std::string& w : r.warnings)
    if (w.find("degrees of freedom") != std::string::npos) return true;
  return false;
}

// Wilson-Hilferty: (χ²_k / k)^(1/3) ≈ N(1 - 2/(9k), 2/(9k)); z the 1 - 5e-4 quantile.
std::pair<double, double> WilsonHilferty(double k) {
  const double z = 3.2905267314919;
  const double m = 1.0 - 2.0 / (9.0 * k), s = std::sqrt(2.0 / (9.0 * k));
  return {std::pow(m - z * s, 3), std::pow(m + z * s, 3)};
}

TEST(GoodnessOfFit, IntervalIsTheChiSquareOne) {
  for (long dof : {600L, 5000L, 2000000L}) {
    const GoodnessOfFit f = AssessFit(0.5 * dof, dof + 20, 20, 0, true);
    ASSERT_TRUE(f.checked);
    EXPECT_EQ(f.dof, dof);
    EXPECT_DOUBLE_EQ(f.normalised, 1.0);
    const auto [lo, hi] = WilsonHilferty(static_cast<double>(dof));
    EXPECT_NEAR(f.lower, lo, 2e-3 * lo) << dof;
    EXPECT_NEAR(f.upper, hi, 2e-3 * hi) << dof;
    EXPECT_TRUE(f.fits);
  }
  // dof 600: the interval is about 1 ± 0.19; 1.3 is outside and warns.
  EXPECT_FALSE(AssessFit(0.5 * 1.3 * 600, 620, 20, 0, true).fits);
  EXPECT_TRUE(FitWarning(AssessFit(0.5 * 1.3 * 600, 620, 20, 0, true)).has_value());
  // dof 2e6: 1.05 is far outside the χ² interval (±0.0033) but within the
  // 10 % slack; 1.2 is not.
  EXPECT_TRUE(AssessFit(0.5 * 1.05 * 2e6, 2000020, 20, 0, true).fits);
  EXPECT_FALSE(AssessFit(0.5 * 1.2 * 2e6, 2000020, 20, 0, true).fits);
  EXPECT_FALSE(AssessFit(0.5 * 0.8 * 2e6, 2000020, 20, 0, true).fits);
  // Nothing to check.
  EXPECT_FALSE(AssessFit(1.0, 20, 20, 0, true).checked);
  EXPECT_FALSE(FitWarning(AssessFit(1e9, 620, 20, 0, false, "a robust loss")).has_value());
}

TEST(GoodnessOfFit, CleanChen2012FitsInMlAndPairwise) {
  const Problem p = Load("chen2012.json");
  const int runs = 20;
  for (Formulation f : {Formulation::kMl, Formulation::kPairwise}) {
    double sum = 0;
    for (int run = 0; run < runs; ++run) {
      const SimulatedRun sim = Simulate(p, run, SimulationOptions{});
      const CalibrationData data = PrepareCalibrationData(sim.plots, sim.sensors);
      BatchOptions o;
      o.formulation = f;
      const CalibrationResult r = RunBatch(data, sim.sensors, o, true, PriorMeans(data, sim.sensors));
      ASSERT_TRUE(r.converged);
      ASSERT_EQ(r.plots_used, 400);
      ASSERT_EQ(r.multi_radar_groups, 200);
      const GoodnessOfFit& g = r.fit;
      ASSERT_TRUE(g.checked) << g.not_checked_because;
      EXPECT_EQ(g.dof, 600);
      EXPECT_EQ(g.residuals, f == Formulation::kMl ? 1214 : 614);
      EXPECT_EQ(g.eliminated, f == Formulation::kMl ? 600 : 0);
      EXPECT_DOUBLE_EQ(g.normalised, 2 * r.cost / 600);
      EXPECT_GE(g.normalised, g.lower) << FormulationName(f) << " run " << run;
      EXPECT_LE(g.normalised, g.upper) << FormulationName(f) << " run " << run;
      EXPECT_FALSE(HasFitWarning(r)) << FormulationName(f) << " run " << run;
      sum += g.normalised;
    }
    const double mean = sum / runs;
    std::printf("%s: mean normalised cost over %d runs %.4f\n", FormulationName(f), runs, mean);
    // ML exactly; pairwise per run only: its whitening is evaluated at the
    // measured geometry, which lowers its cost (0.964 over these runs).
    if (f == Formulation::kMl) {
      EXPECT_NEAR(mean, 1.0, 3.0 * std::sqrt(2.0 / (600.0 * runs)));
    }
  }
}

// chen2012_async shortened: 40 scans, the trajectory formulation.
struct Async {
  Problem problem;
  SimulatedRun run;
  CalibrationData data;
};
Async MakeAsync(int run) {
  Async a;
  a.problem = Load("chen2012_async.json");
  a.problem.scans = 40;
  a.run = Simulate(a.problem, run, SimulationOptions{});
  a.data = PrepareCalibrationData(a.run.plots, a.run.sensors);
  return a;
}
CalibrationResult Trajectory(const Async& a, double interval_s) {
  BatchOptions o;
  o.formulation = Formulation::kTrajectory;
  o.trajectory.interval_s = interval_s;
  o.trajectory.frame_origin = a.problem.fusion_center;
  return RunBatch(a.data, a.run.sensors, o, true, PriorMeans(a.data, a.run.sensors));
}

TEST(GoodnessOfFit, TrajectoryExactModelFits) {
  for (int run = 0; run < 3; ++run) {
    const Async a = MakeAsync(run);
    const CalibrationResult r = Trajectory(a, a.problem.scan_interval_s);
    ASSERT_TRUE(r.converged);
    const GoodnessOfFit& g = r.fit;
    ASSERT_TRUE(g.checked) << g.not_checked_because;
    // Counted by hand: per target 3 per plot - 6 (each w_k's prior
    // residual cancels its parameter, leaving position and velocity); 16
    // prior residuals (7 biases and Δt per radar) against 16 determined
    // parameters (the common Δt held at the prior means' mean, where the
    // prior determines it).
    ASSERT_TRUE(r.trajectory.has_value());
    EXPECT_EQ(g.dof, 3L * r.plots_used - 6L * r.trajectory->targets);
    EXPECT_GE(g.normalised, g.lower) << run;
    EXPECT_LE(g.normalised, g.upper) << run;
    EXPECT_FALSE(HasFitWarning(r)) << run;
  }
}

TEST(GoodnessOfFit, TrajectoryIntervalFarTooLongWarns) {
  const Async a = MakeAsync(0);
  const CalibrationResult r = Trajectory(a, 1000.0);
  ASSERT_TRUE(r.fit.checked);
  EXPECT_FALSE(r.fit.fits);
  EXPECT_GT(r.fit.normalised, r.fit.upper);
  ASSERT_TRUE(HasFitWarning(r));
  bool said = false;
  for (const std::string& w : r.warnings)
    said |= w.find("the model does not fit the data") != std::string::npos &&
            w.find("the std are not to be trusted") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(GoodnessOfFit, WrongNoiseSigmasWarn) {
  const Problem p = Load("chen2012.json");
  const SimulatedRun sim = Simulate(p, 1, SimulationOptions{});
  for (double factor : {0.5, 2.0}) {
    Sensors s = sim.sensors;
    for (RadarSensor& r : s.radars) {
      r.sigma_range_m *= factor;
      r.sigma_azimuth_rad *= factor;
      r.sigma_elevation_rad *= factor;
    }
    const CalibrationData data = PrepareCalibrationData(sim.plots, s);
    for (Formulation f : {Formulation::kMl, Formulation::kPairwise}) {
      BatchOptions o;
      o.formulation = f;
      const CalibrationResult r = RunBatch(data, s, o, true, PriorMeans(data, s));
      ASSERT_TRUE(r.fit.checked);
      EXPECT_FALSE(r.fit.fits) << factor;
      EXPECT_TRUE(HasFitWarning(r)) << factor;
      // The data residuals scale as 1/factor² (the prior's do not).
      EXPECT_NEAR(r.fit.normalised, 1.0 / (factor * factor), 0.3 / (factor * factor)) << factor;
      bool said = false;
      for (const std::string& w : r.warnings)
        said |= w.find(factor < 1 ? "too small" : "too large") != std::string::npos;
      EXPECT_TRUE(said) << factor;
    }
  }
}

TEST(GoodnessOfFit, RobustLossIsNotChecked) {
  const Problem p = Load("chen2012.json");
  const SimulatedRun sim = Simulate(p, 1, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(sim.plots, sim.sensors);
  BatchOptions o;
  o.loss = LossKind::kCauchy;
  const CalibrationResult r = RunBatch(data, sim.sensors, o, true, PriorMeans(data, sim.sensors));
  EXPECT_FALSE(r.fit.checked);
  EXPECT_THAT(r.fit.not_checked_because, HasSubstr("robust loss"));
  EXPECT_EQ(r.fit.dof, 600);
}

}  // namespace
}  // namespace radreg
