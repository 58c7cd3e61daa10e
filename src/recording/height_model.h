// The 4/3-earth height model of SPEC §7: how a 3-D radar turns its measured
// slant range r_m and elevation e_m into the height it reports (I048/110),
// and the exact inverse the import applies.
//
//   h = sqrt(r_m² + (R' + h_a)² + 2 r_m (R' + h_a) sin e_m) − R'
//   sin e_m = ((R' + h)² − (R' + h_a)² − r_m²) / (2 r_m (R' + h_a))
//
// R' = k · 6,371,000 m (k = 4/3 by default, `--earth_radius_factor`), h_a the
// antenna's height (m, from the navigation at the plot's stamp). Both are
// templates on the scalar type (a Jet gives their derivatives) and share
// the effective radius below, so they invert each other to rounding.
#ifndef RADREG_RECORDING_HEIGHT_MODEL_H_
#define RADREG_RECORDING_HEIGHT_MODEL_H_

#include <cmath>

namespace radreg {

constexpr double kMeanEarthRadiusM = 6371000.0;
constexpr double kDefaultEarthRadiusFactor = 4.0 / 3.0;

inline double EffectiveEarthRadiusM(double earth_radius_factor) {
  return earth_radius_factor * kMeanEarthRadiusM;
}

// range_m > 0, elevation_rad, antenna_height_m: -> reported height (m).
template <typename T>
T HeightFromElevation(const T& range_m, const T& elevation_rad, const T& antenna_height_m,
                      double earth_radius_factor) {
  using std::sin;
  using std::sqrt;
  const T radius = EffectiveEarthRadiusM(earth_radius_factor) + antenna_height_m;  // R' + h_a
  return sqrt(range_m * range_m + radius * radius + T(2.0) * range_m * radius * sin(elevation_rad)) -
         T(EffectiveEarthRadiusM(earth_radius_factor));
}

// The inverse: sin e_m from the reported height. (R' + h)² − (R' + h_a)² is
// written (h − h_a)(2R' + h + h_a) to keep its digits. May lie outside
// [−1, 1] for a quantised height (SPEC: then ±90°, counted).
template <typename T>
T SinElevationFromHeight(const T& range_m, const T& height_m, const T& antenna_height_m,
                         double earth_radius_factor) {
  const double r_eff = EffectiveEarthRadiusM(earth_radius_factor);
  const T radius = r_eff + antenna_height_m;
  return ((height_m - antenna_height_m) * (T(2.0 * r_eff) + height_m + antenna_height_m) - range_m * range_m) /
         (T(2.0) * range_m * radius);
}

}  // namespace radreg

#endif  // RADREG_RECORDING_HEIGHT_MODEL_H_
