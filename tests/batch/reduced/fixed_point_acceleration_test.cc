// AndersonAcceleration (batch/reduced/fixed_point_acceleration.h) on affine maps
// x <- A x + b, whose fixed point x* = (I - A)⁻¹ b is known in closed form:
//  - a map with a few slowly contracting directions (spectral radius 0.9):
//    the plain iteration needs ~200 steps to 1e-9; the accelerated one
//    reaches x* to 1e-9 in far fewer (at most dim + 1 = 7 in exact
//    arithmetic; 12 allowed);
//  - with one iterate it is the plain step;
//  - near the fixed point (residuals at rounding) it does not leave it.
#include "batch/reduced/fixed_point_acceleration.h"

#include <Eigen/Dense>
#include <gtest/gtest.h>

namespace radreg {
namespace {

struct Affine {
  Eigen::MatrixXd a;
  Eigen::VectorXd b;
  Eigen::VectorXd operator()(const Eigen::VectorXd& x) const { return a * x + b; }
  Eigen::VectorXd FixedPoint() const {
    return (Eigen::MatrixXd::Identity(a.rows(), a.cols()) - a).partialPivLu().solve(b);
  }
};

Affine SlowMap() {
  // A = Q diag(0.9, -0.7, 0.5, 0.05, -0.03, 0.01) Qᵀ, Q a fixed rotation.
  Eigen::VectorXd lambda(6);
  lambda << 0.9, -0.7, 0.5, 0.05, -0.03, 0.01;
  Eigen::MatrixXd m(6, 6);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) m(i, j) = std::sin(1.0 + 3.0 * i + 7.0 * j);
  const Eigen::MatrixXd q = Eigen::HouseholderQR<Eigen::MatrixXd>(m).householderQ();
  Affine f;
  f.a = q * lambda.asDiagonal() * q.transpose();
  f.b = Eigen::VectorXd::LinSpaced(6, -1.0, 2.0);
  return f;
}

TEST(AndersonAcceleration, ReachesTheFixedPointOfAnAffineMapInFewSteps) {
  const Affine f = SlowMap();
  const Eigen::VectorXd star = f.FixedPoint();
  const Eigen::MatrixXd metric = Eigen::MatrixXd::Identity(6, 6);
  AndersonAcceleration acc(6);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(6);
  int steps = 0;
  while ((x - star).norm() > 1e-9 && steps < 100) {
    x = acc.Next(x, f(x), metric);
    ++steps;
  }
  EXPECT_LE(steps, 12);
  EXPECT_LT((x - star).norm(), 1e-9);
  // The plain iteration, for scale: 0.9^k below 1e-9 takes ~200 steps.
  Eigen::VectorXd y = Eigen::VectorXd::Zero(6);
  int plain = 0;
  while ((y - star).norm() > 1e-9 && plain < 1000) {
    y = f(y);
    ++plain;
  }
  EXPECT_GT(plain, 100);
}

TEST(AndersonAcceleration, FirstStepIsThePlainOne) {
  const Affine f = SlowMap();
  AndersonAcceleration acc(3);
  const Eigen::VectorXd x = Eigen::VectorXd::Ones(6);
  EXPECT_EQ(acc.Next(x, f(x), Eigen::MatrixXd::Identity(6, 6)), f(x));
  EXPECT_EQ(acc.history(), 1);
  acc.Reset();
  EXPECT_EQ(acc.history(), 0);
}

TEST(AndersonAcceleration, StaysAtTheFixedPoint) {
  const Affine f = SlowMap();
  const Eigen::VectorXd star = f.FixedPoint();
  AndersonAcceleration acc(4);
  Eigen::VectorXd x = star;
  for (int k = 0; k < 6; ++k) {
    x = acc.Next(x, f(x), Eigen::MatrixXd::Identity(6, 6));
    EXPECT_LT((x - star).norm(), 1e-12) << "step " << k;
  }
}

}  // namespace
}  // namespace radreg
