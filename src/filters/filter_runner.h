// Runs one of the five recursive registration methods (filters/
// registration_models.h) over a plot log, scan by scan, and records the
// history of SPEC §5.6.
//
//   x(0) = the prior mean, P(0) = diag(prior std²)   (the sensors file)
//   for every scan k = 0, 1, ... (registration_models.h):
//     predict: x, P unchanged (eq. 11: constant biases, zero process noise)
//     update with the stacked measurement of the scan, if any:
//       SRUKF: Z against h(β, w) with w augmented (filters/srukf.h);
//       KF:    innovation Z − h(β̂), H = ∂h/∂x by automatic
//              differentiation at β̂, R = C R_w Cᵀ (filters/kalman.h);
//       the sensitivities taken at the geometry of GeometryKind (below);
//     record every state variable and the derived quantities.
//
// History rows per scan, file units: every state variable under its full
// name (a method's state holds R1.azimuth_minus_yaw_deg or R1.azimuth_deg
// and R1.yaw_deg; OBEM holds no pitch or roll; biases the sensors file
// fixes are not state variables and have no rows), then per radar the
// derived quantities of SPEC §2 that the state does not hold itself:
//   <radar>.azimuth_minus_yaw_deg   Δθ − Δϕ
//   <radar>.gross_range_m           Δr + kr r̄, r̄ the mean range of that
//                                   radar's plots in the whole log (as the
//                                   batch report's at_range_m)
// with std √(cᵀ P c). With <radar>.elevation_deg (a state variable of every
// method) these are the quantities of the paper's Figure 7.
#ifndef RADREG_FILTERS_FILTER_RUNNER_H_
#define RADREG_FILTERS_FILTER_RUNNER_H_

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "data/plot_geometry.h"
#include "data/sensors.h"
#include "filters/registration_models.h"
#include "filters/srukf.h"
#include "io/history.h"

namespace radreg {

// Where a filter evaluates its model's sensitivities (to the biases and to
// the noise) in a scan's update; the value of h is always that of the
// measured plots (eq. 10).
//  kMeasured: at the measured plots, as the paper's eqs. 6a, 10 and 16 do.
//    The measurement noise then enters the regressors (errors in
//    variables): the gain of every scan is correlated with that scan's
//    innovation, so the estimates drift along the weakly determined
//    directions and P does not know it. On chen2012 (40 runs) the gross
//    range bias and Δε come out biased by about 1 σ, their RMS error
//    1.7-2.0 times the σ the filter claims; the batch's pairwise
//    formulation, which also whitens at the measured plots, shares it.
//  kFused (default): at the plots each radar would have measured, at the
//    current estimate and without noise, of the target position fused from
//    the scan's plots (ScanMeasurement::FusedGeometry), which carries far
//    less of any one plot's noise (the radars' ranges constrain it where
//    the angles do not). The KF takes H and C R Cᵀ there; the SRUKF spreads
//    its sigma points there and re-centres them on the measured plots'
//    prediction:
//      h(β, w) = h_measured(β̂, 0) + h_fused(β, w) − h_fused(β̂, 0).
//    On the same runs the errors match the claimed σ (RMS ratio 0.9-1.3,
//    as the batch ML's own 0.9-1.3) and the accuracy is the batch ML's.
enum class GeometryKind { kMeasured, kFused };
const char* GeometryName(GeometryKind g);  // "measured", "fused"
std::optional<GeometryKind> GeometryFromName(const std::string& name);

struct FilterOptions {
  FilterMethod method = FilterMethod::kAbcmSrukf;
  SigmaPointParameters sigma_points;  // SRUKF methods only
  GeometryKind geometry = GeometryKind::kFused;
  // The run's log lines (states, timing, ABCM exclusions) at INFO / WARNING
  // (true) or VLOG(1) (false: inside a study, util/solve_log.h).
  bool log_per_solve = true;
};

struct FilterResult {
  FilterMethod method = FilterMethod::kAbcmSrukf;
  StateLayout layout;
  std::vector<std::string> radar_ids;
  std::vector<double> mean_range_m;  // r̄ per radar (m)
  int scans = 0;                     // scans of the log
  int updates = 0;                   // scans with a measurement
  int groups_used = 0;               // targets seen by >= 2 radars at an instant
  int single_radar_groups = 0;       // seen by one radar only: no information
  int abcm_excluded_plots = 0;       // ABCM methods: plots it cannot use (ScansOf)
  int zenith_undecidable_groups = 0;  // left out at the zenith (ScanMeasurement::OnZenithBranches)
  double seconds = 0.0;              // filtering time (s)
  std::vector<HistoryRow> history;   // SPEC §5.6, every scan
  Eigen::VectorXd state;             // final x (internal units)
  Eigen::MatrixXd covariance;        // final P (internal units)
  std::vector<BiasVector> biases;    // final bias blocks (internal units)
};

// InputError for a sensors file the method cannot start from (see
// StateLayout::ForMethod) and for a log where no target was seen by two
// radars at once; FilterDivergence if a covariance stops being positive
// definite (the message names the scan).
FilterResult RunFilter(const CalibrationData& data, const Sensors& sensors, const FilterOptions& options);

// The history rows of one scan for state x with covariance P (see the file
// comment).
std::vector<HistoryRow> ScanHistoryRows(const StateLayout& layout, const std::vector<std::string>& radar_ids,
                                        const std::vector<double>& mean_range_m, long scan, double time_s,
                                        const Eigen::VectorXd& x, const Eigen::MatrixXd& p);

}  // namespace radreg

#endif  // RADREG_FILTERS_FILTER_RUNNER_H_
