#include "batch/batch_problem.h"

#include <cmath>

#include <glog/logging.h>

#include "io/input_error.h"
#include "model/angles.h"
#include "residuals/ml_residual.h"
#include "residuals/pairwise_residual.h"
#include "residuals/plot_models.h"

namespace radreg {

const char* FormulationName(Formulation f) {
  if (f == Formulation::kTrajectory) return "trajectory";
  return f == Formulation::kMl ? "ml" : "pairwise";
}
const char* ModelName(ModelKind m) { return m == ModelKind::kRotation ? "rotation" : "abcm"; }

Formulation ParseFormulation(const std::string& s) {
  if (s == "ml") return Formulation::kMl;
  if (s == "pairwise") return Formulation::kPairwise;
  if (s == "trajectory") return Formulation::kTrajectory;
  throw InputError("--formulation: expected ml, pairwise or trajectory, got \"" + s + "\"");
}

ModelKind ParseModel(const std::string& s) {
  if (s == "rotation") return ModelKind::kRotation;
  if (s == "abcm") return ModelKind::kAbcm;
  throw InputError("--model: expected rotation or abcm, got \"" + s + "\"");
}

const char* LossName(LossKind l) {
  switch (l) {
    case LossKind::kNone: return "none";
    case LossKind::kHuber: return "huber";
    case LossKind::kCauchy: return "cauchy";
  }
  return "?";
}

LossKind ParseLoss(const std::string& s) {
  if (s == "none" || s.empty()) return LossKind::kNone;
  if (s == "huber") return LossKind::kHuber;
  if (s == "cauchy") return LossKind::kCauchy;
  throw InputError("--loss: expected none, huber or cauchy, got \"" + s + "\"");
}

namespace {

std::unique_ptr<ceres::LossFunction> MakeLoss(const BatchOptions& o) {
  switch (o.loss) {
    case LossKind::kNone: return nullptr;
    case LossKind::kHuber: return std::make_unique<ceres::HuberLoss>(o.loss_scale);
    case LossKind::kCauchy: return std::make_unique<ceres::CauchyLoss>(o.loss_scale);
  }
  return nullptr;
}

ceres::Problem::Options ProblemOptions() {
  ceres::Problem::Options o;
  o.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  return o;
}

// Runs f.template operator()<Model>() for the chosen model.
template <typename F>
auto WithModel(ModelKind kind, F&& f) {
  if (kind == ModelKind::kRotation) return f(RotationModel{});
  return f(AbcmModel{});
}

}  // namespace

BatchProblem::BatchProblem(const CalibrationData& data, const Sensors& sensors,
                           const BatchOptions& options, const std::vector<BiasVector>& start)
    : data_(data),
      options_(options),
      loss_(MakeLoss(options)),
      problem_(std::make_unique<ceres::Problem>(ProblemOptions())) {
  CHECK_EQ(start.size(), data.radar_ids.size());
  biases_ = start;
  fixed_.resize(data.radar_ids.size());
  for (size_t r = 0; r < data.radar_ids.size(); ++r) {
    const RadarSensor& s = sensors.radars[data.sensor_index[r]];
    fixed_[r] = s.fixed;
    for (int b = 0; b < kNumBiases; ++b)
      if (s.fixed[b]) biases_[r][b] = s.prior_mean[b];
  }
  for (size_t r = 0; r < biases_.size(); ++r) {
    problem_->AddParameterBlock(biases_[r].data(), kNumBiases);
    radar_of_block_[biases_[r].data()] = static_cast<int>(r);
  }
  if (options.formulation == Formulation::kMl) {
    AddMl();
  } else {
    AddPairwise();
  }
  AddPriorsAndManifolds(sensors);
}

void BatchProblem::AddMl() {
  // Count first: target_blocks_ must not reallocate once Ceres holds pointers.
  std::vector<std::vector<int>> usable;
  for (const PlotGroup& g : data_.groups) usable.push_back(UsableMembers(g));
  int blocks = 0;
  for (const auto& u : usable) blocks += u.size() >= 2;
  target_blocks_.assign(blocks, {0.0, 0.0, 0.0});
  positions_.resize(blocks);
  int block = 0;
  for (const std::vector<int>& members : usable) {
    if (members.size() < 2) {
      ++single_radar_groups_;
      continue;
    }
    ++multi_radar_groups_;
    // Anchor: the mean of the positions the plots imply at the start.
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    const Eigen::Vector3d& origin = data_.plots[members[0]].radar_ecef;
    for (int m : members) {
      const PlotGeometry& g = data_.plots[m];
      sum += WithModel(options_.model, [&](auto model) -> Eigen::Vector3d {
        return PlotEcefRelative<decltype(model)>(g, biases_[g.radar].data(), origin);
      });
    }
    positions_[block].anchor_ecef = origin + sum / members.size();
    double* target = target_blocks_[block].data();
    problem_->AddParameterBlock(target, 3);
    for (int m : members) {
      const PlotGeometry& g = data_.plots[m];
      ceres::CostFunction* cost = WithModel(options_.model, [&](auto model) {
        return MlResidual<decltype(model)>::Create(g, positions_[block]);
      });
      data_blocks_.push_back(
          {problem_->AddResidualBlock(cost, loss_.get(), biases_[g.radar].data(), target), block, {m}});
      ++plots_used_;
    }
    ++block;
  }
}

void BatchProblem::AddPairwise() {
  for (const PlotGroup& group : data_.groups) {
    const std::vector<int> usable = UsableMembers(group);
    const int n = static_cast<int>(usable.size());
    if (n < 2) {
      ++single_radar_groups_;
      continue;
    }
    ++multi_radar_groups_;
    std::vector<PlotGeometry> members;
    std::vector<Eigen::Matrix3d> cov;
    for (int m : usable) {
      members.push_back(data_.plots[m]);
      cov.push_back(PlotEcefCovariance(data_.plots[m], biases_[data_.plots[m].radar].data()));
    }
    ceres::CostFunction* cost = nullptr;
    std::vector<double*> blocks;
    for (const PlotGeometry& g : members) blocks.push_back(biases_[g.radar].data());
    if (n == 2) {
      const Eigen::Matrix3d w = WhiteningFromCovariance(cov[0] + cov[1]);
      cost = WithModel(options_.model, [&](auto model) {
        return PairwiseResidual<decltype(model)>::Create(members[0], members[1], w);
      });
    } else {
      // Stacked differences against the first radar share its noise.
      Eigen::MatrixXd c = Eigen::MatrixXd::Zero(3 * (n - 1), 3 * (n - 1));
      for (int i = 0; i < n - 1; ++i) {
        for (int j = 0; j < n - 1; ++j) c.block<3, 3>(3 * i, 3 * j) = cov[0];
        c.block<3, 3>(3 * i, 3 * i) += cov[i + 1];
      }
      const Eigen::MatrixXd w = WhiteningFromCovariance(c);
      cost = WithModel(options_.model, [&](auto model) {
        return PairwiseGroupResidual<decltype(model)>::Create(members, w);
      });
    }
    data_blocks_.push_back({problem_->AddResidualBlock(cost, loss_.get(), blocks), -1, usable});
    plots_used_ += n;
  }
}

void BatchProblem::AddPriorsAndManifolds(const Sensors& sensors) {
  for (size_t r = 0; r < biases_.size(); ++r) {
    const RadarSensor& s = sensors.radars[data_.sensor_index[r]];
    ceres::Matrix a = ceres::Matrix::Zero(kNumBiases, kNumBiases);
    ceres::Vector mean(kNumBiases);
    bool any = false;
    for (int b = 0; b < kNumBiases; ++b) {
      mean[b] = s.prior_mean[b];
      if (!s.fixed[b] && s.prior_std[b]) {
        a(b, b) = 1.0 / *s.prior_std[b];
        any = true;
      }
    }
    if (any) {
      prior_blocks_.push_back(
          problem_->AddResidualBlock(new ceres::NormalPrior(a, mean), nullptr, biases_[r].data()));
    }
    std::vector<int> constant;
    for (int b = 0; b < kNumBiases; ++b)
      if (fixed_[r][b]) constant.push_back(b);
    if (static_cast<int>(constant.size()) == kNumBiases) {
      problem_->SetParameterBlockConstant(biases_[r].data());
    } else if (!constant.empty()) {
      problem_->SetManifold(biases_[r].data(), new ceres::SubsetManifold(kNumBiases, constant));
    }
  }
}

ceres::Solver::Summary BatchProblem::Solve() {
  ceres::Solver::Options o;
  o.max_num_iterations = options_.max_iterations;
  o.num_threads = options_.threads;
  o.function_tolerance = options_.tolerance;
  o.gradient_tolerance = options_.tolerance;
  o.parameter_tolerance = options_.tolerance;
  o.logging_type = ceres::SILENT;
  if (options_.formulation == Formulation::kMl && !target_blocks_.empty()) {
    o.linear_solver_type = ceres::DENSE_SCHUR;
    auto* ordering = new ceres::ParameterBlockOrdering;
    for (auto& t : target_blocks_) ordering->AddElementToGroup(t.data(), 0);
    for (auto& b : biases_) ordering->AddElementToGroup(b.data(), 1);
    o.linear_solver_ordering.reset(ordering);
  } else {
    o.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  }
  ceres::Solver::Summary summary;
  ceres::Solve(o, problem_.get(), &summary);
  VLOG(1) << summary.FullReport();
  return summary;
}

std::vector<int> BatchProblem::UsableMembers(const PlotGroup& group) {
  if (options_.model != ModelKind::kAbcm) return group.members;
  std::vector<int> usable;
  const double limit = DegToRad(options_.abcm_max_elevation_deg);
  for (int m : group.members) {
    const PlotGeometry& g = data_.plots[m];
    // The elevation in the frame the ABCM works in (platform frame of the
    // reported attitude), from the measured point.
    const double rho = std::hypot(g.abcm.x_measured.x(), g.abcm.x_measured.y());
    if (std::atan2(std::abs(g.abcm.x_measured.z()), rho) > limit || AbcmIsSingular(g.abcm)) {
      ++plots_excluded_abcm_;
      continue;
    }
    usable.push_back(m);
  }
  return usable;
}

double BatchProblem::BlockWeight(const DataBlock& block, double* squared_norm) const {
  std::vector<double*> params;
  problem_->GetParameterBlocksForResidualBlock(block.id, &params);
  const ceres::CostFunction* cost = problem_->GetCostFunctionForResidualBlock(block.id);
  std::vector<double> r(cost->num_residuals());
  CHECK(cost->Evaluate(params.data(), r.data(), nullptr));
  double s = 0;
  for (double v : r) s += v * v;
  if (squared_norm) *squared_norm = s;
  if (!loss_) return 1.0;
  double rho[3];
  loss_->Evaluate(s, rho);
  return rho[1];
}

int BatchProblem::RadarOfBlock(const double* block) const {
  const auto it = radar_of_block_.find(block);
  return it == radar_of_block_.end() ? -1 : it->second;
}

Eigen::Vector3d BatchProblem::TargetEcef(int block) const {
  return positions_[block].anchor_ecef +
         Eigen::Vector3d(target_blocks_[block][0], target_blocks_[block][1], target_blocks_[block][2]);
}

}  // namespace radreg
