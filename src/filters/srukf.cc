#include "filters/srukf.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include <Eigen/Cholesky>
#include <Eigen/QR>

namespace radreg {

void SigmaPointParameters::Check(int augmented_dimension) const {
  const double k = kappa ? *kappa : 3.0 - augmented_dimension;
  if (!(alpha > 0.0) || !std::isfinite(alpha))
    throw std::invalid_argument("sigma points: alpha must be > 0, got " + std::to_string(alpha));
  if (!std::isfinite(beta)) throw std::invalid_argument("sigma points: beta must be finite");
  if (!(augmented_dimension + k > 0.0) || !std::isfinite(k)) {
    throw std::invalid_argument("sigma points: L + kappa must be > 0 (L = " +
                                std::to_string(augmented_dimension) +
                                ", kappa = " + std::to_string(k) + ")");
  }
}

UnscentedWeights ComputeUnscentedWeights(int augmented_dimension, const SigmaPointParameters& p) {
  p.Check(augmented_dimension);
  const double l = augmented_dimension;
  const double kappa = p.kappa ? *p.kappa : 3.0 - l;
  UnscentedWeights w;
  w.dimension = augmented_dimension;
  w.lambda = p.alpha * p.alpha * (l + kappa) - l;
  w.gamma = std::sqrt(l + w.lambda);
  w.mean0 = w.lambda / (l + w.lambda);
  w.covariance0 = w.mean0 + 1.0 - p.alpha * p.alpha + p.beta;
  w.others = 1.0 / (2.0 * (l + w.lambda));
  return w;
}

void CholeskyRankOne(Eigen::MatrixXd* lower, Eigen::VectorXd v, double weight) {
  Eigen::MatrixXd& l = *lower;
  if (weight == 0.0) return;
  // Eigen's own rank-one modification of a lower factor in place (the one
  // behind LLT::rankUpdate; Givens rotations for an update, the
  // Gill-Golub-Murray-Saunders recurrence for a downdate). It returns the
  // failing pivot when a downdate's pivot would be <= 0; a NaN or infinite
  // pivot is caught by the check after it.
  const Eigen::Index failed = Eigen::internal::llt_inplace<double, Eigen::Lower>::rankUpdate(l, v, weight);
  Eigen::Index bad = failed;
  for (Eigen::Index k = 0; bad < 0 && k < l.rows(); ++k)
    if (!(l(k, k) > 0.0) || !std::isfinite(l(k, k))) bad = k;
  if (bad >= 0) {
    throw FilterDivergence(std::string("Cholesky rank-one ") + (weight > 0 ? "update" : "downdate") +
                           ": the result is not positive definite (pivot " + std::to_string(bad) + ")");
  }
}

Eigen::MatrixXd LowerFactorOfProduct(const Eigen::MatrixXd& a) {
  const int n = static_cast<int>(a.rows());
  if (a.cols() < a.rows()) {
    throw FilterDivergence("square root by QR: " + std::to_string(a.cols()) + " columns for a " +
                           std::to_string(n) + "-square factor (rank deficient)");
  }
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(a.transpose());
  Eigen::MatrixXd g = Eigen::MatrixXd::Zero(n, n);
  g.triangularView<Eigen::Lower>() =
      qr.matrixQR().topRows(n).triangularView<Eigen::Upper>().toDenseMatrix().transpose();
  for (int i = 0; i < n; ++i) {
    if (g(i, i) < 0.0) g.col(i) = -g.col(i);  // R's row sign is arbitrary; G Gᵀ is not changed
    if (!(g(i, i) > 0.0) || !std::isfinite(g(i, i)))
      throw FilterDivergence("square root by QR: rank deficient (diagonal " + std::to_string(i) + ")");
  }
  return g;
}

namespace {

// The sigma points of [x; w] with factor blockdiag(S, S_w) pushed through h.
struct SigmaEvaluation {
  UnscentedWeights weights;
  Eigen::MatrixXd state_deviation;  // n × (2L + 1): χ_i^x − x (column 0 is zero)
  Eigen::MatrixXd z;                // m × (2L + 1)
  Eigen::VectorXd z_mean;           // m
};

SigmaEvaluation EvaluateSigmaPoints(const Eigen::VectorXd& x, const Eigen::MatrixXd& s,
                                    const MeasurementFunction& h, const MeasurementNoise& noise,
                                    int m, const SigmaPointParameters& parameters) {
  const int n = static_cast<int>(x.size());
  const int q = static_cast<int>(noise.noise_sqrt.rows());
  const int l = n + q;
  SigmaEvaluation e;
  e.weights = ComputeUnscentedWeights(l, parameters);
  const double gamma = e.weights.gamma;
  e.state_deviation = Eigen::MatrixXd::Zero(n, 2 * l + 1);
  e.z.resize(m, 2 * l + 1);
  Eigen::VectorXd xi(n), wi = Eigen::VectorXd::Zero(q), zi(m);
  auto eval = [&](int column) {
    zi.setZero();
    h(xi, wi, &zi);
    if (zi.size() != m) throw std::logic_error("measurement function changed the measurement size");
    e.z.col(column) = zi;
  };
  xi = x;
  eval(0);
  for (int i = 0; i < l; ++i) {
    for (const int sign : {+1, -1}) {
      const int column = sign > 0 ? 1 + i : 1 + l + i;
      if (i < n) {
        const Eigen::VectorXd d = sign * gamma * s.col(i);
        e.state_deviation.col(column) = d;
        xi = x + d;
        wi.setZero();
      } else {
        xi = x;
        wi = sign * gamma * noise.noise_sqrt.col(i - n);
      }
      eval(column);
    }
  }
  // z̄ = Z_0 + Σ_{i≥1} W_i (Z_i − Z_0): the weights sum to one.
  e.z_mean = e.z.col(0);
  Eigen::VectorXd acc = Eigen::VectorXd::Zero(m);
  for (int c = 1; c <= 2 * l; ++c) acc += e.z.col(c) - e.z.col(0);
  e.z_mean += e.weights.others * acc;
  return e;
}

void CheckSizes(const Eigen::VectorXd& x, const Eigen::MatrixXd& s, const MeasurementNoise& noise,
                const Eigen::VectorXd& z) {
  if (s.rows() != x.size() || s.cols() != x.size())
    throw std::invalid_argument("covariance size does not match the state");
  if (noise.noise_sqrt.rows() != noise.noise_sqrt.cols())
    throw std::invalid_argument("noise square root must be square");
  if (noise.additive_sqrt.size() != 0 &&
      (noise.additive_sqrt.rows() != z.size() || noise.additive_sqrt.cols() != z.size()))
    throw std::invalid_argument("additive noise square root must be m × m");
}

}  // namespace

SquareRootUkf::SquareRootUkf(Eigen::VectorXd x0, Eigen::MatrixXd s0, SigmaPointParameters parameters)
    : x_(std::move(x0)), s_(std::move(s0)), parameters_(parameters) {
  if (s_.rows() != x_.size() || s_.cols() != x_.size())
    throw std::invalid_argument("SquareRootUkf: S(0) must be n × n");
  s_.triangularView<Eigen::StrictlyUpper>().setZero();
  for (int i = 0; i < s_.rows(); ++i)
    if (!(s_(i, i) > 0.0)) throw std::invalid_argument("SquareRootUkf: S(0) needs a positive diagonal");
}

SquareRootUkf SquareRootUkf::FromCovariance(Eigen::VectorXd x0, const Eigen::MatrixXd& p0,
                                            SigmaPointParameters parameters) {
  const Eigen::LLT<Eigen::MatrixXd> llt(p0);
  if (llt.info() != Eigen::Success) throw std::invalid_argument("SquareRootUkf: P(0) is not positive definite");
  return SquareRootUkf(std::move(x0), llt.matrixL(), parameters);
}

void SquareRootUkf::Predict(const Eigen::MatrixXd& process_sqrt) {
  if (process_sqrt.size() == 0) return;
  const int n = static_cast<int>(x_.size());
  Eigen::MatrixXd a(n, 2 * n);
  a << s_, process_sqrt;
  s_ = LowerFactorOfProduct(a);
}

void SquareRootUkf::Update(const Eigen::VectorXd& z, const MeasurementFunction& h,
                           const MeasurementNoise& noise) {
  CheckSizes(x_, s_, noise, z);
  const int n = static_cast<int>(x_.size());
  const int m = static_cast<int>(z.size());
  const SigmaEvaluation e = EvaluateSigmaPoints(x_, s_, h, noise, m, parameters_);
  const int l = e.weights.dimension;
  const double root = std::sqrt(e.weights.others);

  // S_z = qr([√W_i (Z_i − z̄), i = 1..2L, √R]) then ± √|Wc_0| (Z_0 − z̄).
  const int additive = static_cast<int>(noise.additive_sqrt.cols());
  Eigen::MatrixXd a(m, 2 * l + additive);
  for (int c = 1; c <= 2 * l; ++c) a.col(c - 1) = root * (e.z.col(c) - e.z_mean);
  if (additive) a.rightCols(additive) = noise.additive_sqrt;
  Eigen::MatrixXd s_z = LowerFactorOfProduct(a);
  CholeskyRankOne(&s_z, e.z.col(0) - e.z_mean, e.weights.covariance0);

  // P_xz = Σ Wc_i (χ_i − x)(Z_i − z̄)ᵀ; the i = 0 term is zero (χ_0 = x).
  Eigen::MatrixXd p_xz = Eigen::MatrixXd::Zero(n, m);
  for (int c = 1; c <= 2 * l; ++c) p_xz += e.state_deviation.col(c) * (e.z.col(c) - e.z_mean).transpose();
  p_xz *= e.weights.others;

  // K = (P_xz / S_zᵀ) / S_z: two triangular solves.
  const Eigen::MatrixXd y = s_z.triangularView<Eigen::Lower>().solve(p_xz.transpose());  // m × n
  const Eigen::MatrixXd k = s_z.transpose().triangularView<Eigen::Upper>().solve(y).transpose();
  const Eigen::MatrixXd u = k * s_z;
  Eigen::MatrixXd s_new = s_;
  for (int j = 0; j < m; ++j) CholeskyRankOne(&s_new, u.col(j), -1.0);

  x_ += k * (z - e.z_mean);
  s_ = std::move(s_new);
  z_pred_ = e.z_mean;
  s_z_ = std::move(s_z);
}

UnscentedKf::UnscentedKf(Eigen::VectorXd x0, Eigen::MatrixXd p0, SigmaPointParameters parameters)
    : x_(std::move(x0)), p_(std::move(p0)), parameters_(parameters) {}

void UnscentedKf::Predict(const Eigen::MatrixXd& process_sqrt) {
  if (process_sqrt.size() == 0) return;
  p_ += process_sqrt * process_sqrt.transpose();
}

void UnscentedKf::Update(const Eigen::VectorXd& z, const MeasurementFunction& h,
                         const MeasurementNoise& noise) {
  CheckSizes(x_, p_, noise, z);
  const int m = static_cast<int>(z.size());
  const Eigen::LLT<Eigen::MatrixXd> llt(p_);
  if (llt.info() != Eigen::Success) throw FilterDivergence("UKF: P is not positive definite");
  const Eigen::MatrixXd s = llt.matrixL();
  const SigmaEvaluation e = EvaluateSigmaPoints(x_, s, h, noise, m, parameters_);
  const int l = e.weights.dimension;
  Eigen::MatrixXd p_zz = Eigen::MatrixXd::Zero(m, m);
  Eigen::MatrixXd p_xz = Eigen::MatrixXd::Zero(x_.size(), m);
  for (int c = 0; c <= 2 * l; ++c) {
    const double w = c == 0 ? e.weights.covariance0 : e.weights.others;
    const Eigen::VectorXd dz = e.z.col(c) - e.z_mean;
    p_zz += w * dz * dz.transpose();
    p_xz += w * e.state_deviation.col(c) * dz.transpose();
  }
  if (noise.additive_sqrt.size() != 0) p_zz += noise.additive_sqrt * noise.additive_sqrt.transpose();
  const Eigen::LLT<Eigen::MatrixXd> zz(p_zz);
  if (zz.info() != Eigen::Success) throw FilterDivergence("UKF: P_zz is not positive definite");
  const Eigen::MatrixXd k = zz.solve(p_xz.transpose()).transpose();
  x_ += k * (z - e.z_mean);
  p_ -= k * p_zz * k.transpose();
  p_ = 0.5 * (p_ + p_.transpose()).eval();
}

}  // namespace radreg
