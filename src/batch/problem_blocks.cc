#include "batch/problem_blocks.h"

#include <ceres/normal_prior.h>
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

}  // namespace radreg
