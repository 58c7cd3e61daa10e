// Options of the trajectory formulation of the ML calibrator (asynchronous
// radars, clock offsets, reference targets; SPEC §6) and the reference
// reports it ties trajectories to. See batch/trajectory_problem.h.
#ifndef RADREG_BATCH_TRAJECTORY_OPTIONS_H_
#define RADREG_BATCH_TRAJECTORY_OPTIONS_H_

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "geodesy/geodesy.h"

namespace radreg {

// The target motion noise used when the sensors file states none for a
// target (no "targets" entry for it and no "default"), m/s² per axis of
// the fusion-centre ENU frame.
inline constexpr double kDefaultTrajectoryAccelNoiseMps2 = 1.0;

// One reference report (SPEC §6) as the calibrator uses it.
struct ReferencePoint {
  int target = -1;      // index into CalibrationData::target_ids
  double time_s = 0.0;  // true time
  Eigen::Vector3d ecef = Eigen::Vector3d::Zero();                // reported position
  Eigen::Matrix3d ecef_from_enu = Eigen::Matrix3d::Identity();  // ENU at the reported position
  double sigma_horizontal_m = 0.0, sigma_vertical_m = 0.0;
  long line = 0;  // in reference.csv, 0 if none
};

struct TrajectoryOptions {
  // T, the interval on which each target's acceleration is constant (s).
  // 0: the smallest radar scan interval of the log (per radar, the median
  // spacing of its distinct stamps).
  double interval_s = 0.0;
  // The frame the trajectories and their motion noise live in (SPEC §5.2:
  // fusion-centre ENU). Empty: the first radar's position at its first plot.
  std::optional<Geodetic> frame_origin;
  // Reference reports tying the trajectories (empty: none).
  std::vector<ReferencePoint> reference;
  // Without a reference report and with every radar's clock offset free,
  // an offset common to all radars is not separable from the targets'
  // unknown motion (batch/trajectory_problem.h): by default the solve holds
  // the offsets' mean and the data carry no information on it. true: let
  // the data speak on it anyway (what they say then comes from the
  // acceleration grid's phase and the platforms' velocity differences).
  bool estimate_common_offset = false;
};

}  // namespace radreg

#endif  // RADREG_BATCH_TRAJECTORY_OPTIONS_H_
