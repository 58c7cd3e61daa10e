// The per-radar bias block (SPEC §2) and its layout in parameter vectors.
//
// One radar's biases are one Ceres parameter block of kNumBiases doubles, in
// internal units (metres, unitless gain, radians):
//
//   [0] kRange      Δr   range offset (m)            file name range_m
//   [1] kRangeGain  kr   range gain error (1)        file name range_gain
//   [2] kAzimuth    Δθ   azimuth offset (rad)        file name azimuth_deg
//   [3] kElevation  Δε   elevation offset (rad)      file name elevation_deg
//   [4] kYaw        Δϕ   platform yaw bias (rad)     file name yaw_deg
//   [5] kPitch      Δη   platform pitch bias (rad)   file name pitch_deg
//   [6] kRoll       Δψ   platform roll bias (rad)    file name roll_deg
//
// The paper's state eq. (1) orders the offset biases of both radars first
// and the attitude biases after; radreg keeps each radar's seven together.
#ifndef RADREG_MODEL_BIAS_H_
#define RADREG_MODEL_BIAS_H_

#include <array>
#include <string>

#include "model/angles.h"

namespace radreg {

enum BiasIndex : int {
  kRange = 0,
  kRangeGain = 1,
  kAzimuth = 2,
  kElevation = 3,
  kYaw = 4,
  kPitch = 5,
  kRoll = 6,
};
inline constexpr int kNumBiases = 7;

using BiasVector = std::array<double, kNumBiases>;

// File names of the biases (SPEC §2), in block order.
inline constexpr std::array<const char*, kNumBiases> kBiasNames = {
    "range_m", "range_gain", "azimuth_deg", "elevation_deg",
    "yaw_deg", "pitch_deg", "roll_deg"};

// Multiply an internal value by this to get the file unit (degrees for the
// angles, 1 otherwise).
inline constexpr double BiasFileScale(int index) {
  return index >= kAzimuth ? kRadToDeg : 1.0;
}

// Index of a file name ("yaw_deg"), or -1.
inline int BiasIndexFromName(const std::string& name) {
  for (int i = 0; i < kNumBiases; ++i) {
    if (name == kBiasNames[i]) return i;
  }
  return -1;
}

// "<radar>.<bias>", e.g. "R1.azimuth_deg".
inline std::string BiasFullName(const std::string& radar, int index) {
  return radar + "." + kBiasNames[index];
}

// A step in a radar's biases (SPEC §5.3 `bias_change`): from true time
// at_s on, the biases flagged in `changed` take the values of `after` (the
// others keep theirs; `after` holds the whole vector after the step).
struct BiasStep {
  double at_s = 0.0;
  BiasVector after{};
  std::array<bool, kNumBiases> changed{};

  // The biases in force at true time t, given those before the step.
  const BiasVector& At(double t, const BiasVector& before) const { return t >= at_s ? after : before; }
};

}  // namespace radreg

#endif  // RADREG_MODEL_BIAS_H_
