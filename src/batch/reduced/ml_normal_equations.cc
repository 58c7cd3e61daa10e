#include "batch/reduced/ml_normal_equations.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <type_traits>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <glog/logging.h>

#include "util/parallel_for.h"
#include "residuals/zenith_branch.h"
#include "residuals/analytic_models.h"
#include "residuals/attitude_rotation.h"
#include "residuals/hessian_jet.h"
#include "model/direction.h"
#include "residuals/ml_residual.h"

namespace radreg {
namespace {

// Groups per chunk of the parallel accumulation (fixed: the rounding does
// not depend on the number of threads).
constexpr long kGroupsPerChunk = 2048;

// A group with more plots in zenith doubt than this starts from its plain
// mean only (2^3 starts at most per group).
constexpr int kMaxDoubtfulReadings = 3;

// One plot of a group at a target position: whitened residual e, ∂e/∂t
// and (optionally) ∂e/∂β of its radar's slot.
struct PlotTerms {
  Eigen::Vector3d e;
  Eigen::Matrix3d jx;
  BiasJacobian jb;
  int slot;
};

// A group's plots at target offset t: fills terms[0..n), returns Σ |e|².
template <class Model, class Plot>
double EvaluateGroup(const Plot* plots, int n, const Eigen::Vector3d& t, double const* const* slot_bias,
                     const std::vector<AttitudeRotation>& rotations, bool bias_jacobians, PlotTerms* terms) {
  double cost = 0.0;
  for (int k = 0; k < n; ++k) {
    const Plot& g = plots[k];
    PlotTerms& out = terms[k];
    out.slot = g.slot;
    const double* bias = slot_bias[g.slot];
    // As MlResidual: the block is an offset from the anchor.
    const Eigen::Vector3d d_ecef = g.anchor_from_radar + t;
    const Eigen::Vector3d x_enu = g.ecef_from_enu.transpose() * d_ecef;
    Eigen::Matrix3d dx;
    const Polar<double> predicted =
        Model::Predict(g, x_enu, bias, &rotations[g.slot], &dx, bias_jacobians ? &out.jb : nullptr);
    MlWhitenedResidual(g, predicted, out.e.data());
    const Eigen::Matrix3d dt = dx * g.ecef_from_enu.transpose();
    for (int r = 0; r < 3; ++r) {
      out.jx.row(r) = -dt.row(r) / g.sigma[r];
      if (bias_jacobians) out.jb.row(r) = -out.jb.row(r) / g.sigma[r];
    }
    cost += out.e.squaredNorm();
  }
  return cost;
}

// H_xx = Σ J_xᵀJ_x and J_xᵀe of a group's terms.
void TargetNormalEquations(const PlotTerms* terms, int n, Eigen::Matrix3d* a, Eigen::Vector3d* b) {
  a->setZero();
  b->setZero();
  for (int k = 0; k < n; ++k) {
    a->noalias() += terms[k].jx.transpose() * terms[k].jx;
    b->noalias() += terms[k].jx.transpose() * terms[k].e;
  }
}

// H_xx⁻¹: Eigen's closed form for 3 x 3 when H_xx is safely positive
// definite (the usual case: two or more lines of sight), the
// pseudo-inverse should a degenerate group make it (nearly) singular.
Eigen::Matrix3d InverseOrPseudoInverse(const Eigen::Matrix3d& a) {
  const double scale = a.diagonal().maxCoeff();
  if (scale > 0.0 && a.determinant() > 1e-12 * scale * scale * scale) return a.inverse();
  return a.completeOrthogonalDecomposition().pseudoInverse();
}

// Whether H_xx = Σ J_xᵀJ_x is too ill-conditioned to be formed: its
// product squares J_x's condition number, so below a determinant of 1e-10
// of scale³ (a condition beyond ~1e8; a group of two lines of sight at
// 150 km has ~1e-6) its small eigenvalues are lost in the rounding of the
// large ones, and Hbx H_xx⁻¹ Hxb with them. It happens next to a radar's
// vertical axis, where ∂θ/∂x grows as 1/(r cos ε) without bound: a
// target within micrometres of the axis gave eigenvalues of H_xx of 1e15
// and a rounded 0, and a Schur complement with scaled eigenvalues of -0.38.
bool IllConditioned(const Eigen::Matrix3d& a) {
  const double scale = a.diagonal().maxCoeff();
  return !(scale > 0.0 && a.determinant() > 1e-10 * scale * scale * scale);
}

// Whether a group has a plot within kProjectionElevationRad of its radar's
// vertical axis. There the attitude biases' azimuth rows of J_b grow as
// 1/cos ε like J_x's, and the Schur complement through H_xx⁻¹ cancels
// them even where H_xx itself is well conditioned: on a pass overhead
// (tests/sim/zenith_test.cc) the summed information's smallest scaled
// eigenvalue was -9e-8 with only the conditioning test, -4e-7 with plots
// above 89° projected explicitly too, and rounding (1e-15) with those above
// 85° (8 runs, measured, not derived). Above 80° (the ABCM's own default limit, where 1/cos ε > 5.8) the
// group is projected explicitly (StackedTarget below), positive
// semi-definite by construction; such plots are rare, so this costs little.
constexpr double kProjectionElevationRad = 80.0 * kPi / 180.0;

template <class Plot>
bool NearVerticalAxis(const Plot* plots, int n) {
  for (int k = 0; k < n; ++k)
    if (std::abs(plots[k].measured.elevation) > kProjectionElevationRad) return true;
  return false;
}

// An ill-conditioned group's target least squares from the Householder QR
// of its stacked J_x (3n x 3), never forming J_xᵀJ_x: Q's columns span J_x's
// range, so the projection of e and J_b on it is exact to rounding of J_x,
// not of its square. Mathematically the same as H_xx⁻¹: Q Qᵀ = J_x H_xx⁻¹ J_xᵀ.
struct StackedTarget {
  Eigen::MatrixXd q;    // 3n x 3, orthonormal
  Eigen::Vector3d qte;  // Qᵀ e
  Eigen::Matrix3d r;    // J_x = Q R
  bool full_rank = false;

  void Factor(const PlotTerms* terms, int n) {
    Eigen::MatrixXd jx(3 * n, 3);
    Eigen::VectorXd e(3 * n);
    for (int k = 0; k < n; ++k) {
      jx.middleRows<3>(3 * k) = terms[k].jx;
      e.segment<3>(3 * k) = terms[k].e;
    }
    const Eigen::HouseholderQR<Eigen::MatrixXd> qr(jx);
    q = qr.householderQ() * Eigen::MatrixXd::Identity(3 * n, 3);
    r = qr.matrixQR().topLeftCorner<3, 3>().triangularView<Eigen::Upper>();
    qte = q.transpose() * e;
    const double rmax = r.diagonal().cwiseAbs().maxCoeff();
    full_rank = rmax > 0.0 && r.diagonal().cwiseAbs().minCoeff() > 1e-14 * rmax;
  }
  // The Gauss-Newton step, argmin |J_x dx + e|.
  Eigen::Vector3d Step() const { return r.triangularView<Eigen::Upper>().solve(-qte); }
};

// ResidualTargetHessians (below) by Ceres' nested Jets through
// Reference::Predict: any model.
template <class Reference, class Plot>
void ResidualTargetHessiansByJets(const Plot& g, const Eigen::Vector3d& t, const double* bias,
                                  Eigen::Matrix3d* hessians) {
  Vec3<HessianJet> tj;
  for (int i = 0; i < 3; ++i) tj[i] = HessianJet::Seed(t[i], i);
  HessianJet b[kNumBiases];
  for (int k = 0; k < kNumBiases; ++k) b[k] = HessianJet(bias[k]);
  Vec3<HessianJet> d_ecef;
  for (int i = 0; i < 3; ++i) d_ecef[i] = tj[i] + g.anchor_from_radar[i];
  Vec3<HessianJet> x_enu;
  for (int r = 0; r < 3; ++r)
    x_enu[r] = g.ecef_from_enu(0, r) * d_ecef[0] + g.ecef_from_enu(1, r) * d_ecef[1] +
               g.ecef_from_enu(2, r) * d_ecef[2];
  const Polar<HessianJet> p = Reference::template Predict<HessianJet>(g, x_enu, b);
  const HessianJet* pc[3] = {&p.range, &p.azimuth, &p.elevation};
  for (int r = 0; r < 3; ++r)
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) hessians[r](i, k) = -pc[r]->Hessian(i, k) / g.sigma[r];
}

// ∂²e/∂t_i∂t_j of a plot's whitened residual e (3: one matrix per
// component) at target offset t: Ceres' nested Jets through the model's
// templates (Reference, residuals/plot_models.h), or for the rotation model
// its hand-derived curvature (RotationAnalytic::PredictionHessians, checked
// against the Jets in tests/residuals/analytic_models_test.cc: a tenth of
// the time). `cached`: the radar's rotation at these biases. e_c = (m_c - p_c) / σ_c
// up to a constant (MlWhitenedResidual: the azimuth wrap and the zenith
// fold add multiples of π; both readings have ∂e_c/∂p_c = -1/σ_c), so its
// second derivatives are -∂²p_c/∂t²/σ_c of the prediction p.
template <class Reference, class Plot>
void ResidualTargetHessians(const Plot& g, const Eigen::Vector3d& t, const double* bias,
                            const AttitudeRotation* cached, Eigen::Matrix3d* hessians) {
  if constexpr (std::is_same_v<Reference, RotationModel>) {
    // x_enu = T(L, λ)ᵀ (anchor - X_s + t): ∂²/∂t² = T(L, λ) ∂²/∂x_enu² T(L, λ)ᵀ.
    const Eigen::Vector3d x_enu = g.ecef_from_enu.transpose() * (g.anchor_from_radar + t);
    RotationAnalytic::PredictionHessians(g, x_enu, bias, cached, hessians);
    for (int r = 0; r < 3; ++r) hessians[r] = g.ecef_from_enu * hessians[r] * g.ecef_from_enu.transpose() / -g.sigma[r];
  } else {
    ResidualTargetHessiansByJets<Reference>(g, t, bias, hessians);
  }
}

}  // namespace

MlNormalEquations::MlNormalEquations(const CalibrationData& data, ModelKind model, int threads)
    : data_(data), model_(model), threads_(std::max(1, threads)), slot_of_radar_(data.radar_ids.size(), -1) {
  group_start_.push_back(0);
}

void MlNormalEquations::Reserve(long groups, long plots) {
  group_start_.reserve(groups + 1);
  anchors_.reserve(groups);
  plots_.reserve(plots);
}

MlNormalEquations::Plot MlNormalEquations::MakePlot(int plot, const Eigen::Vector3d& anchor_ecef) const {
  const PlotGeometry& g = data_.plots[plot];
  Plot p;
  p.ecef_from_enu = g.ecef_from_enu;
  p.anchor_from_radar = anchor_ecef - g.radar_ecef;
  p.measured = g.measured;
  std::copy(g.sigma, g.sigma + 3, p.sigma);
  p.attitude = g.attitude;
  p.abcm.frame = &g.abcm;
  p.slot = g.radar;
  return p;
}

void MlNormalEquations::AddGroup(const int* plots, int n, const Eigen::Vector3d& anchor_ecef) {
  for (int k = 0; k < n; ++k) plots_.push_back(MakePlot(plots[k], anchor_ecef));
  group_start_.push_back(static_cast<int>(plots_.size()));
  anchors_.push_back(anchor_ecef);
}

void MlNormalEquations::AddGroups(const std::vector<int>& members, const std::vector<std::pair<int, int>>& spans,
                                  const std::vector<Eigen::Vector3d>& anchors) {
  CHECK_EQ(spans.size(), anchors.size());
  const size_t plots_before = plots_.size();
  int end = 0;
  for (const auto& [first, n] : spans) {
    CHECK_EQ(first, end) << "spans not consecutive";
    end += n;
  }
  CHECK_LE(static_cast<size_t>(end), members.size());
  const size_t total = plots_before + static_cast<size_t>(end);
  ResizeForWriting(&plots_, total, threads_);
  for (const auto& [first, n] : spans) group_start_.push_back(static_cast<int>(plots_before) + first + n);
  anchors_.insert(anchors_.end(), anchors.begin(), anchors.end());
  constexpr long kChunk = 4096;
  ParallelForChunks(ChunkCount(static_cast<long>(spans.size()), kChunk), threads_, [&](int c) {
    const size_t stop = std::min(spans.size(), static_cast<size_t>(c + 1) * kChunk);
    for (size_t k = static_cast<size_t>(c) * kChunk; k < stop; ++k) {
      const auto [first, n] = spans[k];
      for (int i = first; i < first + n; ++i) plots_[plots_before + i] = MakePlot(members[i], anchors[k]);
    }
  });
}

void MlNormalEquations::Finish() {
  std::vector<bool> used(data_.radar_ids.size(), false);
  for (const Plot& p : plots_) used[p.slot] = true;
  slot_radars_.clear();
  for (size_t r = 0; r < used.size(); ++r) {
    if (!used[r]) continue;
    slot_of_radar_[r] = static_cast<int>(slot_radars_.size());
    slot_radars_.push_back(static_cast<int>(r));
  }
  for (Plot& p : plots_) p.slot = slot_of_radar_[p.slot];
  const int n = static_cast<int>(slot_radars_.size());
  targets_.assign(anchors_.size(), Eigen::Vector3d::Zero());
  evaluated_at_.assign(n, BiasVector{});
  evaluated_ = false;
  set_num_residuals(kNumBiases * n + 1);
  mutable_parameter_block_sizes()->assign(n, kNumBiases);
}

template <class Model>
NormalEquations MlNormalEquations::AccumulateModel(double const* const* bias, bool jacobians,
                                                   bool at_anchors) const {
  const int slots = static_cast<int>(slot_radars_.size());
  // What depends on the biases only: T_p2ENU of each (stabilised) radar.
  std::vector<AttitudeRotation> rotations(slots);
  for (int s = 0; s < slots; ++s) rotations[s] = AttitudeRotationAt(bias[s], ReportedAttitude{});

  const long groups = static_cast<long>(anchors_.size());
  const int chunks = ChunkCount(groups, kGroupsPerChunk);
  std::vector<NormalEquationSums> sums(chunks, NormalEquationSums(jacobians ? slots : 0));
  int max_members = 0;
  for (long g = 0; g < groups; ++g) max_members = std::max(max_members, group_start_[g + 1] - group_start_[g]);
  bool same_point = evaluated_ && !at_anchors;
  // Bit for bit (-0 and 0 differ): the stored result is these biases' own.
  for (int s = 0; s < slots && same_point; ++s)
    same_point = std::memcmp(evaluated_at_[s].data(), bias[s], kNumBiases * sizeof(double)) == 0;
  if (same_point && (last_has_jacobians_ || !jacobians)) {
    if (jacobians) return last_;
    NormalEquations cost_only;
    cost_only.squared_norm = last_.squared_norm;
    return cost_only;
  }

  ParallelForChunks(chunks, threads_, [&](int chunk) {
    NormalEquationSums& out = sums[chunk];
    std::vector<PlotTerms> terms(max_members), trial(max_members);
    const long end = std::min<long>(groups, (chunk + 1) * kGroupsPerChunk);
    for (long g = chunk * kGroupsPerChunk; g < end; ++g) {
      const Plot* plots = plots_.data() + group_start_[g];
      const int n = group_start_[g + 1] - group_start_[g];
      auto evaluate = [&](const Eigen::Vector3d& t, PlotTerms* into) {
        return EvaluateGroup<Model>(plots, n, t, bias, rotations, jacobians, into);
      };
      // The position a plot implies at these biases, in its plain reading
      // or read as the raw measurement the radar folded (model/direction.h).
      auto implied = [&](const Plot& pg, bool unfolded) -> Eigen::Vector3d {
        if (!unfolded)
          return pg.ecef_from_enu * Model::EnuFromPlot(pg, bias[pg.slot], &rotations[pg.slot], nullptr) -
                 pg.anchor_from_radar;
        Plot q = pg;
        UnfoldedReading(pg.measured.azimuth, pg.measured.elevation, &q.measured.azimuth, &q.measured.elevation);
        return q.ecef_from_enu * Model::EnuFromPlot(q, bias[q.slot], &rotations[q.slot], nullptr) -
               q.anchor_from_radar;
      };
      Eigen::Matrix3d a;
      Eigen::Vector3d b;
      Eigen::Matrix3d a_inv;
      StackedTarget stacked;
      // From t: the inner Gauss-Newton to the target's minimum for these
      // biases; leaves terms, a, b, a_inv at the result.
      auto solve_from = [&](Eigen::Vector3d* t, int iterations) {
        double cost = evaluate(*t, terms.data());
        TargetNormalEquations(terms.data(), n, &a, &b);
        a_inv = InverseOrPseudoInverse(a);
        InnerGaussNewton(
            iterations, t, &cost,
            [&](double* predicted) {
              if (IllConditioned(a)) {
                stacked.Factor(terms.data(), n);
                if (stacked.full_rank) {
                  *predicted = stacked.qte.squaredNorm();
                  return Eigen::Vector3d(stacked.Step());
                }
              }
              const Eigen::Vector3d step = -(a_inv * b);
              *predicted = -b.dot(step);
              return step;
            },
            [&](const Eigen::Vector3d& t1) { return evaluate(t1, trial.data()); },
            [&]() {
              std::swap(terms, trial);
              TargetNormalEquations(terms.data(), n, &a, &b);
              a_inv = InverseOrPseudoInverse(a);
            });
        return cost;
      };
      // The target for these biases: Gauss-Newton from the mean of the
      // positions the plots imply (or from the last solution at the very
      // same biases: the Jacobian evaluation that follows an accepted
      // step's cost evaluation), so the result is a function of β alone.
      Eigen::Vector3d t;
      double cost;
      if (at_anchors) {
        t.setZero();
        cost = solve_from(&t, 0);
      } else if (same_point) {
        // At the very same biases the last solution is final: the same bits
        // as the evaluation that found it.
        t = targets_[g];
        cost = solve_from(&t, 0);
      } else {
        // A plot within |Δε| (and 3σε) of the zenith may have been folded
        // (model/direction.h): its inversion is then on the wrong side of
        // the zenith, a start in the other branch's basin; the other plots
        // of the group, when there are any, start the target alone.
        Eigen::Vector3d sum = Eigen::Vector3d::Zero();
        int used = 0;
        unsigned doubtful = 0;  // bit k: plot k admits both readings
        for (int pass = 0; pass < 2 && used == 0; ++pass) {
          for (int k = 0; k < n; ++k) {
            const Plot& pg = plots[k];
            if (pass == 0 && k < 32 &&
                PlotReadings(pg.measured.elevation, pg.sigma[2], bias[pg.slot]) == DirectionReadings::kBoth)
              doubtful |= 1u << k;
            if (pass == 0 && std::abs(pg.measured.elevation) >
                                 kPi / 2 - std::abs(bias[pg.slot][kElevation]) - 3.0 * pg.sigma[2])
              continue;
            sum += implied(pg, false);
            ++used;
          }
        }
        t = sum / used;
        cost = solve_from(&t, kMaxTargetIterations);
        // Near the zenith the group's cost has a minimum per reading of its
        // doubtful plots (a target and its mirror image), and a false
        // stationary point on the radar's vertical axis, where the azimuth
        // is undefined and its derivative unbounded: the Gauss-Newton
        // information there is rounding, not information. Start also from
        // every combination of readings (at most 2^3) and keep the lowest
        // minimum: the group's maximum likelihood, a function of β alone.
        if (doubtful != 0 && __builtin_popcount(doubtful) <= kMaxDoubtfulReadings) {
          Eigen::Vector3d best_t = t;
          double best_cost = cost;
          for (unsigned combo = 0; combo <= doubtful; ++combo) {
            if ((combo & ~doubtful) != 0) continue;  // only subsets of the doubtful plots
            Eigen::Vector3d start = Eigen::Vector3d::Zero();
            for (int k = 0; k < n; ++k) start += implied(plots[k], k < 32 && ((combo >> k) & 1u));
            Eigen::Vector3d t1 = start / n;
            const double c1 = solve_from(&t1, kMaxTargetIterations);
            if (c1 < best_cost) {
              best_cost = c1;
              best_t = t1;
            }
          }
          t = best_t;
          cost = solve_from(&t, 0);
        }
      }
      if (!at_anchors) targets_[g] = t;
      const bool ill_conditioned = IllConditioned(a) || NearVerticalAxis(plots, n);
      if (ill_conditioned) stacked.Factor(terms.data(), n);
      // The group's cost at its optimal target, to second order from the
      // last iterate: s - bᵀ H_xx⁻¹ b (= s - |Qᵀe|²), the constant of the
      // reduced model.
      const Eigen::Vector3d y = a_inv * b;
      out.AddCost(std::max(cost - (ill_conditioned ? stacked.qte.squaredNorm() : b.dot(y)), 0.0));
      if (!jacobians) continue;
      if (ill_conditioned) {
        // The same Schur complement from the projection P = I - Q Qᵀ: the
        // projected Jacobian P J_b (and P e) formed explicitly, then its Gram
        // matrix, which is positive semi-definite by construction. Next to
        // the axis J_b's azimuth rows are as large as J_x's (∂θ/∂β grows as
        // 1/cos ε too), so J_bᵀJ_b - (QᵀJ_b)ᵀ(QᵀJ_b) would cancel terms of
        // 1e20 and keep their rounding.
        std::vector<int> columns(slots, -1);  // slot -> its first column in the group's J_b
        int width = 0;
        for (int i = 0; i < n; ++i)
          if (columns[terms[i].slot] < 0) {
            columns[terms[i].slot] = width;
            width += kNumBiases;
          }
        Eigen::MatrixXd pjb = Eigen::MatrixXd::Zero(3 * n, width);
        Eigen::VectorXd pe(3 * n);
        for (int i = 0; i < n; ++i) {
          pjb.block<3, kNumBiases>(3 * i, columns[terms[i].slot]) = terms[i].jb;
          pe.segment<3>(3 * i) = terms[i].e;
        }
        pjb -= stacked.q * (stacked.q.transpose() * pjb);
        pe -= stacked.q * stacked.qte;
        const Eigen::MatrixXd h = pjb.transpose() * pjb;
        const Eigen::VectorXd gr = pjb.transpose() * pe;
        for (int s1 = 0; s1 < slots; ++s1) {
          if (columns[s1] < 0) continue;
          out.g[s1].noalias() += gr.segment<kNumBiases>(columns[s1]);
          for (int s2 = s1; s2 < slots; ++s2)
            if (columns[s2] >= 0)
              out.H(s1, s2).noalias() += h.block<kNumBiases, kNumBiases>(columns[s1], columns[s2]);
        }
        continue;
      }
      // The Schur complement of the target block (Kaufman's reduced
      // Gauss-Newton matrix and gradient).
      for (int i = 0; i < n; ++i) {
        const PlotTerms& ti = terms[i];
        out.H(ti.slot, ti.slot).noalias() += ti.jb.transpose() * ti.jb;
        const Eigen::Matrix<double, kNumBiases, 3> hbx_i = ti.jb.transpose() * ti.jx;
        out.g[ti.slot].noalias() += ti.jb.transpose() * ti.e - hbx_i * y;
        const Eigen::Matrix<double, kNumBiases, 3> z = hbx_i * a_inv;
        for (int j = 0; j < n; ++j) {
          const PlotTerms& tj = terms[j];
          if (ti.slot > tj.slot) continue;
          out.H(ti.slot, tj.slot).noalias() -= z * (tj.jb.transpose() * tj.jx).transpose();
        }
      }
    }
  });
  NormalEquations result = Reduce(sums, slots, jacobians);
  if (!at_anchors) {
    for (int s = 0; s < slots; ++s) std::copy(bias[s], bias[s] + kNumBiases, evaluated_at_[s].begin());
    evaluated_ = true;
    last_ = result;
    last_has_jacobians_ = jacobians;
  }
  return result;
}

template <class Model>
MlNormalEquations::ScoreBias MlNormalEquations::ScoreBiasModel(double const* const* bias) const {
  const int slots = static_cast<int>(slot_radars_.size());
  // Every target at its optimum for these biases (targets_).
  AccumulateModel<Model>(bias, false, false);
  std::vector<AttitudeRotation> rotations(slots);
  for (int s = 0; s < slots; ++s) rotations[s] = AttitudeRotationAt(bias[s], ReportedAttitude{});
  const long groups = static_cast<long>(anchors_.size());
  const int chunks = ChunkCount(groups, kGroupsPerChunk);
  std::vector<Eigen::VectorXd> sums(chunks, Eigen::VectorXd::Zero(kNumBiases * slots));
  std::vector<long> left_out(chunks, 0);
  int max_members = 0;
  for (long g = 0; g < groups; ++g) max_members = std::max(max_members, group_start_[g + 1] - group_start_[g]);
  ParallelForChunks(chunks, threads_, [&](int chunk) {
    std::vector<PlotTerms> terms(max_members);
    std::vector<Eigen::Vector3d> h(max_members);
    const long end = std::min<long>(groups, (chunk + 1) * kGroupsPerChunk);
    for (long g = chunk * kGroupsPerChunk; g < end; ++g) {
      const Plot* plots = plots_.data() + group_start_[g];
      const int n = group_start_[g + 1] - group_start_[g];
      const Eigen::Vector3d& t = targets_[g];
      EvaluateGroup<Model>(plots, n, t, bias, rotations, true, terms.data());
      Eigen::Matrix3d a;
      Eigen::Vector3d unused;
      TargetNormalEquations(terms.data(), n, &a, &unused);
      if (IllConditioned(a)) {
        ++left_out[chunk];
        continue;
      }
      const Eigen::Matrix3d a_inv = a.inverse();
      // h = Σ_ij (H_xx⁻¹)_ij ∂²e/∂t_i∂t_j per plot, then P h = h - J_x H_xx⁻¹ J_xᵀ h.
      Eigen::Vector3d jxt_h = Eigen::Vector3d::Zero();
      for (int k = 0; k < n; ++k) {
        Eigen::Matrix3d hess[3];
        ResidualTargetHessians<typename Model::Reference>(plots[k], t, bias[plots[k].slot], &rotations[plots[k].slot],
                                                         hess);
        for (int r = 0; r < 3; ++r) h[k][r] = (a_inv.array() * hess[r].array()).sum();
        jxt_h.noalias() += terms[k].jx.transpose() * h[k];
      }
      const Eigen::Vector3d y = a_inv * jxt_h;
      for (int k = 0; k < n; ++k) {
        const Eigen::Vector3d ph = h[k] - terms[k].jx * y;
        sums[chunk].segment<kNumBiases>(kNumBiases * terms[k].slot).noalias() += 0.5 * terms[k].jb.transpose() * ph;
      }
    }
  });
  ScoreBias out;
  out.b = Eigen::VectorXd::Zero(kNumBiases * slots);
  for (int c = 0; c < chunks; ++c) {
    out.b += sums[c];
    out.groups_left_out += left_out[c];
  }
  return out;
}

MlNormalEquations::ScoreBias MlNormalEquations::ProfileScoreBias(double const* const* slot_biases) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (model_ == ModelKind::kRotation) return ScoreBiasModel<RotationAnalytic>(slot_biases);
  if (model_ == ModelKind::kAbcmAboutZero) return ScoreBiasModel<AbcmAboutZeroAnalytic>(slot_biases);
  return ScoreBiasModel<AbcmAnalytic>(slot_biases);
}

NormalEquations MlNormalEquations::Accumulate(double const* const* slot_biases, bool jacobians,
                                              bool at_anchors) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (model_ == ModelKind::kRotation) return AccumulateModel<RotationAnalytic>(slot_biases, jacobians, at_anchors);
  if (model_ == ModelKind::kAbcmAboutZero)
    return AccumulateModel<AbcmAboutZeroAnalytic>(slot_biases, jacobians, at_anchors);
  return AccumulateModel<AbcmAnalytic>(slot_biases, jacobians, at_anchors);
}

bool MlNormalEquations::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  return EvaluateFromNormalEquations(parameter_block_sizes(), residuals, jacobians,
                                     [&](bool with_jacobians) { return Accumulate(parameters, with_jacobians); });
}

}  // namespace radreg
