#include "batch/information.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <glog/logging.h>

#include "batch/reduced/ml_normal_equations.h"
#include "batch/problem_blocks.h"
#include "batch/reduced/pairwise_normal_equations.h"
#include "util/parallel_for.h"

namespace radreg {
namespace {



// The reference path's computation (radreg before the fast path): block
// by block, serially, through each residual block's cost function with
// dynamic matrices.
BiasInformation ComputeBiasInformationReference(const BatchProblem& bp) {
  const int n = kNumBiases * static_cast<int>(bp.biases().size());
  BiasInformation info;
  info.data = Eigen::MatrixXd::Zero(n, n);
  info.prior = Eigen::MatrixXd::Zero(n, n);
  const ceres::Problem& problem = bp.problem();

  std::vector<double*> blocks;
  std::vector<RowMajorMatrix> jac;
  const auto& data_blocks = bp.data_blocks();
  for (size_t i = 0; i < data_blocks.size();) {
    const int target = data_blocks[i].target_block;
    // One group: consecutive blocks sharing the target block (pairwise
    // blocks have none and are groups of one).
    size_t end = i + 1;
    if (target >= 0)
      while (end < data_blocks.size() && data_blocks[end].target_block == target) ++end;
    Eigen::Matrix3d hxx = Eigen::Matrix3d::Zero();
    Eigen::MatrixXd hxb = Eigen::MatrixXd::Zero(3, n);
    for (size_t k = i; k < end; ++k) {
      const double sq = EvaluateResidualBlock(problem, data_blocks[k].id, &blocks, &jac);
      // A robust loss weighs the block by ρ'(s) (Ceres' corrector without
      // its curvature term, which vanishes for inliers of Huber's loss).
      if (const ceres::LossFunction* loss = bp.loss()) {
        double rho[3];
        loss->Evaluate(sq, rho);
        const double w = std::sqrt(std::max(rho[1], 0.0));
        for (auto& j : jac) j *= w;
      }
      const int m = static_cast<int>(jac[0].rows());
      // Assemble the residual's Jacobian in the bias columns.
      Eigen::MatrixXd jb = Eigen::MatrixXd::Zero(m, n);
      Eigen::MatrixXd jx;
      for (size_t p = 0; p < blocks.size(); ++p) {
        const int radar = bp.RadarOfBlock(blocks[p]);
        if (radar >= 0) {
          jb.middleCols(kNumBiases * radar, kNumBiases) += jac[p];
        } else {
          jx = jac[p];
        }
      }
      info.data.noalias() += jb.transpose() * jb;
      if (jx.size() > 0) {
        hxx.noalias() += jx.transpose() * jx;
        hxb.noalias() += jx.transpose() * jb;
      }
    }
    if (target >= 0) {
      // Schur complement; hxx is positive definite for two or more plots
      // (two lines of sight), the pseudo-inverse guards degenerate ones.
      const Eigen::Matrix3d hxx_inv = hxx.completeOrthogonalDecomposition().pseudoInverse();
      info.data.noalias() -= hxb.transpose() * hxx_inv * hxb;
    }
    i = end;
  }
  info.data = 0.5 * (info.data + info.data.transpose()).eval();

  for (ceres::ResidualBlockId id : bp.prior_blocks()) {
    EvaluateResidualBlock(problem, id, &blocks, &jac);
    const int radar = bp.RadarOfBlock(blocks[0]);
    CHECK_GE(radar, 0);
    info.prior.block(kNumBiases * radar, kNumBiases * radar, kNumBiases, kNumBiases) +=
        jac[0].transpose() * jac[0];
  }
  return info;
}

// ---- The fast path ----

// Groups (consecutive data blocks sharing a target block, or one block)
// per chunk of the parallel accumulation; fixed, so that the rounding does
// not depend on the number of threads.
constexpr long kGroupsPerChunk = 1024;
using Jacobian7 = Eigen::Matrix<double, Eigen::Dynamic, kNumBiases, Eigen::RowMajor>;
using Jacobian3 = Eigen::Matrix<double, Eigen::Dynamic, 3, Eigen::RowMajor>;
using Block37 = Eigen::Matrix<double, 3, kNumBiases>;

// H_data over the groups [first_group, end_group) of the fast path's
// residual blocks (ML blocks with their target eliminated, or the per-pair
// blocks of a robust pairwise problem), added into *h (7N x 7N). Scratch
// buffers are reused from block to block (no allocation per block).
void AccumulateGroups(const BatchProblem& bp, const std::vector<size_t>& group_starts, long first_group,
                      long end_group, Eigen::MatrixXd* h) {
  const ceres::Problem& problem = bp.problem();
  const auto& data_blocks = bp.data_blocks();
  const ceres::LossFunction* loss = bp.loss();
  std::vector<double*> blocks;
  std::vector<int> radar_of;  // per parameter block, -1 for the target
  std::vector<double> residuals, jacobians;
  std::vector<double*> jacobian_ptrs;
  std::vector<int> touched;   // radars with a target cross term in this group
  std::vector<Block37> hxb(bp.biases().size());
  for (long grp = first_group; grp < end_group; ++grp) {
    Eigen::Matrix3d hxx = Eigen::Matrix3d::Zero();
    touched.clear();
    bool has_target = false;
    for (size_t k = group_starts[grp]; k < group_starts[grp + 1]; ++k) {
      problem.GetParameterBlocksForResidualBlock(data_blocks[k].id, &blocks);
      const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(data_blocks[k].id);
      const int m = cost->num_residuals();
      const std::vector<int32_t>& sizes = cost->parameter_block_sizes();
      const size_t np = sizes.size();
      int total = 0;
      for (int32_t size : sizes) total += size;
      residuals.resize(m);
      jacobians.resize(static_cast<size_t>(m) * total);
      jacobian_ptrs.resize(np);
      radar_of.resize(np);
      for (size_t p = 0, offset = 0; p < np; offset += static_cast<size_t>(m) * sizes[p], ++p) {
        jacobian_ptrs[p] = jacobians.data() + offset;
        radar_of[p] = bp.RadarOfBlock(blocks[p]);
      }
      CHECK(cost->Evaluate(blocks.data(), residuals.data(), jacobian_ptrs.data()))
          << "a residual could not be evaluated";
      double w = 1.0;
      if (loss != nullptr) {
        // Weighted by ρ'(s), as the reference (Ceres' corrector without its
        // curvature term); the reference scales J by sqrt(ρ'), JᵀJ by ρ'.
        double sq = 0;
        for (double r : residuals) sq += r * r;
        double rho[3];
        loss->Evaluate(sq, rho);
        w = std::max(rho[1], 0.0);
      }
      const double* jx_data = nullptr;
      for (size_t p = 0; p < np; ++p)
        if (radar_of[p] < 0) jx_data = jacobian_ptrs[p];
      const Eigen::Map<const Jacobian3> jx(jx_data, jx_data ? m : 0, 3);
      for (size_t p = 0; p < np; ++p) {
        const int rp = radar_of[p];
        if (rp < 0) continue;
        const Eigen::Map<const Jacobian7> jp(jacobian_ptrs[p], m, kNumBiases);
        for (size_t q = 0; q < np; ++q) {
          const int rq = radar_of[q];
          if (rq < 0) continue;
          const Eigen::Map<const Jacobian7> jq(jacobian_ptrs[q], m, kNumBiases);
          h->block<kNumBiases, kNumBiases>(kNumBiases * rp, kNumBiases * rq).noalias() += w * (jp.transpose() * jq);
        }
        if (jx_data != nullptr) {
          if (std::find(touched.begin(), touched.end(), rp) == touched.end()) {
            touched.push_back(rp);
            hxb[rp].setZero();
          }
          hxb[rp].noalias() += w * (jx.transpose() * jp);
        }
      }
      if (jx_data != nullptr) {
        hxx.noalias() += w * (jx.transpose() * jx);
        has_target = true;
      }
    }
    if (!has_target) continue;
    // Schur complement, with the reference's pseudo-inverse (hxx is
    // positive definite for two or more plots; it guards degenerate ones).
    const Eigen::Matrix3d hxx_inv = hxx.completeOrthogonalDecomposition().pseudoInverse();
    for (int ri : touched) {
      const Block37 y = hxx_inv * hxb[ri];
      for (int rj : touched)
        h->block<kNumBiases, kNumBiases>(kNumBiases * rj, kNumBiases * ri).noalias() -= hxb[rj].transpose() * y;
    }
  }
}

}  // namespace

BiasInformation ComputeBiasInformation(const BatchProblem& bp) {
  if (bp.options().reference_autodiff) return ComputeBiasInformationReference(bp);
  const int num_radars = static_cast<int>(bp.biases().size());
  const int n = kNumBiases * num_radars;
  BiasInformation info;
  info.data = Eigen::MatrixXd::Zero(n, n);
  info.prior = Eigen::MatrixXd::Zero(n, n);

  // The aggregated cost functions: the same accumulation the solver used,
  // at the current biases (ML: each target at its optimum for them).
  auto scatter = [&](const std::vector<int>& slots, const NormalEquations& ne) {
    for (size_t i = 0; i < slots.size(); ++i)
      for (size_t j = 0; j < slots.size(); ++j)
        info.data.block<kNumBiases, kNumBiases>(kNumBiases * slots[i], kNumBiases * slots[j]) =
            ne.jtj.block<kNumBiases, kNumBiases>(kNumBiases * i, kNumBiases * j);
  };
  auto slot_biases = [&](const std::vector<int>& slots) {
    std::vector<const double*> b;
    for (int r : slots) b.push_back(bp.biases()[r].data());
    return b;
  };
  if (const PairwiseNormalEquations* all = bp.pairwise_normal_equations()) {
    scatter(all->slot_radars(), all->Accumulate(slot_biases(all->slot_radars()).data(), true));
  } else if (const MlNormalEquations* all = bp.ml_normal_equations()) {
    // Unsolved (observe): the targets at their anchors, as the joint
    // problem's target blocks are before a solve.
    scatter(all->slot_radars(), all->Accumulate(slot_biases(all->slot_radars()).data(), true, !bp.solved()));
  } else {
    const auto& data_blocks = bp.data_blocks();
    std::vector<size_t> group_starts;
    for (size_t i = 0; i < data_blocks.size();) {
      group_starts.push_back(i);
      const int target = data_blocks[i].target_block;
      size_t end = i + 1;
      if (target >= 0)
        while (end < data_blocks.size() && data_blocks[end].target_block == target) ++end;
      i = end;
    }
    const long groups = static_cast<long>(group_starts.size());
    group_starts.push_back(data_blocks.size());
    const int chunks = ChunkCount(groups, kGroupsPerChunk);
    std::vector<Eigen::MatrixXd> partial(chunks);
    ParallelForChunks(chunks, bp.options().threads, [&](int c) {
      partial[c] = Eigen::MatrixXd::Zero(n, n);
      AccumulateGroups(bp, group_starts, c * kGroupsPerChunk, std::min<long>(groups, (c + 1) * kGroupsPerChunk),
                       &partial[c]);
    });
    for (const Eigen::MatrixXd& p : partial) info.data += p;
  }
  info.data = 0.5 * (info.data + info.data.transpose()).eval();

  // Priors: diag(1/σ²) from each NormalPrior's A (its Jacobian).
  std::vector<double*> blocks;
  std::vector<RowMajorMatrix> jac;
  for (ceres::ResidualBlockId id : bp.prior_blocks()) {
    EvaluateResidualBlock(bp.problem(), id, &blocks, &jac);
    const int radar = bp.RadarOfBlock(blocks[0]);
    CHECK_GE(radar, 0);
    info.prior.block(kNumBiases * radar, kNumBiases * radar, kNumBiases, kNumBiases) +=
        jac[0].transpose() * jac[0];
  }
  return info;
}

}  // namespace radreg
