// Target identities of imported plots (SPEC §7 "Association").
//
// 1. Mode 3/A split: the plots of one code `A:<oooo>` (in time order) are
//    grouped per radar: a plot continues the group of its radar and its
//    track number (I048/161, when present) whose last plot is nearest,
//    within kMode3aGateM + kMaxSpeedMps · Δt of it and at most
//    kMode3aMaxGapS before; else it starts a new group. So two track
//    numbers of one radar wearing one code at once are two aircraft
//    whatever their distance, and without track numbers plots farther
//    apart than the gate are. The groups of different radars are then
//    joined into aircraft, in order of first plot, where that is
//    unambiguous under the bias envelope of the track-to-track association
//    (association.cc): a group joins the one aircraft that has no group of
//    its radar at the same time and one of another radar at the same time
//    with most time-aligned plots within the envelope; when several
//    aircraft qualify (two aircraft closer than the biases), it and the
//    single-radar candidates are named apart and associated across radars
//    as radar tracks are (step 2; counted as mode3a_unresolved). Aircraft
//    are named A:<oooo>, A:<oooo>.2, ... in order of first plot.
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
  int track = -1;                 // I048/161 track number, -1 when absent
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
  long mode3a_unresolved = 0;             // split aircraft left to the track-to-track association
  long ambiguous_pairs = 0;               // track pairs left unassociated: margin too small
  long conflicting_merges = 0;            // merges refused: two tracks of one radar in one target
  int iterations = 0;                     // assignment/fit rounds of the last radar pair
};

constexpr double kMode3aGateM = 10000.0;
constexpr double kMode3aMaxGapS = 60.0;
constexpr double kMaxSpeedMps = 400.0;

// `radar_count` radars; plots in time order.
AssociationResult AssociatePlots(const std::vector<AssociationPlot>& plots, int radar_count,
                                 const std::vector<std::string>& radar_ids);

}  // namespace radreg

#endif  // RADREG_RECORDING_ASSOCIATION_H_
