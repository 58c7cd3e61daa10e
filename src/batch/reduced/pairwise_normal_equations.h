// Every pairwise residual of a calibration without a robust loss, as ONE
// Ceres cost function over the radars' bias blocks (the fast path of the
// pairwise formulation, BatchOptions::reference_autodiff = false).
//
// Two geometries (BatchOptions::pairwise_geometry):
//  - fused (the default, consistent; batch/reduced/pairwise_linearisation.h):
//    Relinearise(β_k) accumulates, in the same parallel chunked pass as
//    below, H_k = Σ J̃ᵀJ̃, g_k = Σ J̃ᵀe and s_k = Σ |e|² with W and J̃ at the
//    fused geometry of every pair and group at β_k; the cost function is
//    then the linear model e(β) = e_k + J̃ (β - β_k), whose normal equations
//    are exactly H_k, g_k + H_k Δ, s_k + 2 g_kᵀΔ + ΔᵀH_kΔ (Δ = β - β_k):
//    Levenberg-Marquardt's evaluations cost O(N_radar²), not a pass over
//    the pairs; BatchProblem::Solve re-linearises between solves;
//  - measured (the paper's variant, biased): W fixed at set-up at the
//    measured plots and the start biases, the exact nonlinear d(β) and its
//    Jacobian at the measured plots, as follows.
//
// The pairwise problem has only 7 N_radar parameters and fixed weights, so
// all Levenberg-Marquardt needs of its 3 N_pairs residuals r(β) are
// H = JᵀJ, g = Jᵀr and s = |r|², accumulated pair by pair with the analytic
// Jacobians of residuals/pairwise_residual_analytic.h (groups of three or
// more radars stacked as there) and handed to Ceres compressed
// (batch/reduced/normal_equations.h): the same LM iterations, without ever storing
// the 3 N_pairs x 7 N_radar Jacobian.
//
// Per pair, set up once: W T_a, W T_b and W (X_as - X_bs) (W the whitening);
// per evaluation and radar: T_p2ENU and its derivatives; per plot: the
// model's inverse and its 3 x 7 Jacobian.
//
// The accumulation is parallel over fixed chunks of pairs (ChunkCount,
// util/parallel_for.h) reduced in chunk order: the result does not depend
// on the number of threads.
//
// Robust losses do not compress: BatchProblem falls back to one analytic
// residual block per pair when a loss is set.
//
// Parameter blocks: the bias blocks of the radars that appear in at least
// one pair, in radar order ("slots"); residuals: 7 N_slots + 1.
#ifndef RADREG_BATCH_REDUCED_PAIRWISE_NORMAL_EQUATIONS_H_
#define RADREG_BATCH_REDUCED_PAIRWISE_NORMAL_EQUATIONS_H_

#include <functional>
#include <mutex>
#include <utility>
#include <vector>

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "batch/batch_problem.h"
#include "util/bulk_allocator.h"
#include "batch/reduced/normal_equations.h"
#include "data/plot_geometry.h"
#include "residuals/analytic_models.h"

namespace radreg {

class PairwiseNormalEquations final : public ceres::CostFunction {
 public:
  // The data's plots must outlive this object.
  // fused: the consistent geometry (Relinearise before any evaluation).
  PairwiseNormalEquations(const CalibrationData& data, ModelKind model, int threads, bool fused);

  // Groups of two plots (indices into data.plots, first the reference
  // radar's), with the whitening of each difference (3 x 3, computed in
  // parallel by whitening(a, b); measured geometry only, an empty function
  // when fused). May be called once, or AddPair per pair.
  void AddPairs(std::vector<std::pair<int, int>> plots,
                const std::function<Eigen::Matrix3d(int, int)>& whitening);
  void AddPair(int plot_a, int plot_b, const Eigen::Matrix3d& whitening);
  // A group of three or more, whitening 3(n-1) square (pairwise_residual.h).
  void AddGroup(const std::vector<int>& plots, const Eigen::MatrixXd& whitening);
  // Call once after the last Add: fixes the parameter blocks and sizes.
  void Finish();

  // Fused geometry: the linear model about these biases (one block per
  // slot), from one parallel pass over the pairs and groups; deterministic
  // regardless of the number of threads. The pass is made when the model
  // is first used (an evaluation, zenith_undecidable()), so that a
  // linearisation replaced before any use (the start's, by
  // RelineariseSampled) costs nothing.
  void Relinearise(double const* const* slot_biases);
  // The same from every stride-th chunk of pairs and of groups only, the
  // pairs' sums scaled by (all pairs) / (those sampled) and the groups'
  // likewise: the linear model of a subsample weighing as much as the
  // whole (a start for the outer iteration, BatchProblem::
  // SolveFusedPairwise). Made at once.
  void RelineariseSampled(double const* const* slot_biases, int stride);
  // The stride that samples about `items` pairs and groups in all, or 1
  // when that is more than a quarter of them (no sample worth taking).
  int SampleStride(long items) const;
  bool fused() const { return fused_; }

  // The radars of the parameter blocks, in block order.
  const std::vector<int>& slot_radars() const { return slot_radars_; }

  // H, g and s at the biases of the slots (one 7-block per slot); with
  // jacobians = false only s is needed (jtj and jtr may be left empty).
  //
  // An evaluation without Jacobians (Levenberg-Marquardt's trial point)
  // computes them all the same and keeps them: a step is nearly always
  // accepted, and the Jacobian evaluation at the accepted point that Ceres
  // asks for next (and the information matrix at the solution) is then
  // the kept one. A trial costs 1.6x a cost-only pass; each accepted
  // iteration saves a whole pass. Not a change of results: the kept
  // normal equations are those a fresh evaluation at the same biases (bit
  // for bit) computes.
  NormalEquations Accumulate(double const* const* slot_biases, bool jacobians) const;

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  long num_pairs() const { return static_cast<long>(pairs_.size()); }
  // The pairs and groups left out (adding nothing) at the last
  // linearisation or evaluation because the zenith branch of a plot could
  // not be decided (residuals/zenith_branch.h).
  int zenith_undecidable() const;

 private:
  // What the rotation model reads of a plot, copied so that the
  // accumulation streams through the pairs instead of gathering from the
  // CalibrationData (measured: twice as fast at 10^6 plots): the measured
  // range and the direction cosines of the measured angles (model/polar.h:
  // eq. 6a without a sine per plot), and for the fused geometry the sigmas
  // and the measured elevation (the zenith test, residuals/zenith_branch.h).
  // An unstabilised platform's attitude, a plot near the zenith and
  // everything the ABCM reads come from the plot itself. 88 bytes: the
  // records of 10^6 pairs are 352 MB, each evaluation streams them and the
  // kernel zeroes them once (0.3 s of system time at 368 bytes).
  // Default construction leaves every member uninitialised (BulkAllocator:
  // AddPairs writes each record once, in parallel).
  struct PlotView {
    const PlotGeometry* plot;  // in the CalibrationData
    double range;
    DirectionCosines direction;
    double sigma[3];
    double elevation;
    bool stabilized;
  };
  // A two-radar group: e = c + A x_a(β_a) - B x_b(β_b) with A = W T_a,
  // B = W T_b, c = W (X_as - X_bs) (W the whitening, T = T(L, λ) of each
  // plot), all set up once. Fused: W = I (the weights are the
  // linearisation's), so A = T_a, B = T_b and c = X_as - X_bs, which the
  // rotation model's fused pass reads instead of the plots.
  struct Pair {
    PlotView a, b;
    int slot_a, slot_b;  // radars until Finish()
    Eigen::Matrix3d wa, wb;
    Eigen::Vector3d c;
  };
  Pair MakePair(int plot_a, int plot_b, const Eigen::Matrix3d& whitening) const;
  struct Group {
    std::vector<const PlotGeometry*> members;
    std::vector<int> slots;
    Eigen::MatrixXd whitening;
  };
  // *zenith_undecidable: the pairs and groups left out as undecidable at
  // the zenith (residuals/zenith_branch.h).
  template <class Model>
  NormalEquations AccumulateModel(double const* const* slot_biases, bool jacobians, int* zenith_undecidable) const;
  // stride > 1: every stride-th chunk only, scaled as RelineariseSampled.
  template <class Model>
  NormalEquations AccumulateFused(double const* const* slot_biases, int stride, int* zenith_undecidable) const;
  // linear_at_ <- the slots' biases.
  void SetLinearisationPoint(double const* const* slot_biases);
  // AccumulateFused of the model at linear_at_.
  NormalEquations FusedAtLinearisationPoint(int stride) const;
  // The pending linearisation at linear_at_ (Relinearise), if any; under
  // kept_mutex_.
  void LinearisePending() const;
  // The measured geometry's zenith branch of a pair (false: neither plot
  // needs one, *xa, *xb untouched; true: the positions on the chosen
  // branches, or *xa NaN when undecidable) and of a group (false when
  // undecidable; *resolved the plots to invert).
  template <class Model>
  bool ZenithBranchOf(const Pair& p, double const* const* bias, const AttitudeRotation* rotations,
                      BiasJacobian* ja, BiasJacobian* jb, Eigen::Vector3d* xa, Eigen::Vector3d* xb) const;
  template <class Model>
  bool GroupZenithBranches(const Group& grp, double const* const* bias, const AttitudeRotation* rotations,
                           std::vector<PlotGeometry>* storage, std::vector<const PlotGeometry*>* resolved) const;
  NormalEquations LinearModelAt(double const* const* slot_biases) const;

  // The last evaluation (see Accumulate): at `kept_at_` (the slots' biases
  // in slot order), complete with H and g.
  mutable std::mutex kept_mutex_;
  mutable std::vector<double> kept_at_;
  mutable NormalEquations kept_;
  // Pairs and groups left out as undecidable at the zenith at the last
  // linearisation (fused) or evaluation (measured; under kept_mutex_).
  mutable int zenith_undecidable_ = 0;

  const CalibrationData& data_;
  const ModelKind model_;
  const int threads_;
  const bool fused_;
  // Fused: the linear model (H_k, g_k, s_k at linear_at_, slot order),
  // computed by LinearisePending when pending_ (under kept_mutex_).
  mutable NormalEquations linear_;
  std::vector<double> linear_at_;
  mutable bool pending_ = false;
  std::vector<int> slot_of_radar_;  // -1: not in any pair
  std::vector<int> slot_radars_;
  std::vector<Pair, BulkAllocator<Pair>> pairs_;
  std::vector<Group> groups_;
};

}  // namespace radreg

#endif  // RADREG_BATCH_REDUCED_PAIRWISE_NORMAL_EQUATIONS_H_
