// The ABCM's model error at the solution (batch/model_error.h).
#include "batch/model_error.h"

#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "batch/calibrate.h"
#include "io/sensors_io.h"
#include "sim/simulator.h"

namespace radreg {
namespace {

struct Chen2012Run {
  Problem problem;
  SimulatedRun run;
  CalibrationData data;
};

Chen2012Run LoadRun(int index) {
  Chen2012Run r{ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json"), {}, {}};
  r.run = Simulate(r.problem, index, SimulationOptions{});
  r.data = PrepareCalibrationData(r.run.plots, r.run.sensors);
  return r;
}

CalibrationResult Solve(const Chen2012Run& r, Formulation f, ModelKind m) {
  BatchOptions o;
  o.formulation = f;
  o.model = m;
  return RunBatch(r.data, r.run.sensors, o, true, PriorMeans(r.data, r.run.sensors));
}

bool Warned(const CalibrationResult& r) {
  for (const std::string& w : r.warnings)
    if (w.find("ABCM model error") != std::string::npos) return true;
  return false;
}

class ModelErrorTest : public ::testing::TestWithParam<Formulation> {};

// Linearised about the estimate, the solution is a fixed point where the
// ABCM's prediction and Jacobian are the exact model's: the exact model's
// Gauss-Newton step from it is zero (to the solver's tolerance, 1e-14
// relative in the cost: far below 1e-6σ), and so is every plot's gap.
TEST_P(ModelErrorTest, AboutTheEstimateTheExactModelDoesNotMove) {
  const Chen2012Run r = LoadRun(3);
  const CalibrationResult a = Solve(r, GetParam(), ModelKind::kAbcm);
  ASSERT_TRUE(a.converged) << a.termination;
  ASSERT_TRUE(a.model_error.has_value());
  const ModelError& e = *a.model_error;
  ASSERT_TRUE(e.shift_computed) << e.shift_note;
  EXPECT_EQ(e.plots, a.plots_used);
  EXPECT_LT(e.max_sigma, 1e-6);
  EXPECT_LT(e.max_shift_sigma, 1e-4);
  EXPECT_FALSE(Warned(a));
}

// About zero (the paper's conversion), the exact model's Gauss-Newton step
// from the ABCM solution lands on the exact model's own solution up to the
// step's second-order remainder: for shifts of O(1σ) in a problem whose
// curvature changes over O(prior σ) (the 2° attitude priors), that
// remainder is a few hundredths of a σ; 0.1σ allowed. A shift above
// 0.5σ is warned about, and only then.
TEST_P(ModelErrorTest, AboutZeroTheShiftIsTheStepToTheExactSolution) {
  for (int index : {0, 1, 2}) {
    const Chen2012Run r = LoadRun(index);
    const CalibrationResult a = Solve(r, GetParam(), ModelKind::kAbcmAboutZero);
    const CalibrationResult exact = Solve(r, GetParam(), ModelKind::kRotation);
    ASSERT_TRUE(a.converged && exact.converged);
    ASSERT_TRUE(a.model_error.has_value());
    const ModelError& e = *a.model_error;
    ASSERT_TRUE(e.shift_computed) << e.shift_note;
    EXPECT_GT(e.max_sigma, 0.0);
    double largest = 0.0;
    for (int i = 0; i < a.space.size(); ++i) {
      ASSERT_TRUE(e.shift_determined[i]);
      const double sd = *a.Std(i);
      const double moved =
          (exact.biases[a.space.radar[i]][a.space.bias[i]] - a.biases[a.space.radar[i]][a.space.bias[i]]) / sd;
      EXPECT_NEAR(e.shift_sigma[i], moved, 0.1) << a.space.names[i] << " run " << index;
      largest = std::max(largest, std::abs(e.shift_sigma[i]));
    }
    EXPECT_DOUBLE_EQ(e.max_shift_sigma, largest);
    EXPECT_EQ(Warned(a), e.max_shift_sigma > kModelErrorWarningSigma) << e.max_shift_sigma;
  }
}

INSTANTIATE_TEST_SUITE_P(Formulations, ModelErrorTest, ::testing::Values(Formulation::kMl, Formulation::kPairwise),
                         [](const auto& info) { return std::string(FormulationName(info.param)); });

// The rotation model has no model error to report.
TEST(ModelError, RotationReportsNone) {
  const Chen2012Run r = LoadRun(0);
  EXPECT_FALSE(Solve(r, Formulation::kMl, ModelKind::kRotation).model_error.has_value());
}

}  // namespace
}  // namespace radreg
