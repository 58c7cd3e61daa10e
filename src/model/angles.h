// Angle helpers for the measurement model (SPEC §1).
//
// Inside radreg every angle is in radians; degrees appear only at the file
// and flag boundary (io/, cli/), converted with DegToRad/RadToDeg.
// Templated on the scalar type so that ceres::Jet goes through them.
#ifndef RADREG_MODEL_ANGLES_H_
#define RADREG_MODEL_ANGLES_H_

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <vector>

namespace radreg {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDegToRad = kPi / 180.0;
inline constexpr double kRadToDeg = 180.0 / kPi;

inline double DegToRad(double deg) { return deg * kDegToRad; }
inline double RadToDeg(double rad) { return rad * kRadToDeg; }

// Wraps an angle (radians) to (-pi, pi]. The derivative is 1 everywhere
// (the shift is a constant), so the result is safe for automatic
// differentiation. Used for azimuth residuals.
template <typename T>
T WrapPi(const T& angle) {
  using std::floor;
  // floor is piecewise constant: the Jet's derivative part is dropped by
  // taking the scalar part of the shift only.
  double a = 0.0;
  if constexpr (std::is_arithmetic_v<T>) {
    a = angle;
  } else {
    a = angle.a;
  }
  const double turns = std::ceil((a - kPi) / (2.0 * kPi));
  return angle - T(turns * 2.0 * kPi);
}

// Wraps an angle (radians) to [0, 2 pi): the azimuth range of the files.
inline double WrapTwoPi(double angle) {
  double w = std::fmod(angle, 2.0 * kPi);
  if (w < 0.0) w += 2.0 * kPi;
  if (w >= 2.0 * kPi) w = 0.0;  // fmod of a tiny negative number
  return w;
}

// The largest gap between circularly consecutive angles (degrees in
// [0, 360), at least one), exactly, in O(n) (the maximum-gap bucket argument: with n
// buckets of width (max - min) / (n - 1) between the extremes, a largest
// gap is at least one bucket wide, so it never lies inside a bucket and is
// the largest difference between the minimum of a non-empty bucket and the
// maximum of the previous non-empty one); the gap across 360 wraps.
inline double LargestCircularGapDeg(const std::vector<double>& a) {
  const auto [lo_it, hi_it] = std::minmax_element(a.begin(), a.end());
  const double lo = *lo_it, hi = *hi_it;
  double gap = 360.0 - (hi - lo);
  const size_t n = a.size();
  if (n < 2 || hi == lo) return gap;
  const double width = (hi - lo) / static_cast<double>(n - 1);
  std::vector<double> bmin(n, 1e300), bmax(n, -1e300);
  for (double v : a) {
    const size_t b = std::min(n - 1, static_cast<size_t>((v - lo) / width));
    bmin[b] = std::min(bmin[b], v);
    bmax[b] = std::max(bmax[b], v);
  }
  double previous = bmax[0];  // bucket 0 holds lo
  for (size_t b = 1; b < n; ++b) {
    if (bmin[b] > bmax[b]) continue;  // empty
    gap = std::max(gap, bmin[b] - previous);
    previous = bmax[b];
  }
  return gap;
}

}  // namespace radreg

#endif  // RADREG_MODEL_ANGLES_H_
