// What the batch calibrator keeps of each plot: the measurement, its sigmas
// and every per-plot constant of the measurement model computed once at
// load (radar ECEF, T(L, λ), the ABCM's measured point), and the grouping
// of plots into simultaneous looks at one target (SPEC §5.1: same target,
// same time_s within 1 ms).
#ifndef RADREG_DATA_PLOT_GEOMETRY_H_
#define RADREG_DATA_PLOT_GEOMETRY_H_

#include <string>
#include <vector>

#include <Eigen/Core>

#include "data/plot.h"
#include "data/sensors.h"
#include "model/bias.h"
#include "model/measurement.h"
#include "util/parallel_for.h"

namespace radreg {

// Plots closer in time than this are simultaneous (SPEC §5.1).
inline constexpr double kSimultaneousWindowS = 1e-3;

struct PlotGeometry {
  int plot = -1;      // index into PlotLog::plots
  int radar = -1;     // index into CalibrationData::radar_ids
  int target = -1;    // index into PlotLog::target_ids
  double time_s = 0.0;
  long line = 0;      // line in the plot log (1-based), 0 if none
  Polar<double> measured{0, 0, 0};       // range m, azimuth rad, elevation rad
  double sigma[3] = {0, 0, 0};           // σr m, σθ rad, σε rad
  Eigen::Vector3d radar_ecef = Eigen::Vector3d::Zero();        // m
  Eigen::Matrix3d ecef_from_enu = Eigen::Matrix3d::Identity();  // T(L, λ), eq. 8
  ReportedAttitude attitude;
  AbcmFrame abcm;
};

// The plots of one target at one instant, at most one per radar, ordered
// by radar index.
struct PlotGroup {
  int target = -1;
  double time_s = 0.0;      // the earliest stamp in the group
  std::vector<int> members;  // indices into CalibrationData::plots
};

struct CalibrationData {
  std::string plots_source;
  std::vector<std::string> radar_ids;  // radars that have plots, in sensors order
  std::vector<int> sensor_index;       // radar -> index into Sensors::radars
  std::vector<std::string> target_ids;
  std::vector<PlotGeometry> plots;
  std::vector<PlotGroup> groups;       // every plot in exactly one group
  std::vector<double> mean_range_m;    // per radar, r̄ of SPEC §2
  std::vector<std::string> sensors_without_plots;  // reported, not estimated
};

// Sorts keys with the fields target, time_s and index (a plot's) into the
// order the groups are formed in: by target, time and index (util/
// parallel_for.h BucketSortDistinctKeys; `scratch` as there).
template <typename Key>
void SortIntoGroupOrder(std::vector<Key>* keys, std::vector<Key>* scratch, int targets, int threads) {
  BucketSortDistinctKeys(
      keys, scratch, targets, threads, [](const Key& k) { return k.target; },
      [](const Key& a, const Key& b) {
        if (a.target != b.target) return a.target < b.target;
        if (a.time_s != b.time_s) return a.time_s < b.time_s;
        return a.index < b.index;
      });
}

// Validates the log against the sensors file and precomputes the per-plot
// constants. InputError for a radar of the log that the sensors file lacks
// (naming the first line) and for two plots of the same target by the same
// radar in one instant (naming both lines), and for a radar whose noise
// sigma is not positive (the residuals are divided by it).
// group_order: the plots already in the order the groups are formed in
// (by target, time_s and index: io/validation's ValidationReport::
// group_order), or empty to sort them here; checked as it is used.
CalibrationData PrepareCalibrationData(const PlotLog& log, const Sensors& sensors,
                                       std::vector<int> group_order = {});

}  // namespace radreg

#endif  // RADREG_DATA_PLOT_GEOMETRY_H_
