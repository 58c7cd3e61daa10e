// The square-root UKF (filters/srukf.h) against the plain UKF with the same
// sigma points, its Cholesky rank-one update/downdate and QR factor, and
// its behaviour over 10,000 updates.
#include "filters/srukf.h"

#include <cmath>
#include <random>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "filters/kalman.h"

namespace radreg {
namespace {

Eigen::MatrixXd RandomSpd(int n, std::mt19937_64* rng, double floor = 0.5) {
  std::normal_distribution<double> normal;
  Eigen::MatrixXd a(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = normal(*rng);
  return a * a.transpose() + floor * Eigen::MatrixXd::Identity(n, n);
}

Eigen::VectorXd RandomVector(int n, std::mt19937_64* rng, double scale = 1.0) {
  std::normal_distribution<double> normal;
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i) v[i] = scale * normal(*rng);
  return v;
}

double RelativeDifference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(a.norm(), b.norm());
}

TEST(CholeskyRankOne, UpdateAndDowndateGiveTheFactorOfTheModifiedMatrix) {
  std::mt19937_64 rng(1);
  const Eigen::MatrixXd p = RandomSpd(6, &rng);
  const Eigen::VectorXd v = RandomVector(6, &rng);
  for (const double weight : {0.7, -0.05}) {
    Eigen::MatrixXd l = Eigen::LLT<Eigen::MatrixXd>(p).matrixL();
    CholeskyRankOne(&l, v, weight);
    const Eigen::MatrixXd expected = p + weight * v * v.transpose();
    // The factor with a positive diagonal is unique: equal to LLT's, to
    // rounding (|P| ~ 10, ~1e-15 relative per operation, O(n²) of them).
    const Eigen::MatrixXd reference = Eigen::LLT<Eigen::MatrixXd>(expected).matrixL();
    EXPECT_LT(RelativeDifference(l, reference), 1e-12) << weight;
    EXPECT_LT(RelativeDifference(l * l.transpose(), expected), 1e-12) << weight;
    EXPECT_TRUE((l.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().array() == 0.0).all());
  }
}

TEST(CholeskyRankOne, DowndateBeyondPositiveDefiniteThrows) {
  Eigen::MatrixXd l = Eigen::MatrixXd::Identity(3, 3);
  // I − 2 e1 e1ᵀ has a negative eigenvalue.
  EXPECT_THROW(CholeskyRankOne(&l, Eigen::Vector3d(1, 0, 0), -2.0), FilterDivergence);
}

// Eigen's rank update does not flag a NaN: the factor's diagonal is checked.
TEST(CholeskyRankOne, NotFiniteThrows) {
  for (const double weight : {1.0, -0.5}) {
    Eigen::MatrixXd l = Eigen::MatrixXd::Identity(3, 3);
    EXPECT_THROW(CholeskyRankOne(&l, Eigen::Vector3d(0.1, std::nan(""), 0.2), weight), FilterDivergence) << weight;
  }
}

TEST(LowerFactorOfProduct, IsTheCholeskyFactorOfAAt) {
  std::mt19937_64 rng(2);
  Eigen::MatrixXd a(4, 9);
  for (int c = 0; c < 9; ++c) a.col(c) = RandomVector(4, &rng);
  const Eigen::MatrixXd g = LowerFactorOfProduct(a);
  const Eigen::MatrixXd reference = Eigen::LLT<Eigen::MatrixXd>(a * a.transpose()).matrixL();
  EXPECT_LT(RelativeDifference(g, reference), 1e-12);
  EXPECT_THROW(LowerFactorOfProduct(Eigen::MatrixXd::Zero(3, 2)), FilterDivergence);
}

TEST(UnscentedWeights, DefaultsAreThoseDocumented) {
  // L = 20 (two radars: 14 biases + 6 noise components), α = 1, β = 2,
  // κ = 3 − L: λ = 3 − L = −17, γ² = 3, Wm0 = −17/3, Wc0 = −17/3 + 2.
  const UnscentedWeights w = ComputeUnscentedWeights(20, SigmaPointParameters{});
  EXPECT_DOUBLE_EQ(w.lambda, -17.0);
  EXPECT_DOUBLE_EQ(w.gamma * w.gamma, 3.0);
  EXPECT_DOUBLE_EQ(w.mean0, -17.0 / 3.0);
  EXPECT_DOUBLE_EQ(w.covariance0, -17.0 / 3.0 + 2.0);
  EXPECT_DOUBLE_EQ(w.others, 1.0 / 6.0);
  EXPECT_NEAR(w.mean0 + 2 * 20 * w.others, 1.0, 1e-15);  // mean weights sum to 1
  SigmaPointParameters bad;
  bad.kappa = -20.0;
  EXPECT_THROW(ComputeUnscentedWeights(20, bad), std::invalid_argument);
}

// A nonlinear measurement at step k with noise entering non-additively:
// range and bearing of the state's first two components from a point that
// moves with k, and a nonlinear mix of the last two, the noise scaled by
// the state. The moving point and the k-dependent mix make all four
// states observable over the steps.
MeasurementFunction NonlinearH(int k) {
  return [k](const Eigen::VectorXd& x, const Eigen::VectorXd& w, Eigen::VectorXd* z) {
    const double w0 = w.size() ? w[0] : 0.0, w1 = w.size() ? w[1] : 0.0, w2 = w.size() ? w[2] : 0.0;
    const double dx = x[0] - 10.0 * std::cos(0.1 * k), dy = x[1] - 5.0 * std::sin(0.1 * k);
    (*z)[0] = std::hypot(dx, dy) + w0;
    (*z)[1] = std::atan2(dy, dx) + w1 * (1.0 + 0.1 * x[2]);
    (*z)[2] = x[2] * x[3] + std::sin(0.3 * k) * x[3] + std::exp(0.1 * x[0]) * w2 + 0.2 * w0 * w1;
  };
}

struct Pair {
  SquareRootUkf sr;
  UnscentedKf plain;
};

Pair MakePair(const SigmaPointParameters& p) {
  const Eigen::Vector4d x0(1.0, -2.0, 0.5, 3.0);
  Eigen::MatrixXd p0 = Eigen::Vector4d(4.0, 4.0, 1.0, 1.0).asDiagonal();
  p0(0, 1) = p0(1, 0) = 1.0;
  return {SquareRootUkf::FromCovariance(x0, p0, p), UnscentedKf(x0, p0, p)};
}

MeasurementNoise Noise(bool additive) {
  MeasurementNoise n;
  n.noise_sqrt = Eigen::Vector3d(0.3, 0.02, 0.2).asDiagonal();
  if (additive) n.additive_sqrt = Eigen::Vector3d(0.1, 0.01, 0.1).asDiagonal();
  return n;
}

// The two filters agree update after update: the SRUKF carries the
// Cholesky factor the UKF recomputes, and the sigma points are the same.
// 1e-9 relative (the bound): the two differ only by rounding (QR
// and downdates against LLT and the covariance subtraction, ~1e-15
// relative each); measured below 1e-13 after every update.
TEST(SquareRootUkf, EqualsThePlainUkfOnANonlinearProblem) {
  // L = 4 states + 3 noise components = 7. With α = 1, λ = κ and
  // Wc0 = κ / (7 + κ) + 2: the defaults (κ = 3 − L = −4) give Wc0 = 2/3,
  // κ = −5.5 gives Wc0 = −5/3 (the downdate), κ = 0 gives Wc0 = 2.
  SigmaPointParameters with_downdate;
  with_downdate.kappa = -5.5;
  SigmaPointParameters positive;
  positive.kappa = 0.0;
  const UnscentedWeights wd = ComputeUnscentedWeights(7, with_downdate);
  ASSERT_LT(wd.covariance0, 0.0);  // the case that needs the downdate
  ASSERT_GT(ComputeUnscentedWeights(7, positive).covariance0, 0.0);

  for (const SigmaPointParameters& params : {with_downdate, positive, SigmaPointParameters{}}) {
    for (const bool additive : {false, true}) {
      Pair f = MakePair(params);
      std::mt19937_64 rng(3);
      const Eigen::Vector4d truth(2.0, -1.0, 0.8, 2.5);
      for (int k = 0; k < 50; ++k) {
        Eigen::VectorXd z(3);
        NonlinearH(k)(truth, RandomVector(3, &rng, 0.1), &z);
        if (k == 25) {  // a prediction with process noise, in the middle
          const Eigen::MatrixXd q = Eigen::Vector4d(0.1, 0.1, 0.01, 0.01).asDiagonal();
          f.sr.Predict(q);
          f.plain.Predict(q);
        }
        f.sr.Update(z, NonlinearH(k), Noise(additive));
        f.plain.Update(z, NonlinearH(k), Noise(additive));
        ASSERT_LT((f.sr.state() - f.plain.state()).norm(), 1e-9 * (1.0 + f.plain.state().norm())) << k;
        ASSERT_LT(RelativeDifference(f.sr.covariance(), f.plain.covariance()), 1e-9) << k;
      }
      // And it learned: the state moved toward the truth.
      EXPECT_LT((f.sr.state() - truth).norm(), 0.5);
    }
  }
}

// For a linear h with additive noise the unscented transform is exact: the
// SRUKF is the Kalman filter.
TEST(SquareRootUkf, EqualsTheKalmanFilterOnALinearProblem) {
  std::mt19937_64 rng(4);
  const int n = 5, m = 2;
  const Eigen::MatrixXd p0 = RandomSpd(n, &rng);
  const Eigen::VectorXd x0 = RandomVector(n, &rng);
  SquareRootUkf sr = SquareRootUkf::FromCovariance(x0, p0);
  KalmanFilter kf(x0, p0);
  for (int k = 0; k < 30; ++k) {
    Eigen::MatrixXd h(m, n);
    for (int c = 0; c < n; ++c) h.col(c) = RandomVector(m, &rng);
    const Eigen::MatrixXd r_sqrt = Eigen::LLT<Eigen::MatrixXd>(RandomSpd(m, &rng, 0.1)).matrixL();
    const Eigen::VectorXd z = RandomVector(m, &rng);
    MeasurementNoise noise;
    noise.additive_sqrt = r_sqrt;
    sr.Update(z, [&](const Eigen::VectorXd& x, const Eigen::VectorXd&, Eigen::VectorXd* out) { *out = h * x; },
              noise);
    kf.Update(z - h * kf.state(), h, r_sqrt * r_sqrt.transpose());
    ASSERT_LT((sr.state() - kf.state()).norm(), 1e-9 * (1.0 + kf.state().norm())) << k;
    ASSERT_LT(RelativeDifference(sr.covariance(), kf.covariance()), 1e-9) << k;
  }
}

// 10,000 updates of the nonlinear problem: the factor stays exactly lower
// triangular with a positive diagonal and P positive definite, and still
// agrees with the plain UKF to 1e-9 (measured: below 1e-13 at the end).
TEST(SquareRootUkf, StaysTriangularAndPositiveDefiniteOverTenThousandUpdates) {
  Pair f = MakePair(SigmaPointParameters{});
  std::mt19937_64 rng(5);
  const Eigen::Vector4d truth(2.0, -1.0, 0.8, 2.5);
  const double initial_trace = f.sr.covariance().trace();
  for (int k = 0; k < 10000; ++k) {
    Eigen::VectorXd z(3);
    NonlinearH(k)(truth, RandomVector(3, &rng, 0.1), &z);
    f.sr.Update(z, NonlinearH(k), Noise(false));
    f.plain.Update(z, NonlinearH(k), Noise(false));
    if (k % 100 != 99) continue;
    const Eigen::MatrixXd& s = f.sr.sqrt_covariance();
    ASSERT_TRUE((s.triangularView<Eigen::StrictlyUpper>().toDenseMatrix().array() == 0.0).all()) << k;
    ASSERT_TRUE((s.diagonal().array() > 0.0).all()) << k;
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(f.sr.covariance());
    ASSERT_GT(eig.eigenvalues().minCoeff(), 0.0) << k;
  }
  EXPECT_LT(f.sr.covariance().trace(), 1e-2 * initial_trace);  // it did learn
  EXPECT_LT((f.sr.state() - f.plain.state()).norm(), 1e-9 * (1.0 + f.plain.state().norm()));
  EXPECT_LT(RelativeDifference(f.sr.covariance(), f.plain.covariance()), 1e-9);
}

}  // namespace
}  // namespace radreg
