// The fast path of the trajectory formulation (batch/trajectory_problem.h):
// every plot, motion-prior and reference residual as ONE Ceres cost function
// over the radars' bias and clock-offset blocks, each target's trajectory
// eliminated exactly inside it, as MlNormalEquations does for the
// per-instant targets (variable projection, Golub & Pereyra 1973; Kaufman's
// reduced Gauss-Newton matrix, 1975; see batch/reduced/ml_normal_equations.h).
//
// For fixed biases β and clock offsets Δt the targets separate:
//
//   f(β, Δt) = Σ_targets min_c [ Σ_plots |e(β, Δt, p(τ; c))|² + |prior(c)|² + Σ_refs |e_ref(c)|² ]
//
// with c the target's trajectory in the spline basis of
// WhiteAccelerationGrid::SplineBasis (the same trajectories as the
// [p0, v0, w] block, another basis): a plot touches 9 of the 3 (N + 2)
// parameters, the motion prior w_k / σ is a second difference and a
// reference report touches 9, so the target's Gauss-Newton matrix is a
// band of half-width 8 (batch/reduced/band_cholesky.h: O(N) per factorisation
// instead of the O(N³) of the dense 612-wide block Ceres' Schur solver
// eliminates). Each evaluation solves every target's problem by
// Gauss-Newton from the trajectories StartFromLast() last kept (at first
// those the problem started with; between two calls the result is a
// function of (β, Δt) alone, to the inner tolerance of the start; steps halved while they do not
// decrease the target's cost, the stop and the unchecked small steps of
// kTargetDecrement / kTargetUncheckedDecrement), then accumulates per
// target the Schur complement of its trajectory,
//
//   H = Σ (J_bᵀJ_b - H_bc A⁻¹ H_cb),   g = Σ (J_bᵀe - H_bc A⁻¹ J_cᵀe),   s = Σ (|e|² - bᵀA⁻¹b),
//
// b = J_cᵀe, A = J_cᵀJ_c (plots, prior and references), and hands them to
// Ceres compressed (batch/reduced/normal_equations.h). Per plot the residual and
// its Jacobians in (β, Δt, p) are those of the joint problem's
// TrajectoryPlotCost: automatic differentiation of the one measurement
// model, TrajectoryPlotMeasurement; ∂e/∂Δt = ∂e/∂Δt|_p - ∂e/∂p v(τ).
// Within one evaluation Δt is fixed, so is each plot's τ and its radar's
// pose there: it is computed once (TrajectoryPlotMeasurement::PoseAt,
// PoseAndRateAt) and the inner solve differentiates only the measurement at
// that pose in x_enu (3 dual parts, EvaluateAtPose), the outer Jacobians in
// β and Δt at the solved trajectory (8 dual parts, JacobiansAtPose), both
// checked against the autodiff of the whole measurement
// (tests/batch/trajectory_test.cc).
//
// An axis with motion noise σ = 0 (w = 0 on it: a straight line) is two
// parameters instead of a band, α and β of c_i = α + β i, which every plot
// touches: A is then the band bordered by 2 columns per held axis, solved
// by block elimination (TargetSolver in the .cc). Parallel over targets, reduced in target order: the
// result does not depend on the number of threads. The last trajectories
// are kept between evaluations (state mutated by the const Evaluate): a
// mutex serialises evaluations and the block accessors, so that Ceres'
// threads (num_threads > 1), or any other caller, may evaluate
// concurrently; each evaluation is exactly what it would be alone, in the
// order the lock was taken (tests/batch/thread_safety_test.cc).
//
// Parameter blocks: per radar with plots ("slot", in radar order) its
// biases (7) then its clock offset (1); residuals 8 N_slots + 1.
#ifndef RADREG_BATCH_REDUCED_TRAJECTORY_NORMAL_EQUATIONS_H_
#define RADREG_BATCH_REDUCED_TRAJECTORY_NORMAL_EQUATIONS_H_

#include <memory>
#include <mutex>
#include <vector>

#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "batch/batch_problem.h"
#include "batch/reduced/normal_equations.h"
#include "data/plot_geometry.h"
#include "batch/trajectory_options.h"
#include "residuals/trajectory.h"
#include "residuals/trajectory_residual.h"

namespace radreg {

class TrajectoryNormalEquations final : public ceres::CostFunction {
 public:
  static constexpr int kSlotSize = kNumBiases + 1;  // β then Δt

  // data, tracks (one per radar) and frame must outlive this object.
  TrajectoryNormalEquations(const CalibrationData& data, ModelKind model, const WhiteAccelerationGrid& grid,
                            const TrajectoryFrame& frame, const std::vector<RadarTrack>* tracks, int threads);
  ~TrajectoryNormalEquations() override;

  // A target: its plots (indices into data.plots), anchor (fusion-centre
  // ENU), motion noise σ (0: that axis held at w = 0), reference reports, and the
  // trajectory every solve starts from ([p0, v0, w] block).
  void AddTarget(const std::vector<int>& plots, const Eigen::Vector3d& anchor_enu, const Eigen::Vector3d& sigma,
                 const std::vector<const ReferencePoint*>& references, const double* start_block);
  // Call once after the last AddTarget.
  void Finish();

  const std::vector<int>& slot_radars() const { return slot_radars_; }

  // H, g and s in the slots' parameters (8 per slot) at `slot_parameters`
  // (per slot its β block then its Δt block, as Evaluate's parameters).
  // solve: each target at its optimum for them (kept); else at the kept
  // trajectories as they are (the information at given trajectories: the
  // Monte Carlo's bound, an unsolved problem).
  NormalEquations Accumulate(double const* const* slot_parameters, bool jacobians, bool solve) const;

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override;

  // Later solves start from the trajectories of the last evaluation (kept)
  // instead of those they started from so far (at first the start). Called
  // by TrajectoryProblem::Solve after each accepted Levenberg-Marquardt
  // step, whose Jacobian evaluation is at the new iterate: its trial points
  // are near it. Between two calls an evaluation is a function of its
  // point alone (the ThreadSafety tests).
  void StartFromLast();

  // Target i's kept trajectory as a [p0, v0, w] block / set from one.
  void GetBlock(int i, double* block) const;
  void SetBlock(int i, const double* block);

 private:
  struct Target {
    std::vector<int> plots;
    Eigen::Vector3d anchor_enu;
    Eigen::Vector3d sigma;
    std::vector<ReferenceMap> references;
    std::vector<double> reference_times;
    // Parameters: per spline coefficient i its free axes (σ > 0) at
    // nf i + q (the band), then per held axis (σ = 0: w = 0, a straight
    // line c_i = α + β i) α and β (the border).
    std::vector<int> free_axes, held_axes;
    int band_size = 0, size = 0;
    Eigen::VectorXd start;
  };
  struct Terms;   // one evaluation of a target's residuals (the .cc)
  struct PlotAt;  // per plot what one evaluation holds fixed: its τ (the .cc)

  void FromBlock(const Target& t, const double* block, Eigen::VectorXd* x) const;
  // Position (and velocity, if db) at spline interval k with weights b,
  // held-axis line weight g = k + b_1 + 2 b_2.
  Eigen::Vector3d PositionAt(const Target& t, const Eigen::VectorXd& x, int k, const double* b, double g,
                             const double* db, Eigen::Vector3d* velocity) const;
  // Per plot of t its spline weights at τ and its radar's pose there (and
  // the pose's derivative in Δt if rates).
  void PrepareTarget(const Target& t, double const* const* slot_parameters, bool rates, std::vector<PlotAt>* at) const;
  // The residuals at trajectory c and their Jacobians in c; the cost.
  double EvaluateTarget(const Target& t, const std::vector<PlotAt>& at, const Eigen::VectorXd& c,
                        double const* const* slot_parameters, Terms* out) const;
  // out's Jacobians in (β, Δt) at c (out evaluated at c).
  void OuterJacobians(const Target& t, const std::vector<PlotAt>& at, const Eigen::VectorXd& c,
                      double const* const* slot_parameters, Terms* out) const;

  const CalibrationData& data_;
  const ModelKind model_;
  const WhiteAccelerationGrid grid_;
  const TrajectoryFrame frame_;
  const std::vector<RadarTrack>* tracks_;
  const int threads_;
  std::vector<int> slot_of_radar_;
  std::vector<int> slot_radars_;
  std::vector<Target> targets_;
  // Per plot (index into data.plots) its measurement (the .cc: the pose at
  // τ, e and ∂e/∂p at a pose, and the autodiff over β, Δt, p; the anchor is
  // that of its target).
  struct PlotModel;
  template <class Model>
  struct PlotModelOf;
  std::vector<std::unique_ptr<PlotModel>> plot_costs_;
  std::vector<int> plot_cost_of_;  // data.plots index -> plot_costs_ index, -1 if unused

  mutable std::mutex mutex_;  // guards kept_, warm_, evaluated_at_, evaluated_
  mutable std::vector<Eigen::VectorXd> kept_;  // per target, spline coefficients
  // Per target the trajectory a solve starts from (StartFromLast).
  mutable std::vector<Eigen::VectorXd> warm_;
  mutable std::vector<double> evaluated_at_;
  mutable bool evaluated_ = false;
};

}  // namespace radreg

#endif  // RADREG_BATCH_REDUCED_TRAJECTORY_NORMAL_EQUATIONS_H_
