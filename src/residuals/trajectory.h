// Target trajectories and radar tracks as functions of true time, for the
// trajectory formulation of the ML calibrator (asynchronous radars, clock
// offsets; SPEC §6).
//
// WhiteAccelerationGrid: the target motion of SPEC §5.3, exactly. Time is cut
// into N intervals [t0 + kT, t0 + (k+1)T); on interval k the acceleration w_k
// (3, fusion-centre ENU, m/s²) is constant. The target's parameter block is
//
//   [p0 (3), v0 (3), w_0 (3), ..., w_{N-1} (3)]     size 6 + 3N
//
// (p0 relative to an anchor, fusion-centre ENU, m; v0 m/s; w m/s²) and, with
// s = t - t0 in interval k (τ = s - kT),
//
//   p(t) = p0 + s v0 + Σ_{j<k} T (s - (j + ½) T) w_j + ½ τ² w_k,
//
// linear in the block: p(t) = Σ_i a_i(t) block[3i .. 3i+2] with a = [1, s,
// c_0(t), ..., c_{N-1}(t)]. The velocity is Σ_i a_i'(t) block[3i ..], a' =
// [0, 1, T (j < k), τ (j = k), 0 (j > k)]. Position and velocity are
// continuous in t (the acceleration jumps at the grid times), so the map is
// once continuously differentiable in t. Outside [t0, t0 + NT] the first or
// last interval's quadratic is extended. This is the simulator's
// WhiteAccelerationTrack (sim/motion.h) written in its parameters; with the
// same grid (t0 a multiple of the problem's scan interval T) it reproduces
// the simulated motion to rounding.
//
// RadarTrack: a radar's pose at any true time from its own samples in the
// log (the INS record at each plot stamp, SPEC §6): position (ECEF relative
// to an origin), latitude and longitude, and the reported heading, pitch and
// roll, each interpolated by a piecewise-cubic Hermite interpolant whose
// node slopes are those of the quadratic through the node and its two
// neighbours (one-sided at the ends; linear with two samples, constant with
// one). It is C¹, reproduces the samples exactly, and is exact for motion
// that is quadratic over the three samples around a segment; for the
// simulator's ships (piecewise-quadratic, acceleration jumping every scan
// interval) the error at a time δ from a sample is ≲ |Δa| h δ / 4 (h the
// sample spacing, Δa the acceleration jump). Beyond the first and last
// samples it extends linearly with the end slope. T(L, λ) is eq. 8 at the
// latitude and longitude of the interpolated position (LatLonFromEcef and
// EcefFromEnuRotation of geodesy/geodesy.h, templated for the Jets).
#ifndef RADREG_RESIDUALS_TRAJECTORY_H_
#define RADREG_RESIDUALS_TRAJECTORY_H_

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include <ceres/jet.h>
#include <Eigen/Core>

#include "geodesy/geodesy.h"
#include "model/direction.h"
#include "model/measurement.h"
#include "model/polar.h"

namespace radreg {


class WhiteAccelerationGrid {
 public:
  WhiteAccelerationGrid() = default;
  WhiteAccelerationGrid(double origin_s, double interval_s, int intervals)
      : origin_s_(origin_s), interval_s_(interval_s), intervals_(intervals) {}

  double origin_s() const { return origin_s_; }
  double interval_s() const { return interval_s_; }
  int intervals() const { return intervals_; }
  int coefficients() const { return 2 + intervals_; }
  int block_size() const { return 3 * coefficients(); }
  // Index in the block of w_k's first component.
  static int AccelerationIndex(int k) { return 6 + 3 * k; }

  // The interval k holding t (clamped to [0, N-1]) and τ = t - t0 - kT.
  int IntervalOf(double t, double* tau) const {
    const double s = t - origin_s_;
    int k = static_cast<int>(std::floor(s / interval_s_));
    if (k > 0 && k * interval_s_ > s) --k;
    if (k < intervals_ - 1 && (k + 1) * interval_s_ <= s) ++k;
    k = std::clamp(k, 0, intervals_ - 1);
    *tau = s - k * interval_s_;
    return k;
  }

  // a(t) and a'(t) (each of length coefficients(); either may be null).
  // Returns the interval k: a_i = 0 for i > k + 2.
  int Coefficients(double t, double* a, double* da) const {
    double tau;
    const int k = IntervalOf(t, &tau);
    const double s = t - origin_s_, T = interval_s_;
    if (a) {
      a[0] = 1.0;
      a[1] = s;
      for (int j = 0; j < k; ++j) a[2 + j] = T * (s - (j + 0.5) * T);
      a[2 + k] = 0.5 * tau * tau;
      for (int j = k + 1; j < intervals_; ++j) a[2 + j] = 0.0;
    }
    if (da) {
      da[0] = 0.0;
      da[1] = 1.0;
      for (int j = 0; j < k; ++j) da[2 + j] = T;
      da[2 + k] = tau;
      for (int j = k + 1; j < intervals_; ++j) da[2 + j] = 0.0;
    }
    return k;
  }

  // Position (relative to the anchor) and velocity at t from a block.
  void Evaluate(const double* block, double t, Eigen::Vector3d* position,
                Eigen::Vector3d* velocity) const {
    std::vector<double> a(coefficients()), da(coefficients());
    const int k = Coefficients(t, a.data(), da.data());
    Eigen::Vector3d p = Eigen::Vector3d::Zero(), v = Eigen::Vector3d::Zero();
    for (int i = 0; i <= k + 2 && i < coefficients(); ++i) {
      const Eigen::Map<const Eigen::Vector3d> b(block + 3 * i);
      p += a[i] * b;
      v += da[i] * b;
    }
    if (position) *position = p;
    if (velocity) *velocity = v;
  }

  // The same trajectories in the uniform quadratic B-spline basis (the
  // fast path, batch/reduced/trajectory_normal_equations.h): the C¹ piecewise
  // quadratics on the grid are also p(t) = Σ_i c_i B_i(t), i = 0 .. N+1,
  // with on interval k (u = τ / T, only three coefficients)
  //
  //   p = ½(1-u)² c_k + ½(1 + 2u - 2u²) c_{k+1} + ½u² c_{k+2},
  //   p' = ((u-1) c_k + (1-2u) c_{k+1} + u c_{k+2}) / T,
  //   w_k = p'' = (c_k - 2 c_{k+1} + c_{k+2}) / T²,
  //
  // so a plot touches 9 parameters and the motion prior is a second
  // difference: banded normal equations instead of dense ones. Returns k;
  // b, db (3 each; db may be null) the weights of c_k, c_{k+1}, c_{k+2}.
  int SplineBasis(double t, double* b, double* db) const {
    double tau;
    const int k = IntervalOf(t, &tau);
    const double u = tau / interval_s_;
    b[0] = 0.5 * (1.0 - u) * (1.0 - u);
    b[1] = 0.5 * (1.0 + 2.0 * u - 2.0 * u * u);
    b[2] = 0.5 * u * u;
    if (db) {
      db[0] = (u - 1.0) / interval_s_;
      db[1] = (1.0 - 2.0 * u) / interval_s_;
      db[2] = u / interval_s_;
    }
    return k;
  }
  // block [p0, v0, w_0 ..] -> spline coefficients c (3 (N + 2), c_i at 3i):
  // c_0 = p0 - ½T v0, c_1 = p0 + ½T v0, c_{k+2} = 2 c_{k+1} - c_k + T² w_k.
  void SplineFromBlock(const double* block, double* c) const {
    const double T = interval_s_;
    for (int a = 0; a < 3; ++a) {
      c[a] = block[a] - 0.5 * T * block[3 + a];
      c[3 + a] = block[a] + 0.5 * T * block[3 + a];
      for (int k = 0; k < intervals_; ++k)
        c[3 * (k + 2) + a] = 2.0 * c[3 * (k + 1) + a] - c[3 * k + a] + T * T * block[AccelerationIndex(k) + a];
    }
  }
  // The inverse: p0 = ½(c_0 + c_1), v0 = (c_1 - c_0) / T, w_k as above.
  void BlockFromSpline(const double* c, double* block) const {
    const double T = interval_s_;
    for (int a = 0; a < 3; ++a) {
      block[a] = 0.5 * (c[a] + c[3 + a]);
      block[3 + a] = (c[3 + a] - c[a]) / T;
      for (int k = 0; k < intervals_; ++k)
        block[AccelerationIndex(k) + a] = (c[3 * k + a] - 2.0 * c[3 * (k + 1) + a] + c[3 * (k + 2) + a]) / (T * T);
    }
  }

  // The same position for any scalar (ceres::Jet in t and the block): the
  // interval is chosen from t's scalar part. Used by tests as the full
  // automatic-differentiation reference of the analytic map.
  template <typename T>
  Vec3<T> Position(const T* block, const T& t) const {
    double tau_d;
    const int k = IntervalOf(ScalarPart(t), &tau_d);
    const T s = t - T(origin_s_);
    const T tau = s - T(k * interval_s_);
    const T dT(interval_s_);
    Vec3<T> p(block[0], block[1], block[2]);
    p += s * Vec3<T>(block[3], block[4], block[5]);
    for (int j = 0; j < k; ++j) {
      const int i = AccelerationIndex(j);
      p += dT * (s - T((j + 0.5) * interval_s_)) * Vec3<T>(block[i], block[i + 1], block[i + 2]);
    }
    const int i = AccelerationIndex(k);
    p += T(0.5) * tau * tau * Vec3<T>(block[i], block[i + 1], block[i + 2]);
    return p;
  }

 private:
  double origin_s_ = 0.0;
  double interval_s_ = 1.0;
  int intervals_ = 1;
};

class RadarTrack {
 public:
  // One INS record: position relative to the track's origin (ECEF, m),
  // latitude, longitude (rad) and the reported heading, pitch, roll (rad;
  // zero for a stabilised platform).
  struct Sample {
    double time_s = 0.0;
    Eigen::Vector3d ecef_relative = Eigen::Vector3d::Zero();
    double lat_rad = 0.0, lon_rad = 0.0;
    double heading = 0.0, pitch = 0.0, roll = 0.0;
  };
  static constexpr int kChannels = 8;  // x, y, z, lat, lon, heading, pitch, roll

  RadarTrack() = default;
  // samples: sorted by time, distinct times. Heading is unwrapped here.
  // origin_ecef: the point the samples' ecef_relative are relative to.
  RadarTrack(const std::vector<Sample>& samples, const Eigen::Vector3d& origin_ecef) : origin_ecef_(origin_ecef) {
    for (const Sample& s : samples) {
      times_.push_back(s.time_s);
      values_.push_back({s.ecef_relative.x(), s.ecef_relative.y(), s.ecef_relative.z(), s.lat_rad,
                         s.lon_rad, s.heading, s.pitch, s.roll});
    }
    for (size_t k = 1; k < values_.size(); ++k) {
      for (int c : {4, 5}) {  // longitude, heading
        double d = values_[k][c] - values_[k - 1][c];
        while (d > kPi) d -= 2 * kPi, values_[k][c] -= 2 * kPi;
        while (d < -kPi) d += 2 * kPi, values_[k][c] += 2 * kPi;
      }
    }
    slopes_.assign(values_.size(), {});
    const size_t n = values_.size();
    for (size_t k = 0; k < n; ++k) {
      for (int c = 0; c < kChannels; ++c) slopes_[k][c] = Slope(k, c);
    }
  }

  int size() const { return static_cast<int>(times_.size()); }

  // The pose at true time t, any scalar: position relative to the origin
  // (ECEF), T(L, λ), and the reported attitude (heading, pitch, roll).
  template <typename T>
  void At(const T& t, Vec3<T>* ecef_relative, Mat3<T>* ecef_from_enu, T* attitude) const {
    T v[kChannels];
    Interpolate(t, v);
    *ecef_relative = Vec3<T>(v[0], v[1], v[2]);
    // T(L, λ) at the interpolated position itself (the frame is a function
    // of where the radar is, as the simulator and the per-plot geometry have
    // it): interpolating latitude and longitude instead breaks where the
    // longitude turns by 180° (a track across a pole), and between samples
    // near it even its unwrapped value is no position's. The interpolated
    // latitude is the iteration's start.
    T lat, lon;
    LatLonFromEcef(Vec3<T>(*ecef_relative + origin_ecef_.cast<T>()), v[3], v[4], &lat, &lon);
    *ecef_from_enu = EcefFromEnuRotation(lat, lon);  // eq. 8, geodesy/geodesy.h
    for (int c = 0; c < 3; ++c) attitude[c] = v[5 + c];
  }

  template <typename T>
  void Interpolate(const T& t, T* out) const {
    const int n = size();
    const double td = ScalarPart(t);
    if (n == 1 || td <= times_.front() || td >= times_.back()) {
      const int k = (n == 1 || td <= times_.front()) ? 0 : n - 1;
      const T dt = t - T(times_[k]);
      for (int c = 0; c < kChannels; ++c) out[c] = T(values_[k][c]) + T(slopes_[k][c]) * dt;
      return;
    }
    const int k = static_cast<int>(std::upper_bound(times_.begin(), times_.end(), td) - times_.begin()) - 1;
    const double h = times_[k + 1] - times_[k];
    const T u = (t - T(times_[k])) / h;
    const T u2 = u * u, u3 = u2 * u;
    const T h00 = T(2.0) * u3 - T(3.0) * u2 + T(1.0);
    const T h10 = u3 - T(2.0) * u2 + u;
    const T h01 = T(-2.0) * u3 + T(3.0) * u2;
    const T h11 = u3 - u2;
    for (int c = 0; c < kChannels; ++c) {
      out[c] = h00 * values_[k][c] + h10 * (h * slopes_[k][c]) + h01 * values_[k + 1][c] +
               h11 * (h * slopes_[k + 1][c]);
    }
  }

 private:
  double Slope(size_t k, int c) const {
    const size_t n = values_.size();
    if (n < 2) return 0.0;
    if (n == 2) return (values_[1][c] - values_[0][c]) / (times_[1] - times_[0]);
    auto y = [&](size_t i) { return values_[i][c]; };
    if (k == 0 || k == n - 1) {
      // One-sided: the quadratic through the end sample and its next two.
      const size_t i0 = k == 0 ? 0 : n - 1, i1 = k == 0 ? 1 : n - 2, i2 = k == 0 ? 2 : n - 3;
      const double t0 = times_[i0], t1 = times_[i1], t2 = times_[i2];
      // Derivative at t0 of the Lagrange quadratic.
      return y(i0) * (2 * t0 - t1 - t2) / ((t0 - t1) * (t0 - t2)) +
             y(i1) * (t0 - t2) / ((t1 - t0) * (t1 - t2)) + y(i2) * (t0 - t1) / ((t2 - t0) * (t2 - t1));
    }
    const double h1 = times_[k] - times_[k - 1], h2 = times_[k + 1] - times_[k];
    return -h2 / (h1 * (h1 + h2)) * y(k - 1) + (h2 - h1) / (h1 * h2) * y(k) +
           h1 / (h2 * (h1 + h2)) * y(k + 1);
  }

  Eigen::Vector3d origin_ecef_ = Eigen::Vector3d::Zero();
  std::vector<double> times_;
  std::vector<std::array<double, kChannels>> values_;
  std::vector<std::array<double, kChannels>> slopes_;
};

}  // namespace radreg

#endif  // RADREG_RESIDUALS_TRAJECTORY_H_
