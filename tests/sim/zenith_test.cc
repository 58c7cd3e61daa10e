// The zenith fold in the simulator and the estimators (SPEC §3): a radar
// reports a direction; past 90° of elevation the same line of sight with
// elevation 180° - ε and azimuth + 180°.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "batch/batch_problem.h"
#include "batch/calibrate.h"
#include "analysis/covariance.h"
#include "batch/information.h"
#include "io/plot_log.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "model/measurement.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace radreg {
namespace {

Problem Chen2012() { return ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json"); }

// Every run of the shipped chen2012 simulates and its plot log can be
// written (run 72 used to fail: a noisy elevation above 90°).
TEST(Zenith, Chen2012ThousandRunsAllSimulate) {
  const Problem p = Chen2012();
  ::radreg::testing::TempDir dir;
  double max_el = 0;
  for (int run = 0; run < 1000; ++run) {
    const SimulatedRun r = Simulate(p, run, SimulationOptions{});
    for (const Plot& pl : r.plots.plots) {
      ASSERT_LE(std::abs(pl.measured.elevation), kPi / 2) << "run " << run;
      ASSERT_GE(pl.measured.azimuth, 0.0);
      ASSERT_LT(pl.measured.azimuth, 2 * kPi);
      max_el = std::max(max_el, pl.measured.elevation);
    }
    if (run == 72) {
      ASSERT_NO_THROW(WritePlotLog(dir.Sub("plots.csv"), r.plots));
    }
  }
  EXPECT_GT(RadToDeg(max_el), 89.0);  // the runs do reach the zenith
}

// chen2012 with R1 and R2 at rest and the target passing 40 m from straight
// over R1 at 150 m/s, 5 km up: its true elevation at R1 peaks at 89.5°, and
// with the elevation offset of 2° the measurements within ~1.2 s of the
// pass exceed 90° and are folded (scans every 0.25 s around it).
Problem OverheadProblem() {
  Problem p = Chen2012();
  for (auto& r : p.radars) {
    r.platform.enu_velocity_mps = {0, 0, 0};
    r.platform.accel_noise_mps2 = {0, 0, 0};
    r.scan_interval_s = 0.25;
  }
  p.targets[0].enu_state = {-30000, 150, 40, 0, 5000, 0};  // over R1 at t = 200 s
  p.targets[0].accel_noise_mps2 = {0, 0, 0};
  p.scan_interval_s = 0.25;
  p.scans = 1600;
  return p;
}

// Noise-free data with folded plots: the maximum-likelihood formulations
// (per instant, and the trajectory formulation) recover every bias to
// rounding, the fold being the same line of sight to their residual.
TEST(Zenith, FoldedPlotsNoiseFreeRecovery) {
  const Problem p = OverheadProblem();
  SimulationOptions quiet;
  quiet.measurement_noise = false;
  quiet.process_noise = false;
  const SimulatedRun run = Simulate(p, 0, quiet);
  // Some plots are folded: their measured elevation is within 2° of the
  // zenith and their azimuth about 180° from where the target is.
  int folded = 0;
  for (const Plot& pl : run.plots.plots) {
    if (pl.radar != 0 || RadToDeg(pl.measured.elevation) < 87.0) continue;
    // The target is at East x = -3000 + 15 t of R1: before the pass it is
    // West (azimuth ~270°), after it East (~90°), give or take the biases.
    const double t = pl.time_s;
    const double az = RadToDeg(pl.measured.azimuth);
    const bool west = -3000 + 15 * t < 0;
    const double expected = west ? 270.0 : 90.0;
    const double off = std::abs(std::remainder(az - expected, 360.0));
    if (off > 90.0) ++folded;
  }
  ASSERT_GT(folded, 0) << "no folded plot: the test would not test the fold";

  Sensors s = p.ToSensors();
  for (size_t r = 0; r < s.radars.size(); ++r) {
    s.radars[r].prior_std.fill(std::nullopt);
    for (int b : {kYaw, kPitch, kRoll}) {
      s.radars[r].fixed[b] = true;
      s.radars[r].prior_mean[b] = p.radars[r].bias[b];
    }
  }
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  // The start: the truth's offset biases scaled by 0.8 (this test is of the
  // residual, not of the basin). A folded plot is ambiguous within |Δε| of
  // the zenith (a target mirrored across it, 2Δε·r away, measures the
  // same): the per-instant ML starts each target from the group's other
  // plots there (batch/reduced/ml_normal_equations.cc); started from the plain
  // mean it settled in the mirror's basin (cost 61 instead of 1e-24).
  std::vector<BiasVector> start(2, BiasVector{});
  for (int k = 0; k < 2; ++k) {
    start[k] = p.radars[k].bias;
    for (int b : {kRange, kRangeGain, kAzimuth, kElevation}) start[k][b] *= 0.8;
  }
  for (Formulation f : {Formulation::kMl, Formulation::kTrajectory}) {
    BatchOptions o;
    o.ml_bias_correction = false;  // the exact minimiser (docs/ml_bias.md: the correction is noisy data's expected bias)
    o.formulation = f;
    if (f == Formulation::kTrajectory) {
      o.trajectory.interval_s = p.scan_interval_s;
      o.trajectory.frame_origin = p.fusion_center;
    }
    const CalibrationResult r = RunBatch(data, s, o, true, start);
    ASSERT_TRUE(r.converged) << FormulationName(f) << " " << r.termination;
    double worst = 0;
    for (int k = 0; k < 2; ++k) {
      for (int b : {kRange, kRangeGain, kAzimuth, kElevation}) {
        const double relative = std::abs(r.biases[k][b] - p.radars[k].bias[b]) / std::abs(p.radars[k].bias[b]);
        worst = std::max(worst, relative);
        EXPECT_LT(relative, 1e-9) << FormulationName(f) << " " << BiasFullName(p.radars[k].sensor.id, b);
      }
    }
    std::printf("%s: %d folded plots, worst relative error %.2e, cost %.2e\n", FormulationName(f), folded, worst,
                r.cost);
  }
}

// Noisy plots around the pass over R1 (Δε = 2°: within 2° of the zenith a
// report admits both readings). Next to R1's vertical axis the azimuth is
// undefined and ∂θ/∂x, ∂θ/∂β grow as 1/(r cos ε): where a group's target
// lies within micrometres of the axis (a minimum of the per-instant ML
// there, or a false stationary point of its inner solve), H_xx = J_xᵀJ_x had
// eigenvalues of 1e15 and a rounded 0, and the Schur complement computed
// from its inverse was rounding: the summed data information had scaled
// eigenvalues down to -0.75, and with every bias under a proper prior the
// posterior reported null directions, every std missing. Such groups are
// now projected with the QR of J_x (batch/reduced/ml_normal_equations.cc), and the
// inner solve starts from every reading of the doubtful plots.
// A sum of Gauss-Newton matrices is positive semi-definite: its smallest
// scaled eigenvalue is rounding, |λ| ≲ 1e-12 (the scaled sum's entries are
// O(1)); -1e-9 leaves three orders for the sum's length.
TEST(Zenith, NoisyPassOverheadKeepsTheInformationPositive) {
  Problem p = OverheadProblem();
  p.scans = 1600;
  const Sensors s = p.ToSensors();  // chen2012's priors on every bias
  int doubtful_runs = 0;
  for (int run = 0; run < 8; ++run) {
    const SimulatedRun sim = Simulate(p, run, SimulationOptions{});
    const CalibrationData data = PrepareCalibrationData(sim.plots, s);
    BatchOptions o;
    o.formulation = Formulation::kMl;
    const CalibrationResult r = RunBatch(data, s, o, true, PriorMeans(data, s));
    ASSERT_TRUE(r.converged) << "run " << run << ": " << r.termination;
    EXPECT_EQ(r.posterior.null_dimension(), 0) << "run " << run << ": a proper prior leaves no null direction";
    for (int i = 0; i < r.space.size(); ++i) EXPECT_TRUE(r.Std(i).has_value()) << "run " << run << " parameter " << i;
    BatchProblem bp(data, s, o, PriorMeans(data, s));
    bp.Solve();
    const ScaledEigen e = ScaledEigenDecomposition(ComputeBiasInformation(bp).data);
    EXPECT_GT(e.eigenvalues.minCoeff(), -1e-9) << "run " << run;
    for (const PlotGeometry& g : data.plots)
      if (g.radar == 0 && RadToDeg(g.measured.elevation) > 88.0) {
        ++doubtful_runs;
        break;
      }
  }
  EXPECT_GT(doubtful_runs, 0) << "no plot near the zenith: the test would not test it";
}

}  // namespace
}  // namespace radreg
