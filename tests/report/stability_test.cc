// Bias stability (report/stability.h, SPEC §5.4): the windows of a log,
// the χ² test of "constant over the sortie", its size on constant biases
// and its power on a step (SPEC §5.3 bias_change).
#include "report/stability.h"

#include <cmath>
#include <iostream>
#include <map>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "batch/calibrate.h"
#include "data/plot_geometry.h"
#include "io/validation.h"
#include "util/input_error.h"
#include "io/sensors_io.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using ::radreg::testing::ReadBytes;
using ::radreg::testing::SourcePath;

// The whole-log solve as calibrate does it (ML, rotation model, prior mean start).
CalibrationResult Solve(const PlotLog& log, const Sensors& sensors) {
  const CalibrationData data = PrepareCalibrationData(log, sensors);
  BatchOptions o;
  o.formulation = Formulation::kMl;
  o.threads = 1;
  o.log_per_solve = false;
  return RunBatch(data, sensors, o, true, PriorMeans(data, sensors));
}

Stability Analyse(const SimulatedRun& run, double window_s) {
  return AnalyseStability(run.plots, window_s, [&](const PlotLog& w) { return Solve(w, run.sensors); });
}

const StabilityTest* FindTest(const Stability& s, const std::string& name) {
  for (const StabilityTest& t : s.tests)
    if (t.name == name) return &t;
  return nullptr;
}

TEST(Stability, WindowsCutTheLogAtT0PlusKW) {
  const Problem p = ReadProblem(SourcePath("problems/chen2012.json"));
  const SimulatedRun run = Simulate(p, 0, SimulationOptions{});
  // chen2012: 200 scans every 5 s from 0: [0, 400), [400, 800), [800, 1200).
  const Stability s = Analyse(run, 400.0);
  ASSERT_EQ(s.windows.size(), 3u);
  long plots = 0;
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(s.windows[k].start_s, 400.0 * k);
    EXPECT_DOUBLE_EQ(s.windows[k].end_s, 400.0 * (k + 1));
    EXPECT_TRUE(s.windows[k].solved) << s.windows[k].note;
    plots += s.windows[k].plots;
  }
  EXPECT_EQ(plots, static_cast<long>(run.plots.plots.size()));
  EXPECT_EQ(s.windows[0].plots, 80 * 2);   // scans 0..79, two radars
  EXPECT_EQ(s.windows[2].plots, 40 * 2);   // scans 160..199
  // Tested: what the data determine (range offset, gain, elevation, the
  // derived quantities), never what only the prior holds (azimuth, yaw alone).
  EXPECT_NE(FindTest(s, "R1.azimuth_minus_yaw_deg"), nullptr);
  EXPECT_NE(FindTest(s, "R2.elevation_deg"), nullptr);
  EXPECT_EQ(FindTest(s, "R1.azimuth_deg"), nullptr);
  EXPECT_EQ(FindTest(s, "R1.yaw_deg"), nullptr);
  for (const StabilityTest& t : s.tests) EXPECT_EQ(t.dof, 2) << t.name;

  // The gross range at a given r̄ (the whole sortie's), the same quantity in
  // every window: Δr + kr·r̄ of that window's estimates.
  const Stability at = AnalyseStability(
      run.plots, 400.0, [&](const PlotLog& w) { return Solve(w, run.sensors); }, {{"R1", 90000.0}});
  for (const StabilityWindow& w : at.windows) {
    std::map<std::string, double> v;
    for (const ReportedQuantity& q : w.quantities) v[q.name] = q.value;
    EXPECT_NEAR(v.at("R1.gross_range_m"), v.at("R1.range_m") + v.at("R1.range_gain") * 90000.0, 1e-9);
  }
}

// The χ² about the inverse-variance mean, by hand.
TEST(Stability, ChiSquareAboutTheInverseVarianceMean) {
  std::vector<StabilityWindow> w(3);
  const double x[3] = {1.0, 2.0, 4.0}, s[3] = {1.0, 2.0, 0.5};
  for (int k = 0; k < 3; ++k) {
    w[k].solved = true;
    ReportedQuantity q;
    q.name = "R1.range_m";
    q.value = x[k];
    q.std = s[k];
    q.determined_by = k == 1 ? "data+prior" : "data";
    w[k].quantities.push_back(q);
  }
  const auto tests = StabilityTests(w);
  ASSERT_EQ(tests.size(), 1u);
  const double mean = (1.0 / 1 + 2.0 / 4 + 4.0 / 0.25) / (1.0 + 0.25 + 4.0);
  const double chi2 = std::pow(1 - mean, 2) + std::pow(2 - mean, 2) / 4 + std::pow(4 - mean, 2) / 0.25;
  EXPECT_NEAR(tests[0].mean, mean, 1e-12);
  EXPECT_NEAR(tests[0].chi2, chi2, 1e-12);
  EXPECT_EQ(tests[0].dof, 2);
  EXPECT_NEAR(tests[0].p_value, std::exp(-chi2 / 2), 1e-12);  // χ²(2): survival e^{-x/2}
  // A window whose estimate the prior alone holds does not count.
  w[2].quantities[0].determined_by = "prior";
  const auto two = StabilityTests(w);
  ASSERT_EQ(two.size(), 1u);
  EXPECT_EQ(two[0].dof, 1);
  w[1].solved = false;
  EXPECT_TRUE(StabilityTests(w).empty());
}

TEST(Stability, BadWindowsAreRefused) {
  const Problem p = ReadProblem(SourcePath("problems/chen2012.json"));
  const SimulatedRun run = Simulate(p, 0, SimulationOptions{});
  EXPECT_THROW(Analyse(run, 0.0), InputError);
  EXPECT_THROW(Analyse(run, -5.0), InputError);
  EXPECT_THROW(Analyse(run, NAN), InputError);
  try {
    Analyse(run, 0.5);  // 995 s of plots in 1991 windows
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("windows (at most 1000)"), std::string::npos) << e.what();
  }
}

// A window that cannot be solved is noted and counted, not dropped.
TEST(Stability, AWindowThatCannotBeSolvedIsNoted) {
  const Problem p = ReadProblem(SourcePath("problems/chen2012.json"));
  SimulatedRun run = Simulate(p, 0, SimulationOptions{});
  // Drop R2's plots after 500 s: the second window has one radar only,
  // so no simultaneous group (the per-instant formulation refuses it).
  std::vector<Plot> kept;
  for (const Plot& q : run.plots.plots)
    if (!(q.radar == 1 && q.time_s >= 500.0)) kept.push_back(q);
  run.plots.plots = kept;
  const Stability s = AnalyseStability(run.plots, 500.0, [&](const PlotLog& w) {
    ValidationOptions checks;
    checks.allow_radars_without_plots = true;
    checks.require_simultaneous = true;
    ValidatePlotLog(w, run.sensors, checks);
    return Solve(w, run.sensors);
  });
  ASSERT_EQ(s.windows.size(), 2u);
  EXPECT_TRUE(s.windows[0].solved);
  EXPECT_FALSE(s.windows[1].solved);
  EXPECT_FALSE(s.windows[1].note.empty());
  ASSERT_FALSE(s.warnings.empty());
  EXPECT_NE(s.warnings[0].find("1 of 2 windows"), std::string::npos) << s.warnings[0];
}

// chen2012 with R1's azimuth offset stepping from 2° to 4° half-way (at
// 500 s): over two windows of 500 s the azimuth − yaw of R1 is rejected as
// constant (p < 0.01): its window stds are ~0.14° and ~0.33° (the geometry
// of the second half is poorer), so the step is ~5.6σ of their difference
// and a miss (|z| < 2.58) has probability ~3e-4 per run.
TEST(Stability, AStepHalfWayIsRejected) {
  auto j = nlohmann::json::parse(ReadBytes(SourcePath("problems/chen2012.json")));
  j["radars"][0]["bias_change"] = {{"at_s", 500}, {"bias", {{"azimuth_deg", 4}}}};
  const Problem p = ProblemFromJson(j, "step.json");
  ASSERT_TRUE(p.radars[0].bias_change);
  for (int run = 0; run < 5; ++run) {
    const SimulatedRun sim = Simulate(p, run, SimulationOptions{});
    ASSERT_EQ(sim.truth.bias_changes.size(), 2u);
    const Stability s = Analyse(sim, 500.0);
    const StabilityTest* t = FindTest(s, "R1.azimuth_minus_yaw_deg");
    ASSERT_NE(t, nullptr);
    EXPECT_LT(t->p_value, kStabilityRejectP) << "run " << run << " chi2 " << t->chi2;
    bool warned = false;
    for (const std::string& w : s.warnings) warned = warned || w.find("R1.azimuth_minus_yaw_deg is not constant") == 0;
    EXPECT_TRUE(warned) << "run " << run;
  }
}

// The test's size: on constant biases (chen2012 as shipped) each quantity
// is rejected at p < 0.01 in at most 3 of 100 runs (Binomial(100, 0.01):
// P(> 3) = 1.8 %), and over all the quantities' tests together the
// rejection rate is within the binomial's 99.9 % bound.
TEST(Stability, AConstantBiasIsRarelyRejected) {
  const Problem p = ReadProblem(SourcePath("problems/chen2012.json"));
  std::map<std::string, int> rejected, tested;
  int total = 0, total_rejected = 0;
  for (int run = 0; run < 100; ++run) {
    const SimulatedRun sim = Simulate(p, run, SimulationOptions{});
    const Stability s = Analyse(sim, 500.0);
    for (const StabilityTest& t : s.tests) {
      ++tested[t.name];
      ++total;
      if (t.p_value < kStabilityRejectP) ++rejected[t.name], ++total_rejected;
    }
  }
  std::cout << "constant biases, 100 runs: " << total_rejected << " of " << total << " tests rejected at p < 0.01";
  for (const auto& [name, k] : rejected) std::cout << "; " << name << " " << k;
  std::cout << "\n";
  for (const char* name : {"R1.azimuth_minus_yaw_deg", "R2.azimuth_minus_yaw_deg"}) {
    EXPECT_EQ(tested[name], 100) << name;
    EXPECT_LE(rejected[name], 3) << name;
  }
  // Binomial(n, 0.01), 99.9 % upper bound by its normal approximation.
  const double n = total, bound = 0.01 * n + 3.1 * std::sqrt(n * 0.01 * 0.99) + 1;
  EXPECT_LE(total_rejected, bound) << total_rejected << " of " << total;
}

}  // namespace
}  // namespace radreg
