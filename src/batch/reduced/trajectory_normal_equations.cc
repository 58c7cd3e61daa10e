#include "batch/reduced/trajectory_normal_equations.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Cholesky>
#include <Eigen/QR>
#include <glog/logging.h>

#include "batch/reduced/band_cholesky.h"
#include "batch/reduced/inner_gauss_newton.h"
#include "util/parallel_for.h"
#include "residuals/plot_models.h"

namespace radreg {
namespace {

// A x = y for a target's Gauss-Newton matrix A = [B C; Cᵀ D]: B the band
// of its spline coefficients (free axes), D the border of its held axes'
// straight lines, C their coupling. Block elimination with B's band
// factor and the Schur complement S = D - CᵀB⁻¹C (2 per held axis); or,
// when that fails (a target whose trajectory the data do not determine:
// rank-deficient A), the minimum-norm least-squares solution.
class TargetSolver {
 public:
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  // A = L Lᵀ, L = [L_B 0; Mᵀ L_S]: B = L_B L_Bᵀ (band), M = L_B⁻¹C,
  // S = D - MᵀM = L_S L_Sᵀ.
  void Factor(const BandMatrix& a, const Eigen::MatrixXd& c, const Eigen::MatrixXd& d) {
    band_ = a;
    ok_ = band_.Factorize();
    m_.resize(c.rows(), c.cols());
    if (ok_ && d.rows() > 0) {
      m_ = c;
      band_.ForwardSolveRows(&m_);
      s_.compute(d - m_.transpose() * m_);
      ok_ = s_.info() == Eigen::Success;
    }
    if (!ok_) {
      const int nb = a.size(), m = static_cast<int>(d.rows());
      Eigen::MatrixXd full(nb + m, nb + m);
      full.topLeftCorner(nb, nb) = a.Dense();
      full.topRightCorner(nb, m) = c;
      full.bottomLeftCorner(m, nb) = c.transpose();
      full.bottomRightCorner(m, m) = d;
      cod_.compute(full);
    }
  }
  // True when A is positive definite and factored (else the minimum-norm
  // solution of Solve, and no Forward).
  bool ok() const { return ok_; }
  // x := L⁻¹ x for the rows of x (x with A's size rows).
  void Forward(RowMatrix* x) const {
    const int nb = band_.size(), m = static_cast<int>(m_.cols());
    auto top = x->topRows(nb);
    band_.ForwardSolveRows(&top);
    if (m == 0) return;
    auto bottom = x->bottomRows(m);
    bottom -= m_.transpose() * top;
    s_.matrixL().solveInPlace(bottom);
  }
  void Solve(double* x) const {
    const int nb = band_.size(), m = static_cast<int>(m_.cols());
    if (!ok_) {
      const Eigen::Map<Eigen::VectorXd> v(x, nb + m);
      const Eigen::VectorXd s = cod_.solve(Eigen::VectorXd(v));
      std::copy(s.data(), s.data() + s.size(), x);
      return;
    }
    band_.ForwardSolve(x);
    if (m > 0) {
      Eigen::Map<Eigen::VectorXd> xb(x, nb), xc(x + nb, m);
      xc -= m_.transpose() * xb;
      s_.matrixL().solveInPlace(xc);
      s_.matrixU().solveInPlace(xc);
      xb -= m_ * xc;
    }
    band_.BackwardSolve(x);
  }

 private:
  BandMatrix band_;
  RowMatrix m_;
  Eigen::LLT<Eigen::MatrixXd> s_;
  bool ok_ = false;
  Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod_;
};

struct PartialSums {
  Eigen::MatrixXd h;
  Eigen::VectorXd g;
  double s = 0.0;
};

}  // namespace

struct TrajectoryNormalEquations::PlotModel {
  virtual ~PlotModel() = default;
  // The radar's pose at τ = time_s - Δt.
  virtual TrajectoryPlotPose PoseAt(double dt) const = 0;
  // e and ∂e/∂p (row-major) at the target position p, the pose held.
  virtual void AtPose(const TrajectoryPlotPose& pose, const double* bias, const double* p, double* e,
                      double* jp) const = 0;
  // The pose and its derivative in Δt.
  virtual void PoseAndRateAt(double dt, TrajectoryPlotPose* pose, TrajectoryPlotPose* rate) const = 0;
  // ∂e/∂β (row-major 3x7) and ∂e/∂Δt at fixed p, from the pose and its rate.
  virtual void Jacobians(const TrajectoryPlotPose& pose, const TrajectoryPlotPose& rate, const double* bias,
                         const double* p, double* jb, double* jt) const = 0;
};

template <class Model>
struct TrajectoryNormalEquations::PlotModelOf final : TrajectoryNormalEquations::PlotModel {
  PlotModelOf(const PlotGeometry& g, const RadarTrack* track, const TrajectoryFrame& frame,
              const Eigen::Vector3d& anchor_enu)
      : measurement(g, track, frame, anchor_enu) {}
  TrajectoryPlotPose PoseAt(double dt) const override { return measurement.PoseAt(dt); }
  void AtPose(const TrajectoryPlotPose& pose, const double* bias, const double* p, double* e,
              double* jp) const override {
    measurement.EvaluateAtPose(pose, bias, p, e, jp);
  }
  void PoseAndRateAt(double dt, TrajectoryPlotPose* pose, TrajectoryPlotPose* rate) const override {
    measurement.PoseAndRateAt(dt, pose, rate);
  }
  void Jacobians(const TrajectoryPlotPose& pose, const TrajectoryPlotPose& rate, const double* bias, const double* p,
                 double* jb, double* jt) const override {
    measurement.JacobiansAtPose(pose, rate, bias, p, jb, jt);
  }
  const TrajectoryPlotMeasurement<Model> measurement;
};

struct TrajectoryNormalEquations::PlotAt {
  TrajectoryPlotPose pose;
  TrajectoryPlotPose rate;  // ∂pose/∂Δt, when the evaluation wants Jacobians
  double b[3], db[3];  // spline weights of c_k .. c_{k+2} and their τ-derivatives
  double g = 0.0;      // a held axis' line weight (Target)
  int k = 0;
  int slot = 0;
};

struct TrajectoryNormalEquations::Terms {
  struct Plot {
    Eigen::Vector3d e;
    Eigen::Matrix3d jp;                      // ∂e/∂p
    Eigen::Matrix<double, 3, kSlotSize> jb;  // ∂e/∂(β, Δt), p a function of Δt (OuterJacobians)
  };
  std::vector<Plot> plots;
  std::vector<Eigen::Vector3d> references;  // e_ref
};

TrajectoryNormalEquations::~TrajectoryNormalEquations() = default;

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
  Target t;
  t.plots = plots;
  t.anchor_enu = anchor_enu;
  t.sigma = sigma;
  for (int a = 0; a < 3; ++a) (sigma[a] > 0.0 ? t.free_axes : t.held_axes).push_back(a);
  t.band_size = static_cast<int>(t.free_axes.size()) * grid_.coefficients();
  t.size = t.band_size + 2 * static_cast<int>(t.held_axes.size());
  for (const ReferencePoint* ref : references) {
    t.references.push_back(ReferenceMapOf(*ref, frame_, anchor_enu));
    t.reference_times.push_back(ref->time_s);
  }
  t.start.resize(t.size);
  FromBlock(t, start_block, &t.start);
  for (int i : plots) {
    const PlotGeometry& g = data_.plots[i];
    CHECK_EQ(plot_cost_of_[i], -1) << "plot " << i << " in two targets";
    plot_cost_of_[i] = static_cast<int>(plot_costs_.size());
    const RadarTrack* track = &(*tracks_)[g.radar];
    if (model_ == ModelKind::kRotation) {
      plot_costs_.emplace_back(new PlotModelOf<RotationModel>(g, track, frame_, anchor_enu));
    } else if (model_ == ModelKind::kAbcmAboutZero) {
      plot_costs_.emplace_back(new PlotModelOf<AbcmAboutZeroModel>(g, track, frame_, anchor_enu));
    } else {
      plot_costs_.emplace_back(new PlotModelOf<AbcmModel>(g, track, frame_, anchor_enu));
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
  warm_ = kept_;
  evaluated_ = false;
  const int slots = static_cast<int>(slot_radars_.size());
  set_num_residuals(kSlotSize * slots + 1);
  std::vector<int32_t> sizes;
  for (int s = 0; s < slots; ++s) sizes.push_back(kNumBiases), sizes.push_back(1);
  *mutable_parameter_block_sizes() = sizes;
}

void TrajectoryNormalEquations::FromBlock(const Target& t, const double* block, Eigen::VectorXd* x) const {
  std::vector<double> c(3 * grid_.coefficients());
  grid_.SplineFromBlock(block, c.data());
  const int nf = static_cast<int>(t.free_axes.size());
  for (int i = 0; i < grid_.coefficients(); ++i)
    for (int q = 0; q < nf; ++q) (*x)[nf * i + q] = c[3 * i + t.free_axes[q]];
  // A held axis (w = 0) is the line c_i = α + β i: α = c_0, β = c_1 - c_0.
  for (size_t h = 0; h < t.held_axes.size(); ++h) {
    const int a = t.held_axes[h];
    (*x)[t.band_size + 2 * h] = c[a];
    (*x)[t.band_size + 2 * h + 1] = c[3 + a] - c[a];
  }
}

void TrajectoryNormalEquations::GetBlock(int i, double* block) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  const Target& t = targets_[i];
  const Eigen::VectorXd& x = kept_[i];
  std::vector<double> c(3 * grid_.coefficients());
  const int nf = static_cast<int>(t.free_axes.size());
  for (int k = 0; k < grid_.coefficients(); ++k) {
    for (int q = 0; q < nf; ++q) c[3 * k + t.free_axes[q]] = x[nf * k + q];
    for (size_t h = 0; h < t.held_axes.size(); ++h)
      c[3 * k + t.held_axes[h]] = x[t.band_size + 2 * h] + k * x[t.band_size + 2 * h + 1];
  }
  grid_.BlockFromSpline(c.data(), block);
  for (int a : t.held_axes)
    for (int k = 0; k < grid_.intervals(); ++k) block[WhiteAccelerationGrid::AccelerationIndex(k) + a] = 0.0;
}

void TrajectoryNormalEquations::StartFromLast() {
  const std::lock_guard<std::mutex> lock(mutex_);
  warm_ = kept_;
}

void TrajectoryNormalEquations::SetBlock(int i, const double* block) {
  const std::lock_guard<std::mutex> lock(mutex_);
  FromBlock(targets_[i], block, &kept_[i]);
  warm_[i] = kept_[i];
  evaluated_ = false;
}

Eigen::Vector3d TrajectoryNormalEquations::PositionAt(const Target& t, const Eigen::VectorXd& x, int k,
                                                     const double* b, double g, const double* db,
                                                     Eigen::Vector3d* velocity) const {
  const int nf = static_cast<int>(t.free_axes.size());
  Eigen::Vector3d p, v;
  for (int q = 0; q < nf; ++q) {
    const int a = t.free_axes[q];
    p[a] = v[a] = 0.0;
    for (int j = 0; j < 3; ++j) {
      p[a] += b[j] * x[nf * (k + j) + q];
      if (db) v[a] += db[j] * x[nf * (k + j) + q];
    }
  }
  for (size_t h = 0; h < t.held_axes.size(); ++h) {
    const int a = t.held_axes[h];
    p[a] = x[t.band_size + 2 * h] + g * x[t.band_size + 2 * h + 1];
    v[a] = x[t.band_size + 2 * h + 1] / grid_.interval_s();
  }
  if (velocity) *velocity = v;
  return p;
}

void TrajectoryNormalEquations::PrepareTarget(const Target& t, double const* const* slot_parameters, bool rates,
                                              std::vector<PlotAt>* at) const {
  at->resize(t.plots.size());
  for (size_t n = 0; n < t.plots.size(); ++n) {
    const PlotGeometry& g = data_.plots[t.plots[n]];
    PlotAt& a = (*at)[n];
    a.slot = slot_of_radar_[g.radar];
    const double dt = slot_parameters[2 * a.slot + 1][0];
    a.k = grid_.SplineBasis(g.time_s - dt, a.b, a.db);
    a.g = a.k + a.b[1] + 2.0 * a.b[2];  // k + ½ + u: the line through the coefficients
    const PlotModel& model = *plot_costs_[plot_cost_of_[t.plots[n]]];
    if (rates) {
      model.PoseAndRateAt(dt, &a.pose, &a.rate);
    } else {
      a.pose = model.PoseAt(dt);
    }
  }
}

void TrajectoryNormalEquations::OuterJacobians(const Target& t, const std::vector<PlotAt>& at,
                                               const Eigen::VectorXd& c, double const* const* slot_parameters,
                                               Terms* out) const {
  for (size_t n = 0; n < t.plots.size(); ++n) {
    const PlotAt& a = at[n];
    Terms::Plot& p = out->plots[n];
    Eigen::Vector3d velocity;
    const Eigen::Vector3d position = PositionAt(t, c, a.k, a.b, a.g, a.db, &velocity);
    Eigen::Matrix<double, 3, kNumBiases, Eigen::RowMajor> jb;
    Eigen::Vector3d jt;
    plot_costs_[plot_cost_of_[t.plots[n]]]->Jacobians(a.pose, a.rate, slot_parameters[2 * a.slot], position.data(),
                                                      jb.data(), jt.data());
    p.jb.leftCols<kNumBiases>() = jb;
    p.jb.col(kNumBiases) = jt - p.jp * velocity;
  }
}

double TrajectoryNormalEquations::EvaluateTarget(const Target& t, const std::vector<PlotAt>& at,
                                                 const Eigen::VectorXd& c, double const* const* slot_parameters,
                                                 Terms* out) const {
  out->plots.resize(t.plots.size());
  double cost = 0.0;
  for (size_t n = 0; n < t.plots.size(); ++n) {
    const PlotAt& a = at[n];
    Terms::Plot& p = out->plots[n];
    const Eigen::Vector3d position = PositionAt(t, c, a.k, a.b, a.g, nullptr, nullptr);
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> jp;
    plot_costs_[plot_cost_of_[t.plots[n]]]->AtPose(a.pose, slot_parameters[2 * a.slot], position.data(), p.e.data(),
                                                   jp.data());
    p.jp = jp;
    cost += p.e.squaredNorm();
  }
  // The motion prior, (c_k - 2 c_{k+1} + c_{k+2}) / (T² σ) per free axis.
  const double T2 = grid_.interval_s() * grid_.interval_s();
  const int nf = static_cast<int>(t.free_axes.size());
  for (int k = 0; k < grid_.intervals(); ++k) {
    for (int q = 0; q < nf; ++q) {
      const double w = (c[nf * k + q] - 2.0 * c[nf * (k + 1) + q] + c[nf * (k + 2) + q]) / T2;
      cost += (w / t.sigma[t.free_axes[q]]) * (w / t.sigma[t.free_axes[q]]);
    }
  }
  out->references.resize(t.references.size());
  for (size_t r = 0; r < t.references.size(); ++r) {
    double b[3];
    const int k = grid_.SplineBasis(t.reference_times[r], b, nullptr);
    const Eigen::Vector3d p = PositionAt(t, c, k, b, k + b[1] + 2.0 * b[2], nullptr, nullptr);
    out->references[r] = t.references[r].map * p + t.references[r].offset;
    cost += out->references[r].squaredNorm();
  }
  return cost;
}

NormalEquations TrajectoryNormalEquations::Accumulate(double const* const* slot_parameters, bool jacobians,
                                                      bool solve) const {
  const std::lock_guard<std::mutex> lock(mutex_);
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
    const int nf = static_cast<int>(t.free_axes.size());
    const int nh = static_cast<int>(t.held_axes.size());
    const int nb = t.band_size, m = t.size;
    Terms terms, trial;
    std::vector<PlotAt> at;
    PrepareTarget(t, slot_parameters, jacobians, &at);
    // A = [B C; Cᵀ D] and b = J_cᵀe at coefficients c with these terms.
    BandMatrix a(nb, std::max(0, 3 * nf - 1));
    Eigen::MatrixXd border_c(nb, 2 * nh), border_d(2 * nh, 2 * nh);
    Eigen::VectorXd grad(m);
    TargetSolver solver;
    const double d[3] = {1.0, -2.0, 1.0};
    // A whitened 3-vector r with ∂r/∂p = G at spline interval k (weights b,
    // held-axis line weight g): its share of A and b.
    auto add_term = [&](const Eigen::Matrix3d& G, const Eigen::Vector3d& r, int k, const double* b, double g) {
      const Eigen::Matrix3d gtg = G.transpose() * G;
      const Eigen::Vector3d gtr = G.transpose() * r;
      for (int j1 = 0; j1 < 3; ++j1) {
        for (int q = 0; q < nf; ++q) grad[nf * (k + j1) + q] += b[j1] * gtr[t.free_axes[q]];
        for (int j2 = 0; j2 <= j1; ++j2) {
          const Eigen::Matrix3d blk = (b[j1] * b[j2]) * gtg;
          for (int cq = 0; cq < nf; ++cq)
            for (int rq = j1 == j2 ? cq : 0; rq < nf; ++rq)
              a(nf * (k + j1) + rq, nf * (k + j2) + cq) += blk(t.free_axes[rq], t.free_axes[cq]);
        }
      }
      const double w[2] = {1.0, g};
      for (int h = 0; h < nh; ++h) {
        const int ah = t.held_axes[h];
        for (int s1 = 0; s1 < 2; ++s1) {
          grad[nb + 2 * h + s1] += w[s1] * gtr[ah];
          for (int j = 0; j < 3; ++j)
            for (int q = 0; q < nf; ++q) border_c(nf * (k + j) + q, 2 * h + s1) += b[j] * w[s1] * gtg(t.free_axes[q], ah);
          for (int h2 = 0; h2 < nh; ++h2)
            for (int s2 = 0; s2 < 2; ++s2) border_d(2 * h + s1, 2 * h2 + s2) += w[s1] * w[s2] * gtg(ah, t.held_axes[h2]);
        }
      }
    };
    auto normal_equations = [&](const Eigen::VectorXd& c, const Terms& e) {
      a.SetZero();
      border_c.setZero();
      border_d.setZero();
      grad.setZero();
      for (size_t n = 0; n < e.plots.size(); ++n) add_term(e.plots[n].jp, e.plots[n].e, at[n].k, at[n].b, at[n].g);
      for (int k = 0; k < grid_.intervals(); ++k) {
        for (int q = 0; q < nf; ++q) {
          const double wq = 1.0 / (t.sigma[t.free_axes[q]] * t.sigma[t.free_axes[q]]);
          const double r = wq * (c[nf * k + q] - 2.0 * c[nf * (k + 1) + q] + c[nf * (k + 2) + q]) / T2;
          for (int j1 = 0; j1 < 3; ++j1) {
            grad[nf * (k + j1) + q] += (d[j1] / T2) * r;
            for (int j2 = 0; j2 <= j1; ++j2) a(nf * (k + j1) + q, nf * (k + j2) + q) += (d[j1] * d[j2] / (T2 * T2)) * wq;
          }
        }
      }
      for (size_t r = 0; r < t.references.size(); ++r) {
        double b[3];
        const int k = grid_.SplineBasis(t.reference_times[r], b, nullptr);
        add_term(t.references[r].map, e.references[r], k, b, k + b[1] + 2.0 * b[2]);
      }
      solver.Factor(a, border_c, border_d);
    };

    Eigen::VectorXd c = solve && !same_point ? warm_[i] : kept_[i];
    double cost = EvaluateTarget(t, at, c, slot_parameters, &terms);
    normal_equations(c, terms);
    const int iterations = solve && !same_point ? kMaxTargetIterations : 0;
    InnerGaussNewton(
        iterations, &c, &cost,
        [&](double* predicted) {
          Eigen::VectorXd step = -grad;
          solver.Solve(step.data());
          *predicted = -grad.dot(step);
          return step;
        },
        [&](const Eigen::VectorXd& c1) { return EvaluateTarget(t, at, c1, slot_parameters, &trial); },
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
    OuterJacobians(t, at, c, slot_parameters, &terms);
    out.h = Eigen::MatrixXd::Zero(n, n);
    out.g = Eigen::VectorXd::Zero(n);
    Eigen::MatrixXd hcb = Eigen::MatrixXd::Zero(m, n);
    for (size_t np = 0; np < terms.plots.size(); ++np) {
      const Terms::Plot& p = terms.plots[np];
      const PlotAt& a = at[np];
      const int col = kSlotSize * a.slot;
      out.h.block<kSlotSize, kSlotSize>(col, col).noalias() += p.jb.transpose() * p.jb;
      out.g.segment<kSlotSize>(col).noalias() += p.jb.transpose() * p.e;
      const Eigen::Matrix<double, 3, kSlotSize> jpt_jb = p.jp.transpose() * p.jb;
      for (int j = 0; j < 3; ++j)
        for (int q = 0; q < nf; ++q) hcb.block<1, kSlotSize>(nf * (a.k + j) + q, col) += a.b[j] * jpt_jb.row(t.free_axes[q]);
      for (int h = 0; h < nh; ++h) {
        hcb.block<1, kSlotSize>(nb + 2 * h, col) += jpt_jb.row(t.held_axes[h]);
        hcb.block<1, kSlotSize>(nb + 2 * h + 1, col) += a.g * jpt_jb.row(t.held_axes[h]);
      }
    }
    if (solver.ok()) {
      // hcbᵀA⁻¹hcb = WᵀW, W = L⁻¹hcb: one forward substitution of every
      // column at once instead of a solve per column.
      TargetSolver::RowMatrix w(m, n + 1);
      w.leftCols(n) = hcb;
      w.col(n) = grad;
      solver.Forward(&w);
      out.g.noalias() -= w.leftCols(n).transpose() * w.col(n);
      out.h.noalias() -= w.leftCols(n).transpose() * w.leftCols(n);
      return;
    }
    out.g.noalias() -= hcb.transpose() * y;
    Eigen::MatrixXd z = hcb;
    for (int col = 0; col < n; ++col)
      if (z.col(col).squaredNorm() > 0.0) solver.Solve(z.col(col).data());
    out.h.noalias() -= hcb.transpose() * z;
  });

  NormalEquations ne;
  NormalEquationSums total(0);
  for (const PartialSums& p : partial) total.AddCost(p.s);
  ne.squared_norm = total.cost();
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
