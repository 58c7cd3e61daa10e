// The Gauss-Newton normal equations of a least-squares problem in the bias
// blocks only, and their "compression" into a small Ceres residual, shared
// by the fast path's aggregated cost functions (pairwise_normal_equations.h,
// ml_normal_equations.h).
//
// For residuals r(β) with Jacobian J (m x n, n = 7 N_slots), all that
// Levenberg-Marquardt uses is
//
//   H = JᵀJ,   g = Jᵀr,   s = |r|².
//
// CompressedResidual turns them into an (n + 1)-vector ρ and Jacobian ∂ρ
//
//   ρ = [ F⁺ g ; sqrt(s - |F⁺ g|²) ],   ∂ρ = [ Fᵀ ; 0 ],   F Fᵀ = H,
//
// with F = D⁻¹ V Λ^1/2 from the eigen-decomposition of the Jacobi-scaled
// D H D = V Λ Vᵀ, D = diag(H)^-1/2 (F⁺ g = Λ^-1/2 Vᵀ D g; an eigenvalue
// λ <= n ε λmax (IsNullEigenvalue) drops its row: the symmetric eigensolver's
// error on each eigenvalue is O(ε λmax), so such a λ — an exactly singular
// H's zero, or a direction the data determine to 1e-18 of the best one —
// is rounding, of either sign, and keeping it would add a made-up curvature
// sqrt(λ) and a component Λ^-1/2 vᵀ D g of pure noise; scaled, the
// decomposition's rounding follows the problem's conditioning, not its
// units').
// Then ∂ρᵀ∂ρ = H, ∂ρᵀρ = g (g is in the range of H) and |ρ|² = s, so for every
// step δ, |ρ + ∂ρ δ|² = |r + J δ|²: cost, gradient, Gauss-Newton matrix,
// column norms (Jacobi scaling) and model cost change of each LM iteration
// are those of the full problem, and no m x n Jacobian is ever stored. The
// last entry is clamped at 0 should rounding make s - |F⁺ g|² negative
// (gᵀH⁺g <= s holds exactly). Without Jacobians (the cost of a trial step)
// the residual is (0, ..., 0, sqrt(s)): the same norm, hence the same cost,
// which is all the minimiser uses of it.
//
// A robust loss does not compress (Ceres' cost of a robustified block is
// ρ(s)/2, not a sum of squares): callers fall back to one block per pair
// or plot then.
#ifndef RADREG_BATCH_NORMAL_EQUATIONS_H_
#define RADREG_BATCH_NORMAL_EQUATIONS_H_

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "model/bias.h"

namespace radreg {

struct NormalEquations {
  Eigen::MatrixXd jtj;        // H (n x n); empty when only s was asked for
  Eigen::VectorXd jtr;        // g
  double squared_norm = 0.0;  // s
};

// One chunk's partial sums of H (by 7x7 blocks of slot pairs; only i <= j
// are used), g (by slot) and s, reduced in chunk order by Reduce().
struct NormalEquationSums {
  using Block = Eigen::Matrix<double, kNumBiases, kNumBiases>;
  using Segment = Eigen::Matrix<double, kNumBiases, 1>;

  // slots = 0: s only.
  explicit NormalEquationSums(int slots)
      : slots(slots), h(static_cast<size_t>(slots) * slots, Block::Zero()), g(slots, Segment::Zero()) {}
  Block& H(int i, int j) { return h[static_cast<size_t>(i) * slots + j]; }
  // s += v, compensated (Neumaier): the cost is compared between
  // evaluations to 1e-14 of itself (Ceres' function tolerance), so its
  // rounding must stay well below that however many terms it has.
  void AddCost(double v) {
    const double t = s + v;
    c += std::abs(s) >= std::abs(v) ? (s - t) + v : (v - t) + s;
    s = t;
  }
  double cost() const { return s + c; }

  int slots;
  std::vector<Block> h;
  std::vector<Segment> g;
  double s = 0.0, c = 0.0;
};

// The sum of the chunks, in order; H symmetric (upper blocks mirrored).
NormalEquations Reduce(const std::vector<NormalEquationSums>& chunks, int slots, bool jacobians);

// The relative cut of the compression: an eigenvalue of the n x n scaled
// D H D at or below n ε λmax (ε = DBL_EPSILON; the rank rule of LAPACK's and
// NumPy's matrix_rank) is a null direction. Every eigenvalue is null when
// λmax <= 0.
inline bool IsNullEigenvalue(double lambda, double lambda_max, int n) {
  return !(lambda_max > 0.0) || !(lambda > n * std::numeric_limits<double>::epsilon() * lambda_max);
}

// Writes ρ (n + 1) and, where jacobians[slot] is non-null, ∂ρ/∂β_slot
// ((n + 1) x 7, row-major) for the normal equations of `slots` bias blocks.
// False if the eigen-decomposition fails.
bool CompressedResidual(const NormalEquations& ne, int slots, double* residuals, double** jacobians);
// The same for parameter blocks of any sizes, in order (their sum is H's
// size): jacobians[s] is (n + 1) x block_sizes[s], row-major.
bool CompressedResidual(const NormalEquations& ne, const std::vector<int>& block_sizes, double* residuals,
                        double** jacobians);

// ρ = (0, ..., 0, sqrt(s)) for an evaluation without Jacobians.
void CostOnlyResidual(double squared_norm, int slots, double* residuals);
// ρ = (0, ..., 0, sqrt(s)) of n + 1 entries.
void CostOnlyResidualOfSize(double squared_norm, int n, double* residuals);

// An aggregated cost function's Evaluate: accumulate(with_jacobians) gives
// the normal equations (H and g only when asked), written as ρ and ∂ρ, or
// as the cost-only residual when Ceres wants no Jacobian. False if the
// cost is not finite or the decomposition fails.
template <class Accumulate>
bool EvaluateFromNormalEquations(const std::vector<int32_t>& block_sizes, double* residuals, double** jacobians,
                                 Accumulate&& accumulate) {
  bool with_jacobians = false;
  int n = 0;
  for (size_t b = 0; b < block_sizes.size(); ++b) {
    n += block_sizes[b];
    if (jacobians != nullptr) with_jacobians |= jacobians[b] != nullptr;
  }
  const NormalEquations ne = accumulate(with_jacobians);
  if (!std::isfinite(ne.squared_norm)) return false;
  if (!with_jacobians) {
    CostOnlyResidualOfSize(ne.squared_norm, n, residuals);
    return true;
  }
  return CompressedResidual(ne, std::vector<int>(block_sizes.begin(), block_sizes.end()), residuals, jacobians);
}

}  // namespace radreg

#endif  // RADREG_BATCH_NORMAL_EQUATIONS_H_
