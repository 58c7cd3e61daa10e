#include "batch/reduced/pairwise_normal_equations.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <type_traits>

#include <glog/logging.h>

#include "batch/reduced/pairwise_linearisation.h"
#include "util/parallel_for.h"
#include "residuals/analytic_models.h"
#include "residuals/pairwise_residual_analytic.h"

namespace radreg {
namespace {

// Work items per chunk of the parallel accumulation (fixed: the chunking,
// hence the rounding, does not depend on the number of threads).
constexpr long kPairsPerChunk = 4096;
constexpr long kGroupsPerChunk = 256;

using RowJacobian = Eigen::Matrix<double, Eigen::Dynamic, kNumBiases>;

// Pairs stacked before their rows are multiplied into H: 96 x 14 rows, 10 kB.
constexpr int kPairsPerProduct = 32;

// The Jacobian rows and residuals of up to kPairsPerProduct pairs of one
// (slot_a, slot_b), added to a chunk's sums as H += JᵀJ, g += Jᵀe.
struct PairRows {
  PairRows(int a, int b) : slot_a(a), slot_b(b) {}
  void AddTo(NormalEquationSums* out) {
    if (pairs == 0) return;
    const int m = 3 * pairs;
    // Dynamic-size views, so that Eigen takes its matrix-product kernel.
    const Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> jm(
        j.data(), m, 2 * kNumBiases);
    const Eigen::Map<const Eigen::VectorXd> em(e.data(), m);
    // H = JᵀJ: its lower triangle by Eigen's symmetric rank update (half a
    // general product's work), mirrored.
    Eigen::Matrix<double, 2 * kNumBiases, 2 * kNumBiases> h = Eigen::Matrix<double, 2 * kNumBiases, 2 * kNumBiases>::Zero();
    h.selfadjointView<Eigen::Lower>().rankUpdate(jm.transpose());
    h.triangularView<Eigen::StrictlyUpper>() = h.transpose();
    Eigen::Matrix<double, 2 * kNumBiases, 1> g;
    g.noalias() = jm.transpose() * em;
    out->H(slot_a, slot_a) += h.topLeftCorner<kNumBiases, kNumBiases>();
    out->H(slot_b, slot_b) += h.bottomRightCorner<kNumBiases, kNumBiases>();
    if (slot_a < slot_b) {
      out->H(slot_a, slot_b) += h.topRightCorner<kNumBiases, kNumBiases>();
    } else {
      out->H(slot_b, slot_a) += h.bottomLeftCorner<kNumBiases, kNumBiases>();
    }
    out->g[slot_a] += g.head<kNumBiases>();
    out->g[slot_b] += g.tail<kNumBiases>();
    pairs = 0;
  }
  int slot_a, slot_b;
  int pairs = 0;
  Eigen::Matrix<double, 3 * kPairsPerProduct, 2 * kNumBiases, Eigen::RowMajor> j;
  Eigen::Matrix<double, 3 * kPairsPerProduct, 1> e;
};

// What one evaluation needs of the biases alone, per radar slot: T_p2ENU of
// a stabilised platform and the direction cosines of (Δθ, Δε).
struct SlotFrames {
  std::vector<AttitudeRotation> rotations;
  std::vector<DirectionCosines> angle_biases;
  SlotFrames(double const* const* bias, int slots) : rotations(slots), angle_biases(slots) {
    for (int s = 0; s < slots; ++s) {
      rotations[s] = AttitudeRotationAt(bias[s], ReportedAttitude{});
      angle_biases[s] = DirectionCosinesOf(bias[s][kAzimuth], bias[s][kElevation]);
    }
  }
};

}  // namespace

template <class Model>
bool PairwiseNormalEquations::ZenithBranchOf(const Pair& p, double const* const* bias,
                                             const AttitudeRotation* rotations, BiasJacobian* ja, BiasJacobian* jb,
                                             Eigen::Vector3d* xa, Eigen::Vector3d* xb) const {
  const double* ba = bias[p.slot_a];
  const double* bb = bias[p.slot_b];
  if (!NeedsZenithBranch(*p.a.plot, ba) && !NeedsZenithBranch(*p.b.plot, bb)) return false;
  std::vector<PlotGeometry> storage;
  std::vector<const PlotGeometry*> resolved;
  if (!pairwise_internal::ResolveBranches<Model>({p.a.plot, p.b.plot}, {ba, bb},
                                                 {&rotations[p.slot_a], &rotations[p.slot_b]}, &storage,
                                                 &resolved)) {
    xa->setConstant(std::numeric_limits<double>::quiet_NaN());
    return true;
  }
  *xa = Model::EnuFromPlot(*resolved[0], ba, &rotations[p.slot_a], ja);
  *xb = Model::EnuFromPlot(*resolved[1], bb, &rotations[p.slot_b], jb);
  return true;
}

template <class Model>
bool PairwiseNormalEquations::GroupZenithBranches(const Group& grp, double const* const* bias,
                                                  const AttitudeRotation* rotations,
                                                  std::vector<PlotGeometry>* storage,
                                                  std::vector<const PlotGeometry*>* resolved) const {
  const int n = static_cast<int>(grp.members.size());
  std::vector<const double*> b(n);
  std::vector<const AttitudeRotation*> cached(n);
  for (int k = 0; k < n; ++k) {
    b[k] = bias[grp.slots[k]];
    cached[k] = &rotations[grp.slots[k]];
  }
  if (!AnyNeedsZenithBranch(grp.members, b)) {
    *resolved = grp.members;
    return true;
  }
  return pairwise_internal::ResolveBranches<Model>(grp.members, b, cached, storage, resolved);
}

PairwiseNormalEquations::PairwiseNormalEquations(const CalibrationData& data, ModelKind model, int threads,
                                                 bool fused)
    : data_(data),
      model_(model),
      threads_(std::max(1, threads)),
      fused_(fused),
      slot_of_radar_(data.radar_ids.size(), -1) {}

PairwiseNormalEquations::Pair PairwiseNormalEquations::MakePair(int plot_a, int plot_b,
                                                                const Eigen::Matrix3d& whitening) const {
  const PlotGeometry& a = data_.plots[plot_a];
  const PlotGeometry& b = data_.plots[plot_b];
  // Slots are renumbered in radar order by Finish(); until then they hold radars.
  auto view = [](const PlotGeometry& g) -> PlotView {
    return {&g,
            g.measured.range,
            DirectionCosinesOf(g.measured.azimuth, g.measured.elevation),
            {g.sigma[0], g.sigma[1], g.sigma[2]},
            g.measured.elevation,
            g.attitude.stabilized};
  };
  if (fused_) return {view(a), view(b), a.radar, b.radar, a.ecef_from_enu, b.ecef_from_enu, a.radar_ecef - b.radar_ecef};
  return {view(a),
          view(b),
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
  pairs_.resize(first + plots.size());  // default-initialised (BulkAllocator): the loop below touches first
  constexpr long kChunk = 4096;
  ParallelForChunks(ChunkCount(static_cast<long>(plots.size()), kChunk), threads_, [&](int c) {
    const size_t end = std::min(plots.size(), static_cast<size_t>(c + 1) * kChunk);
    for (size_t i = static_cast<size_t>(c) * kChunk; i < end; ++i) {
      const auto [a, b] = plots[i];
      // Fused: the weights are the linearisation's (W unused, left identity).
      pairs_[first + i] = MakePair(a, b, whitening ? whitening(a, b) : Eigen::Matrix3d::Identity());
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
                                                                                  bool jacobians,
                                                                                  int* zenith_undecidable) const {
  const int slots = static_cast<int>(slot_radars_.size());
  SlotFrames frames(bias, slots);  // what depends on the biases only
  std::vector<AttitudeRotation>& rotations = frames.rotations;
  const std::vector<DirectionCosines>& angle_biases = frames.angle_biases;
  // A plot's position in its radar's ENU frame (and ∂/∂β into *d): the
  // rotation model from the kept direction cosines, no sine per plot.
  auto enu = [&](const PlotView& v, int slot, BiasJacobian* d) -> Eigen::Vector3d {
    if constexpr (std::is_same_v<Model, RotationAnalytic>) {
      static const ReportedAttitude kStabilized{};
      return RotationAnalytic::EnuFromPlatformPoint(
          PlatformFromMeasurement(v.range, v.direction, angle_biases[slot], bias[slot]),
          v.stabilized ? kStabilized : v.plot->attitude, bias[slot], &rotations[slot], d);
    } else {
      return Model::EnuFromPlot(*v.plot, bias[slot], &rotations[slot], d);
    }
  };

  const int pair_chunks = ChunkCount(static_cast<long>(pairs_.size()), kPairsPerChunk);
  const int group_chunks = ChunkCount(static_cast<long>(groups_.size()), kGroupsPerChunk);
  std::vector<NormalEquationSums> sums(pair_chunks + group_chunks, NormalEquationSums(jacobians ? slots : 0));
  std::vector<int> undecidable(pair_chunks + group_chunks, 0);  // at the zenith (residuals/zenith_branch.h)
  ParallelForChunks(pair_chunks + group_chunks, threads_, [&](int chunk) {
    NormalEquationSums& out = sums[chunk];
    if (chunk < pair_chunks) {
      const long begin = chunk * kPairsPerChunk;
      const long end = std::min<long>(begin + kPairsPerChunk, static_cast<long>(pairs_.size()));
      BiasJacobian ja, jb;
      // The pairs' Jacobian rows [∂e/∂β_a | ∂e/∂β_b] and residuals, stacked
      // per radar pair and added to H and g kPairsPerProduct at a time as
      // one matrix product (Eigen's blocked, vectorised kernel instead of
      // 3 x 14 x 14 scalar products per pair).
      std::vector<PairRows> stacks;
      auto stack_for = [&](int sa, int sb) -> PairRows& {
        for (PairRows& r : stacks)
          if (r.slot_a == sa && r.slot_b == sb) return r;
        stacks.emplace_back(sa, sb);
        return stacks.back();
      };
      for (long i = begin; i < end; ++i) {
        const Pair& p = pairs_[i];
        Eigen::Vector3d xa, xb;
        if (!ZenithBranchOf<Model>(p, bias, rotations.data(), jacobians ? &ja : nullptr, jacobians ? &jb : nullptr,
                                   &xa, &xb)) {
          xa = enu(p.a, p.slot_a, jacobians ? &ja : nullptr);
          xb = enu(p.b, p.slot_b, jacobians ? &jb : nullptr);
        } else if (!xa.allFinite()) {
          ++undecidable[chunk];  // left out
          continue;
        }
        const Eigen::Vector3d e = p.c + p.wa * xa - p.wb * xb;
        out.AddCost(e.squaredNorm());
        if (!jacobians) continue;
        PairRows& rows = stack_for(p.slot_a, p.slot_b);
        const int row = 3 * rows.pairs;
        rows.j.block<3, kNumBiases>(row, 0).noalias() = p.wa * ja;
        rows.j.block<3, kNumBiases>(row, kNumBiases).noalias() = -(p.wb * jb);
        rows.e.segment<3>(row) = e;
        if (++rows.pairs == kPairsPerProduct) rows.AddTo(&out);
      }
      for (PairRows& rows : stacks) rows.AddTo(&out);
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
      std::vector<PlotGeometry> storage;
      std::vector<const PlotGeometry*> resolved;
      if (!GroupZenithBranches<Model>(grp, bias, rotations.data(), &storage, &resolved)) {
        ++undecidable[chunk];  // left out
        continue;
      }
      for (int k = 0; k < n; ++k)
        x[k] = Model::EnuFromPlot(*resolved[k], bias[grp.slots[k]], &rotations[grp.slots[k]],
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
  *zenith_undecidable = std::accumulate(undecidable.begin(), undecidable.end(), 0);
  return Reduce(sums, slots, jacobians);
}

template <class Model>
NormalEquations PairwiseNormalEquations::AccumulateFused(double const* const* bias, int stride,
                                                         int* zenith_undecidable) const {
  const int slots = static_cast<int>(slot_radars_.size());
  SlotFrames frames(bias, slots);  // what depends on the biases only
  std::vector<AttitudeRotation>& rotations = frames.rotations;
  const std::vector<DirectionCosines>& angle_biases = frames.angle_biases;
  // The rotation model's pair of two stabilised plots away from the zenith
  // from the pair record alone (the common case; RotationPlotInputs): the
  // same steps as LinearisePairFused on the plots, without reading them.
  auto compact = [&](const Pair& p) {
    if constexpr (!pairwise_internal::kIsRotation<Model>) {
      return false;
    } else {
      auto plain = [&](const PlotView& v, int slot) {
        return v.stabilized && PlotReadings(v.elevation, v.sigma[2], bias[slot]) == DirectionReadings::kPlain;
      };
      return plain(p.a, p.slot_a) && plain(p.b, p.slot_b);
    }
  };
  const int pair_chunks = ChunkCount(static_cast<long>(pairs_.size()), kPairsPerChunk);
  const int group_chunks = ChunkCount(static_cast<long>(groups_.size()), kGroupsPerChunk);
  std::vector<NormalEquationSums> sums(pair_chunks + group_chunks, NormalEquationSums(slots));
  std::vector<int> undecidable(pair_chunks + group_chunks, 0);  // at the zenith (residuals/zenith_branch.h)
  // A sample: the chunks k * stride of the pairs' and of the groups'.
  const bool sampled = stride > 1;
  ParallelForChunks(pair_chunks + group_chunks, threads_, [&](int chunk) {
    NormalEquationSums& out = sums[chunk];
    if (sampled && (chunk < pair_chunks ? chunk : chunk - pair_chunks) % stride != 0) return;
    if (chunk < pair_chunks) {
      const long begin = chunk * kPairsPerChunk;
      const long end = std::min<long>(begin + kPairsPerChunk, static_cast<long>(pairs_.size()));
      std::vector<PairRows> stacks;
      auto stack_for = [&](int sa, int sb) -> PairRows& {
        for (PairRows& r : stacks)
          if (r.slot_a == sa && r.slot_b == sb) return r;
        stacks.emplace_back(sa, sb);
        return stacks.back();
      };
      Eigen::Vector3d e;
      PairJacobian ja, jb;
      for (long i = begin; i < end; ++i) {
        const Pair& p = pairs_[i];
        if (compact(p)) {
          // Origin: radar b's position (as LinearisePairFused takes it).
          LinearisePairFusedRotation({p.a.range, p.a.direction, p.a.sigma, &p.wa, p.c},
                                     {p.b.range, p.b.direction, p.b.sigma, &p.wb, Eigen::Vector3d::Zero()},
                                     bias[p.slot_a], bias[p.slot_b], angle_biases[p.slot_a], angle_biases[p.slot_b],
                                     rotations[p.slot_a], rotations[p.slot_b], &e, &ja, &jb);
        } else if (!LinearisePairFused<Model>(*p.a.plot, *p.b.plot, bias[p.slot_a], bias[p.slot_b],
                                              &rotations[p.slot_a], &rotations[p.slot_b], &e, &ja, &jb)) {
          ++undecidable[chunk];  // left out
          continue;
        }
        out.AddCost(e.squaredNorm());
        PairRows& rows = stack_for(p.slot_a, p.slot_b);
        const int row = 3 * rows.pairs;
        rows.j.block<3, kNumBiases>(row, 0) = ja;
        rows.j.block<3, kNumBiases>(row, kNumBiases) = jb;
        rows.e.segment<3>(row) = e;
        if (++rows.pairs == kPairsPerProduct) rows.AddTo(&out);
      }
      for (PairRows& rows : stacks) rows.AddTo(&out);
      return;
    }
    const long begin = (chunk - pair_chunks) * kGroupsPerChunk;
    const long end = std::min<long>(begin + kGroupsPerChunk, static_cast<long>(groups_.size()));
    std::vector<const double*> b;
    std::vector<const AttitudeRotation*> cached;
    for (long i = begin; i < end; ++i) {
      const Group& grp = groups_[i];
      const int n = static_cast<int>(grp.members.size());
      b.resize(n);
      cached.resize(n);
      for (int k = 0; k < n; ++k) {
        b[k] = bias[grp.slots[k]];
        cached[k] = &rotations[grp.slots[k]];
      }
      const GroupLinearisation lin = LineariseGroupFused<Model>(grp.members, b, cached);
      if (lin.zenith_undecidable) {
        ++undecidable[chunk];  // left out
        continue;
      }
      out.AddCost(lin.e.squaredNorm());
      for (int k = 0; k < n; ++k) {
        out.g[grp.slots[k]].noalias() += lin.jacobians[k].transpose() * lin.e;
        for (int l = 0; l < n; ++l)
          if (grp.slots[k] <= grp.slots[l])
            out.H(grp.slots[k], grp.slots[l]).noalias() += lin.jacobians[k].transpose() * lin.jacobians[l];
      }
    }
  });
  *zenith_undecidable = std::accumulate(undecidable.begin(), undecidable.end(), 0);
  if (!sampled) return Reduce(sums, slots, true);
  // The pairs' and the groups' sums each scaled to their whole: items in
  // all / sampled.
  NormalEquations ne;
  const int n = kNumBiases * slots;
  ne.jtj = Eigen::MatrixXd::Zero(n, n);
  ne.jtr = Eigen::VectorXd::Zero(n);
  ne.squared_norm = 0.0;
  for (const bool pair : {true, false}) {
    const int first = pair ? 0 : pair_chunks, chunks = pair ? pair_chunks : group_chunks;
    const long items = pair ? static_cast<long>(pairs_.size()) : static_cast<long>(groups_.size());
    const long per_chunk = pair ? kPairsPerChunk : kGroupsPerChunk;
    long taken = 0;
    for (int c = 0; c < chunks; c += stride) taken += std::min<long>(per_chunk, items - c * per_chunk);
    if (taken == 0) continue;
    const NormalEquations part =
        Reduce(std::vector<NormalEquationSums>(sums.begin() + first, sums.begin() + first + chunks), slots, true);
    const double scale = static_cast<double>(items) / static_cast<double>(taken);
    ne.jtj += scale * part.jtj;
    ne.jtr += scale * part.jtr;
    ne.squared_norm += scale * part.squared_norm;
  }
  return ne;
}

void PairwiseNormalEquations::SetLinearisationPoint(double const* const* slot_biases) {
  const int slots = static_cast<int>(slot_radars_.size());
  linear_at_.resize(static_cast<size_t>(slots) * kNumBiases);
  for (int s = 0; s < slots; ++s)
    std::copy(slot_biases[s], slot_biases[s] + kNumBiases, linear_at_.begin() + kNumBiases * s);
}

NormalEquations PairwiseNormalEquations::FusedAtLinearisationPoint(int stride) const {
  const int slots = static_cast<int>(slot_radars_.size());
  std::vector<const double*> at(slots);
  for (int s = 0; s < slots; ++s) at[s] = linear_at_.data() + kNumBiases * s;
  int* u = &zenith_undecidable_;
  return model_ == ModelKind::kRotation        ? AccumulateFused<RotationAnalytic>(at.data(), stride, u)
         : model_ == ModelKind::kAbcmAboutZero ? AccumulateFused<AbcmAboutZeroAnalytic>(at.data(), stride, u)
                                               : AccumulateFused<AbcmAnalytic>(at.data(), stride, u);
}

void PairwiseNormalEquations::Relinearise(double const* const* slot_biases) {
  CHECK(fused_);
  const std::lock_guard<std::mutex> lock(kept_mutex_);
  SetLinearisationPoint(slot_biases);
  pending_ = true;
}

void PairwiseNormalEquations::LinearisePending() const {
  if (!pending_) return;
  linear_ = FusedAtLinearisationPoint(1);
  pending_ = false;
}

void PairwiseNormalEquations::RelineariseSampled(double const* const* slot_biases, int stride) {
  CHECK(fused_);
  CHECK_GE(stride, 1);
  const std::lock_guard<std::mutex> lock(kept_mutex_);
  SetLinearisationPoint(slot_biases);
  linear_ = FusedAtLinearisationPoint(stride);
  pending_ = false;
}

int PairwiseNormalEquations::SampleStride(long pairs) const {
  if (pairs <= 0) return 1;
  const long stride = (static_cast<long>(pairs_.size()) + static_cast<long>(groups_.size())) / pairs;
  return stride >= 4 ? static_cast<int>(stride) : 1;
}

NormalEquations PairwiseNormalEquations::LinearModelAt(double const* const* slot_biases) const {
  const std::lock_guard<std::mutex> lock(kept_mutex_);
  CHECK(!linear_at_.empty() || slot_radars_.empty()) << "the fused pairwise model was never linearised";
  LinearisePending();
  const int slots = static_cast<int>(slot_radars_.size());
  Eigen::VectorXd delta(static_cast<Eigen::Index>(slots) * kNumBiases);
  for (int s = 0; s < slots; ++s)
    for (int b = 0; b < kNumBiases; ++b)
      delta[kNumBiases * s + b] = slot_biases[s][b] - linear_at_[kNumBiases * s + b];
  NormalEquations ne;
  ne.jtj = linear_.jtj;
  ne.jtr = linear_.jtr + linear_.jtj * delta;
  // |e_k + J̃Δ|² = s_k + 2 g_kᵀΔ + ΔᵀHΔ; exactly s_k at Δ = 0 (the information
  // and the cost at the linearisation point are the pass's own).
  ne.squared_norm = linear_.squared_norm;
  if (delta.squaredNorm() > 0.0) ne.squared_norm += 2.0 * linear_.jtr.dot(delta) + delta.dot(linear_.jtj * delta);
  return ne;
}

NormalEquations PairwiseNormalEquations::Accumulate(double const* const* slot_biases,
                                                    bool /*jacobians*/) const {
  if (fused_) return LinearModelAt(slot_biases);
  const int slots = static_cast<int>(slot_radars_.size());
  std::vector<double> at(static_cast<size_t>(slots) * kNumBiases);
  for (int s = 0; s < slots; ++s) std::copy(slot_biases[s], slot_biases[s] + kNumBiases, at.begin() + kNumBiases * s);
  const std::lock_guard<std::mutex> lock(kept_mutex_);
  if (at != kept_at_) {
    int* u = &zenith_undecidable_;
    kept_ = model_ == ModelKind::kRotation        ? AccumulateModel<RotationAnalytic>(slot_biases, true, u)
            : model_ == ModelKind::kAbcmAboutZero ? AccumulateModel<AbcmAboutZeroAnalytic>(slot_biases, true, u)
                                                  : AccumulateModel<AbcmAnalytic>(slot_biases, true, u);
    kept_at_ = std::move(at);
  }
  return kept_;
}

int PairwiseNormalEquations::zenith_undecidable() const {
  const std::lock_guard<std::mutex> lock(kept_mutex_);
  if (fused_) LinearisePending();
  return zenith_undecidable_;
}

bool PairwiseNormalEquations::Evaluate(double const* const* parameters, double* residuals,
                                       double** jacobians) const {
  return EvaluateFromNormalEquations(parameter_block_sizes(), residuals, jacobians,
                                     [&](bool with_jacobians) { return Accumulate(parameters, with_jacobians); });
}

}  // namespace radreg
