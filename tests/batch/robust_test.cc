// Bad data and hard geometry: outliers under a robust loss, a target
// passing overhead, a solver stopped before convergence.
#include <cmath>
#include <set>

#include <gtest/gtest.h>

#include "batch/calibrate.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "sim/simulator.h"

namespace radreg {
namespace {

Problem Chen2012() { return ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json"); }

// chen2012 with a second target, so that a plot of the wrong target exists.
Problem TwoTargets() {
  Problem p = Chen2012();
  ProblemTarget t2 = p.targets[0];
  t2.id = "T2";
  t2.enu_state = {30000, 120, 90000, -80, 8000, 0};
  p.targets.push_back(t2);
  return p;
}

void NumberLines(PlotLog* log) {
  for (size_t i = 0; i < log->plots.size(); ++i) log->plots[i].line = static_cast<long>(i) + 2;
}

// 1% of the plots (8 of 800) are R1's plots of T2 labelled T1: a wrong
// association, 30-100σ off. With a Cauchy loss (redescending: a gross
// outlier's pull vanishes) no determined bias moves by more than its σ from
// the clean solution, and every bad plot is listed, in the 8 most
// down-weighted groups. (A Huber loss bounds the pull but keeps it: here it
// leaves the biases 11-17σ off, and in ML the flat L1 valley of a group of
// two disagreeing plots keeps it from converging in 1000 iterations.)
TEST(Robust, OnePercentWrongTargetPlotsAreDownWeightedAndListed) {
  const Problem p = TwoTargets();
  SimulatedRun run = Simulate(p, 7, SimulationOptions{});
  NumberLines(&run.plots);
  const int t1 = run.plots.TargetIndex("T1"), t2 = run.plots.TargetIndex("T2");
  const int r1 = run.plots.RadarIndex("R1");
  PlotLog bad = run.plots;
  std::set<long> bad_lines;
  for (size_t i = 0; i < bad.plots.size(); ++i) {
    Plot& pl = bad.plots[i];
    const int scan = static_cast<int>(std::lround(pl.time_s / p.scan_interval_s));
    if (pl.radar != r1 || pl.target != t1 || scan % 25 != 3) continue;
    for (const Plot& other : run.plots.plots)
      if (other.radar == r1 && other.target == t2 && std::abs(other.time_s - pl.time_s) < 1e-6)
        pl.measured = other.measured;
    bad_lines.insert(pl.line);
  }
  ASSERT_EQ(bad_lines.size(), 8u);

  const CalibrationData clean_data = PrepareCalibrationData(run.plots, run.sensors);
  const CalibrationData bad_data = PrepareCalibrationData(bad, run.sensors);
  for (Formulation f : {Formulation::kMl, Formulation::kPairwise}) {
    BatchOptions plain;
    plain.formulation = f;
    BatchOptions robust = plain;
    robust.loss = LossKind::kCauchy;
    robust.loss_scale = 3.0;
    const auto start = PriorMeans(clean_data, run.sensors);
    const CalibrationResult clean = RunBatch(clean_data, run.sensors, plain, true, start);
    CalibrationResult fooled = RunBatch(bad_data, run.sensors, plain, true, start);
    if (f == Formulation::kPairwise && !fooled.converged) {
      // Without a loss the fused pairwise geometry of a pair of plots of
      // two targets (fused to a point of neither) need not settle: it does
      // not here, and says so instead of reporting a wrong answer. The
      // paper's fixed-weight variant shows what the bad plots do to an
      // unprotected fit.
      EXPECT_NE(fooled.termination.find("no fixed point"), std::string::npos) << fooled.termination;
      BatchOptions measured = plain;
      measured.pairwise_geometry = PairwiseGeometry::kMeasured;
      fooled = RunBatch(bad_data, run.sensors, measured, true, start);
    }
    const CalibrationResult held = RunBatch(bad_data, run.sensors, robust, true, start);
    ASSERT_TRUE(clean.converged && fooled.converged && held.converged)
        << clean.termination << " | " << fooled.termination << " | " << held.termination;
    double worst_fooled = 0, worst_held = 0;
    for (int i = 0; i < clean.space.size(); ++i) {
      if (clean.determined_by[i] == DeterminedBy::kPrior) continue;  // not determined by the data
      const int r = clean.space.radar[i], b = clean.space.bias[i];
      const double s = *clean.Std(i);
      worst_fooled = std::max(worst_fooled, std::abs(fooled.biases[r][b] - clean.biases[r][b]) / s);
      worst_held = std::max(worst_held, std::abs(held.biases[r][b] - clean.biases[r][b]) / s);
      EXPECT_LT(std::abs(held.biases[r][b] - clean.biases[r][b]), 1.0 * s)
          << FormulationName(f) << " " << clean.space.names[i];
    }
    // The test can fail: without the loss the bad plots do move the answer.
    EXPECT_GT(worst_fooled, 1.0) << FormulationName(f);
    EXPECT_LT(worst_held, worst_fooled);

    std::set<long> listed;
    for (const DownWeighted& d : held.down_weighted)
      for (long l : d.lines) listed.insert(l);
    for (long l : bad_lines) EXPECT_TRUE(listed.count(l)) << FormulationName(f) << " line " << l;
    // The strongest down-weighting falls on the groups of the bad plots.
    ASSERT_GE(held.down_weighted.size(), bad_lines.size());
    for (size_t k = 0; k < bad_lines.size(); ++k) {
      bool hit = false;
      for (long l : held.down_weighted[k].lines) hit |= bad_lines.count(l) > 0;
      EXPECT_TRUE(hit) << FormulationName(f) << " rank " << k;
    }
  }
}

// A target passing nearly overhead R1 (86.5° elevation at the closest
// scan): the rotation model is exact there and recovers the truth from
// noise-free data; the ABCM, whose equivalent errors grow as tan ε, excludes
// the plots above 80° (counted) and still recovers the biases to its
// first-order accuracy, which it would not with them.
TEST(Robust, OverheadPassBothModels) {
  Problem p = Chen2012();
  p.radars[0].platform.enu_velocity_mps = {0, 0, 0};
  p.radars[1].platform.enu_velocity_mps = {0, 0, 0};
  p.targets[0].enu_state = {-30000, 150, 300, 0, 5000, 0};  // over R1 at t = 200 s
  p.targets[0].accel_noise_mps2 = {0, 0, 0};
  for (auto& r : p.radars) r.platform.accel_noise_mps2 = {0, 0, 0};
  p.scans = 80;
  SimulationOptions quiet;
  quiet.measurement_noise = false;
  const SimulatedRun run = Simulate(p, 0, quiet);
  double max_el = 0;
  for (const Plot& pl : run.plots.plots) max_el = std::max(max_el, RadToDeg(pl.measured.elevation));
  ASSERT_GT(max_el, 85.0);

  Sensors s = p.ToSensors();
  for (size_t r = 0; r < s.radars.size(); ++r) {
    s.radars[r].prior_std.fill(std::nullopt);
    for (int b : {kYaw, kPitch, kRoll}) {
      s.radars[r].fixed[b] = true;
      s.radars[r].prior_mean[b] = p.radars[r].bias[b];
    }
  }
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  const std::vector<BiasVector> zero(2, BiasVector{});
  BatchOptions rot;
  rot.ml_bias_correction = false;  // the exact minimiser (docs/ml_bias.md: the correction is noisy data's expected bias)
  const CalibrationResult a = RunBatch(data, s, rot, true, zero);
  ASSERT_TRUE(a.converged);
  EXPECT_EQ(a.plots_excluded_abcm, 0);
  for (int r = 0; r < 2; ++r)
    for (int b : {kRange, kRangeGain, kAzimuth, kElevation})
      EXPECT_NEAR(a.biases[r][b], p.radars[r].bias[b], 1e-6 * std::abs(p.radars[r].bias[b]));

  // The paper's ABCM (about zero), whose first-order error grows near the
  // zenith; linearised about the estimate it is exact there too, but the
  // exclusion rule is the same for both.
  BatchOptions abcm;
  abcm.model = ModelKind::kAbcmAboutZero;
  const CalibrationResult b = RunBatch(data, s, abcm, true, zero);
  ASSERT_TRUE(b.converged);
  EXPECT_GT(b.plots_excluded_abcm, 0);
  EXPECT_LT(b.plots_excluded_abcm, 10);
  EXPECT_EQ(b.plots_used + b.plots_excluded_abcm + b.single_radar_groups, b.plots_total);
  bool warned = false;
  for (const auto& w : b.warnings) warned |= w.find("excluded from the ABCM") != std::string::npos;
  EXPECT_TRUE(warned);
  // Within the ABCM's first-order budget (see calibrate_test)...
  double err_excluded = 0, err_kept = 0;
  BatchOptions keep = abcm;
  keep.abcm_max_elevation_deg = 90.0;
  const CalibrationResult c = RunBatch(data, s, keep, true, zero);
  EXPECT_EQ(c.plots_excluded_abcm, 0);
  for (int r = 0; r < 2; ++r) {
    for (int k : {kAzimuth, kElevation}) {
      EXPECT_NEAR(b.biases[r][k], p.radars[r].bias[k], DegToRad(0.1));
      err_excluded = std::max(err_excluded, std::abs(b.biases[r][k] - p.radars[r].bias[k]));
      err_kept = std::max(err_kept, std::abs(c.biases[r][k] - p.radars[r].bias[k]));
    }
  }
  // ...and the zenith plots, kept, make it worse.
  EXPECT_GT(err_kept, 2.0 * err_excluded) << RadToDeg(err_kept) << " vs " << RadToDeg(err_excluded);
}

// Stopped after one iteration: converged is false, and the CLI exits 1.
TEST(Robust, NonConvergenceIsReported) {
  const Problem p = Chen2012();
  const SimulatedRun run = Simulate(p, 0, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  BatchOptions o;
  o.max_iterations = 1;
  const CalibrationResult r = RunBatch(data, run.sensors, o, true, PriorMeans(data, run.sensors));
  EXPECT_FALSE(r.converged);
  EXPECT_FALSE(r.termination.empty());
}

}  // namespace
}  // namespace radreg
