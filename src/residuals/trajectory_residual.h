// Maximum-likelihood residual of one plot against a target trajectory
// (residuals/trajectory.h), with the radar's clock offset Δt (SPEC §6):
//
//   τ = time_s - Δt                      the plot's true time
//   X_s(τ), T(τ), attitude(τ)             the radar's pose, from its own track
//   x_enu = T(τ)ᵀ (X_f + R_f (anchor + p(τ)) - X_s(τ))
//   e = [ (r_m - r̂) / σr, Δθ / σθ, Δε / σε ],  (r̂, θ̂, ε̂) = Model(x_enu, β),
//   (Δθ, Δε) = DirectionResidual (model/direction.h: the zenith fold and the azimuth wrap)
//
// with p(τ) the target's position in the fusion-centre ENU frame (origin X_f,
// ENU->ECEF rotation R_f) relative to an anchor, linear in the trajectory
// block. Parameter blocks: β (7, model/bias.h), Δt (1, s), the trajectory
// (WhiteAccelerationGrid::block_size()).
//
// Jacobians: TrajectoryPlotMeasurement is autodiffed over [β, Δt, p] (p as
// an input of its own: Δt enters it through the radar's pose only); the
// linear map block -> p(τ) is applied analytically:
//   ∂e/∂block = ∂e/∂p · (aᵀ(τ) ⊗ I₃),   ∂e/∂Δt = ∂e/∂Δt|_p − ∂e/∂p · v(τ),
// v(τ) = dp/dτ. TrajectoryPlotFullAutoDiff is the same residual with the
// trajectory evaluated in Jets (full automatic differentiation over every
// block), the reference the tests check the chained Jacobian against.
//
// Model: RotationModel is evaluated at the interpolated attitude(τ);
// AbcmModel keeps its frame (the measured point and, for an unstabilised
// platform, the reported attitude at the stamp), a first-order model.
//
// TrajectoryMotionPrior: w_k,axis / σ_axis for every interval and every axis
// with σ_axis > 0 (the others are held at 0 by a SubsetManifold).
// ReferenceResidual: a reference report (SPEC §6) at true time t:
//   e = W E_refᵀ (X_f + R_f (anchor + p(t)) - X_ref),  W = diag(1/σh, 1/σh, 1/σv),
// E_ref the ENU->ECEF rotation at the reported position.
#ifndef RADREG_RESIDUALS_TRAJECTORY_RESIDUAL_H_
#define RADREG_RESIDUALS_TRAJECTORY_RESIDUAL_H_

#include <memory>
#include <type_traits>
#include <vector>

#include <ceres/autodiff_cost_function.h>
#include <ceres/cost_function.h>
#include <Eigen/Core>

#include "data/plot_geometry.h"
#include "data/reference_geometry.h"
#include "model/angles.h"
#include "model/direction.h"
#include "residuals/plot_models.h"
#include "residuals/trajectory.h"

namespace radreg {

// What a trajectory residual needs besides the plot: the frame the
// trajectories live in and the target's anchor in it.
struct TrajectoryFrame {
  Eigen::Vector3d origin_ecef = Eigen::Vector3d::Zero();      // X_f
  Eigen::Matrix3d ecef_from_enu = Eigen::Matrix3d::Identity();  // R_f
};

// A radar's pose at a plot's true time τ in the form the measurement needs:
// the target at p (fusion-centre ENU relative to its anchor) is at
// x_enu = enu_from_frame p + offset in the radar's ENU frame, the platform's
// reported attitude (heading, pitch, roll) beside it. See
// TrajectoryPlotMeasurement::PoseAt.
struct TrajectoryPlotPose {
  Eigen::Matrix3d enu_from_frame;
  Eigen::Vector3d offset;
  double attitude[3];
};

template <class Model>
class TrajectoryPlotMeasurement {
 public:
  TrajectoryPlotMeasurement(const PlotGeometry& g, const RadarTrack* track,
                            const TrajectoryFrame& frame, const Eigen::Vector3d& anchor_enu)
      : g_(g), track_(track), frame_(frame), anchor_enu_(anchor_enu) {}

  template <typename T>
  bool operator()(const T* bias, const T* dt, const T* p, T* residual) const {
    const T tau = T(g_.time_s) - dt[0];
    Vec3<T> radar;
    Mat3<T> ecef_from_enu;
    T att[3];
    track_->At(tau, &radar, &ecef_from_enu, att);
    const Vec3<T> target =
        frame_.ecef_from_enu.cast<T>() * (anchor_enu_.cast<T>() + Vec3<T>(p[0], p[1], p[2]));
    const Vec3<T> x_enu = ecef_from_enu.transpose() * (target - radar);
    ResidualAtEnu(x_enu, bias, att, residual);
    return true;
  }

  // The radar's pose at τ = time_s - Δt as operator() has it, for
  // evaluating the plot at many target positions p with Δt fixed (the
  // inner solve of batch/reduced/trajectory_normal_equations.h):
  //   x_enu = enu_from_frame p + offset,
  //   enu_from_frame = T(τ)ᵀ R_f,  offset = T(τ)ᵀ (X_f + R_f anchor - X_s(τ)).
  using Pose = TrajectoryPlotPose;
  Pose PoseAt(double dt) const {
    Vec3<double> radar;
    Mat3<double> ecef_from_enu;
    Pose pose;
    track_->At(g_.time_s - dt, &radar, &ecef_from_enu, pose.attitude);
    pose.enu_from_frame = ecef_from_enu.transpose() * frame_.ecef_from_enu;
    pose.offset = ecef_from_enu.transpose() * (frame_.ecef_from_enu * anchor_enu_ - radar);
    return pose;
  }

  // PoseAt(dt) and its derivative in Δt (the same computation carried out
  // in dual numbers through the track: ∂τ/∂Δt = -1).
  void PoseAndRateAt(double dt, Pose* pose, Pose* rate) const {
    using J = ceres::Jet<double, 1>;
    J tau(g_.time_s - dt);
    tau.v[0] = -1.0;
    Vec3<J> radar;
    Mat3<J> ecef_from_enu;
    J att[3];
    track_->At(tau, &radar, &ecef_from_enu, att);
    const Mat3<J> enu_from_frame = ecef_from_enu.transpose() * frame_.ecef_from_enu.cast<J>();
    const Vec3<J> offset = ecef_from_enu.transpose() * ((frame_.ecef_from_enu * anchor_enu_).cast<J>() - radar);
    for (int i = 0; i < 3; ++i) {
      for (int j = 0; j < 3; ++j) {
        pose->enu_from_frame(i, j) = enu_from_frame(i, j).a;
        rate->enu_from_frame(i, j) = enu_from_frame(i, j).v[0];
      }
      pose->offset[i] = offset[i].a;
      rate->offset[i] = offset[i].v[0];
      pose->attitude[i] = att[i].a;
      rate->attitude[i] = att[i].v[0];
    }
  }

  // ∂e/∂β (row-major 3x7) and ∂e/∂Δt at fixed p, from the pose and its
  // rate of PoseAndRateAt: ResidualAtEnu differentiated in β, x_enu and the
  // attitude (8 dual parts), x_enu and the attitude moving with Δt at their
  // rates. What automatic differentiation of operator() gives for blocks 0
  // and 1.
  void JacobiansAtPose(const Pose& pose, const Pose& rate, const double* bias, const double* p, double* jacobian_bias,
                       double* jacobian_dt) const {
    using J = ceres::Jet<double, kNumBiases + 1>;
    const Eigen::Vector3d pp(p[0], p[1], p[2]);
    const Eigen::Vector3d x = pose.enu_from_frame * pp + pose.offset;
    const Eigen::Vector3d dx = rate.enu_from_frame * pp + rate.offset;
    Vec3<J> xj;
    J bj[kNumBiases], aj[3], r[3];
    for (int i = 0; i < 3; ++i) {
      xj[i] = J(x[i]);
      xj[i].v[kNumBiases] = dx[i];
      aj[i] = J(pose.attitude[i]);
      aj[i].v[kNumBiases] = rate.attitude[i];
    }
    for (int b = 0; b < kNumBiases; ++b) bj[b] = J(bias[b], b);
    ResidualAtEnu(xj, bj, aj, r);
    for (int i = 0; i < 3; ++i) {
      for (int b = 0; b < kNumBiases; ++b) jacobian_bias[kNumBiases * i + b] = r[i].v[b];
      jacobian_dt[i] = r[i].v[kNumBiases];
    }
  }

  // The residual at the radar-ENU target position x_enu (the model and the
  // whitening: the part of operator() after the pose).
  template <typename T>
  void ResidualAtEnu(const Vec3<T>& x_enu, const T* bias, const T* att, T* residual) const {
    Polar<T> predicted;
    if constexpr (std::is_same_v<Model, RotationModel>) {
      predicted = MeasureFromEnuAtAttitude(x_enu, bias, att[0], att[1], att[2]);
    } else {
      predicted = Model::Predict(g_, x_enu, bias);
    }
    residual[0] = (T(g_.measured.range) - predicted.range) / g_.sigma[0];
    T d_azimuth, d_elevation;
    DirectionResidual(T(g_.measured.azimuth), T(g_.measured.elevation), predicted.azimuth,
                      predicted.elevation, &d_azimuth, &d_elevation);
    residual[1] = d_azimuth / g_.sigma[1];
    residual[2] = d_elevation / g_.sigma[2];
  }

  // e and ∂e/∂p (row-major 3x3) at p for fixed β and the pose of PoseAt:
  // ResidualAtEnu differentiated in x_enu (automatic differentiation, 3
  // dual parts), chained through the linear x_enu(p).
  void EvaluateAtPose(const Pose& pose, const double* bias, const double* p, double* residual,
                      double* jacobian_p) const {
    using J = ceres::Jet<double, 3>;
    const Eigen::Vector3d x = pose.enu_from_frame * Eigen::Vector3d(p[0], p[1], p[2]) + pose.offset;
    Vec3<J> xj;
    for (int i = 0; i < 3; ++i) {
      xj[i].a = x[i];
      xj[i].v = pose.enu_from_frame.row(i).transpose();
    }
    J bj[kNumBiases], aj[3], r[3];
    for (int b = 0; b < kNumBiases; ++b) bj[b] = J(bias[b]);
    for (int c = 0; c < 3; ++c) aj[c] = J(pose.attitude[c]);
    ResidualAtEnu(xj, bj, aj, r);
    for (int i = 0; i < 3; ++i) {
      residual[i] = r[i].a;
      for (int j = 0; j < 3; ++j) jacobian_p[3 * i + j] = r[i].v[j];
    }
  }

 private:
  const PlotGeometry g_;
  const RadarTrack* track_;
  const TrajectoryFrame frame_;
  const Eigen::Vector3d anchor_enu_;
};

template <class Model>
class TrajectoryPlotCost : public ceres::CostFunction {
 public:
  TrajectoryPlotCost(const PlotGeometry& g, const RadarTrack* track, const TrajectoryFrame& frame,
                     const Eigen::Vector3d& anchor_enu, const WhiteAccelerationGrid& grid)
      : time_s_(g.time_s),
        grid_(grid),
        inner_(new TrajectoryPlotMeasurement<Model>(g, track, frame, anchor_enu)) {
    set_num_residuals(3);
    mutable_parameter_block_sizes()->assign({kNumBiases, 1, grid.block_size()});
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* block = parameters[2];
    const double tau = time_s_ - parameters[1][0];
    const int n = grid_.coefficients();
    std::vector<double> a(n), da(n);
    const int k = grid_.Coefficients(tau, a.data(), da.data());
    const int used = std::min(n, k + 3);
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
    for (int i = 0; i < used; ++i) {
      const Eigen::Map<const Eigen::Vector3d> b(block + 3 * i);
      p += a[i] * b;
      v += da[i] * b;
    }
    const double* inner_params[3] = {parameters[0], parameters[1], p.data()};
    if (jacobians == nullptr) return inner_.Evaluate(inner_params, residuals, nullptr);
    Eigen::Matrix<double, 3, kNumBiases, Eigen::RowMajor> jb;
    Eigen::Matrix<double, 3, 1> jt;
    Eigen::Matrix<double, 3, 3, Eigen::RowMajor> jp;
    double* inner_jac[3] = {jb.data(), jt.data(), jp.data()};
    if (!inner_.Evaluate(inner_params, residuals, inner_jac)) return false;
    if (jacobians[0]) {
      Eigen::Map<decltype(jb)> j0(jacobians[0]);
      j0 = jb;
    }
    if (jacobians[1]) {
      Eigen::Map<Eigen::Vector3d> j1(jacobians[1]);
      j1 = jt - jp * v;
    }
    if (jacobians[2]) {
      const int cols = grid_.block_size();
      Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>> j(jacobians[2], 3, cols);
      j.setZero();
      for (int i = 0; i < used; ++i) j.middleCols<3>(3 * i) = a[i] * jp;
    }
    return true;
  }

 private:
  const double time_s_;
  const WhiteAccelerationGrid grid_;
  ceres::AutoDiffCostFunction<TrajectoryPlotMeasurement<Model>, 3, kNumBiases, 1, 3> inner_;
};

// The same residual with full automatic differentiation through the
// trajectory (tests: ceres::DynamicAutoDiffCostFunction over [β, Δt, block]).
template <class Model>
class TrajectoryPlotFullAutoDiff {
 public:
  TrajectoryPlotFullAutoDiff(const PlotGeometry& g, const RadarTrack* track,
                             const TrajectoryFrame& frame, const Eigen::Vector3d& anchor_enu,
                             const WhiteAccelerationGrid& grid)
      : time_s_(g.time_s), grid_(grid), inner_(g, track, frame, anchor_enu) {}

  template <typename T>
  bool operator()(T const* const* parameters, T* residual) const {
    const T tau = T(time_s_) - parameters[1][0];
    const Vec3<T> p = grid_.Position(parameters[2], tau);
    return inner_(parameters[0], parameters[1], p.data(), residual);
  }

 private:
  const double time_s_;
  const WhiteAccelerationGrid grid_;
  const TrajectoryPlotMeasurement<Model> inner_;
};

class TrajectoryMotionPrior : public ceres::CostFunction {
 public:
  TrajectoryMotionPrior(const WhiteAccelerationGrid& grid, const Eigen::Vector3d& sigma)
      : block_size_(grid.block_size()) {
    for (int k = 0; k < grid.intervals(); ++k)
      for (int axis = 0; axis < 3; ++axis)
        if (sigma[axis] > 0.0) {
          index_.push_back(WhiteAccelerationGrid::AccelerationIndex(k) + axis);
          weight_.push_back(1.0 / sigma[axis]);
        }
    set_num_residuals(static_cast<int>(index_.size()));
    mutable_parameter_block_sizes()->assign({block_size_});
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    for (size_t m = 0; m < index_.size(); ++m) residuals[m] = weight_[m] * parameters[0][index_[m]];
    if (jacobians && jacobians[0]) {
      std::fill(jacobians[0], jacobians[0] + index_.size() * block_size_, 0.0);
      for (size_t m = 0; m < index_.size(); ++m) jacobians[0][m * block_size_ + index_[m]] = weight_[m];
    }
    return true;
  }
  bool empty() const { return index_.empty(); }

 private:
  const int block_size_;
  std::vector<int> index_;
  std::vector<double> weight_;
};

// A reference report's whitened residual as an affine map of the target's
// position p (relative to its anchor, fusion-centre ENU): e = map p + offset,
// i.e. e = L (anchor + p) - W E_refᵀ (X_ref - X_f), L = W E_refᵀ R_f.
struct ReferenceMap {
  Eigen::Matrix3d map;
  Eigen::Vector3d offset;
};
inline ReferenceMap ReferenceMapOf(const ReferencePoint& ref, const TrajectoryFrame& frame,
                                   const Eigen::Vector3d& anchor_enu) {
  const Eigen::Vector3d w(1.0 / ref.sigma_horizontal_m, 1.0 / ref.sigma_horizontal_m, 1.0 / ref.sigma_vertical_m);
  ReferenceMap m;
  m.map = w.asDiagonal() * ref.ecef_from_enu.transpose() * frame.ecef_from_enu;
  m.offset = m.map * anchor_enu - w.asDiagonal() * ref.ecef_from_enu.transpose() * (ref.ecef - frame.origin_ecef);
  return m;
}

class ReferenceResidual : public ceres::CostFunction {
 public:
  ReferenceResidual(const ReferencePoint& ref, const TrajectoryFrame& frame,
                    const Eigen::Vector3d& anchor_enu, const WhiteAccelerationGrid& grid)
      : grid_(grid) {
    const ReferenceMap m = ReferenceMapOf(ref, frame, anchor_enu);
    map_ = m.map;
    offset_ = m.offset;
    a_.resize(grid.coefficients());
    used_ = std::min(grid.coefficients(), grid.Coefficients(ref.time_s, a_.data(), nullptr) + 3);
    set_num_residuals(3);
    mutable_parameter_block_sizes()->assign({grid.block_size()});
  }
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int i = 0; i < used_; ++i) p += a_[i] * Eigen::Map<const Eigen::Vector3d>(parameters[0] + 3 * i);
    Eigen::Map<Eigen::Vector3d> e(residuals);
    e = map_ * p + offset_;
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>> j(jacobians[0], 3,
                                                                              grid_.block_size());
      j.setZero();
      for (int i = 0; i < used_; ++i) j.middleCols<3>(3 * i) = a_[i] * map_;
    }
    return true;
  }

 private:
  const WhiteAccelerationGrid grid_;
  Eigen::Matrix3d map_;
  Eigen::Vector3d offset_;
  std::vector<double> a_;
  int used_ = 0;
};

}  // namespace radreg

#endif  // RADREG_RESIDUALS_TRAJECTORY_RESIDUAL_H_
