// Options of the trajectory formulation of the ML calibrator (asynchronous
// radars, clock offsets, reference targets; SPEC §6), with the reference
// reports it ties trajectories to (data/reference_geometry.h). See
// batch/trajectory_problem.h.
#ifndef RADREG_BATCH_TRAJECTORY_OPTIONS_H_
#define RADREG_BATCH_TRAJECTORY_OPTIONS_H_

#include <optional>
#include <vector>

#include <Eigen/Core>

#include "data/reference_geometry.h"
#include "geodesy/geodesy.h"

namespace radreg {

// The target motion noise used when the sensors file states none for a
// target (no "targets" entry for it and no "default"), m/s² per axis of
// the fusion-centre ENU frame.
inline constexpr double kDefaultTrajectoryAccelNoiseMps2 = 1.0;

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
