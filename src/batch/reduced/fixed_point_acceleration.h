// Anderson acceleration (type II, "Anderson mixing") of a fixed-point
// iteration x <- F(x) in a small space: the fused pairwise formulation's
// outer iteration (BatchProblem::SolveFusedPairwise, docs/pairwise.md),
// whose map contracts linearly (about 0.06 per iteration on the paper's
// scenario, so ~10 re-linearisation passes over the pairs from the prior
// mean to 1e-8 σ).
//
// From the last m + 1 iterates x_j and images g_j = F(x_j), residuals
// f_j = g_j - x_j, the next iterate is
//   x⁺ = g_k - ΔG γ,   γ = argmin_γ |f_k - ΔF γ|_M,
// ΔF, ΔG the columns f_{j+1} - f_j, g_{j+1} - g_j, M a metric (the
// information matrix: residuals measured in σ). With one iterate it is the
// plain step x⁺ = g_k. For an affine map it is the secant (multi-secant
// Broyden) method: exact after at most dim + 1 iterations, in practice
// after as many as the map has slowly contracting directions.
//
// Only the iteration changes: any fixed point of F is one of the
// accelerated iteration and the caller's stopping rule (|f_k|_M small) is
// the plain one's, so the result is the same fixed point.
//
// Directions whose ΔF column is (numerically) a combination of the others,
// or zero in the metric, get no weight (rank-revealing QR): near the fixed
// point, where the residuals are rounding, x⁺ stays g_k.
#ifndef RADREG_BATCH_REDUCED_FIXED_POINT_ACCELERATION_H_
#define RADREG_BATCH_REDUCED_FIXED_POINT_ACCELERATION_H_

#include <algorithm>
#include <deque>
#include <utility>

#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>

namespace radreg {

class AndersonAcceleration {
 public:
  explicit AndersonAcceleration(int memory) : memory_(std::max(1, memory)) {}

  // Forgets the history (the next Next() is the plain step).
  void Reset() { history_.clear(); }
  int history() const { return static_cast<int>(history_.size()); }

  // The iterate after x, given g = F(x), with residuals measured in the
  // metric (symmetric positive semi-definite, dim x dim).
  Eigen::VectorXd Next(const Eigen::VectorXd& x, const Eigen::VectorXd& g, const Eigen::MatrixXd& metric) {
    history_.emplace_back(x, g);
    while (static_cast<int>(history_.size()) > memory_ + 1) history_.pop_front();
    const int m = static_cast<int>(history_.size()) - 1;
    if (m == 0) return g;
    // W with WᵀW = M (M = V Λ Vᵀ, W = Λ^½ Vᵀ; negative rounding clipped).
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(metric);
    const Eigen::MatrixXd w =
        eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal() * eig.eigenvectors().transpose();
    const Eigen::Index n = x.size();
    Eigen::MatrixXd df(n, m), dg(n, m);
    for (int j = 0; j < m; ++j) {
      const auto& [x0, g0] = history_[j];
      const auto& [x1, g1] = history_[j + 1];
      df.col(j) = (g1 - x1) - (g0 - x0);
      dg.col(j) = g1 - g0;
    }
    Eigen::MatrixXd a = w * df;
    // Columns scaled to unit length, so that the QR's threshold is relative
    // to each difference's own size.
    Eigen::VectorXd scale(m);
    for (int j = 0; j < m; ++j) {
      const double norm = a.col(j).norm();
      scale[j] = norm > 0.0 ? 1.0 / norm : 0.0;
      a.col(j) *= scale[j];
    }
    Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
    qr.setThreshold(kRankThreshold);
    const Eigen::VectorXd gamma = scale.asDiagonal() * Eigen::VectorXd(qr.solve(Eigen::VectorXd(w * (g - x))));
    if (!gamma.allFinite()) return g;
    return g - dg * gamma;
  }

 private:
  // Relative size below which a (scaled) ΔF direction counts as dependent
  // on the others.
  static constexpr double kRankThreshold = 1e-10;

  const int memory_;
  std::deque<std::pair<Eigen::VectorXd, Eigen::VectorXd>> history_;
};

}  // namespace radreg

#endif  // RADREG_BATCH_REDUCED_FIXED_POINT_ACCELERATION_H_
