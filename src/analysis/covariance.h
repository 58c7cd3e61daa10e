// Posterior covariance of the free biases from their information matrix
// (data + prior, target blocks eliminated), with determinacy decided by
// radreg itself.
//
// Scaling: Jacobi, D = diag(H)^-1/2 (a parameter with zero information
// gets D = 1), H_s = D H D; everything below is unit-free in H_s.
// Null space: eigenvectors of H_s with eigenvalue <= kNullTolerance · λmax
// (for exact null directions the computed eigenvalue is rounding, ~1e-16 λmax).
// Covariance: D H_s⁺ D, the pseudo-inverse on the determined subspace. It is
// the covariance of every linear function cᵀx that is orthogonal to the null
// space; for any other, Std() returns nothing: the data and the prior do not
// determine it and a finite number would be a lie (Ceres' DENSE_SVD
// covariance would give the Moore-Penrose value here).
// A function is taken as determined when the cosine between D c and the null
// space is below kDeterminacyTolerance: moving along a null direction by one
// scaled unit changes it by less than 1e-3 of its scaled norm (second-order
// couplings of the rotation model at large attitude biases stay determined).
#ifndef RADREG_ANALYSIS_COVARIANCE_H_
#define RADREG_ANALYSIS_COVARIANCE_H_

#include <optional>

#include <Eigen/Core>

namespace radreg {

inline constexpr double kNullTolerance = 1e-12;        // on eigenvalues of H_s / λmax
inline constexpr double kDeterminacyTolerance = 1e-3;  // cosine to the null space

struct ScaledEigen {
  Eigen::VectorXd scale;         // D (diagonal), x = D y
  Eigen::VectorXd eigenvalues;   // of H_s, descending
  Eigen::MatrixXd eigenvectors;  // columns, in y (scaled) coordinates
};

// Jacobi-scaled symmetric eigen-decomposition, eigenvalues descending.
ScaledEigen ScaledEigenDecomposition(const Eigen::MatrixXd& information);

class PosteriorCovariance {
 public:
  PosteriorCovariance() = default;
  explicit PosteriorCovariance(const Eigen::MatrixXd& information);

  // Covariance of the free parameters (internal units); rows/columns of
  // undetermined parameters are meaningless: check Determined().
  const Eigen::MatrixXd& matrix() const { return covariance_; }
  int null_dimension() const { return static_cast<int>(null_basis_.cols()); }
  bool Determined(const Eigen::VectorXd& c) const;
  bool Determined(int i) const;
  // Standard deviation of cᵀx, or nothing when cᵀx is not determined.
  std::optional<double> Std(const Eigen::VectorXd& c) const;
  std::optional<double> Std(int i) const;

 private:
  Eigen::MatrixXd covariance_;
  Eigen::VectorXd scale_;
  Eigen::MatrixXd null_basis_;  // scaled coordinates, orthonormal columns
};

}  // namespace radreg

#endif  // RADREG_ANALYSIS_COVARIANCE_H_
