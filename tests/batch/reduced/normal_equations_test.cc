// The compression of the normal equations (batch/reduced/normal_equations.h): its
// null directions are cut relative to the largest eigenvalue.
#include "batch/reduced/normal_equations.h"

#include <cfloat>
#include <random>
#include <vector>

#include <gtest/gtest.h>

namespace radreg {
namespace {

TEST(NormalEquations, NullEigenvalueIsRelativeToTheLargest) {
  EXPECT_TRUE(IsNullEigenvalue(1e-18, 1.0, 14));
  EXPECT_TRUE(IsNullEigenvalue(1e-18 * 3e7, 3e7, 14));  // the same ratio, other units
  EXPECT_TRUE(IsNullEigenvalue(0.0, 1.0, 14));
  EXPECT_TRUE(IsNullEigenvalue(-1e-17, 1.0, 14));
  EXPECT_TRUE(IsNullEigenvalue(14 * DBL_EPSILON, 1.0, 14));
  EXPECT_FALSE(IsNullEigenvalue(15 * DBL_EPSILON, 1.0, 14));
  EXPECT_FALSE(IsNullEigenvalue(1e-10, 1.0, 14));  // weak (σ ratio 1e-5), kept
  EXPECT_TRUE(IsNullEigenvalue(1.0, 0.0, 14));     // H = 0: nothing is determined
}

// H = JᵀJ with one direction the data determine to 1e-18 of the best one
// (a column equal to a combination of the others up to 1e-9 of its size):
// its eigenvalue, ~1e-18 λmax, is below the eigensolver's rounding
// (~1e-16 λmax, of either sign), so the compressed Jacobian drops its row
// whatever the sign rounding gave it (with a cut at λ <= 0 about half of
// these cases kept a row of made-up curvature), and the compression is
// still exact: ∂ρᵀ∂ρ = H, ∂ρᵀρ = g, |ρ|² = s.
TEST(NormalEquations, NearNullDirectionAt1e18IsDropped) {
  const int n = 14, m = 60;
  for (unsigned seed = 1; seed <= 24; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0.0, 1.0);
    Eigen::MatrixXd j(m, n);
    for (int i = 0; i < j.size(); ++i) j.data()[i] = g(rng);
    Eigen::VectorXd c(n - 1), noise(m);
    for (int i = 0; i < n - 1; ++i) c[i] = g(rng);
    for (int i = 0; i < m; ++i) noise[i] = g(rng);
    j.col(n - 1) = j.leftCols(n - 1) * c;
    j.col(n - 1) += 1e-9 * j.col(n - 1).norm() / noise.norm() * noise;
    j.col(3) *= 1e3;  // units: nothing depends on them
    Eigen::VectorXd r(m);
    for (int i = 0; i < m; ++i) r[i] = g(rng);
    NormalEquations ne;
    ne.jtj = j.transpose() * j;
    ne.jtr = j.transpose() * r;
    ne.squared_norm = r.squaredNorm();

    std::vector<double> rho(n + 1), jac(static_cast<size_t>(n + 1) * n);
    double* jacobians[1] = {jac.data()};
    ASSERT_TRUE(CompressedResidual(ne, std::vector<int>{n}, rho.data(), jacobians));
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jr(jac.data(),
                                                                                                   n + 1, n);
    const Eigen::Map<const Eigen::VectorXd> rv(rho.data(), n + 1);
    int zero_rows = 0;
    for (int row = 0; row < n; ++row) zero_rows += jr.row(row).isZero(0.0) && rv[row] == 0.0;
    EXPECT_EQ(zero_rows, 1) << "seed " << seed;
    // The dropped direction carried ~1e-18 of H: the rest is H to rounding.
    const double hs = ne.jtj.cwiseAbs().maxCoeff();
    EXPECT_LT((jr.transpose() * jr - ne.jtj).cwiseAbs().maxCoeff(), 1e-12 * hs) << "seed " << seed;
    EXPECT_NEAR(rv.squaredNorm(), ne.squared_norm, 1e-12 * ne.squared_norm) << "seed " << seed;
  }
}

}  // namespace
}  // namespace radreg
