// PolishMinimum (batch/problem_blocks.h): Gauss-Newton steps to the minimum
// itself, with the symmetric rank-one correction after a step that
// overshot.
//
// The problem: r = (x - 3/4, y + 2, x²), cost ½|r|². Its minimum: y = -2
// and x - 3/4 + 2 x³ = 0, x = 1/2 exactly (convex: a unique minimum). The
// third residual's own curvature r₃ ∇²r₃ = 2 x² (along x), which
// Gauss-Newton leaves out, is half its JᵀJ = 1 + 4 x² there: each plain
// Gauss-Newton step's error along x is multiplied by -1/4 (an overshoot,
// every step), as ML's profile cost overshoots along its weak direction.
#include <cmath>

#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include "batch/problem_blocks.h"

namespace radreg {
namespace {

struct Curved {
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = p[0] - T(0.75);
    r[1] = p[1] + T(2.0);
    r[2] = p[0] * p[0];
    return true;
  }
};

// The polish stops at a Gauss-Newton predicted decrease below
// kPolishDecrease = 1e-16: a remaining Gauss-Newton step of at most
// √(2·1e-16 / λ_min) with λ_min(JᵀJ) = 1, 1.4e-8, and the minimum within
// 4/3 of that (the step overshoots by a quarter): 2e-8.
TEST(Polish, ReachesTheMinimumWhereGaussNewtonOvershoots) {
  for (const double dx : {1e-3, -2e-4, 3e-2}) {
    for (const double dy : {2e-3, 0.0, -1e-2}) {
      double p[2] = {0.5 + dx, -2.0 + dy};
      ceres::Problem problem;
      problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Curved, 3, 2>(new Curved), nullptr, p);
      const PolishSummary s = PolishMinimum(&problem, 1);
      EXPECT_TRUE(s.converged) << dx << " " << dy << ": last predicted decrease " << s.last_predicted_decrease;
      EXPECT_NEAR(p[0], 0.5, 2e-8) << dx << " " << dy;
      EXPECT_NEAR(p[1], -2.0, 2e-8) << dx << " " << dy;
    }
  }
}

// Without overshoot (a linear problem: Gauss-Newton is exact) the polish
// goes to the minimum, to rounding, in at most two steps (the damping
// kPolishDamping = 1e-8 of the scaled matrix leaves ~1e-8 of the first).
struct Linear {
  template <typename T>
  bool operator()(const T* p, T* r) const {
    r[0] = p[0] - T(1.0);
    r[1] = T(3.0) * (p[1] + T(2.0));
    r[2] = p[0] + p[1];
    return true;
  }
};

TEST(Polish, LinearProblemInOneStep) {
  double p[2] = {0.3, 0.7};
  ceres::Problem problem;
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Linear, 3, 2>(new Linear), nullptr, p);
  const PolishSummary s = PolishMinimum(&problem, 1);
  EXPECT_TRUE(s.converged);
  EXPECT_LE(s.steps, 2);
  // The normal equations [[2, 1], [1, 10]] x = (1, -18): x = (28, -37) / 19.
  EXPECT_NEAR(p[0], 28.0 / 19.0, 1e-12);
  EXPECT_NEAR(p[1], -37.0 / 19.0, 1e-12);
}

}  // namespace
}  // namespace radreg
