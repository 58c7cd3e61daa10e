// The consistent linearisation of the pairwise formulation
// (BatchOptions::pairwise_geometry = kFused, the default; docs/pairwise.md).
//
// A group of n >= 2 simultaneous plots of one target gives the stacked
// differences d_k(β) = X_k(m_k, β_k) - X_0(m_0, β_0), k = 1..n-1 (for a
// pair: d = X_a - X_b), X the model's inverse at the measured plot m_k.
// Their covariance C and Jacobian ∂d/∂β are NOT evaluated at the measured
// plots (the paper's variant, kMeasured: there the noise enters the lever
// arms and the weights stay where they were first computed, which biases the
// estimate toward that point and adds curvature that is not information).
// At biases β (the current estimate) they are evaluated as follows:
//
//   1. X_k at β and, for the fusion, C_k at the measured plot;
//   2. the minimum-variance target estimate x̂ = (Σ C_k⁻¹)⁻¹ Σ C_k⁻¹ X_k;
//   3. per member the noise-free measurement of x̂ under β,
//      m̂_k = Model::Predict(x̂ in radar k's ENU, β_k), and there
//      J̃_k = T_k ∂x/∂β_k (the model's inverse at m̂_k) and C̃_k (the rotation
//      model's noise propagation at m̂_k, as PlotEcefCovariance);
//   4. C = the stacked covariance of the differences (C̃_0 shared by every
//      difference), W = L⁻¹ for C = L Lᵀ, and
//        e = W (d(β) - b),   ∂e/∂β_k = W E_k J̃_k (k >= 1),   ∂e/∂β_0 = -W (Σ E_k) J̃_0,
//      b = b_k - b_0 the mean of d that the noise alone makes: the inverse
//      is not linear in the angles, E[X(m̂ + δ)] = X(m̂) + b + O(σ⁴) with
//      b = ½ Σ σ_i² ∂²X/∂m_i² (ConversionBiasEnu). It is ~r σ², a shrink
//      toward the radar (~8 m at 100 km for σ = 0.5°): left in, it biases
//      the range gains by ~σθ²/2 + σε²/2 (7.6e-5, one ML std of the gain at
//      10^4 plots, several at 10^5).
// For the ABCM the point at which the noise-free plot's equivalent errors
// (eqs. 4-5) are taken is x̂ itself in the platform frame (where eqs. 3-5
// derive them and the ML formulation takes them), not the biased
// measurement m̂: at m̂ each radar's lever arm would be displaced by its own
// angle biases (~2°: km at 100 km) and a common rotation about the baseline,
// which the data cannot see, would look observable (pitch and roll std a
// third of ML's).
//
// The solver takes the Gauss-Newton (scoring) step of the linear model
// e(β') = e + Σ_k ∂e/∂β_k (β'_k - β_k) with W and J̃ held, re-linearises at
// the new β and iterates to the fixed point (BatchProblem::Solve); the
// information at the solution is Σ J̃ᵀ C⁻¹ J̃ with that J̃. With noise-free
// plots at the true biases x̂ is the target and this is the exact Fisher
// information of the ML formulation (tests/batch/pairwise_consistency_test.cc).
//
// Two implementations of the same steps, as everywhere in the batch code:
//  - the fast path's, with the analytic models (residuals/analytic_models.h),
//    fixed-size algebra for pairs (LinearisePairFused) and one for groups
//    (LineariseGroupFused);
//  - the reference's (LineariseGroupReference), automatic differentiation
//    of the templated models (residuals/plot_models.h,
//    PlotEcefCovariance), dynamic matrices.
// The noise-free plot of step 3 is the plot with m̂ in place of the
// measurement (NoiseFreePlot): the same model functions evaluate it.
#ifndef RADREG_BATCH_REDUCED_PAIRWISE_LINEARISATION_H_
#define RADREG_BATCH_REDUCED_PAIRWISE_LINEARISATION_H_

#include <cmath>
#include <type_traits>
#include <vector>

#include <ceres/cost_function.h>
#include <ceres/jet.h>
#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "data/plot_geometry.h"
#include "residuals/zenith_branch.h"
#include "model/measurement.h"
#include "model/polar.h"
#include "residuals/analytic_models.h"
#include "residuals/pairwise_residual.h"
#include "residuals/pairwise_residual_analytic.h"
#include "residuals/plot_models.h"

namespace radreg {

using PairJacobian = Eigen::Matrix<double, 3, kNumBiases>;

// The plot g with the measurement m in place of its own (what the model's
// inverse and the ABCM's frame read of it): the noise-free plot of step 3.
// with_abcm = false leaves the ABCM frame at the measured plot (the
// rotation model does not read it).
inline PlotGeometry NoiseFreePlot(const PlotGeometry& g, const Polar<double>& m, bool with_abcm) {
  PlotGeometry out = g;
  out.measured = m;
  if (with_abcm) out.abcm = MakeAbcmFrame(m, g.attitude);
  return out;
}

// E[x(m̂ + δ)] - x(m̂) to second order in the noise δ ~ N(0, diag(σ²)) of a
// plot, for the rotation model's inverse x = T(a + β) p(r', θ', ε')
// (r' = (r - Δr)/(1 + kr), θ' = θ - Δθ, ε' = ε - Δε; eq. 6a):
// ½ Σ σ_i² ∂²x/∂m_i², with ∂²p/∂r² = 0, ∂²p/∂θ² = -(p_x, p_y, 0),
// ∂²p/∂ε² = -p and no cross terms, so
//   b = -½ T (σθ² (p_x, p_y, 0) + σε² p),   p = Tᵀ x_enu,
// at the noise-free point x_enu (radar ENU). Checked against quadrature of
// the model's inverse (tests/batch/pairwise_consistency_test.cc).
// `rot` is T(a + β) of the plot's platform (PlotRotation).
// `sigma`: the plot's (σr, σθ, σε).
inline Eigen::Vector3d ConversionBiasEnu(const double* sigma, const Eigen::Vector3d& x_enu,
                                         const AttitudeRotation& rot) {
  const Eigen::Vector3d p = rot.t.transpose() * x_enu;
  const double s_az = sigma[1] * sigma[1], s_el = sigma[2] * sigma[2];
  return -0.5 * (s_az * (rot.t * Eigen::Vector3d(p.x(), p.y(), 0.0)) + s_el * x_enu);
}

inline Eigen::Vector3d ConversionBiasEnu(const PlotGeometry& g, const Eigen::Vector3d& x_enu,
                                         const AttitudeRotation& rot) {
  return ConversionBiasEnu(g.sigma, x_enu, rot);
}

inline Eigen::Vector3d ConversionBiasEnu(const PlotGeometry& g, const Eigen::Vector3d& x_enu, const double* bias,
                                         const AttitudeRotation* cached) {
  AttitudeRotation scratch;
  return ConversionBiasEnu(g, x_enu, PlotRotation(g.attitude, bias, cached, &scratch));
}

// What the rotation model's consistent linearisation reads of a plot: the
// measured range and the direction cosines of the measured angles (eq. 6a
// without a sine per plot and pass), the sigmas (σr, σθ, σε), T(L, λ) and
// the radar's position relative to the group's origin. The fast path keeps
// them in its compact pair records (PairwiseNormalEquations, instead of
// reading the 392-byte PlotGeometry of each plot in every pass);
// RotationPlotOf takes them from a PlotGeometry. The platform's rotation
// T(a + β) is passed separately (PlotRotation).
struct RotationPlotInputs {
  double range;
  DirectionCosines direction;
  const double* sigma;
  const Eigen::Matrix3d* ecef_from_enu;
  Eigen::Vector3d radar;  // ECEF minus the origin
};

inline RotationPlotInputs RotationPlotOf(const PlotGeometry& g, const Eigen::Vector3d& origin) {
  return {g.measured.range, DirectionCosinesOf(g.measured.azimuth, g.measured.elevation), g.sigma,
          &g.ecef_from_enu, g.radar_ecef - origin};
}

// C = L Lᵀ of a symmetric positive definite 3 x 3 (the lower triangle
// read, as Eigen::LLT does, and the same algorithm), with the triangular
// solves written out for fixed sizes: Eigen's LLT<Matrix3d> takes its
// generic loop and its solve of a 3 x 7 right-hand side the dynamic
// triangular kernel (together 10 % of a fused pass over the pairs).
class Cholesky3 {
 public:
  explicit Cholesky3(const Eigen::Matrix3d& c) {
    l00_ = std::sqrt(c(0, 0));
    i00_ = 1.0 / l00_;
    l10_ = c(1, 0) * i00_;
    l20_ = c(2, 0) * i00_;
    l11_ = std::sqrt(c(1, 1) - l10_ * l10_);
    i11_ = 1.0 / l11_;
    l21_ = (c(2, 1) - l20_ * l10_) * i11_;
    l22_ = std::sqrt(c(2, 2) - l20_ * l20_ - l21_ * l21_);
    i22_ = 1.0 / l22_;
  }
  // L⁻¹ B, column by column.
  template <int N>
  Eigen::Matrix<double, 3, N> SolveL(const Eigen::Matrix<double, 3, N>& b) const {
    Eigen::Matrix<double, 3, N> y;
    y.row(0) = b.row(0) * i00_;
    y.row(1) = (b.row(1) - l10_ * y.row(0)) * i11_;
    y.row(2) = (b.row(2) - l20_ * y.row(0) - l21_ * y.row(1)) * i22_;
    return y;
  }
  // C⁻¹ b = L⁻ᵀ L⁻¹ b.
  Eigen::Vector3d Solve(const Eigen::Vector3d& b) const {
    const Eigen::Vector3d y = SolveL<1>(b);
    Eigen::Vector3d x;
    x[2] = y[2] * i22_;
    x[1] = (y[1] - l21_ * x[2]) * i11_;
    x[0] = (y[0] - l10_ * x[1] - l20_ * x[2]) * i00_;
    return x;
  }

 private:
  double l00_, l10_, l20_, l11_, l21_, l22_;
  double i00_, i11_, i22_;  // 1 / the diagonal
};

namespace pairwise_internal {

template <class Model>
inline constexpr bool kIsRotation = std::is_same_v<Model, RotationAnalytic>;

// Step 1 for one plot, rotation model: X - origin at β (angle_biases: the
// direction cosines of (Δθ, Δε), rot: the plot's T(a + β)) and the
// covariance of X at the measured plot.
inline Eigen::Vector3d ImpliedPositionRotation(const RotationPlotInputs& g, const double* bias,
                                               const DirectionCosines& angle_biases, const AttitudeRotation& rot,
                                               Eigen::Matrix3d* covariance) {
  BiasJacobian d;  // only the noise's columns are read
  const Eigen::Vector3d x = RotationAnalytic::EnuFromPlatformPoint(
      PlatformFromMeasurement(g.range, g.direction, angle_biases, bias), rot, bias, &d, /*attitude_columns=*/false);
  *covariance = EcefCovarianceFromRotationJacobian(*g.ecef_from_enu, g.sigma, d);
  return g.radar + *g.ecef_from_enu * x;
}

// Step 3 for one plot, rotation model (the direction of g is not read):
// at the fused target (relative to the origin), T ∂x/∂β at the noise-free
// plot (*jacobian, ECEF), the covariance there and the conversion bias
// (ECEF). The rotation model's inverse is exact: at m̂ = MeasureFromEnu(x_enu)
// its platform point PlatformFromMeasurement(m̂, β) is T(a + β)ᵀ x_enu, so
// EnuFromPlot(m̂) is EnuFromPlatformPoint of that point, without the
// trigonometry of m̂ and back (the reference goes through m̂).
inline void AtFusedTargetRotation(const RotationPlotInputs& g, const Eigen::Vector3d& fused, const double* bias,
                                  const AttitudeRotation& rot, PairJacobian* jacobian, Eigen::Matrix3d* covariance,
                                  Eigen::Vector3d* conversion_bias) {
  const Eigen::Matrix3d& t = *g.ecef_from_enu;
  const Eigen::Vector3d x_enu = t.transpose() * (fused - g.radar);
  *conversion_bias = t * ConversionBiasEnu(g.sigma, x_enu, rot);
  BiasJacobian d;
  RotationAnalytic::EnuFromPlatformPoint(rot.t.transpose() * x_enu, rot, bias, &d);
  *covariance = EcefCovarianceFromRotationJacobian(t, g.sigma, d);
  jacobian->noalias() = t * d;
}

}  // namespace pairwise_internal

// A pair (a, b) with the rotation model (steps 1-4): e = W (d - b),
// ∂e/∂β_a, ∂e/∂β_b at the fused geometry, both plots' radars relative to
// one origin. angles_*: the direction cosines of each radar's (Δθ, Δε);
// rot_*: each plot's T(a + β). The fast path calls it on its compact
// records, LinearisePairFusedOnBranch on PlotGeometry.
inline void LinearisePairFusedRotation(const RotationPlotInputs& a, const RotationPlotInputs& b,
                                       const double* bias_a, const double* bias_b, const DirectionCosines& angles_a,
                                       const DirectionCosines& angles_b, const AttitudeRotation& rot_a,
                                       const AttitudeRotation& rot_b, Eigen::Vector3d* e, PairJacobian* jac_a,
                                       PairJacobian* jac_b) {
  using pairwise_internal::AtFusedTargetRotation;
  using pairwise_internal::ImpliedPositionRotation;
  Eigen::Matrix3d ca, cb;
  const Eigen::Vector3d xa = ImpliedPositionRotation(a, bias_a, angles_a, rot_a, &ca);
  const Eigen::Vector3d xb = ImpliedPositionRotation(b, bias_b, angles_b, rot_b, &cb);
  const Eigen::Vector3d d = xa - xb;
  // (C_a⁻¹ + C_b⁻¹)⁻¹ (C_a⁻¹ X_a + C_b⁻¹ X_b) = X_b + C_b (C_a + C_b)⁻¹ (X_a - X_b).
  const Eigen::Vector3d fused = xb + cb * Cholesky3(ca + cb).Solve(d);
  PairJacobian ta, tb;
  Eigen::Vector3d ba, bb;
  AtFusedTargetRotation(a, fused, bias_a, rot_a, &ta, &ca, &ba);
  AtFusedTargetRotation(b, fused, bias_b, rot_b, &tb, &cb, &bb);
  const Cholesky3 l(ca + cb);
  *e = l.SolveL<1>(d - (ba - bb));
  *jac_a = l.SolveL<kNumBiases>(ta);
  *jac_b = -l.SolveL<kNumBiases>(tb);
}

namespace pairwise_internal {

// Step 1 for one plot: X - origin at β, and the covariance of X at the
// measured plot (*covariance).
template <class Model>
Eigen::Vector3d ImpliedPosition(const PlotGeometry& g, const double* bias, const AttitudeRotation* cached,
                                const Eigen::Vector3d& origin, Eigen::Matrix3d* covariance) {
  if constexpr (kIsRotation<Model>) {
    AttitudeRotation scratch;
    return ImpliedPositionRotation(RotationPlotOf(g, origin), bias,
                                   DirectionCosinesOf(bias[kAzimuth], bias[kElevation]),
                                   PlotRotation(g.attitude, bias, cached, &scratch), covariance);
  } else {
    const Eigen::Vector3d x = Model::EnuFromPlot(g, bias, cached, nullptr);
    *covariance = PlotEcefCovarianceAnalytic(g, bias, cached);
    return EcefRelativeFromEnu(g, x, origin);
  }
}

}  // namespace pairwise_internal

// The noise-free plot of step 3 for the model: the measurement m̂ of the
// target at x_enu (radar ENU) and, for the ABCM, the equivalent errors'
// point at the target (see the file comment).
template <bool kAbcm>
PlotGeometry NoiseFreePlotAt(const PlotGeometry& g, const Polar<double>& m, const Eigen::Vector3d& x_enu) {
  PlotGeometry at = NoiseFreePlot(g, m, kAbcm);
  if constexpr (kAbcm)
    at.abcm.x_measured = at.abcm.stabilized ? x_enu : Eigen::Vector3d(at.abcm.enu_from_reported.transpose() * x_enu);
  return at;
}

namespace pairwise_internal {

// Step 3 for one plot: at the fused target (relative to origin), T ∂x/∂β
// at the noise-free plot (*jacobian, ECEF), the covariance there and the
// conversion bias (ECEF).
template <class Model>
void AtFusedTarget(const PlotGeometry& g, const Eigen::Vector3d& fused, const double* bias,
                   const AttitudeRotation* cached, const Eigen::Vector3d& origin, PairJacobian* jacobian,
                   Eigen::Matrix3d* covariance, Eigen::Vector3d* conversion_bias) {
  AttitudeRotation scratch;
  const AttitudeRotation& rot = PlotRotation(g.attitude, bias, cached, &scratch);
  if constexpr (kIsRotation<Model>) {
    // The direction is not read at the fused target.
    const RotationPlotInputs in{g.measured.range, DirectionCosines{}, g.sigma, &g.ecef_from_enu,
                                g.radar_ecef - origin};
    AtFusedTargetRotation(in, fused, bias, rot, jacobian, covariance, conversion_bias);
    return;
  } else {
    const Eigen::Vector3d x_enu = EnuFromEcef<double>(g.radar_ecef - origin, g.ecef_from_enu, fused);
    *conversion_bias = g.ecef_from_enu * ConversionBiasEnu(g, x_enu, rot);
    BiasJacobian d;
    const Polar<double> m = Model::Predict(g, x_enu, bias, cached, nullptr, nullptr);
    const PlotGeometry at = NoiseFreePlotAt<true>(g, m, x_enu);
    Model::EnuFromPlot(at, bias, cached, &d);
    *covariance = PlotEcefCovarianceAnalytic(at, bias, cached);
    jacobian->noalias() = g.ecef_from_enu * d;
  }
}

}  // namespace pairwise_internal

// A pair (a, b): e = W d, d = X_a - X_b, and ∂e/∂β_a, ∂e/∂β_b at the fused
// geometry (steps 1-4), with the analytic model. cached_*: the radars'
// rotations at β (or null).
template <class Model>
void LinearisePairFusedOnBranch(const PlotGeometry& a, const PlotGeometry& b, const double* bias_a, const double* bias_b,
                        const AttitudeRotation* cached_a, const AttitudeRotation* cached_b, Eigen::Vector3d* e,
                        PairJacobian* jac_a, PairJacobian* jac_b) {
  using pairwise_internal::AtFusedTarget;
  using pairwise_internal::ImpliedPosition;
  const Eigen::Vector3d& origin = b.radar_ecef;
  if constexpr (pairwise_internal::kIsRotation<Model>) {
    AttitudeRotation scratch_a, scratch_b;
    LinearisePairFusedRotation(RotationPlotOf(a, origin), RotationPlotOf(b, origin), bias_a, bias_b,
                               DirectionCosinesOf(bias_a[kAzimuth], bias_a[kElevation]),
                               DirectionCosinesOf(bias_b[kAzimuth], bias_b[kElevation]),
                               PlotRotation(a.attitude, bias_a, cached_a, &scratch_a),
                               PlotRotation(b.attitude, bias_b, cached_b, &scratch_b), e, jac_a, jac_b);
    return;
  }
  Eigen::Matrix3d ca, cb;
  const Eigen::Vector3d xa = ImpliedPosition<Model>(a, bias_a, cached_a, origin, &ca);
  const Eigen::Vector3d xb = ImpliedPosition<Model>(b, bias_b, cached_b, origin, &cb);
  const Eigen::Vector3d d = xa - xb;
  // (C_a⁻¹ + C_b⁻¹)⁻¹ (C_a⁻¹ X_a + C_b⁻¹ X_b) = X_b + C_b (C_a + C_b)⁻¹ (X_a - X_b).
  const Eigen::Vector3d fused = xb + cb * Eigen::LLT<Eigen::Matrix3d>(ca + cb).solve(d);
  PairJacobian ta, tb;
  Eigen::Vector3d ba, bb;
  AtFusedTarget<Model>(a, fused, bias_a, cached_a, origin, &ta, &ca, &ba);
  AtFusedTarget<Model>(b, fused, bias_b, cached_b, origin, &tb, &cb, &bb);
  const Eigen::LLT<Eigen::Matrix3d> llt(ca + cb);
  const auto l = llt.matrixL();
  *e = l.solve(d - (ba - bb));
  *jac_a = l.solve(ta);
  *jac_b = -l.solve(tb);
}

// A group's stacked linearisation: e (3(n-1)) and ∂e/∂β_k per member
// (3(n-1) x 7 each), members[0] the reference radar's plot.
struct GroupLinearisation {
  Eigen::VectorXd e;
  std::vector<Eigen::Matrix<double, Eigen::Dynamic, kNumBiases>> jacobians;
  // The group is undecidable at the zenith (residuals/zenith_branch.h): e and
  // the Jacobians are zero (it adds nothing); the caller counts it.
  bool zenith_undecidable = false;
};

namespace pairwise_internal {

// The zenith branch of a group's plots at the biases with the analytic
// model's inversion (ResolveZenithBranches); false when undecidable.
template <class Model>
bool ResolveBranches(const std::vector<const PlotGeometry*>& members, const std::vector<const double*>& bias,
                     const std::vector<const AttitudeRotation*>& cached, std::vector<PlotGeometry>* storage,
                     std::vector<const PlotGeometry*>* resolved) {
  const Eigen::Vector3d origin = members[0]->radar_ecef;
  return ResolveZenithBranches(
      members, bias,
      [&](const PlotGeometry& g, int k, Eigen::Matrix3d* cov) {
        return ImpliedPosition<Model>(g, bias[k], cached[k], origin, cov);
      },
      storage, resolved);
}

// An undecidable group's linearisation: zero rows.
inline GroupLinearisation UndecidableGroup(int n) {
  GroupLinearisation out;
  out.e = Eigen::VectorXd::Zero(3 * (n - 1));
  out.jacobians.assign(n, Eigen::Matrix<double, Eigen::Dynamic, kNumBiases>::Zero(3 * (n - 1), kNumBiases));
  out.zenith_undecidable = true;
  return out;
}

}  // namespace pairwise_internal

// LinearisePairFusedOnBranch with each plot on its zenith branch
// (residuals/zenith_branch.h). Returns false for an undecidable pair (e and the
// Jacobians zero: it adds nothing), which the caller counts.
template <class Model>
bool LinearisePairFused(const PlotGeometry& a, const PlotGeometry& b, const double* bias_a, const double* bias_b,
                        const AttitudeRotation* cached_a, const AttitudeRotation* cached_b, Eigen::Vector3d* e,
                        PairJacobian* jac_a, PairJacobian* jac_b) {
  if (!NeedsZenithBranch(a, bias_a) && !NeedsZenithBranch(b, bias_b)) {
    LinearisePairFusedOnBranch<Model>(a, b, bias_a, bias_b, cached_a, cached_b, e, jac_a, jac_b);
    return true;
  }
  std::vector<PlotGeometry> storage;
  std::vector<const PlotGeometry*> resolved;
  if (!pairwise_internal::ResolveBranches<Model>({&a, &b}, {bias_a, bias_b}, {cached_a, cached_b}, &storage,
                                                 &resolved)) {
    e->setZero();
    jac_a->setZero();
    jac_b->setZero();
    return false;
  }
  LinearisePairFusedOnBranch<Model>(*resolved[0], *resolved[1], bias_a, bias_b, cached_a, cached_b, e, jac_a, jac_b);
  return true;
}

namespace pairwise_internal {

// Steps 2 and 4 from the members' positions X_k (relative to origin),
// covariances at the measured plots, and (after at_fused(k, x̂, &J, &C, &b))
// the Jacobians, covariances and conversion biases at the fused geometry.
template <class AtFused>
GroupLinearisation StackGroup(const std::vector<Eigen::Vector3d>& x, const std::vector<Eigen::Matrix3d>& cov,
                              AtFused&& at_fused) {
  const int n = static_cast<int>(x.size());
  const int m = 3 * (n - 1);
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::LLT<Eigen::Matrix3d> llt(cov[k]);
    info += llt.solve(Eigen::Matrix3d::Identity());
    weighted += llt.solve(x[k]);
  }
  const Eigen::Vector3d fused = Eigen::LLT<Eigen::Matrix3d>(info).solve(weighted);
  std::vector<PairJacobian> t(n);
  std::vector<Eigen::Matrix3d> c(n);
  std::vector<Eigen::Vector3d> b(n);
  for (int k = 0; k < n; ++k) at_fused(k, fused, &t[k], &c[k], &b[k]);
  Eigen::MatrixXd stacked = Eigen::MatrixXd::Zero(m, m);
  Eigen::VectorXd d(m);
  for (int i = 0; i < n - 1; ++i) {
    d.segment<3>(3 * i) = (x[i + 1] - b[i + 1]) - (x[0] - b[0]);
    for (int j = 0; j < n - 1; ++j) stacked.block<3, 3>(3 * i, 3 * j) = c[0];
    stacked.block<3, 3>(3 * i, 3 * i) += c[i + 1];
  }
  const Eigen::LLT<Eigen::MatrixXd> llt(stacked);
  const auto l = llt.matrixL();
  GroupLinearisation out;
  out.e = l.solve(d);
  out.jacobians.resize(n);
  Eigen::MatrixXd rows = Eigen::MatrixXd::Zero(m, kNumBiases);
  for (int k = 1; k < n; ++k) {
    rows.setZero();
    rows.middleRows<3>(3 * (k - 1)) = t[k];
    out.jacobians[k] = l.solve(rows);
  }
  for (int k = 1; k < n; ++k) rows.middleRows<3>(3 * (k - 1)) = -t[0];
  out.jacobians[0] = l.solve(rows);
  return out;
}

}  // namespace pairwise_internal

// A group of n >= 2 plots (steps 1-4) with the analytic model.
template <class Model>
GroupLinearisation LineariseGroupFusedOnBranch(const std::vector<const PlotGeometry*>& members,
                                       const std::vector<const double*>& bias,
                                       const std::vector<const AttitudeRotation*>& cached) {
  const int n = static_cast<int>(members.size());
  const Eigen::Vector3d& origin = members[0]->radar_ecef;
  std::vector<Eigen::Vector3d> x(n);
  std::vector<Eigen::Matrix3d> cov(n);
  for (int k = 0; k < n; ++k)
    x[k] = pairwise_internal::ImpliedPosition<Model>(*members[k], bias[k], cached[k], origin, &cov[k]);
  return pairwise_internal::StackGroup(
      x, cov, [&](int k, const Eigen::Vector3d& fused, PairJacobian* t, Eigen::Matrix3d* c, Eigen::Vector3d* b) {
        pairwise_internal::AtFusedTarget<Model>(*members[k], fused, bias[k], cached[k], origin, t, c, b);
      });
}

// The same steps by automatic differentiation of the templated model
// (Model: RotationModel or AbcmModel of residuals/plot_models.h), the
// reference implementation.
// LineariseGroupFusedOnBranch with each plot on its zenith branch
// (zenith_undecidable: excluded, to be counted).
template <class Model>
GroupLinearisation LineariseGroupFused(const std::vector<const PlotGeometry*>& members,
                                       const std::vector<const double*>& bias,
                                       const std::vector<const AttitudeRotation*>& cached) {
  if (!AnyNeedsZenithBranch(members, bias)) return LineariseGroupFusedOnBranch<Model>(members, bias, cached);
  std::vector<PlotGeometry> storage;
  std::vector<const PlotGeometry*> resolved;
  if (!pairwise_internal::ResolveBranches<Model>(members, bias, cached, &storage, &resolved))
    return pairwise_internal::UndecidableGroup(static_cast<int>(members.size()));
  return LineariseGroupFusedOnBranch<Model>(resolved, bias, cached);
}

template <class Model>
GroupLinearisation LineariseGroupReferenceOnBranch(const std::vector<const PlotGeometry*>& members,
                                                   const std::vector<const double*>& bias) {
  const int n = static_cast<int>(members.size());
  const Eigen::Vector3d& origin = members[0]->radar_ecef;
  std::vector<Eigen::Vector3d> x(n);
  std::vector<Eigen::Matrix3d> cov(n);
  for (int k = 0; k < n; ++k) {
    x[k] = PlotEcefRelative<Model>(*members[k], bias[k], origin);
    cov[k] = PlotEcefCovariance(*members[k], bias[k]);
  }
  constexpr bool kAbcm = !std::is_same_v<Model, RotationModel>;  // either ABCM linearisation
  return pairwise_internal::StackGroup(
      x, cov, [&](int k, const Eigen::Vector3d& fused, PairJacobian* t, Eigen::Matrix3d* c, Eigen::Vector3d* cb) {
        const PlotGeometry& g = *members[k];
        const Eigen::Vector3d x_enu = EnuFromEcef<double>(g.radar_ecef - origin, g.ecef_from_enu, fused);
        const PlotGeometry at = NoiseFreePlotAt<kAbcm>(g, Model::template Predict<double>(g, x_enu, bias[k]), x_enu);
        *cb = g.ecef_from_enu * ConversionBiasEnu(g, x_enu, bias[k], nullptr);
        using J = ceres::Jet<double, kNumBiases>;
        J b[kNumBiases];
        for (int i = 0; i < kNumBiases; ++i) b[i] = J(bias[k][i], i);
        const Vec3<J> xj = PlotEcefRelative<Model>(at, b, origin);
        for (int r = 0; r < 3; ++r) t->row(r) = xj[r].v.transpose();
        *c = PlotEcefCovariance(at, bias[k]);
      });
}

// LineariseGroupReferenceOnBranch with each plot on its zenith branch, the
// branch chosen with the templated model's inversion.
template <class Model>
GroupLinearisation LineariseGroupReference(const std::vector<const PlotGeometry*>& members,
                                           const std::vector<const double*>& bias) {
  if (!AnyNeedsZenithBranch(members, bias)) return LineariseGroupReferenceOnBranch<Model>(members, bias);
  std::vector<PlotGeometry> storage;
  std::vector<const PlotGeometry*> resolved;
  const Eigen::Vector3d origin = members[0]->radar_ecef;
  const bool decided = ResolveZenithBranches(
      members, bias,
      [&](const PlotGeometry& g, int k, Eigen::Matrix3d* cov) {
        *cov = PlotEcefCovariance(g, bias[k]);
        return Eigen::Vector3d(PlotEcefRelative<Model>(g, bias[k], origin));
      },
      &storage, &resolved);
  if (!decided) return pairwise_internal::UndecidableGroup(static_cast<int>(members.size()));
  return LineariseGroupReferenceOnBranch<Model>(resolved, bias);
}

// The linear model of a group's residuals about the biases `at` it was
// linearised at: r(β) = e + Σ_k J_k (β_k - at_k). One residual block per
// pair or group of the per-block paths (the reference, and the fast path
// with a robust loss); BatchProblem re-linearises it between outer
// iterations (Set). Evaluate is const and reads only what Set wrote.
class LinearisedPairwiseResidual final : public ceres::CostFunction {
 public:
  explicit LinearisedPairwiseResidual(int members) {
    set_num_residuals(3 * (members - 1));
    for (int k = 0; k < members; ++k) mutable_parameter_block_sizes()->push_back(kNumBiases);
  }

  void Set(GroupLinearisation lin, const std::vector<const double*>& at) {
    lin_ = std::move(lin);
    at_.resize(at.size());
    for (size_t k = 0; k < at.size(); ++k)
      at_[k] = Eigen::Map<const Eigen::Matrix<double, kNumBiases, 1>>(at[k]);
  }

  bool Evaluate(double const* const* parameters, double* residuals, double** jacobians) const override {
    const int m = num_residuals();
    Eigen::Map<Eigen::VectorXd> r(residuals, m);
    r = lin_.e;
    for (size_t k = 0; k < at_.size(); ++k)
      r.noalias() += lin_.jacobians[k] * (Eigen::Map<const Eigen::Matrix<double, kNumBiases, 1>>(parameters[k]) - at_[k]);
    if (jacobians == nullptr) return true;
    for (size_t k = 0; k < at_.size(); ++k) {
      if (jacobians[k] == nullptr) continue;
      Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, kNumBiases, Eigen::RowMajor>>(jacobians[k], m, kNumBiases) =
          lin_.jacobians[k];
    }
    return true;
  }

 private:
  GroupLinearisation lin_;
  std::vector<Eigen::Matrix<double, kNumBiases, 1>> at_;
};

}  // namespace radreg

#endif  // RADREG_BATCH_REDUCED_PAIRWISE_LINEARISATION_H_
