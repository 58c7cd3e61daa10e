// The inner Gauss-Newton of the fast paths' variable projection
// (batch/reduced/ml_normal_equations.h: one target position per group;
// batch/reduced/trajectory_normal_equations.h: one trajectory per target): for
// fixed biases, minimise one target's cost over its own parameters x.
//
// Each iteration takes the Gauss-Newton step from the current normal
// equations and its predicted decrease (-gᵀstep, the cost being Σ|e|²);
// it stops when that is below kTargetDecrement. Steps are halved while
// they do not lower the cost, except that a step predicted to gain less
// than kTargetUncheckedDecrement of the cost is below the cost's rounding
// and is taken as Gauss-Newton gives it (it is then ~1e-6 of the target's
// std, where the model is exact to far below that), instead of halvings
// decided by rounding. 1e-14 (a remaining step of ~1e-7 of the target's
// std) because the reduced gradient must be exact to the level the final
// polish (batch/problem_blocks.h) locates the minimum at: with 1e-10 the
// fast and reference paths' solutions were 5e-7 sigma apart.
#ifndef RADREG_BATCH_REDUCED_INNER_GAUSS_NEWTON_H_
#define RADREG_BATCH_REDUCED_INNER_GAUSS_NEWTON_H_

#include <algorithm>

namespace radreg {

inline constexpr double kTargetDecrement = 1e-14;
inline constexpr double kTargetUncheckedDecrement = 1e-12;  // relative to the target's cost
inline constexpr int kMaxTargetIterations = 50;
inline constexpr int kMaxTargetHalvings = 30;

// x, *cost: the start and its cost (updated in place). step(&predicted)
// returns the Gauss-Newton step at the current point and its predicted
// decrease; trial(x1) evaluates x1 into scratch and returns its cost;
// accept() makes the last trial current (its terms and normal equations).
// Returns the steps taken.
template <class Vector, class Step, class Trial, class Accept>
int InnerGaussNewton(int max_iterations, Vector* x, double* cost, Step&& step, Trial&& trial, Accept&& accept) {
  int taken = 0;
  for (int it = 0; it < max_iterations; ++it) {
    double predicted = 0.0;
    Vector dx = step(&predicted);
    if (!(predicted > kTargetDecrement)) break;
    const bool unchecked = predicted < kTargetUncheckedDecrement * std::max(1.0, *cost);
    bool moved = false;
    for (int h = 0; h < kMaxTargetHalvings; ++h, dx *= 0.5) {
      const Vector x1 = *x + dx;
      const double c1 = trial(x1);
      if (unchecked || c1 <= *cost) {
        *x = x1;
        *cost = c1;
        accept();
        moved = true;
        break;
      }
    }
    if (!moved) break;
    ++taken;
  }
  return taken;
}

}  // namespace radreg

#endif  // RADREG_BATCH_REDUCED_INNER_GAUSS_NEWTON_H_
