// T_p2ENU (SPEC §3, the paper's eq. 13) at a bias block, with its
// derivatives with respect to the three attitude biases, for the analytic
// functors: computed by automatic differentiation of the model's own
// EnuFromPlatformBiased (model/measurement.h) with a 3-component Jet, once
// per iteration per radar for a stabilised platform (where it depends on
// the biases only) and once per plot for an unstabilised one (where the
// INS-reported attitude enters).
//
//   t     = T_p2ENU(a + β_att)                 (a = 0 when stabilised)
//   dt[k] = ∂T/∂β_att[k], k = 0 yaw Δϕ, 1 pitch Δη, 2 roll Δψ
//
// `at` records the attitude biases it was computed for, so that a functor
// can tell a cached rotation from a stale one.
#ifndef RADREG_RESIDUALS_ATTITUDE_ROTATION_H_
#define RADREG_RESIDUALS_ATTITUDE_ROTATION_H_

#include <ceres/jet.h>
#include <Eigen/Core>

#include "model/bias.h"
#include "model/measurement.h"

namespace radreg {

// Left uninitialised by default (it is scratch space in the functors'
// inner loops): fill it with AttitudeRotationAt.
struct AttitudeRotation {
  Eigen::Matrix3d t;
  Eigen::Matrix3d dt[3];
  double at[3];  // β[kYaw], β[kPitch], β[kRoll]

  // True when this is the rotation of a stabilised platform at `bias`.
  bool IsFor(const double* bias) const {
    return at[0] == bias[kYaw] && at[1] == bias[kPitch] && at[2] == bias[kRoll];
  }
};

// T_p2ENU(a + β) and its attitude-bias derivatives (a: the reported
// attitude, zero for a stabilised platform).
inline AttitudeRotation AttitudeRotationAt(const double* bias, const ReportedAttitude& att) {
  using J3 = ceres::Jet<double, 3>;
  J3 b[kNumBiases];
  for (int i = 0; i < kNumBiases; ++i) b[i] = J3(bias[i]);
  b[kYaw].v[0] = 1.0;
  b[kPitch].v[1] = 1.0;
  b[kRoll].v[2] = 1.0;
  const Mat3<J3> t = EnuFromPlatformBiased(b, att);
  AttitudeRotation out;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) {
      out.t(r, c) = t(r, c).a;
      for (int k = 0; k < 3; ++k) out.dt[k](r, c) = t(r, c).v[k];
    }
  out.at[0] = bias[kYaw];
  out.at[1] = bias[kPitch];
  out.at[2] = bias[kRoll];
  return out;
}

// The rotation of a plot's platform at `bias`: *cached for a stabilised
// platform when it is current (cached may be null), else computed into
// *scratch.
inline const AttitudeRotation& PlotRotation(const ReportedAttitude& att, const double* bias,
                                            const AttitudeRotation* cached, AttitudeRotation* scratch) {
  if (att.stabilized && cached != nullptr && cached->IsFor(bias)) return *cached;
  *scratch = AttitudeRotationAt(bias, att);
  return *scratch;
}

}  // namespace radreg

#endif  // RADREG_RESIDUALS_ATTITUDE_ROTATION_H_
