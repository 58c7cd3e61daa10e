// Target identities of imported plots (SPEC §7 "Association").
//
// 1. Mode 3/A split: the plots of one code `A:<oooo>` (all radars, in time
//    order) are grouped into aircraft by a position gate: a plot joins the
//    group whose last plot is nearest, when within kMode3aGateM +
//    kMaxSpeedMps · Δt of it (the gate is wide enough for the unknown
//    biases: 3° at 190 km is 10 km); else it starts a new group. Groups are
//    named A:<oooo>, A:<oooo>.2, ... in order of first plot.
// 2. Track-to-track association across radars under the unknown biases:
//    see association.cc (alternating gated assignment and robust relative
//    bias fit).
#ifndef RADREG_RECORDING_ASSOCIATION_H_
#define RADREG_RECORDING_ASSOCIATION_H_

#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/measurement.h"

namespace radreg {

// One plot as the association sees it.
struct AssociationPlot {
  int radar = 0;
  double time_s = 0.0;
  std::string id;                 // S:..., A:oooo, <radar>:T<n> on input
  Polar<double> measured{0.0, 0.0, 0.0};
  ReportedAttitude attitude;
  Eigen::Vector3d radar_ecef = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ecef_from_enu = Eigen::Matrix3d::Identity();
};

struct AssociatedTarget {
  std::string id;
  std::string kind;   // "mode_s", "mode_3a", "track", "associated"
  double margin = 0;  // associated targets only: next-best cost - chosen cost (χ²)
  std::vector<std::string> members;  // associated targets: the member track ids
};

struct AssociationResult {
  std::vector<std::string> plot_ids;      // final id per input plot
  std::vector<AssociatedTarget> targets;  // every final id, in order of first plot
  long mode3a_splits = 0;                 // extra targets made by the split
  long ambiguous_pairs = 0;               // track pairs left unassociated: margin too small
  long conflicting_merges = 0;            // merges refused: two tracks of one radar in one target
  int iterations = 0;                     // assignment/fit rounds of the last radar pair
};

constexpr double kMode3aGateM = 10000.0;
constexpr double kMaxSpeedMps = 400.0;

// `radar_count` radars; plots in time order.
AssociationResult AssociatePlots(const std::vector<AssociationPlot>& plots, int radar_count,
                                 const std::vector<std::string>& radar_ids);

}  // namespace radreg

#endif  // RADREG_RECORDING_ASSOCIATION_H_
