// The square-root unscented Kalman filter of van der Merwe & Wan (2001),
// "The square-root unscented Kalman filter for state and parameter-
// estimation", ICASSP 2001, doi 10.1109/ICASSP.2001.940586, in its
// parameter-estimation form (the paper's eq. 11: the state is a vector of
// constant biases), and the plain UKF with the same sigma points, which the
// tests use as its reference.
//
// Generic over the state size n (dynamic Eigen vectors); nothing here knows
// about radars.
//
// Square root. S is LOWER triangular with a positive diagonal and
// P = S Sᵀ (so S is Eigen's LLT().matrixL() of P; van der Merwe & Wan write
// the upper factor, Sᵀ here). It is never re-factorised from P:
//   - the predicted measurement factor S_z is Rᵀ, R from a Householder QR
//     of Aᵀ, A = [√Wc_i (Z_i − z̄), i = 1..2L] (with the columns of √R
//     appended for additive noise), so that S_z S_zᵀ = A Aᵀ, followed by a
//     rank-one update (or, when Wc_0 < 0, a downdate) with √|Wc_0| (Z_0 − z̄);
//   - the state factor after a measurement is S downdated by each column of
//     U = K S_z (P ← P − K P_zz Kᵀ), by CholeskyRankOne below;
//   - a prediction with process noise Q = S_q S_qᵀ is Rᵀ from a QR of
//     [S, S_q]ᵀ.
// CholeskyRankOne is Eigen 3.4's rank-one modification of a Cholesky
// factor (internal::llt_inplace<double, Lower>::rankUpdate, the function
// behind LLT::rankUpdate, called on the factor itself because an LLT
// object's factor cannot be set from outside) with radreg's error.
//
// Measurement noise entering the measurement function non-additively (the
// registration's noise w enters h(β, w), eq. 10) is handled by augmenting
// the state with it: the sigma points are drawn in [x; w] with the factor
// blockdiag(S, S_w), L = n + q, and h receives both parts. Additive noise
// (z = h(x) + v) may be given as well and enters the QR as √R columns.
//
// Sigma points (the scaled unscented transform, Julier 2002, as in van der
// Merwe & Wan), for an augmented dimension L:
//   λ = α² (L + κ) − L,   γ = √(L + λ) = α √(L + κ),
//   χ_0 = x̄,  χ_i = x̄ + γ S_a e_i,  χ_{L+i} = x̄ − γ S_a e_i   (i = 1..L),
//   Wm_0 = λ / (L + λ),  Wc_0 = Wm_0 + 1 − α² + β,
//   Wm_i = Wc_i = 1 / (2 (L + λ)).
// Defaults: α = 1, β = 2, κ = 3 − L. L + κ = 3 is Julier & Uhlmann's rule
// (the points lie at ±√3 σ along each axis of S_a, which matches the
// fourth moment of a Gaussian whatever L is), the setting van der Merwe
// & Wan use for parameter estimation; the points stay local however many
// biases and noise components there are.
// β = 2 is optimal for a Gaussian prior. α = 1 adds no further scaling: a
// small α (the 1e-3 often quoted) would put the points ~1e-3 σ from the
// mean and give weights of order 1/α², which cost digits in the downdate
// for nothing here. With the defaults Wm_0 = (3 − L)/3, negative for
// L > 3, and Wc_0 = (9 − L)/3, negative for L > 9 (L = 20 for two radars:
// Wc_0 = −11/3), so the Wc_0 term is a downdate. The mean is formed as
// z̄ = Z_0 + Σ_{i≥1} Wm_i (Z_i − Z_0) (the weights sum to 1), which avoids
// the cancellation of a large negative Wm_0 against the rest.
#ifndef RADREG_FILTERS_SRUKF_H_
#define RADREG_FILTERS_SRUKF_H_

#include <functional>
#include <optional>

#include <Eigen/Core>

#include "filters/filter_divergence.h"

namespace radreg {

// (α, β, κ) of the scaled unscented transform; see the file comment.
struct SigmaPointParameters {
  double alpha = 1.0;
  double beta = 2.0;
  std::optional<double> kappa;  // empty: 3 − L (parameter estimation)

  // Throws std::invalid_argument unless α > 0 and L + κ > 0.
  void Check(int augmented_dimension) const;
};

struct UnscentedWeights {
  int dimension = 0;  // L
  double lambda = 0.0;
  double gamma = 0.0;  // √(L + λ)
  double mean0 = 0.0, covariance0 = 0.0, others = 0.0;  // Wm_0, Wc_0, Wm_i = Wc_i
};

UnscentedWeights ComputeUnscentedWeights(int augmented_dimension, const SigmaPointParameters& p);

// In place, for lower-triangular L with a positive diagonal (P = L Lᵀ):
// L ← the Cholesky factor of L Lᵀ + weight · v vᵀ. A negative weight is a
// downdate; it throws FilterDivergence when the result would not be
// positive definite (a diagonal element would become ≤ 0 or not finite).
// Only the lower triangle of L is read or written. O(n²).
void CholeskyRankOne(Eigen::MatrixXd* lower, Eigen::VectorXd v, double weight);

// The lower-triangular factor G (positive diagonal) with G Gᵀ = A Aᵀ, from
// a Householder QR of Aᵀ (A: n × k, k ≥ n, full row rank). Throws
// FilterDivergence if a diagonal element is 0 (A rank deficient).
Eigen::MatrixXd LowerFactorOfProduct(const Eigen::MatrixXd& a);

// The measurement function h(x, w) -> z: x the state (n), w the noise
// sample (q, empty when there is no augmented noise), z (m) to fill.
using MeasurementFunction =
    std::function<void(const Eigen::VectorXd& x, const Eigen::VectorXd& w, Eigen::VectorXd* z)>;

// The noise of one measurement: noise_sqrt (q × q, lower, w ~ N(0, S_w S_wᵀ))
// enters through h (augmented); additive_sqrt (m × m, lower, or empty)
// is added to h's output. At least one of them must be non-empty.
struct MeasurementNoise {
  Eigen::MatrixXd noise_sqrt;
  Eigen::MatrixXd additive_sqrt;
};

class SquareRootUkf {
 public:
  // x0: initial estimate (n); s0: lower-triangular factor of P(0), positive
  // diagonal (e.g. diag of the prior std).
  SquareRootUkf(Eigen::VectorXd x0, Eigen::MatrixXd s0, SigmaPointParameters parameters = {});
  // From P(0) (factorised once, here).
  static SquareRootUkf FromCovariance(Eigen::VectorXd x0, const Eigen::MatrixXd& p0,
                                      SigmaPointParameters parameters = {});

  // Time update of a constant state (eq. 11): x unchanged; with process
  // noise Q = S_q S_qᵀ (lower, n × n), S ← factor of S Sᵀ + Q by QR. An
  // empty S_q is the paper's zero process noise (no-op).
  void Predict(const Eigen::MatrixXd& process_sqrt);

  // Measurement update with z (m). Throws FilterDivergence if a downdate
  // fails; the filter is then left unchanged.
  void Update(const Eigen::VectorXd& z, const MeasurementFunction& h, const MeasurementNoise& noise);

  const Eigen::VectorXd& state() const { return x_; }
  const Eigen::MatrixXd& sqrt_covariance() const { return s_; }  // lower
  Eigen::MatrixXd covariance() const { return s_ * s_.transpose(); }
  const SigmaPointParameters& parameters() const { return parameters_; }
  // z̄ and S_z of the last update (m, lower m × m), for diagnostics.
  const Eigen::VectorXd& last_predicted_measurement() const { return z_pred_; }
  const Eigen::MatrixXd& last_innovation_sqrt() const { return s_z_; }

 private:
  Eigen::VectorXd x_;
  Eigen::MatrixXd s_;
  SigmaPointParameters parameters_;
  Eigen::VectorXd z_pred_;
  Eigen::MatrixXd s_z_;
};

// The textbook UKF with a full covariance and the same sigma points and
// weights (S = LLT(P).matrixL() at every step), for testing SquareRootUkf.
class UnscentedKf {
 public:
  UnscentedKf(Eigen::VectorXd x0, Eigen::MatrixXd p0, SigmaPointParameters parameters = {});
  void Predict(const Eigen::MatrixXd& process_sqrt);  // P += S_q S_qᵀ
  // P_zz = Σ Wc_i (Z_i − z̄)(Z_i − z̄)ᵀ + R, K = P_xz P_zz⁻¹, x += K (z − z̄),
  // P −= K P_zz Kᵀ (then symmetrised). Throws FilterDivergence if P or P_zz
  // is not positive definite.
  void Update(const Eigen::VectorXd& z, const MeasurementFunction& h, const MeasurementNoise& noise);
  const Eigen::VectorXd& state() const { return x_; }
  const Eigen::MatrixXd& covariance() const { return p_; }

 private:
  Eigen::VectorXd x_;
  Eigen::MatrixXd p_;
  SigmaPointParameters parameters_;
};

}  // namespace radreg

#endif  // RADREG_FILTERS_SRUKF_H_
