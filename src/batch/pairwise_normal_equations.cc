#include "batch/pairwise_normal_equations.h"

#include <algorithm>
#include <cmath>

#include <glog/logging.h>

#include "batch/parallel_for.h"
#include "residuals/analytic_models.h"
#include "residuals/pairwise_residual_analytic.h"

namespace radreg {
namespace {

// Work items per chunk of the parallel accumulation (fixed: the chunking,
// hence the rounding, does not depend on the number of threads).
constexpr long kPairsPerChunk = 4096;
constexpr long kGroupsPerChunk = 256;

using RowJacobian = Eigen::Matrix<double, Eigen::Dynamic, kNumBiases>;

// The upper triangle of h += dᵀd (Reduce mirrors it): 84 multiply-adds
// instead of 147 for a diagonal block.
inline void AddGramUpper(const BiasJacobian& d, NormalEquationSums::Block* h) {
  for (int j = 0; j < kNumBiases; ++j)
    for (int i = 0; i <= j; ++i) (*h)(i, j) += d(0, i) * d(0, j) + d(1, i) * d(1, j) + d(2, i) * d(2, j);
}

}  // namespace

PairwiseNormalEquations::PairwiseNormalEquations(const CalibrationData& data, ModelKind model, int threads)
    : data_(data), model_(model), threads_(std::max(1, threads)), slot_of_radar_(data.radar_ids.size(), -1) {}

PairwiseNormalEquations::Pair PairwiseNormalEquations::MakePair(int plot_a, int plot_b,
                                                                const Eigen::Matrix3d& whitening) const {
  const PlotGeometry& a = data_.plots[plot_a];
  const PlotGeometry& b = data_.plots[plot_b];
  // Slots are renumbered in radar order by Finish(); until then they hold radars.
  return {{a.measured, a.attitude, {&a.abcm}},
          {b.measured, b.attitude, {&b.abcm}},
          a.radar,
          b.radar,
          whitening * a.ecef_from_enu,
          whitening * b.ecef_from_enu,
          whitening * (a.radar_ecef - b.radar_ecef)};
}

void PairwiseNormalEquations::AddPair(int plot_a, int plot_b, const Eigen::Matrix3d& whitening) {
  pairs_.push_back(MakePair(plot_a, plot_b, whitening));
}

void PairwiseNormalEquations::AddPairs(std::vector<std::pair<int, int>> plots,
                                       const std::function<Eigen::Matrix3d(int, int)>& whitening) {
  const size_t first = pairs_.size();
  pairs_.resize(first + plots.size());
  constexpr long kChunk = 4096;
  ParallelForChunks(ChunkCount(static_cast<long>(plots.size()), kChunk), threads_, [&](int c) {
    const size_t end = std::min(plots.size(), static_cast<size_t>(c + 1) * kChunk);
    for (size_t i = static_cast<size_t>(c) * kChunk; i < end; ++i) {
      const auto [a, b] = plots[i];
      pairs_[first + i] = MakePair(a, b, whitening(a, b));
    }
  });
}

void PairwiseNormalEquations::AddGroup(const std::vector<int>& plots, const Eigen::MatrixXd& whitening) {
  Group g;
  for (int m : plots) {
    g.members.push_back(&data_.plots[m]);
    g.slots.push_back(data_.plots[m].radar);
  }
  g.whitening = whitening;
  groups_.push_back(std::move(g));
}

void PairwiseNormalEquations::Finish() {
  std::vector<bool> used(data_.radar_ids.size(), false);
  for (const Pair& p : pairs_) used[p.slot_a] = used[p.slot_b] = true;
  for (const Group& g : groups_)
    for (int r : g.slots) used[r] = true;
  slot_radars_.clear();
  for (size_t r = 0; r < used.size(); ++r) {
    if (!used[r]) continue;
    slot_of_radar_[r] = static_cast<int>(slot_radars_.size());
    slot_radars_.push_back(static_cast<int>(r));
  }
  for (Pair& p : pairs_) {
    p.slot_a = slot_of_radar_[p.slot_a];
    p.slot_b = slot_of_radar_[p.slot_b];
  }

  for (Group& g : groups_)
    for (int& s : g.slots) s = slot_of_radar_[s];
  const int n = static_cast<int>(slot_radars_.size());
  set_num_residuals(kNumBiases * n + 1);
  mutable_parameter_block_sizes()->assign(n, kNumBiases);
}

template <class Model>
NormalEquations PairwiseNormalEquations::AccumulateModel(double const* const* bias,
                                                                                  bool jacobians) const {
  const int slots = static_cast<int>(slot_radars_.size());
  // What depends on the biases only: T_p2ENU of each (stabilised) radar.
  std::vector<AttitudeRotation> rotations(slots);
  for (int s = 0; s < slots; ++s) rotations[s] = AttitudeRotationAt(bias[s], ReportedAttitude{});

  const int pair_chunks = ChunkCount(static_cast<long>(pairs_.size()), kPairsPerChunk);
  const int group_chunks = ChunkCount(static_cast<long>(groups_.size()), kGroupsPerChunk);
  std::vector<NormalEquationSums> sums(pair_chunks + group_chunks, NormalEquationSums(jacobians ? slots : 0));
  ParallelForChunks(pair_chunks + group_chunks, threads_, [&](int chunk) {
    NormalEquationSums& out = sums[chunk];
    if (chunk < pair_chunks) {
      const long begin = chunk * kPairsPerChunk;
      const long end = std::min<long>(begin + kPairsPerChunk, static_cast<long>(pairs_.size()));
      BiasJacobian ja, jb;
      for (long i = begin; i < end; ++i) {
        const Pair& p = pairs_[i];
        const Eigen::Vector3d xa =
            Model::EnuFromPlot(p.a, bias[p.slot_a], &rotations[p.slot_a], jacobians ? &ja : nullptr);
        const Eigen::Vector3d xb =
            Model::EnuFromPlot(p.b, bias[p.slot_b], &rotations[p.slot_b], jacobians ? &jb : nullptr);
        const Eigen::Vector3d e = p.c + p.wa * xa - p.wb * xb;
        out.AddCost(e.squaredNorm());
        if (!jacobians) continue;
        const BiasJacobian da = p.wa * ja;
        const BiasJacobian db = -(p.wb * jb);
        AddGramUpper(da, &out.H(p.slot_a, p.slot_a));
        AddGramUpper(db, &out.H(p.slot_b, p.slot_b));
        if (p.slot_a < p.slot_b) {
          out.H(p.slot_a, p.slot_b).noalias() += da.transpose() * db;
        } else {
          out.H(p.slot_b, p.slot_a).noalias() += db.transpose() * da;
        }
        out.g[p.slot_a].noalias() += da.transpose() * e;
        out.g[p.slot_b].noalias() += db.transpose() * e;
      }
      return;
    }
    const long begin = (chunk - pair_chunks) * kGroupsPerChunk;
    const long end = std::min<long>(begin + kGroupsPerChunk, static_cast<long>(groups_.size()));
    for (long i = begin; i < end; ++i) {
      const Group& grp = groups_[i];
      const int n = static_cast<int>(grp.members.size());
      const int m = 3 * (n - 1);
      std::vector<BiasJacobian> j(n);
      std::vector<Eigen::Vector3d> x(n);
      for (int k = 0; k < n; ++k)
        x[k] = Model::EnuFromPlot(*grp.members[k], bias[grp.slots[k]], &rotations[grp.slots[k]],
                                  jacobians ? &j[k] : nullptr);
      const Eigen::Vector3d& origin = grp.members[0]->radar_ecef;
      const Eigen::Vector3d ref = EcefRelativeFromEnu(*grp.members[0], x[0], origin);
      Eigen::VectorXd d(m);
      for (int k = 1; k < n; ++k)
        d.segment<3>(3 * (k - 1)) = EcefRelativeFromEnu(*grp.members[k], x[k], origin) - ref;
      const Eigen::VectorXd e = grp.whitening * d;
      out.AddCost(e.squaredNorm());
      if (!jacobians) continue;
      // ∂e/∂β_k = W_k T_k ∂x_k (k >= 1), ∂e/∂β_0 = -(Σ W_k) T_0 ∂x_0.
      std::vector<RowJacobian> dk(n);
      Eigen::MatrixXd w_sum = Eigen::MatrixXd::Zero(m, 3);
      for (int k = 1; k < n; ++k) {
        const Eigen::MatrixXd wk = grp.whitening.middleCols(3 * (k - 1), 3);
        w_sum += wk;
        dk[k] = wk * (grp.members[k]->ecef_from_enu * j[k]);
      }
      dk[0] = -(w_sum * (grp.members[0]->ecef_from_enu * j[0]));
      for (int k = 0; k < n; ++k) {
        out.g[grp.slots[k]].noalias() += dk[k].transpose() * e;
        for (int l = 0; l < n; ++l) {
          if (grp.slots[k] <= grp.slots[l]) out.H(grp.slots[k], grp.slots[l]).noalias() += dk[k].transpose() * dk[l];
        }
      }
    }
  });

  return Reduce(sums, slots, jacobians);
}

NormalEquations PairwiseNormalEquations::Accumulate(double const* const* slot_biases,
                                                    bool /*jacobians*/) const {
  const int slots = static_cast<int>(slot_radars_.size());
  std::vector<double> at(static_cast<size_t>(slots) * kNumBiases);
  for (int s = 0; s < slots; ++s) std::copy(slot_biases[s], slot_biases[s] + kNumBiases, at.begin() + kNumBiases * s);
  const std::lock_guard<std::mutex> lock(kept_mutex_);
  if (at != kept_at_) {
    kept_ = model_ == ModelKind::kRotation ? AccumulateModel<RotationAnalytic>(slot_biases, true)
                                           : AccumulateModel<AbcmAnalytic>(slot_biases, true);
    kept_at_ = std::move(at);
  }
  return kept_;
}

bool PairwiseNormalEquations::Evaluate(double const* const* parameters, double* residuals,
                                       double** jacobians) const {
  const int slots = static_cast<int>(slot_radars_.size());
  bool want_jacobians = false;
  if (jacobians != nullptr)
    for (int s = 0; s < slots; ++s) want_jacobians |= jacobians[s] != nullptr;
  const NormalEquations ne = Accumulate(parameters, want_jacobians);
  if (!want_jacobians) {
    CostOnlyResidual(ne.squared_norm, slots, residuals);
    return true;
  }
  return CompressedResidual(ne, slots, residuals, jacobians);
}

}  // namespace radreg
