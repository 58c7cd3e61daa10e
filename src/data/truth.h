// The simulator's truth (SPEC §5.5, §6): the true biases of every radar
// (and, for a problem with SPEC §6 features, its true clock offset) and the
// true target positions at every plot time. Internal units (m, rad, s).
#ifndef RADREG_DATA_TRUTH_H_
#define RADREG_DATA_TRUTH_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/bias.h"

namespace radreg {

struct Truth {
  std::string source;  // file path, for messages (empty when simulated)
  std::string problem;
  int run = 0;
  std::uint64_t seed = 0;
  std::vector<std::string> radar_ids;
  std::vector<BiasVector> biases;  // parallel to radar_ids, internal units
  // SPEC §6: each radar's true clock offset Δt (s; its clock is ahead by Δt,
  // a scan at true time t is stamped t + Δt), parallel to radar_ids. Empty
  // for the synchronous form of SPEC §5.5, whose truth.json has no
  // "<radar>.time_offset_s" (every offset 0). truth_io writes the offsets
  // iff this is non-empty and requires every radar's when a file has any.
  std::vector<double> time_offsets_s;
  // SPEC §5.3/§5.5 `bias_change`: per radar (parallel to radar_ids, or empty
  // when no radar has one) the step in its biases; `biases` above are the
  // values before it.
  std::vector<std::optional<BiasStep>> bias_changes;

  // Radar r's clock offset (s): 0 when time_offsets_s is empty.
  double TimeOffset(int r) const {
    return time_offsets_s.empty() ? 0.0 : time_offsets_s[static_cast<size_t>(r)];
  }

  int RadarIndex(const std::string& id) const {
    for (size_t i = 0; i < radar_ids.size(); ++i)
      if (radar_ids[i] == id) return static_cast<int>(i);
    return -1;
  }
};

// One row of truth_targets.csv: the true target position at a plot time.
//
// Two forms (SPEC §5.5, §6), one per file:
//  - synchronous (§5.5): one row per target per scan; time_s is the scan
//    time, radar is empty and true_time_s equals time_s;
//  - SPEC §6 (a problem with clock offsets, own scan intervals or phases,
//    max_range_m or reference targets): one row per plot, in plot order;
//    time_s is the plot's stamp, radar the plot's radar, true_time_s the
//    true time of the measurement (time_s - that radar's Δt), and x_ecef the
//    target at true_time_s. The file has the two more columns
//    radar,true_time_s.
struct TruthTarget {
  double time_s = 0.0;     // stamp (s)
  std::string target;
  Eigen::Vector3d x_ecef = Eigen::Vector3d::Zero();  // at true_time_s, ECEF (m)
  std::string radar;       // SPEC §6 form only; empty in the §5.5 form
  double true_time_s = 0.0;  // true time (s); = time_s in the §5.5 form
};

}  // namespace radreg

#endif  // RADREG_DATA_TRUTH_H_
