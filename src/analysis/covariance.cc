#include "analysis/covariance.h"

#include <cmath>

#include <Eigen/Eigenvalues>

namespace radreg {

ScaledEigen ScaledEigenDecomposition(const Eigen::MatrixXd& h) {
  const int n = static_cast<int>(h.rows());
  ScaledEigen out;
  out.scale.resize(n);
  // Nothing free (every bias fixed): Eigen's eigensolver is not defined
  // for an empty matrix.
  if (n == 0) {
    out.eigenvalues.resize(0);
    out.eigenvectors.resize(0, 0);
    return out;
  }
  for (int i = 0; i < n; ++i) out.scale[i] = h(i, i) > 0.0 ? 1.0 / std::sqrt(h(i, i)) : 1.0;
  const Eigen::MatrixXd hs = out.scale.asDiagonal() * h * out.scale.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(0.5 * (hs + hs.transpose()));
  // Eigen returns ascending order; reverse.
  out.eigenvalues = eig.eigenvalues().reverse();
  out.eigenvectors = eig.eigenvectors().rowwise().reverse();
  return out;
}

PosteriorCovariance::PosteriorCovariance(const Eigen::MatrixXd& information) {
  const int n = static_cast<int>(information.rows());
  const ScaledEigen e = ScaledEigenDecomposition(information);
  scale_ = e.scale;
  const double lmax = n > 0 ? std::max(e.eigenvalues[0], 0.0) : 0.0;
  Eigen::MatrixXd pinv = Eigen::MatrixXd::Zero(n, n);
  int null = 0;
  for (int k = 0; k < n; ++k) {
    if (lmax > 0.0 && e.eigenvalues[k] > kNullTolerance * lmax) {
      pinv.noalias() += e.eigenvectors.col(k) * e.eigenvectors.col(k).transpose() / e.eigenvalues[k];
    } else {
      ++null;
    }
  }
  null_basis_ = e.eigenvectors.rightCols(null);
  covariance_ = scale_.asDiagonal() * pinv * scale_.asDiagonal();
}

bool PosteriorCovariance::Determined(const Eigen::VectorXd& c) const {
  if (null_basis_.cols() == 0) return true;
  const Eigen::VectorXd cy = scale_.asDiagonal() * c;  // cᵀx = (D c)ᵀ y
  const double norm = cy.norm();
  if (norm == 0.0) return true;
  return (null_basis_.transpose() * cy).norm() / norm < kDeterminacyTolerance;
}

bool PosteriorCovariance::Determined(int i) const {
  return Determined(Eigen::VectorXd::Unit(scale_.size(), i));
}

std::optional<double> PosteriorCovariance::Std(const Eigen::VectorXd& c) const {
  if (!Determined(c)) return std::nullopt;
  return std::sqrt(std::max(0.0, c.dot(covariance_ * c)));
}

std::optional<double> PosteriorCovariance::Std(int i) const {
  return Std(Eigen::VectorXd::Unit(scale_.size(), i));
}

}  // namespace radreg
