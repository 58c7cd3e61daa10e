#include "batch/batch_problem.h"

#include <atomic>
#include <cmath>

#include <glog/logging.h>

#include "batch/reduced/attitude_cache.h"
#include "batch/reduced/fixed_point_acceleration.h"
#include "batch/information.h"
#include "batch/reduced/pairwise_linearisation.h"
#include "batch/reduced/ml_normal_equations.h"
#include "batch/reduced/pairwise_normal_equations.h"
#include "util/parallel_for.h"
#include "batch/problem_blocks.h"
#include "util/input_error.h"
#include "model/angles.h"
#include "residuals/analytic_models.h"
#include "residuals/ml_residual.h"
#include "residuals/ml_residual_analytic.h"
#include "residuals/pairwise_residual.h"
#include "residuals/pairwise_residual_analytic.h"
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

ModelKind ParseAbcmLinearization(ModelKind model, const std::string& s) {
  if (s != "estimate" && s != "zero")
    throw InputError("--abcm_linearization: expected estimate or zero, got \"" + s + "\"");
  if (model == ModelKind::kRotation) return model;
  return s == "zero" ? ModelKind::kAbcmAboutZero : ModelKind::kAbcm;
}

const char* AbcmLinearizationName(ModelKind m) {
  switch (m) {
    case ModelKind::kRotation: return "";
    case ModelKind::kAbcm: return "estimate";
    case ModelKind::kAbcmAboutZero: return "zero";
  }
  return "";
}

const char* LossName(LossKind l) {
  switch (l) {
    case LossKind::kNone: return "none";
    case LossKind::kHuber: return "huber";
    case LossKind::kCauchy: return "cauchy";
  }
  return "?";
}

const char* PairwiseGeometryName(PairwiseGeometry g) {
  return g == PairwiseGeometry::kFused ? "fused" : "measured";
}

PairwiseGeometry ParsePairwiseGeometry(const std::string& s) {
  if (s == "fused") return PairwiseGeometry::kFused;
  if (s == "measured") return PairwiseGeometry::kMeasured;
  throw InputError("--pairwise_geometry: expected fused or measured, got \"" + s + "\"");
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
  if (kind == ModelKind::kAbcmAboutZero) return f(AbcmAboutZeroModel{});
  return f(AbcmModel{});
}

// The same with the analytic models of the fast path.
template <typename F>
auto WithAnalyticModel(ModelKind kind, F&& f) {
  if (kind == ModelKind::kRotation) return f(RotationAnalytic{});
  if (kind == ModelKind::kAbcmAboutZero) return f(AbcmAboutZeroAnalytic{});
  return f(AbcmAnalytic{});
}

// See Solve().
constexpr double kFastPathInitialTrustRegionRadius = 1e8;

// W = L^-1 for a 3x3 covariance L Lᵀ (WhiteningFromCovariance without
// dynamic matrices).
Eigen::Matrix3d Whitening3(const Eigen::Matrix3d& covariance) {
  const Eigen::LLT<Eigen::Matrix3d> llt(covariance);
  return llt.matrixL().solve(Eigen::Matrix3d::Identity());
}

}  // namespace

BatchProblem::BatchProblem(const CalibrationData& data, const Sensors& sensors,
                           const BatchOptions& options, const std::vector<BiasVector>& start)
    : data_(data), options_(options), loss_(MakeLoss(options)) {
  CHECK_EQ(start.size(), data.radar_ids.size());
  biases_ = start;
  fixed_.resize(data.radar_ids.size());
  for (size_t r = 0; r < data.radar_ids.size(); ++r) {
    const RadarSensor& s = sensors.radars[data.sensor_index[r]];
    fixed_[r] = s.fixed;
    for (int b = 0; b < kNumBiases; ++b)
      if (s.fixed[b]) biases_[r][b] = s.prior_mean[b];
  }
  ceres::Problem::Options problem_options = ProblemOptions();
  if (!options.reference_autodiff) {
    attitude_cache_ = std::make_unique<AttitudeCache>(&biases_);
    // The aggregated cost functions (no loss) compute their rotations
    // themselves; the per-plot functors share the cache's.
    if (loss_) problem_options.evaluation_callback = attitude_cache_.get();
  }
  problem_ = std::make_unique<ceres::Problem>(problem_options);
  for (size_t r = 0; r < biases_.size(); ++r) {
    problem_->AddParameterBlock(biases_[r].data(), kNumBiases);
    radar_of_block_[biases_[r].data()] = static_cast<int>(r);
  }
  if (options.formulation == Formulation::kMl) {
    AddMl();
  } else if (options.reference_autodiff) {
    AddPairwise();
  } else {
    AddPairwiseFast();
  }
  AddPriorsAndManifolds(sensors);
  Relinearise();
}

BatchProblem::~BatchProblem() = default;

void BatchProblem::AddMl() {
  const FlatGroups flat = FlatUsableGroups();
  const std::vector<int>& members = flat.members;
  const std::vector<std::pair<int, int>>& spans = flat.spans;
  const int blocks = static_cast<int>(spans.size());
  // Anchor of each target block: the mean of the positions its plots imply
  // at the start (in parallel: each is its own).
  std::vector<Eigen::Vector3d> anchors(blocks);
  constexpr long kChunk = 4096;
  ParallelForChunks(ChunkCount(blocks, kChunk), options_.threads, [&](int c) {
    const int end = std::min<long>(blocks, (c + 1) * kChunk);
    for (int k = static_cast<int>(c * kChunk); k < end; ++k) {
      const auto [first, n] = spans[k];
      Eigen::Vector3d sum = Eigen::Vector3d::Zero();
      const Eigen::Vector3d& origin = data_.plots[members[first]].radar_ecef;
      for (int i = first; i < first + n; ++i) {
        const PlotGeometry& g = data_.plots[members[i]];
        sum += WithModel(options_.model, [&](auto model) -> Eigen::Vector3d {
          return PlotEcefRelative<decltype(model)>(g, biases_[g.radar].data(), origin);
        });
      }
      anchors[k] = origin + sum / n;
    }
  });

  if (!options_.reference_autodiff && !loss_) {
    // The fast path without a loss: one cost function, targets inside
    // (batch/reduced/ml_normal_equations.h).
    if (blocks == 0) return;
    auto* reduced = new MlNormalEquations(data_, options_.model, options_.threads);
    reduced->Reserve(blocks, static_cast<long>(members.size()));
    reduced->AddGroups(members, spans, anchors);
    for (const auto& span : spans) plots_used_ += span.second;
    reduced->Finish();
    problem_->AddResidualBlock(reduced, nullptr, BiasBlocks(reduced->slot_radars()));
    ml_normal_ = reduced;
    return;
  }
  // One residual block per plot: target_blocks_ must not reallocate once
  // Ceres holds pointers into it.
  target_blocks_.assign(blocks, {0.0, 0.0, 0.0});
  positions_.resize(blocks);
  for (int block = 0; block < blocks; ++block) {
    const auto [first, n] = spans[block];
    positions_[block].anchor_ecef = anchors[block];
    double* target = target_blocks_[block].data();
    problem_->AddParameterBlock(target, 3);
    for (int i = first; i < first + n; ++i) {
      const int m = members[i];
      const PlotGeometry& g = data_.plots[m];
      ceres::CostFunction* cost =
          options_.reference_autodiff
              ? WithModel(options_.model,
                          [&](auto model) { return MlResidual<decltype(model)>::Create(g, positions_[block]); })
              : WithAnalyticModel(options_.model, [&](auto model) -> ceres::CostFunction* {
                  return new MlAnalyticResidual<decltype(model)>(g, positions_[block],
                                                                 attitude_cache_->rotation(g.radar));
                });
      data_blocks_.push_back(
          {problem_->AddResidualBlock(cost, loss_.get(), biases_[g.radar].data(), target), block, {m}});
      ++plots_used_;
    }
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
    if (FusedPairwise()) {
      // The linear model, re-linearised by Relinearise().
      std::vector<double*> blocks;
      for (int m : usable) blocks.push_back(biases_[data_.plots[m].radar].data());
      auto* cost = new LinearisedPairwiseResidual(n);
      linearised_.push_back(cost);
      data_blocks_.push_back({problem_->AddResidualBlock(cost, loss_.get(), blocks), -1, usable});
      plots_used_ += n;
      continue;
    }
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

void BatchProblem::AddPairwiseFast() {
  const FlatGroups flat = FlatUsableGroups();
  const std::vector<int>& members = flat.members;
  const std::vector<std::pair<int, int>>& spans = flat.spans;
  for (const auto& span : spans) plots_used_ += span.second;
  // The whitening of a group's differences, from its plots' noise at the
  // start (PlotEcefCovariance): fixed weights, as the reference.
  auto covariance = [&](int m) {
    const PlotGeometry& g = data_.plots[m];
    return PlotEcefCovarianceAnalytic(g, biases_[g.radar].data(), attitude_cache_->rotation(g.radar));
  };
  auto pair_whitening = [&](int a, int b) { return Whitening3(covariance(a) + covariance(b)); };
  const bool fused = FusedPairwise();
  auto group_whitening = [&](int first, int n) {
    // Stacked differences against the first radar share its noise.
    std::vector<Eigen::Matrix3d> cov;
    for (int k = 0; k < n; ++k) cov.push_back(covariance(members[first + k]));
    Eigen::MatrixXd c = Eigen::MatrixXd::Zero(3 * (n - 1), 3 * (n - 1));
    for (int i = 0; i < n - 1; ++i) {
      for (int j = 0; j < n - 1; ++j) c.block<3, 3>(3 * i, 3 * j) = cov[0];
      c.block<3, 3>(3 * i, 3 * i) += cov[i + 1];
    }
    return WhiteningFromCovariance(c);
  };

  if (!loss_) {
    // Every pair in one cost function (batch/reduced/pairwise_normal_equations.h).
    if (spans.empty()) return;
    auto* all = new PairwiseNormalEquations(data_, options_.model, options_.threads, fused);
    std::vector<std::pair<int, int>> pairs;
    for (const auto& [first, n] : spans) {
      if (n == 2) {
        pairs.emplace_back(members[first], members[first + 1]);
      } else {
        all->AddGroup(std::vector<int>(members.begin() + first, members.begin() + first + n),
                      fused ? Eigen::MatrixXd() : group_whitening(first, n));
      }
    }
    if (fused) {
      all->AddPairs(std::move(pairs), nullptr);
    } else {
      all->AddPairs(std::move(pairs), pair_whitening);
    }
    all->Finish();
    problem_->AddResidualBlock(all, nullptr, BiasBlocks(all->slot_radars()));
    pairwise_normal_ = all;
    return;
  }
  // A robust loss: one residual block per group, in group order.
  if (fused) {
    // The linear model, re-linearised by Relinearise().
    for (const auto& [first, n] : spans) {
      std::vector<int> usable(members.begin() + first, members.begin() + first + n);
      std::vector<double*> blocks;
      for (int m : usable) blocks.push_back(biases_[data_.plots[m].radar].data());
      auto* cost = new LinearisedPairwiseResidual(n);
      linearised_.push_back(cost);
      data_blocks_.push_back({problem_->AddResidualBlock(cost, loss_.get(), blocks), -1, std::move(usable)});
    }
    return;
  }
  std::vector<Eigen::Matrix3d> whitening(spans.size());
  constexpr long kChunk = 4096;
  ParallelForChunks(ChunkCount(static_cast<long>(spans.size()), kChunk), options_.threads, [&](int c) {
    const size_t end = std::min(spans.size(), static_cast<size_t>(c + 1) * kChunk);
    for (size_t i = static_cast<size_t>(c) * kChunk; i < end; ++i) {
      const auto [first, n] = spans[i];
      if (n == 2) whitening[i] = pair_whitening(members[first], members[first + 1]);
    }
  });
  for (size_t i = 0; i < spans.size(); ++i) {
    const auto [first, n] = spans[i];
    std::vector<int> usable(members.begin() + first, members.begin() + first + n);
    std::vector<double*> blocks;
    std::vector<const PlotGeometry*> plots;
    std::vector<const AttitudeRotation*> cached;
    for (int m : usable) {
      const PlotGeometry& g = data_.plots[m];
      blocks.push_back(biases_[g.radar].data());
      plots.push_back(&g);
      cached.push_back(attitude_cache_->rotation(g.radar));
    }
    ceres::CostFunction* cost = WithAnalyticModel(options_.model, [&](auto model) -> ceres::CostFunction* {
      using M = decltype(model);
      if (n == 2) return new PairwiseAnalyticResidual<M>(*plots[0], *plots[1], whitening[i], cached[0], cached[1]);
      return new PairwiseGroupAnalyticResidual<M>(plots, group_whitening(first, n), cached);
    });
    data_blocks_.push_back({problem_->AddResidualBlock(cost, loss_.get(), blocks), -1, std::move(usable)});
  }
}

void BatchProblem::AddPriorsAndManifolds(const Sensors& sensors) {
  for (size_t r = 0; r < biases_.size(); ++r) {
    const RadarSensor& s = sensors.radars[data_.sensor_index[r]];
    if (const auto prior = AddBiasPriorAndHold(problem_.get(), s, fixed_[r], biases_[r].data()))
      prior_blocks_.push_back(*prior);
  }
}

ceres::Solver::Summary BatchProblem::Solve() {
  ceres::Solver::Options o = BaseSolverOptions(options_);
  if (options_.formulation == Formulation::kMl && !target_blocks_.empty()) {
    o.linear_solver_type = ceres::DENSE_SCHUR;
    auto* ordering = new ceres::ParameterBlockOrdering;
    for (auto& t : target_blocks_) ordering->AddElementToGroup(t.data(), 0);
    for (auto& b : biases_) ordering->AddElementToGroup(b.data(), 1);
    o.linear_solver_ordering.reset(ordering);
  } else {
    o.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;
  }
  // The fast paths work in the biases alone (ML: the targets solved inside
  // each evaluation), where LM's default start (radius 1e4: damping 1e-4 of
  // the Jacobi-scaled diagonal) holds back the weak directions (eigenvalues
  // ~1e-6 of the largest) for some ten iterations while the radius grows;
  // starting near Gauss-Newton takes about half the iterations to the same
  // minimum (ML 10^5 plots: 5 instead of 10; pairwise 10^6 pairs: 7
  // instead of 11). A bad step is refused and the radius shrinks as usual.
  // The two starts stop LM at different points of the flat bottom; the
  // polish below takes both to the minimum.
  if (ml_normal_ != nullptr || pairwise_normal_ != nullptr)
    o.initial_trust_region_radius = kFastPathInitialTrustRegionRadius;
  if (FusedPairwise()) {
    // A linear model each outer iteration (every path alike).
    o.initial_trust_region_radius = kFastPathInitialTrustRegionRadius;
    return SolveFusedPairwise(o);
  }
  ceres::Solver::Summary summary;
  ceres::Solve(o, problem_.get(), &summary);
  // Then to the minimum itself (problem_blocks.h: LM stops where the cost
  // can no longer tell points apart, ~1e-6 sigma short of it).
  if (summary.IsSolutionUsable()) polish_ = PolishMinimum(problem_.get(), options_.threads);
  solved_ = true;
  // The cache may hold a rejected trial point: bring it to the solution.
  if (attitude_cache_) attitude_cache_->Update();
  VLOG(1) << summary.FullReport();
  return summary;
}

void BatchProblem::SetBiases(const std::vector<BiasVector>& biases) {
  CHECK_EQ(biases.size(), biases_.size());
  for (size_t r = 0; r < biases_.size(); ++r)
    for (int b = 0; b < kNumBiases; ++b)
      if (!fixed_[r][b]) biases_[r][b] = biases[r][b];
  if (attitude_cache_) attitude_cache_->Update();
  Relinearise();
}

int BatchProblem::zenith_undecidable_groups() const {
  if (pairwise_normal_ != nullptr) return pairwise_normal_->zenith_undecidable();
  return zenith_undecidable_;
}

void BatchProblem::Relinearise() {
  if (!FusedPairwise()) return;
  if (pairwise_normal_ != nullptr) {
    std::vector<const double*> slots;
    for (int r : pairwise_normal_->slot_radars()) slots.push_back(biases_[r].data());
    pairwise_normal_->Relinearise(slots.data());
    return;
  }
  if (attitude_cache_) attitude_cache_->Update();
  std::atomic<int> undecidable{0};
  auto one = [&](size_t i) {
    const std::vector<int>& plots = data_blocks_[i].plots;
    std::vector<const PlotGeometry*> members;
    std::vector<const double*> bias;
    std::vector<const AttitudeRotation*> cached;
    for (int m : plots) {
      const PlotGeometry& g = data_.plots[m];
      members.push_back(&g);
      bias.push_back(biases_[g.radar].data());
      if (attitude_cache_) cached.push_back(attitude_cache_->rotation(g.radar));
    }
    GroupLinearisation lin =
        options_.reference_autodiff
            ? WithModel(options_.model,
                        [&](auto model) { return LineariseGroupReference<decltype(model)>(members, bias); })
            : WithAnalyticModel(options_.model, [&](auto model) {
                return LineariseGroupFused<decltype(model)>(members, bias, cached);
              });
    if (lin.zenith_undecidable) ++undecidable;  // zero rows: left out
    linearised_[i]->Set(std::move(lin), bias);
  };
  if (options_.reference_autodiff) {
    // The reference: serially, as radreg before the fast path.
    for (size_t i = 0; i < data_blocks_.size(); ++i) one(i);
    zenith_undecidable_ = undecidable;
    return;
  }
  constexpr long kChunk = 1024;
  ParallelForChunks(ChunkCount(static_cast<long>(data_blocks_.size()), kChunk), options_.threads, [&](int c) {
    const size_t end = std::min(data_blocks_.size(), static_cast<size_t>(c + 1) * kChunk);
    for (size_t i = static_cast<size_t>(c) * kChunk; i < end; ++i) one(i);
  });
  zenith_undecidable_ = undecidable;
}

ceres::Solver::Summary BatchProblem::SolveFusedPairwise(const ceres::Solver::Options& o) {
  // Each outer iteration: the linear model at the current biases (set by
  // the constructor, SetBiases or the previous iteration) solved by LM and
  // the polish (its exact minimum: the Gauss-Newton step with W and J̃
  // held, the priors and held biases as Ceres has them), then re-linearised
  // at the new biases. Stops at the fixed point (batch_problem.h).
  //
  // A large problem (the aggregated path) first runs the same iteration on
  // a sample of about BatchOptions::pairwise_sample_pairs pairs, scaled to
  // the whole, until its step is below kPairwiseSampleTolerance: from the
  // prior mean (at 10⁶ pairs ~5·10³ σ away) to within a few σ of the
  // fixed point at a fifteenth of a pass each. The whole then starts
  // there, its own start linearisation never made (it is made only when
  // used, PairwiseNormalEquations::Relinearise). Only the start changes:
  // the fixed point and the stopping rule are the whole problem's.
  ceres::Solver::Summary total;
  bool have_total = false;
  bool converged = false;
  double last_step = 0.0;
  pairwise_outer_iterations_ = 0;
  pairwise_sample_iterations_ = 0;
  // BatchOptions::max_iterations bounds the LM iterations of all the
  // outer iterations together.
  int lm_iterations = 0;
  // The outer iterations on the linear model that relinearise() makes,
  // until a step below the tolerance (the sample's or the whole's); false
  // when a solve was not usable.
  const auto iterate = [&](bool sample, int* outer_count, const std::function<void()>& relinearise) {
    const double tolerance = sample ? std::max(kPairwiseSampleTolerance, options_.pairwise_tolerance_sigma)
                                     : options_.pairwise_tolerance_sigma;
    double relaxation = 1.0;
    AndersonAcceleration acceleration(kPairwiseAccelerationMemory);
    bool accelerated = false;  // the current iterate was extrapolated
    converged = false;
    for (int outer = 0; outer < kMaxPairwiseOuterIterations && lm_iterations < options_.max_iterations; ++outer) {
      const std::vector<BiasVector> before = biases_;
      const BiasInformation info = ComputeBiasInformation(*this);
      ceres::Solver::Options inner = o;
      inner.max_num_iterations = options_.max_iterations - lm_iterations;
      ceres::Solver::Summary summary;
      ceres::Solve(inner, problem_.get(), &summary);
      lm_iterations += std::max(1, static_cast<int>(summary.iterations.size()) - 1);
      ++*outer_count;
      if (!have_total) {
        total = summary;
        have_total = true;
      } else {
        const double initial = total.initial_cost;
        // Iteration 0 of a later solve is the previous one's end.
        std::vector<ceres::IterationSummary> iterations = std::move(total.iterations);
        iterations.insert(iterations.end(), summary.iterations.begin() + (summary.iterations.empty() ? 0 : 1),
                          summary.iterations.end());
        total = summary;
        total.iterations = std::move(iterations);
        total.initial_cost = initial;
      }
      if (!summary.IsSolutionUsable()) return false;
      polish_ = PolishMinimum(problem_.get(), options_.threads);
      const int n = kNumBiases * static_cast<int>(biases_.size());
      Eigen::VectorXd x(n), g(n);
      for (size_t r = 0; r < biases_.size(); ++r)
        for (int b = 0; b < kNumBiases; ++b) {
          x[kNumBiases * r + b] = before[r][b];
          g[kNumBiases * r + b] = biases_[r][b];
        }
      const Eigen::MatrixXd metric = info.data + info.prior;
      const Eigen::VectorXd delta = g - x;
      const double step = std::sqrt(std::max(0.0, delta.dot(metric * delta)));
      // Near the fixed point the map contracts and the full step is taken.
      // Where it does not (gross errors: a pair of plots of two targets fuses
      // to a point of neither), a step longer than the last is halved, and
      // the relaxation stays until the steps shrink again.
      // (Only steps of more than 1 σ: below, rounding and the contraction's
      // own wobble decide which of two tiny steps is the longer.)
      // A step that grew after an accelerated one (x extrapolated from the
      // history, fixed_point_acceleration.h) only restarts the history from
      // here: the plain step decides.
      const bool grew = outer > 0 && step > last_step;
      if (step <= 1.0) {
        relaxation = 1.0;
      } else if (grew && !accelerated) {
        relaxation = std::max(relaxation / 2, 1.0 / 64);
      }
      converged = step < tolerance;
      VLOG(1) << "pairwise fixed point" << (sample ? " (sample)" : "")
              << ", outer iteration " << *outer_count << ": step " << step << " sigma"
              << (accelerated ? " (from an accelerated iterate)" : "");
      if (grew || relaxation < 1.0) acceleration.Reset();
      // The next iterate: F(x) itself (biases_) when converged, else the
      // relaxed step or the accelerated one.
      Eigen::VectorXd next = g;
      accelerated = false;
      if (!converged) {
        if (relaxation < 1.0) {
          next = x + relaxation * (g - x);
        } else if (options_.pairwise_accelerate) {
          next = acceleration.Next(x, g, metric);
          accelerated = acceleration.history() > 1;
        }
      }
      for (size_t r = 0; r < biases_.size(); ++r)
        for (int b = 0; b < kNumBiases; ++b)
          if (!fixed_[r][b]) biases_[r][b] = next[kNumBiases * r + b];
      last_step = step;
      // At the fixed point the aggregated path keeps the linear model it
      // has (at x, less than 1e-8 σ from the solution g in the information
      // metric): a pass over the pairs re-linearised at g would change the
      // information and the cost there only by that step's first-order
      // effect (~1e-8 of a σ's worth), the estimate not at all. The
      // per-block paths re-linearise, for their robust weights.
      if (converged && pairwise_normal_ != nullptr && !sample) break;
      relinearise();
      if (converged) break;
    }
    return true;
  };
  const int stride = pairwise_normal_ != nullptr ? pairwise_normal_->SampleStride(options_.pairwise_sample_pairs) : 1;
  bool usable = true;
  if (stride > 1) {
    const auto sample = [&] {
      std::vector<const double*> slots;
      for (int r : pairwise_normal_->slot_radars()) slots.push_back(biases_[r].data());
      pairwise_normal_->RelineariseSampled(slots.data(), stride);
    };
    sample();  // in place of the start's linearisation
    // Its last step re-linearises the whole (pending: made when used).
    usable = iterate(true, &pairwise_sample_iterations_, [&] {
      if (converged) {
        Relinearise();
      } else {
        sample();
      }
    });
    if (usable && !converged) Relinearise();  // out of iterations: the whole from here
    last_step = 0.0;
  }
  if (usable) iterate(false, &pairwise_outer_iterations_, [&] { Relinearise(); });
  solved_ = true;
  if (attitude_cache_) attitude_cache_->Update();
  if (total.IsSolutionUsable()) {
    // The cost at the solution is the re-linearised model's there.
    double cost = 0.0;
    problem_->Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr);
    total.final_cost = cost;
    if (converged) {
      total.termination_type = ceres::CONVERGENCE;
      total.message = "pairwise (fused geometry): fixed point in " + std::to_string(pairwise_outer_iterations_) +
                      " outer iterations" +
                      (pairwise_sample_iterations_ > 0
                           ? " (from " + std::to_string(pairwise_sample_iterations_) + " on a sample of 1/" +
                                 std::to_string(stride) + " of the pairs)"
                           : std::string()) +
                      "; last: " + total.message;
    } else {
      total.termination_type = ceres::NO_CONVERGENCE;
      total.message = "pairwise (fused geometry): no fixed point in " + std::to_string(pairwise_outer_iterations_) +
                      " outer iterations and " + std::to_string(lm_iterations) +
                      " Levenberg-Marquardt iterations (last step " + std::to_string(last_step) + " sigma)";
    }
  }
  VLOG(1) << total.FullReport();
  return total;
}

std::vector<double*> BatchProblem::BiasBlocks(const std::vector<int>& radars) {
  std::vector<double*> blocks;
  for (int r : radars) blocks.push_back(biases_[r].data());
  return blocks;
}

bool BatchProblem::Usable(const PlotGeometry& g) const {
  if (!IsAbcm(options_.model)) return true;
  // The model's rule (model/measurement.h, as the filters apply it): the
  // elevation in the frame the ABCM works in (platform frame of the
  // reported attitude), from the measured point, and not singular.
  return AbcmUsable(g.abcm, DegToRad(options_.abcm_max_elevation_deg));
}

BatchProblem::FlatGroups BatchProblem::FlatUsableGroups() {
  FlatGroups flat;
  flat.members.reserve(data_.plots.size());
  const bool abcm = IsAbcm(options_.model);
  for (const PlotGroup& g : data_.groups) {
    const int first = static_cast<int>(flat.members.size());
    if (abcm) {
      for (int m : UsableMembers(g)) flat.members.push_back(m);
    } else {
      flat.members.insert(flat.members.end(), g.members.begin(), g.members.end());  // all usable
    }
    const int n = static_cast<int>(flat.members.size()) - first;
    if (n < 2) {
      ++single_radar_groups_;
      flat.members.resize(first);
      continue;
    }
    ++multi_radar_groups_;
    flat.spans.emplace_back(first, n);
  }
  return flat;
}

std::vector<int> BatchProblem::UsableMembers(const PlotGroup& group) {
  if (!IsAbcm(options_.model)) return group.members;
  std::vector<int> usable;
  for (int m : group.members) {
    if (!Usable(data_.plots[m])) {
      ++plots_excluded_abcm_;
      continue;
    }
    usable.push_back(m);
  }
  return usable;
}

double BatchProblem::BlockWeight(const DataBlock& block, double* squared_norm) const {
  // Reused between calls (one per data block in RunBatch's listing).
  thread_local std::vector<double*> params;
  thread_local std::vector<double> r;
  problem_->GetParameterBlocksForResidualBlock(block.id, &params);
  const ceres::CostFunction* cost = problem_->GetCostFunctionForResidualBlock(block.id);
  r.resize(cost->num_residuals());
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
  if (ml_normal_ != nullptr) return ml_normal_->TargetEcef(block);
  return positions_[block].anchor_ecef +
         Eigen::Vector3d(target_blocks_[block][0], target_blocks_[block][1], target_blocks_[block][2]);
}

}  // namespace radreg
