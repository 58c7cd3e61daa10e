// The Gauss-Newton information matrix of the biases at the current
// parameter values, with the target position blocks eliminated by their
// Schur complement:
//
//   H = Σ_groups ( Σ J_bᵀJ_b  -  (Σ J_bᵀJ_x) (Σ J_xᵀJ_x)^-1 (Σ J_xᵀJ_b) )
//
// (J_b: a residual's Jacobian in the biases, J_x: in its target block), so
// H⁻¹ is the covariance of the biases with the target positions as nuisance
// parameters. It is accumulated group by group; no Jacobian of all plots
// is ever formed. With a robust loss each block's Jacobian is weighted by
// sqrt(ρ'(s)) at its current squared residual s. Rows and columns: radar
// r's bias b at 7 r + b, internal units, every bias (fixed ones too:
// callers restrict to the free ones).
//
// How, by BatchProblem's path (batch_problem.h):
//  - fast, no loss: the aggregated cost function's own accumulation at the
//    current biases (pairwise: H = JᵀJ; ML: the Schur complement with each
//    target at its optimum for the biases after a solve, at its anchor —
//    where the reference's target blocks are — before one);
//  - fast with a loss: group by group through each residual block's
//    analytic Jacobian, in parallel over fixed chunks of groups reduced in
//    chunk order (deterministic), with reused buffers (no allocation per
//    block) and 3 x 3 / 7 x 7 fixed-size algebra;
//  - reference: the same, serially, with dynamic matrices (radreg before
//    the fast path).
#ifndef RADREG_BATCH_INFORMATION_H_
#define RADREG_BATCH_INFORMATION_H_

#include <Eigen/Core>

#include "batch/batch_problem.h"

namespace radreg {

struct BiasInformation {
  Eigen::MatrixXd data;   // from the data residuals, targets eliminated
  Eigen::MatrixXd prior;  // diag(1/σ²) of the prior residuals
};

BiasInformation ComputeBiasInformation(const BatchProblem& problem);

}  // namespace radreg

#endif  // RADREG_BATCH_INFORMATION_H_
