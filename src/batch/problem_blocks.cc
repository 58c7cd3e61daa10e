#include "batch/problem_blocks.h"

#include <algorithm>
#include <cmath>

#include <ceres/crs_matrix.h>
#include <ceres/normal_prior.h>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <glog/logging.h>

#include "batch/batch_problem.h"

namespace radreg {

ceres::Solver::Options BaseSolverOptions(const BatchOptions& options) {
  ceres::Solver::Options o;
  o.max_num_iterations = options.max_iterations;
  o.num_threads = options.threads;
  o.function_tolerance = options.tolerance;
  o.gradient_tolerance = options.tolerance;
  o.parameter_tolerance = options.tolerance;
  o.logging_type = ceres::SILENT;
  return o;
}

std::optional<ceres::ResidualBlockId> AddBiasPriorAndHold(ceres::Problem* problem, const RadarSensor& sensor,
                                                          const std::array<bool, kNumBiases>& held, double* bias) {
  std::optional<ceres::ResidualBlockId> prior;
  ceres::Matrix a = ceres::Matrix::Zero(kNumBiases, kNumBiases);
  ceres::Vector mean(kNumBiases);
  bool any = false;
  for (int b = 0; b < kNumBiases; ++b) {
    mean[b] = sensor.prior_mean[b];
    if (!sensor.fixed[b] && sensor.prior_std[b]) {
      a(b, b) = 1.0 / *sensor.prior_std[b];
      any = true;
    }
  }
  if (any) prior = problem->AddResidualBlock(new ceres::NormalPrior(a, mean), nullptr, bias);
  std::vector<int> constant;
  for (int b = 0; b < kNumBiases; ++b)
    if (held[b]) constant.push_back(b);
  if (static_cast<int>(constant.size()) == kNumBiases) {
    problem->SetParameterBlockConstant(bias);
  } else if (!constant.empty()) {
    problem->SetManifold(bias, new ceres::SubsetManifold(kNumBiases, constant));
  }
  return prior;
}

double EvaluateResidualBlock(const ceres::Problem& problem, ceres::ResidualBlockId id, std::vector<double*>* blocks,
                             std::vector<RowMajorMatrix>* jacobians) {
  blocks->clear();
  problem.GetParameterBlocksForResidualBlock(id, blocks);
  const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(id);
  const int m = cost->num_residuals();
  jacobians->resize(blocks->size());
  std::vector<double*> jacobian_ptrs(blocks->size());
  for (size_t k = 0; k < blocks->size(); ++k) {
    (*jacobians)[k].resize(m, cost->parameter_block_sizes()[k]);
    jacobian_ptrs[k] = (*jacobians)[k].data();
  }
  std::vector<double> residuals(m);
  CHECK(cost->Evaluate(blocks->data(), residuals.data(), jacobian_ptrs.data())) << "a residual could not be evaluated";
  double s = 0;
  for (double r : residuals) s += r * r;
  return s;
}

// Why a polish. Levenberg-Marquardt decides each step by the cost it
// computes, and stops when the cost no longer changes (function tolerance
// 1e-14 of itself). Near the minimum a point d standard deviations away
// along a determined direction costs d^2/2 more, which below d ~ 1e-6 is
// under the rounding of a sum of thousands to millions of squares: the last
// steps are taken or refused by rounding, and two implementations of the
// same cost (the fast path and its reference, tests/batch/fast_path_test.cc)
// stop 1e-6 sigma apart. The gradient is computed far more accurately than
// the cost differences, so Gauss-Newton steps from there go on to where the
// gradient itself is rounding: both implementations then agree to ~1e-9
// sigma. The step solves (D H D + mu I) y = -D g, x += D y, with H = J^T J,
// g = J^T r, D = diag(H)^-1/2 (Jacobi scaling, as Ceres' LM) and
// mu = kPolishDamping: small enough to leave every determined direction a
// Gauss-Newton step (eigenvalues of D H D down to ~1e-6 in radreg's
// problems), large enough that a direction the data do not determine (no
// prior: azimuth against yaw), where g is rounding, moves by rounding / mu
// only, as under LM's own damping.
namespace {

constexpr double kPolishDamping = 1e-8;
// A step may raise the cost by rounding only: its predicted decrease is
// far below what the cost can resolve.
constexpr double kPolishCostSlack = 1e-10;

}  // namespace

PolishSummary PolishMinimum(ceres::Problem* problem, int threads) {
  PolishSummary summary;
  ceres::Problem::EvaluateOptions eo;
  eo.num_threads = std::max(1, threads);
  std::vector<double*> all;
  problem->GetParameterBlocks(&all);
  for (double* b : all)
    if (!problem->IsParameterBlockConstant(b)) eo.parameter_blocks.push_back(b);
  if (eo.parameter_blocks.empty()) {
    summary.converged = true;
    return summary;
  }
  std::vector<int> offset, sizes;
  int n = 0;
  for (double* b : eo.parameter_blocks) {
    offset.push_back(n);
    sizes.push_back(problem->ParameterBlockSize(b));
    n += problem->ParameterBlockTangentSize(b);
  }

  // x <- x0 [+] step, block by block through its manifold.
  auto place = [&](const std::vector<std::vector<double>>& x0, const Eigen::VectorXd& step) {
    for (size_t k = 0; k < eo.parameter_blocks.size(); ++k) {
      double* x = eo.parameter_blocks[k];
      const ceres::Manifold* m = problem->GetManifold(x);
      if (m == nullptr) {
        for (int i = 0; i < sizes[k]; ++i) x[i] = x0[k][i] + step[offset[k] + i];
      } else {
        CHECK(m->Plus(x0[k].data(), step.data() + offset[k], x));
      }
    }
  };
  std::vector<std::vector<double>> before(eo.parameter_blocks.size());
  auto save = [&]() {
    for (size_t k = 0; k < eo.parameter_blocks.size(); ++k)
      before[k].assign(eo.parameter_blocks[k], eo.parameter_blocks[k] + sizes[k]);
  };

  using Sparse = Eigen::SparseMatrix<double, Eigen::ColMajor, int>;
  Eigen::VectorXd last_step, last_gradient;  // of the step that led here, at its start
  bool secant_done = false;
  for (int step = 0; step < kMaxPolishSteps; ++step) {
    double cost = 0.0;
    std::vector<double> gradient;
    ceres::CRSMatrix crs;
    CHECK(problem->Evaluate(eo, &cost, nullptr, &gradient, &crs)) << "the problem could not be evaluated";
    CHECK_EQ(crs.num_cols, n);
    const Eigen::Map<const Eigen::VectorXd> g(gradient.data(), n);
    // A Gauss-Newton step can overshoot along a weak direction where the
    // residuals' own curvature (which Gauss-Newton leaves out) is not small
    // against the information: the directional derivative then changes
    // sign across the step s. The gradients at its two ends then say what
    // H lacks: the next step is taken with H + v vᵀ / (vᵀs), v = (g₁ - g₀)
    // - H s, the symmetric rank-one secant update (Nocedal & Wright,
    // Numerical Optimization, 2nd ed., §6.2), for which (H + ...) s =
    // g₁ - g₀ holds. Where that curvature persists from step to step (ML's
    // profile cost at 10⁶ plots: a GN step 2 % too long along the same
    // weak direction each time) the corrected step lands at the minimum to
    // the polish's tolerance; a point placed at the minimum along s and
    // Gauss-Newton from there (the secant, taken should vᵀs not be
    // positive) overshot again and cost an evaluation more each time.
    double along_before = 0.0, along_after = 0.0;  // gᵀs at the step's start and here
    bool overshot = false;
    if (last_step.size() == n && !secant_done) {
      along_before = last_gradient.dot(last_step);  // < 0: a descent step
      along_after = g.dot(last_step);
      overshot = along_before < 0.0 && along_after > 0.0;
    }
    const auto secant = [&]() {
      place(before, (-along_before / (along_after - along_before)) * last_step);
      secant_done = true;
    };
    secant_done = false;
    // H = J^T J from the row-major Jacobian.
    const Eigen::Map<const Eigen::SparseMatrix<double, Eigen::RowMajor, int>> j(
        crs.num_rows, crs.num_cols, static_cast<int>(crs.values.size()), crs.rows.data(), crs.cols.data(),
        crs.values.data());
    const Sparse jc = j;                 // column-major: a sparse-sparse product, not
    const Sparse h = jc.transpose() * jc;  // a coefficient-wise view (.pruned() was one: O(n^2))
    Eigen::VectorXd scale(n);
    for (int i = 0; i < n; ++i) {
      const double d = h.coeff(i, i);
      scale[i] = d > 0.0 ? 1.0 / std::sqrt(d) : 0.0;  // a column without information does not move
    }
    Sparse a = scale.asDiagonal() * h * scale.asDiagonal();
    for (int i = 0; i < n; ++i) a.coeffRef(i, i) += kPolishDamping;
    const Eigen::SimplicialLDLT<Sparse> ldlt(a);
    if (ldlt.info() != Eigen::Success) break;
    const Eigen::VectorXd rhs = -(scale.asDiagonal() * g);
    Eigen::VectorXd y = ldlt.solve(rhs);
    Eigen::VectorXd delta = scale.asDiagonal() * y;
    // Predicted decrease of the Gauss-Newton model: -g.delta - delta.H.delta / 2.
    const double predicted = -g.dot(delta) - 0.5 * delta.dot(h * delta);
    summary.last_predicted_decrease = predicted;
    if (!(predicted >= 0.0) || !delta.allFinite()) break;
    if (predicted < kPolishDecrease) {
      summary.converged = true;
      break;
    }
    if (overshot) {
      // vᵀs = sᵀ(g₁ - g₀) - sᵀHs > 0: the curvature along s exceeds
      // Gauss-Newton's. Sherman-Morrison on the factorisation of the scaled
      // A = D H D + μ I (x = D x̃): the update is u uᵀ / (vᵀs), u = D v.
      const Eigen::VectorXd v = (g - last_gradient) - h * last_step;
      const double vs = v.dot(last_step);
      const Eigen::VectorXd u = scale.asDiagonal() * v;
      const Eigen::VectorXd z = ldlt.solve(u);
      const double denominator = vs + u.dot(z);
      if (!(vs > 0.0) || !(denominator > 0.0) || !z.allFinite()) {
        secant();
        continue;
      }
      y -= z * (u.dot(y) / denominator);
      delta = scale.asDiagonal() * y;
      if (!delta.allFinite()) {
        secant();
        continue;
      }
    }
    save();
    place(before, delta);
    double new_cost = 0.0;
    const bool ok = problem->Evaluate(eo, &new_cost, nullptr, nullptr, nullptr);
    if (!ok || !(new_cost <= cost + kPolishCostSlack * std::max(1.0, cost))) {
      for (size_t k = 0; k < eo.parameter_blocks.size(); ++k)
        std::copy(before[k].begin(), before[k].end(), eo.parameter_blocks[k]);
      break;
    }
    last_step = delta;
    last_gradient = g;
    ++summary.steps;
  }
  return summary;
}

}  // namespace radreg
