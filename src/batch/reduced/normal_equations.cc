#include "batch/reduced/normal_equations.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace radreg {

NormalEquations Reduce(const std::vector<NormalEquationSums>& chunks, int slots, bool jacobians) {
  NormalEquations ne;
  NormalEquationSums total(0);
  for (const NormalEquationSums& c : chunks) {
    total.AddCost(c.s);
    total.AddCost(c.c);
  }
  ne.squared_norm = total.cost();
  if (!jacobians) return ne;
  const int n = kNumBiases * slots;
  ne.jtj = Eigen::MatrixXd::Zero(n, n);
  ne.jtr = Eigen::VectorXd::Zero(n);
  for (const NormalEquationSums& c : chunks) {
    for (int i = 0; i < slots; ++i) {
      ne.jtr.segment<kNumBiases>(kNumBiases * i) += c.g[i];
      for (int j = i; j < slots; ++j)
        ne.jtj.block<kNumBiases, kNumBiases>(kNumBiases * i, kNumBiases * j) +=
            c.h[static_cast<size_t>(i) * slots + j];
    }
  }
  // Diagonal blocks are accumulated in full; mirror the upper triangle.
  ne.jtj.triangularView<Eigen::StrictlyLower>() = ne.jtj.transpose();
  return ne;
}

bool CompressedResidual(const NormalEquations& ne, int slots, double* residuals, double** jacobians) {
  return CompressedResidual(ne, std::vector<int>(slots, kNumBiases), residuals, jacobians);
}

bool CompressedResidual(const NormalEquations& ne, const std::vector<int>& block_sizes, double* residuals,
                        double** jacobians) {
  const int n = static_cast<int>(ne.jtr.size());
  // Decomposed Jacobi-scaled, H = D⁻¹ (V Λ Vᵀ) D⁻¹ with D = diag(H)^-1/2,
  // F = D⁻¹ V Λ^1/2: the rounding of the decomposition is then relative to
  // the scaled matrix, whose condition number is that of the problem, not of
  // its units (metres next to radians: 1e11 unscaled, 1e4 scaled on chen2012).
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d[i] = ne.jtj(i, i) > 0.0 ? 1.0 / std::sqrt(ne.jtj(i, i)) : 1.0;
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(d.asDiagonal() * ne.jtj * d.asDiagonal());
  if (eig.info() != Eigen::Success) return false;
  const Eigen::VectorXd scaled_g = d.cwiseProduct(ne.jtr);
  Eigen::VectorXd top = Eigen::VectorXd::Zero(n);
  Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(n, n);  // Fᵀ = Λ^1/2 Vᵀ D⁻¹
  const double lambda_max = n > 0 ? eig.eigenvalues()[n - 1] : 0.0;  // ascending
  for (int i = 0; i < n; ++i) {
    const double lambda = eig.eigenvalues()[i];
    if (IsNullEigenvalue(lambda, lambda_max, n)) continue;
    const double root = std::sqrt(lambda);
    top[i] = eig.eigenvectors().col(i).dot(scaled_g) / root;
    rows.row(i) = root * eig.eigenvectors().col(i).transpose() * d.cwiseInverse().asDiagonal();
  }
  Eigen::Map<Eigen::VectorXd>(residuals, n) = top;
  residuals[n] = std::sqrt(std::max(ne.squared_norm - top.squaredNorm(), 0.0));
  if (jacobians == nullptr) return true;
  int column = 0;
  for (size_t s = 0; s < block_sizes.size(); column += block_sizes[s], ++s) {
    if (jacobians[s] == nullptr) continue;
    const int size = block_sizes[s];
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> j(jacobians[s], n + 1, size);
    j.topRows(n) = rows.middleCols(column, size);
    j.row(n).setZero();
  }
  return true;
}

void CostOnlyResidual(double squared_norm, int slots, double* residuals) {
  CostOnlyResidualOfSize(squared_norm, kNumBiases * slots, residuals);
}

void CostOnlyResidualOfSize(double squared_norm, int n, double* residuals) {
  std::fill(residuals, residuals + n, 0.0);
  residuals[n] = std::sqrt(squared_norm);
}

}  // namespace radreg
