#include "batch/trajectory_normal_equations.h"

#include <algorithm>
#include <cmath>

#include <ceres/autodiff_cost_function.h>
#include <Eigen/QR>
#include <glog/logging.h>

#include "batch/band_cholesky.h"
#include "batch/inner_gauss_newton.h"
#include "batch/parallel_for.h"
#include "residuals/plot_models.h"

namespace radreg {
namespace {

// Half-width of a target's band: coefficients k .. k+2 interact, 3 axes each.
constexpr int kBandwidth = 8;

// A x = y for a target's Gauss-Newton matrix: the band factor, or (a
// target whose trajectory the data do not determine: rank-deficient A)
// the minimum-norm least-squares solution.
class TargetSolver {
 public:
  void Factor(const BandMatrix& a) {
    band_ = a;
    banded_ = band_.Factorize();
    if (!banded_) cod_.compute(a.Dense());
  }
  void Solve(double* x) const {
    if (banded_) {
      band_.Solve(x);
      return;
    }
    const Eigen::Map<Eigen::VectorXd> v(x, band_.size());
    const Eigen::VectorXd s = cod_.solve(Eigen::VectorXd(v));
    std::copy(s.data(), s.data() + s.size(), x);
  }

 private:
  BandMatrix band_;
  bool banded_ = false;
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod_;
};

struct PartialSums {
  Eigen::MatrixXd h;
  Eigen::VectorXd g;
  double s = 0.0;
  int iterations = 0;
};

}  // namespace

struct TrajectoryNormalEquations::Terms {
  struct Plot {
    Eigen::Vector3d e;
    Eigen::Matrix3d jp;                               // ∂e/∂p
    Eigen::Matrix<double, 3, kSlotSize> jb;           // ∂e/∂(β, Δt), p a function of Δt
    double b[3];                                      // spline weights of c_k .. c_{k+2}
    int k = 0;
    int slot = 0;
  };
  std::vector<Plot> plots;
  std::vector<Eigen::Vector3d> references;  // e_ref
  double cost = 0.0;
};

TrajectoryNormalEquations::TrajectoryNormalEquations(const CalibrationData& data, ModelKind model,
                                                     const WhiteAccelerationGrid& grid, const TrajectoryFrame& frame,
                                                     const std::vector<RadarTrack>* tracks, int threads)
    : data_(data),
      model_(model),
      grid_(grid),
      frame_(frame),
      tracks_(tracks),
      threads_(std::max(1, threads)),
      slot_of_radar_(data.radar_ids.size(), -1),
      plot_cost_of_(data.plots.size(), -1) {}

void TrajectoryNormalEquations::AddTarget(const std::vector<int>& plots, const Eigen::Vector3d& anchor_enu,
                                          const Eigen::Vector3d& sigma,
                                          const std::vector<const ReferencePoint*>& references,
                                          const double* start_block) {
  CHECK((sigma.array() > 0.0).all()) << "the trajectory fast path needs motion noise on every axis";
  Target t;
  t.plots = plots;
  t.anchor_enu = anchor_enu;
  t.sigma = sigma;
  for (const ReferencePoint* ref : references) {
    t.references.push_back(ReferenceMapOf(*ref, frame_, anchor_enu));
    t.reference_times.push_back(ref->time_s);
  }
  t.start.resize(3 * grid_.coefficients());
  grid_.SplineFromBlock(start_block, t.start.data());
  for (int i : plots) {
    const PlotGeometry& g = data_.plots[i];
    CHECK_EQ(plot_cost_of_[i], -1) << "plot " << i << " in two targets";
    plot_cost_of_[i] = static_cast<int>(plot_costs_.size());
    const RadarTrack* track = &(*tracks_)[g.radar];
    if (model_ == ModelKind::kRotation) {
      plot_costs_.emplace_back(
          new ceres::AutoDiffCostFunction<TrajectoryPlotMeasurement<RotationModel>, 3, kNumBiases, 1, 3>(
              new TrajectoryPlotMeasurement<RotationModel>(g, track, frame_, anchor_enu)));
    } else {
      plot_costs_.emplace_back(new ceres::AutoDiffCostFunction<TrajectoryPlotMeasurement<AbcmModel>, 3, kNumBiases, 1, 3>(
          new TrajectoryPlotMeasurement<AbcmModel>(g, track, frame_, anchor_enu)));
    }
  }
  targets_.push_back(std::move(t));
}

void TrajectoryNormalEquations::Finish() {
  std::vector<bool> used(data_.radar_ids.size(), false);
  for (const Target& t : targets_)
    for (int i : t.plots) used[data_.plots[i].radar] = true;
  slot_radars_.clear();
  for (size_t r = 0; r < used.size(); ++r) {
    if (!used[r]) continue;
    slot_of_radar_[r] = static_cast<int>(slot_radars_.size());
    slot_radars_.push_back(static_cast<int>(r));
  }
  kept_.clear();
  for (const Target& t : targets_) kept_.push_back(t.start);
  evaluated_ = false;
  const int slots = static_cast<int>(slot_radars_.size());
  set_num_residuals(kSlotSize * slots + 1);
  std::vector<int32_t> sizes;
  for (int s = 0; s < slots; ++s) sizes.push_back(kNumBiases), sizes.push_back(1);
  *mutable_parameter_block_sizes() = sizes;
}

void TrajectoryNormalEquations::GetBlock(int i, double* block) const { grid_.BlockFromSpline(kept_[i].data(), block); }

void TrajectoryNormalEquations::SetBlock(int i, const double* block) {
  grid_.SplineFromBlock(block, kept_[i].data());
  evaluated_ = false;
}

double TrajectoryNormalEquations::EvaluateTarget(const Target& t, const Eigen::VectorXd& c,
                                                 double const* const* slot_parameters, bool jacobians,
                                                 Terms* out) const {
  out->plots.resize(t.plots.size());
  double cost = 0.0;
  for (size_t n = 0; n < t.plots.size(); ++n) {
    const PlotGeometry& g = data_.plots[t.plots[n]];
    Terms::Plot& p = out->plots[n];
    p.slot = slot_of_radar_[g.radar];
    const double* bias = slot_parameters[2 * p.slot];
    const double* dt = slot_parameters[2 * p.slot + 1];
    double db[3];
    p.k = grid_.SplineBasis(g.time_s - dt[0], p.b, db);
    Eigen::Vector3d position = Eigen::Vector3d::Zero(), velocity = Eigen::Vector3d::Zero();
    for (int j = 0; j < 3; ++j) {
      position += p.b[j] * c.segment<3>(3 * (p.k + j));
      velocity += db[j] * c.segment<3>(3 * (p.k + j));
    }
    const double* params[3] = {bias, dt, position.data()};
    Eigen::Matrix<double, 3, kNumBiases, Eigen::RowMajor> jb;
    Eigen::Vector3d jt;
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> jp;
    double* jac[3] = {jacobians ? jb.data() : nullptr, jacobians ? jt.data() : nullptr, jp.data()};
    CHECK(plot_costs_[plot_cost_of_[t.plots[n]]]->Evaluate(params, p.e.data(), jac));
    p.jp = jp;
    if (jacobians) {
      p.jb.leftCols<kNumBiases>() = jb;
      p.jb.col(kNumBiases) = jt - p.jp * velocity;
    }
    cost += p.e.squaredNorm();
  }
  // The motion prior, (c_k - 2 c_{k+1} + c_{k+2}) / (T² σ) per axis.
  const double T2 = grid_.interval_s() * grid_.interval_s();
  for (int k = 0; k < grid_.intervals(); ++k) {
    const Eigen::Vector3d w = (c.segment<3>(3 * k) - 2.0 * c.segment<3>(3 * k + 3) + c.segment<3>(3 * k + 6)) / T2;
    cost += w.cwiseQuotient(t.sigma).squaredNorm();
  }
  out->references.resize(t.references.size());
  for (size_t r = 0; r < t.references.size(); ++r) {
    double b[3];
    const int k = grid_.SplineBasis(t.reference_times[r], b, nullptr);
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int j = 0; j < 3; ++j) p += b[j] * c.segment<3>(3 * (k + j));
    out->references[r] = t.references[r].map * p + t.references[r].offset;
    cost += out->references[r].squaredNorm();
  }
  out->cost = cost;
  return cost;
}

NormalEquations TrajectoryNormalEquations::Accumulate(double const* const* slot_parameters, bool jacobians,
                                                      bool solve) const {
  const int slots = static_cast<int>(slot_radars_.size());
  const int n = kSlotSize * slots;
  bool same_point = evaluated_ && solve;
  for (int s = 0; s < slots && same_point; ++s) {
    for (int b = 0; b < kNumBiases; ++b) same_point &= evaluated_at_[kSlotSize * s + b] == slot_parameters[2 * s][b];
    same_point &= evaluated_at_[kSlotSize * s + kNumBiases] == slot_parameters[2 * s + 1][0];
  }
  const int num_targets = static_cast<int>(targets_.size());
  std::vector<PartialSums> partial(num_targets);
  const double T2 = grid_.interval_s() * grid_.interval_s();

  ParallelForChunks(num_targets, threads_, [&](int i) {
    const Target& t = targets_[i];
    PartialSums& out = partial[i];
    const int m = 3 * grid_.coefficients();
    Terms terms, trial;
    // A and b = J_cᵀe at coefficients c with these terms.
    BandMatrix a(m, kBandwidth);
    Eigen::VectorXd grad(m);
    TargetSolver solver;
    const Eigen::Matrix3d prior_weight = t.sigma.cwiseInverse().cwiseAbs2().asDiagonal();
    const double d[3] = {1.0, -2.0, 1.0};
    auto normal_equations = [&](const Eigen::VectorXd& c, const Terms& e) {
      a.SetZero();
      grad.setZero();
      for (const Terms::Plot& p : e.plots) {
        const Eigen::Matrix3d jtj = p.jp.transpose() * p.jp;
        const Eigen::Vector3d jte = p.jp.transpose() * p.e;
        for (int j1 = 0; j1 < 3; ++j1) {
          grad.segment<3>(3 * (p.k + j1)) += p.b[j1] * jte;
          for (int j2 = 0; j2 <= j1; ++j2) a.AddBlock3(p.k + j1, p.k + j2, (p.b[j1] * p.b[j2]) * jtj);
        }
      }
      for (int k = 0; k < grid_.intervals(); ++k) {
        const Eigen::Vector3d w = (c.segment<3>(3 * k) - 2.0 * c.segment<3>(3 * k + 3) + c.segment<3>(3 * k + 6)) / T2;
        const Eigen::Vector3d r = prior_weight * w;  // ∂|w/σ|²/∂w / 2
        for (int j1 = 0; j1 < 3; ++j1) {
          grad.segment<3>(3 * (k + j1)) += (d[j1] / T2) * r;
          for (int j2 = 0; j2 <= j1; ++j2) a.AddBlock3(k + j1, k + j2, (d[j1] * d[j2] / (T2 * T2)) * prior_weight);
        }
      }
      for (size_t r = 0; r < t.references.size(); ++r) {
        double b[3];
        const int k = grid_.SplineBasis(t.reference_times[r], b, nullptr);
        const Eigen::Matrix3d& map = t.references[r].map;
        const Eigen::Matrix3d mtm = map.transpose() * map;
        const Eigen::Vector3d mte = map.transpose() * e.references[r];
        for (int j1 = 0; j1 < 3; ++j1) {
          grad.segment<3>(3 * (k + j1)) += b[j1] * mte;
          for (int j2 = 0; j2 <= j1; ++j2) a.AddBlock3(k + j1, k + j2, (b[j1] * b[j2]) * mtm);
        }
      }
      solver.Factor(a);
    };

    Eigen::VectorXd c = solve && !same_point ? t.start : kept_[i];
    double cost = EvaluateTarget(t, c, slot_parameters, jacobians, &terms);
    normal_equations(c, terms);
    const int iterations = solve && !same_point ? kMaxTargetIterations : 0;
    out.iterations = InnerGaussNewton(
        iterations, &c, &cost,
        [&](double* predicted) {
          Eigen::VectorXd step = -grad;
          solver.Solve(step.data());
          *predicted = -grad.dot(step);
          return step;
        },
        [&](const Eigen::VectorXd& c1) { return EvaluateTarget(t, c1, slot_parameters, jacobians, &trial); },
        [&]() {
          std::swap(terms, trial);
          normal_equations(c, terms);
        });
    if (solve) kept_[i] = c;
    // The target's cost at its optimal trajectory to second order from the
    // last iterate, and the Schur complement of the trajectory.
    Eigen::VectorXd y = grad;
    solver.Solve(y.data());
    out.s = std::max(cost - grad.dot(y), 0.0);
    if (!jacobians) return;
    out.h = Eigen::MatrixXd::Zero(n, n);
    out.g = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd hcb = Eigen::MatrixXd::Zero(m, n);
    for (const Terms::Plot& p : terms.plots) {
      const int col = kSlotSize * p.slot;
      out.h.block<kSlotSize, kSlotSize>(col, col).noalias() += p.jb.transpose() * p.jb;
      out.g.segment<kSlotSize>(col).noalias() += p.jb.transpose() * p.e;
      const Eigen::Matrix<double, 3, kSlotSize> jpt_jb = p.jp.transpose() * p.jb;
      for (int j = 0; j < 3; ++j) hcb.block<3, kSlotSize>(3 * (p.k + j), col) += p.b[j] * jpt_jb;
    }
    out.g.noalias() -= hcb.transpose() * y;
    Eigen::MatrixXd z = hcb;
    for (int col = 0; col < n; ++col)
      if (z.col(col).squaredNorm() > 0.0) solver.Solve(z.col(col).data());
    out.h.noalias() -= hcb.transpose() * z;
  });

  NormalEquations ne;
  NormalEquationSums total(0);
  int iterations = 0;
  for (const PartialSums& p : partial) total.AddCost(p.s), iterations += p.iterations;
  ne.squared_norm = total.cost();
  last_inner_iterations_ = iterations;
  if (solve) {
    evaluated_at_.assign(n, 0.0);
    for (int s = 0; s < slots; ++s) {
      std::copy(slot_parameters[2 * s], slot_parameters[2 * s] + kNumBiases, evaluated_at_.begin() + kSlotSize * s);
      evaluated_at_[kSlotSize * s + kNumBiases] = slot_parameters[2 * s + 1][0];
    }
    evaluated_ = true;
  }
  if (!jacobians) return ne;
  ne.jtj = Eigen::MatrixXd::Zero(n, n);
  ne.jtr = Eigen::VectorXd::Zero(n);
  for (const PartialSums& p : partial) {
    ne.jtj += p.h;
    ne.jtr += p.g;
  }
  ne.jtj = (0.5 * (ne.jtj + ne.jtj.transpose())).eval();
  return ne;
}

bool TrajectoryNormalEquations::Evaluate(double const* const* parameters, double* residuals,
                                         double** jacobians) const {
  return EvaluateFromNormalEquations(parameter_block_sizes(), residuals, jacobians,
                                     [&](bool with_jacobians) { return Accumulate(parameters, with_jacobians, true); });
}

}  // namespace radreg
