// Observability of the biases from the data alone: the information matrix
// of the data residuals at a point (target blocks eliminated, no prior),
// Jacobi-scaled (analysis/covariance.h: H_s = D H D, D = diag(H)^-1/2) so that
// nothing depends on units. The singular values reported are those of the
// scaled, whitened Jacobian: σ_k = sqrt(λ_k(H_s)), descending.
//
//   null:  σ_k / σ_max <= sqrt(kNullTolerance) = 1e-6  (λ ratio 1e-12); the
//          numerical rank counts the others.
//   weak:  σ_k / σ_max <  kWeakTolerance = 1e-2 (λ ratio 1e-4): determined,
//          but so loosely that noise or the prior decides them in practice.
//
// Each null (and weak) direction is reported as a named combination of the
// parameters in scaled coordinates and in file units (unit norm, largest
// component positive; an
// exactly degenerate null space is first brought to reduced row-echelon form
// so that each basis vector involves as few parameters as it can), with a
// plain-words explanation recognised from the vector itself: an offset that
// trades exactly against another (azimuth vs yaw), a rigid rotation common
// to all radars (and its axis against the baseline), a range-scale trade of
// range offset, gain and elevation, a parameter the data do not touch.
#ifndef RADREG_ANALYSIS_OBSERVABILITY_H_
#define RADREG_ANALYSIS_OBSERVABILITY_H_

#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "analysis/parameter_space.h"

namespace radreg {

inline constexpr double kWeakTolerance = 1e-2;  // on σ / σmax

// What the explanations may refer to: per radar, its mean ECEF position
// and ENU->ECEF rotation over the log, and the range span it saw.
struct RadarContext {
  Eigen::Vector3d mean_ecef = Eigen::Vector3d::Zero();
  Eigen::Matrix3d ecef_from_enu = Eigen::Matrix3d::Identity();
  double min_range_m = 0.0, max_range_m = 0.0, mean_range_m = 0.0;
  double azimuth_span_deg = 0.0;
};

struct NamedDirection {
  double singular_value = 0.0;   // σ_k of the scaled Jacobian
  double relative = 0.0;         // σ_k / σ_max
  // Unit-norm direction in the scaled coordinates (each parameter in units
  // of its scale D_i), largest component positive; components >= 1e-3.
  std::vector<std::pair<std::string, double>> combination;
  // The same direction in file units (m, 1, deg), unit norm.
  std::vector<std::pair<std::string, double>> combination_file_units;
  std::string explanation;
};

struct Observability {
  int parameters = 0;
  int rank = 0;
  std::string scaling;
  std::vector<double> singular_values;  // descending
  std::vector<std::string> parameter_names;
  std::vector<NamedDirection> null_space;
  std::vector<NamedDirection> weak;
};

Observability AnalyzeObservability(const Eigen::MatrixXd& data_information,
                                   const ParameterSpace& space,
                                   const std::vector<RadarContext>& radars);

}  // namespace radreg

#endif  // RADREG_ANALYSIS_OBSERVABILITY_H_
