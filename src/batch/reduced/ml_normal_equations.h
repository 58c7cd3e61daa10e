// Every maximum-likelihood residual of a calibration without a robust loss,
// as ONE Ceres cost function over the radars' bias blocks, the target
// positions eliminated exactly inside it (the fast path of the ML
// formulation, BatchOptions::reference_autodiff = false).
//
// The ML problem is min over (β, t) of Σ |e(β, t)|² (+ the prior on β), one
// target block t_g (3) per (target, instant) group g, e the whitened plot
// residuals of residuals/ml_residual.h. For fixed β the groups separate, so
//
//   f(β) = Σ_g min_t_g Σ_{plots of g} |e(β, t_g)|²
//
// has the same minimum in β as the joint problem (variable projection,
// Golub & Pereyra, SIAM J. Numer. Anal. 10(2), 1973, doi 10.1137/0710036).
// Each evaluation solves every group's 3-parameter problem by Gauss-Newton
// (started from the mean of the positions its plots imply at these biases,
// so that the result is a function of β alone; steps halved while they do
// not decrease the group's cost; stopped by kTargetDecrement), then
// accumulates per group the Schur complement of the target block,
//
//   H = Σ_g (H_bb - H_bx H_xx⁻¹ H_xb),   g = Σ_g (J_bᵀe - H_bx H_xx⁻¹ J_xᵀe),
//   s = Σ_g (|e|² - eᵀJ_x H_xx⁻¹ J_xᵀe),
//
// (Kaufman's Jacobian, BIT 15(1), 1975, doi 10.1007/BF01932995: the
// reduced Gauss-Newton matrix is the information matrix with the targets
// eliminated, exactly what batch/information.h computes), and hands them
// to Ceres compressed (batch/reduced/normal_equations.h). Levenberg-Marquardt then
// works in the 7 N_radar biases only: no 3 N_plots x (7 N_radar + 3 N_groups)
// Jacobian, no Schur solver, and far fewer iterations than the joint
// problem needs, whose LM damping of the target blocks makes its tail slow
// (10^5 plots: 5 iterations instead of 32). Both converge to the same
// estimate, the target positions included (tests/batch/fast_path_test.cc).
//
// Per plot: the analytic Jacobians of residuals/analytic_models.h, with
// T_p2ENU and its derivatives computed once per evaluation per radar.
// Parallel over fixed chunks of groups reduced in chunk order: the result
// does not depend on the number of threads. The last targets are kept
// between evaluations (state mutated by the const Evaluate): a mutex
// serialises evaluations, so that Ceres' threads (Solver::Options::
// num_threads > 1), or any other caller, may evaluate concurrently; each
// evaluation is then exactly what it would be alone, in the order the lock
// was taken (tests/batch/thread_safety_test.cc).
//
// Parameter blocks: the bias blocks of the radars with plots in at least
// one group, in radar order ("slots"); residuals: 7 N_slots + 1.
#ifndef RADREG_BATCH_REDUCED_ML_NORMAL_EQUATIONS_H_
#define RADREG_BATCH_REDUCED_ML_NORMAL_EQUATIONS_H_

#include <mutex>
#include <vector>

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "batch/batch_problem.h"
#include "batch/reduced/inner_gauss_newton.h"
#include "batch/reduced/normal_equations.h"
#include "data/plot_geometry.h"

namespace radreg {

// The inner solve of each group's target (batch/reduced/inner_gauss_newton.h).
// The group's cost, gradient and information are then taken from the
// reduced quadratic model at the last iterate (cost |e|² - bᵀH_xx⁻¹b,
// gradient J_bᵀe - H_bx H_xx⁻¹ b with b = J_xᵀe), exact to second order in
// the untaken step.

class MlNormalEquations final : public ceres::CostFunction {
 public:
  // The data's plots must outlive this object.
  MlNormalEquations(const CalibrationData& data, ModelKind model, int threads);

  void Reserve(long groups, long plots);
  // A (target, instant) group: its plots (indices into data.plots, one per
  // radar) and the anchor its target block is an offset from (ECEF, m).
  void AddGroup(const int* plots, int n, const Eigen::Vector3d& anchor_ecef);
  void AddGroup(const std::vector<int>& plots, const Eigen::Vector3d& anchor_ecef) {
    AddGroup(plots.data(), static_cast<int>(plots.size()), anchor_ecef);
  }
  // Groups k = 0, 1, ...: plots members[spans[k].first, + spans[k].second),
  // spans consecutive in members, anchors[k]; the same as AddGroup for
  // each in order, on the object's threads.
  void AddGroups(const std::vector<int>& members, const std::vector<std::pair<int, int>>& spans,
                 const std::vector<Eigen::Vector3d>& anchors);
  // Call once after the last AddGroup.
  void Finish();

  const std::vector<int>& slot_radars() const { return slot_radars_; }
  int num_groups() const { return static_cast<int>(anchors_.size()); }

  // H (targets eliminated), g and s at the biases of the slots, each target
  // at its optimum for them; with jacobians = false only s. at_anchors:
  // each target at its anchor instead (no solve), where the joint problem's
  // target blocks start: the information of an unsolved problem
  // (`radreg observe`).
  NormalEquations Accumulate(double const* const* slot_biases, bool jacobians, bool at_anchors = false) const;

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  // The incidental-parameter bias of the ML estimate (docs/ml_bias.md):
  // the expected value, to first order in the noise variance, of the
  // reduced gradient g = ∇_β ½ Σ_g min_t |e_g|² at these biases, each
  // target at its optimum for them. Per group (whitened, e ~ N(0, I)):
  //
  //   b_g = ½ (P J_b)ᵀ h,   h = Σ_ij (H_xx⁻¹)_ij ∂²e/∂t_i∂t_j,
  //   P = I - J_x H_xx⁻¹ J_xᵀ,
  //
  // the curvature of the plots' measurement in the target position,
  // averaged over the target's estimation error (covariance H_xx⁻¹),
  // projected off the target's tangent space and onto the biases. The
  // second derivatives are Ceres' nested Jets through the model's
  // templates (Model::Reference, residuals/plot_models.h), or for the
  // rotation model its curvature by hand, checked against them
  // (RotationAnalytic::PredictionHessians). g's expectation
  // at the true biases is Σ_g b_g: the ML estimate errs by -H⁻¹ Σ_g b_g,
  // which BatchOptions::ml_bias_correction adds back (batch/calibrate.cc).
  // Ill-conditioned groups (next to a radar's vertical axis, where the
  // expansion does not hold) contribute nothing and are counted.
  struct ScoreBias {
    Eigen::VectorXd b;  // 7 per slot
    long groups_left_out = 0;
  };
  ScoreBias ProfileScoreBias(double const* const* slot_biases) const;

  // Group g's target (ECEF, m) at the last evaluation.
  Eigen::Vector3d TargetEcef(int g) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    return anchors_[g] + targets_[g];
  }

 private:
  template <class Model>
  ScoreBias ScoreBiasModel(double const* const* slot_biases) const;
  template <class Model>
  NormalEquations AccumulateModel(double const* const* slot_biases, bool jacobians, bool at_anchors) const;

  const CalibrationData& data_;
  const ModelKind model_;
  const int threads_;
  std::vector<int> slot_of_radar_;
  std::vector<int> slot_radars_;
  // What the solves read of a plot, copied group by group so that they
  // stream through memory instead of gathering from the CalibrationData
  // (measured: the solve at 10^6 plots 1.6 times as fast).
  struct AbcmRef {  // a const AbcmFrame& that can be default-constructed and assigned
    const AbcmFrame* frame = nullptr;
    operator const AbcmFrame&() const { return *frame; }
  };
  struct Plot {
    Eigen::Matrix3d ecef_from_enu;      // T(L, λ)
    Eigen::Vector3d anchor_from_radar;  // X_anchor - X_s (m, ECEF)
    Polar<double> measured{0, 0, 0};
    double sigma[3];
    ReportedAttitude attitude;
    AbcmRef abcm;  // in the CalibrationData
    int slot;      // the radar until Finish()
  };
  Plot MakePlot(int plot, const Eigen::Vector3d& anchor_ecef) const;
  std::vector<int> group_start_;  // into plots_, one past the end last
  std::vector<Plot> plots_;
  std::vector<Eigen::Vector3d> anchors_;
  // The last evaluation: its biases, targets (offsets from the anchors)
  // and result (H and g too when it had them), reused when the next is at
  // the same biases; guarded by mutex_. At the very same biases an
  // evaluation is a function of them alone, so the stored result is the
  // bits a new one would give: Ceres' Jacobian at an accepted step, the
  // polish's first, the information step's and the bias correction's
  // evaluations at the solution are the last one's.
  mutable std::mutex mutex_;
  mutable std::vector<Eigen::Vector3d> targets_;
  mutable std::vector<BiasVector> evaluated_at_;
  mutable bool evaluated_ = false;
  mutable NormalEquations last_;
  mutable bool last_has_jacobians_ = false;
};

}  // namespace radreg

#endif  // RADREG_BATCH_REDUCED_ML_NORMAL_EQUATIONS_H_
