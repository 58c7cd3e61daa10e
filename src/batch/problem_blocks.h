// What the batch problems (batch/batch_problem.h, the per-instant ML and
// pairwise; batch/trajectory_problem.h, the trajectory ML) do alike with
// their ceres::Problem: the solver options, a radar's bias prior and held
// biases, and the evaluation of one residual block's Jacobians for the
// information matrix.
#ifndef RADREG_BATCH_PROBLEM_BLOCKS_H_
#define RADREG_BATCH_PROBLEM_BLOCKS_H_

#include <array>
#include <optional>
#include <vector>

#include <ceres/ceres.h>
#include <Eigen/Core>

#include "data/sensors.h"
#include "model/bias.h"

namespace radreg {

struct BatchOptions;

// The solver options both problems share: Levenberg-Marquardt with
// BatchOptions' iteration limit, threads and (function, gradient,
// parameter) tolerance, silent; the linear solver is each problem's own.
ceres::Solver::Options BaseSolverOptions(const BatchOptions& options);

using RowMajorMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Adds to `problem` the Gaussian prior of a radar's seven biases (a
// ceres::NormalPrior S^-1/2 (x - μ) on the biases that have a prior std and
// are not held; none if no bias has one) and holds the biases `held` marks
// (SubsetManifold, or the whole block constant). `bias` is its parameter
// block of kNumBiases doubles, already in the problem. Returns the prior's
// residual block, if any.
std::optional<ceres::ResidualBlockId> AddBiasPriorAndHold(ceres::Problem* problem, const RadarSensor& sensor,
                                                          const std::array<bool, kNumBiases>& held, double* bias);

// Evaluates one residual block at the current parameter values: its
// parameter blocks into `blocks` and one row-major Jacobian per block into
// `jacobians`. Returns the squared norm of its residuals. CHECKs that the
// cost function evaluates (it always does at values the solver accepted).
double EvaluateResidualBlock(const ceres::Problem& problem, ceres::ResidualBlockId id, std::vector<double*>* blocks,
                             std::vector<RowMajorMatrix>* jacobians);

// Gauss-Newton steps from where Levenberg-Marquardt stopped, to locate the
// minimum to rounding rather than to where the cost stops telling points
// apart (see the .cc); after a step that overshot, corrected by the
// symmetric rank-one secant update from the gradients at its two ends. Every parameter block that is not constant moves
// (through its manifold). Steps stop when the Gauss-Newton model's
// predicted decrease, in the whitened residuals' units (a step of d
// standard deviations along a determined direction predicts d^2/2), falls
// below kPolishDecrease, after kMaxPolishSteps, or when a step raised the
// cost beyond rounding (undone).
struct PolishSummary {
  int steps = 0;                         // steps taken (kept)
  double last_predicted_decrease = 0.0;  // of the last step computed
  bool converged = false;                // the last predicted decrease < kPolishDecrease
};
inline constexpr double kPolishDecrease = 1e-16;  // a remaining step of ~1.4e-8 sigma
inline constexpr int kMaxPolishSteps = 6;
PolishSummary PolishMinimum(ceres::Problem* problem, int threads);

}  // namespace radreg

#endif  // RADREG_BATCH_PROBLEM_BLOCKS_H_
