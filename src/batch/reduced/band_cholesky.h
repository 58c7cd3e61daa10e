// Cholesky factorisation of a symmetric positive-definite band matrix
// (A(i, j) = 0 for |i - j| > p), in O(n p²) instead of O(n³): the normal
// equations of one target trajectory in the spline basis
// (batch/reduced/trajectory_normal_equations.h; n = 3 (N + 2) ~ 600, p = 8).
// Eigen has dense and general sparse Cholesky but no band one; this is the
// textbook column algorithm (Golub & Van Loan, Matrix Computations, 4th ed.,
// Algorithm 4.3.5), checked against Eigen's dense LLT in
// tests/batch/trajectory_fast_path_test.cc (BandMatrix.SolvesAsDenseCholesky).
#ifndef RADREG_BATCH_BAND_CHOLESKY_H_
#define RADREG_BATCH_BAND_CHOLESKY_H_

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Core>

namespace radreg {

class BandMatrix {
 public:
  BandMatrix() = default;
  BandMatrix(int n, int p) : n_(n), p_(p), a_(static_cast<size_t>(n) * (p + 1), 0.0) {}

  int size() const { return n_; }
  int bandwidth() const { return p_; }
  void SetZero() { std::fill(a_.begin(), a_.end(), 0.0); }
  // The lower band: i >= j, i - j <= p. Column j holds rows j .. j + p.
  double& operator()(int i, int j) { return a_[static_cast<size_t>(j) * (p_ + 1) + (i - j)]; }
  double operator()(int i, int j) const { return a_[static_cast<size_t>(j) * (p_ + 1) + (i - j)]; }

  Eigen::MatrixXd Dense() const {
    Eigen::MatrixXd d = Eigen::MatrixXd::Zero(n_, n_);
    for (int j = 0; j < n_; ++j)
      for (int i = j; i <= std::min(n_ - 1, j + p_); ++i) d(i, j) = d(j, i) = (*this)(i, j);
    return d;
  }

  // A = L Lᵀ in place (the band then holds L). False, leaving the band
  // partly overwritten, if a pivot is not positive: A is not (numerically)
  // positive definite.
  bool Factorize() {
    for (int j = 0; j < n_; ++j) {
      const double d = (*this)(j, j);
      if (!(d > 0.0)) return false;
      const double l = std::sqrt(d);
      (*this)(j, j) = l;
      const int last = std::min(n_ - 1, j + p_);
      for (int i = j + 1; i <= last; ++i) (*this)(i, j) /= l;
      for (int k = j + 1; k <= last; ++k) {
        const double lkj = (*this)(k, j);
        for (int i = k; i <= last; ++i) (*this)(i, k) -= (*this)(i, j) * lkj;
      }
    }
    return true;
  }

  // x := A⁻¹ x with the factor of Factorize().
  void Solve(double* x) const {
    ForwardSolve(x);
    BackwardSolve(x);
  }
  // x := L⁻¹ x, then x := L⁻ᵀ x: the two halves of Solve.
  void ForwardSolve(double* x) const {
    for (int j = 0; j < n_; ++j) {
      x[j] /= (*this)(j, j);
      const int last = std::min(n_ - 1, j + p_);
      for (int i = j + 1; i <= last; ++i) x[i] -= (*this)(i, j) * x[j];
    }
  }
  void BackwardSolve(double* x) const {
    for (int j = n_ - 1; j >= 0; --j) {
      const int last = std::min(n_ - 1, j + p_);
      double s = x[j];
      for (int i = j + 1; i <= last; ++i) s -= (*this)(i, j) * x[i];
      x[j] = s / (*this)(j, j);
    }
  }
  // X := L⁻¹ X for every column of X at once (X with n rows, row-major:
  // each step a row operation). Then XᵀA⁻¹X = (L⁻¹X)ᵀ(L⁻¹X).
  template <class RowMajorMatrix>
  void ForwardSolveRows(RowMajorMatrix* x) const {
    for (int j = 0; j < n_; ++j) {
      x->row(j) /= (*this)(j, j);
      const int last = std::min(n_ - 1, j + p_);
      for (int i = j + 1; i <= last; ++i) x->row(i) -= (*this)(i, j) * x->row(j);
    }
  }
  void Solve(Eigen::Ref<Eigen::VectorXd> x) const { Solve(x.data()); }
  void SolveColumns(Eigen::MatrixXd* x) const {
    for (int c = 0; c < x->cols(); ++c) Solve(x->col(c).data());
  }

 private:
  int n_ = 0, p_ = 0;
  std::vector<double> a_;
};

}  // namespace radreg

#endif  // RADREG_BATCH_BAND_CHOLESKY_H_
