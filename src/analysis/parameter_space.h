// The free (estimated) biases of a calibration: their full names, the radar
// and bias index of each, and the factor from internal to file units.
// The clock offset Δt of SPEC §6 (trajectory formulation) is the parameter
// "bias" kTimeOffset = kNumBiases of its radar, listed after the radar's
// seven, at global index kNumBiases * R + r (R radars: after every bias
// block), seconds in files and inside.
#ifndef RADREG_ANALYSIS_PARAMETER_SPACE_H_
#define RADREG_ANALYSIS_PARAMETER_SPACE_H_

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "model/bias.h"

namespace radreg {

inline constexpr int kTimeOffset = kNumBiases;  // ParameterSpace::bias of a clock offset
inline constexpr const char* kTimeOffsetFileName = "time_offset_s";

struct ParameterSpace {
  std::vector<std::string> radar_ids;  // every radar of the calibration
  std::vector<std::string> names;      // free parameters, "<radar>.<bias>"
  std::vector<int> radar;              // per free parameter
  std::vector<int> bias;               // per free parameter (model/bias.h)
  std::vector<int> global;             // 7 * radar + bias

  // time_offset_free: per radar, whether its clock offset is estimated
  // (empty: none is).
  static ParameterSpace Free(const std::vector<std::string>& radar_ids,
                             const std::vector<std::array<bool, kNumBiases>>& fixed,
                             const std::vector<bool>& time_offset_free = {}) {
    ParameterSpace s;
    s.radar_ids = radar_ids;
    const int n = static_cast<int>(radar_ids.size());
    for (size_t r = 0; r < radar_ids.size(); ++r) {
      for (int b = 0; b < kNumBiases; ++b) {
        if (fixed[r][b]) continue;
        s.names.push_back(BiasFullName(radar_ids[r], b));
        s.radar.push_back(static_cast<int>(r));
        s.bias.push_back(b);
        s.global.push_back(kNumBiases * static_cast<int>(r) + b);
      }
      if (r < time_offset_free.size() && time_offset_free[r]) {
        s.names.push_back(radar_ids[r] + "." + kTimeOffsetFileName);
        s.radar.push_back(static_cast<int>(r));
        s.bias.push_back(kTimeOffset);
        s.global.push_back(kNumBiases * n + static_cast<int>(r));
      }
    }
    return s;
  }

  int size() const { return static_cast<int>(names.size()); }
  // Index of (radar, bias) among the free parameters, or -1 if fixed.
  int Find(int r, int b) const {
    for (int i = 0; i < size(); ++i)
      if (radar[i] == r && bias[i] == b) return i;
    return -1;
  }
  double FileScale(int i) const { return bias[i] == kTimeOffset ? 1.0 : BiasFileScale(bias[i]); }

  // The rows/columns of a 7N-square (8N with clock offsets) matrix for the
  // free parameters.
  Eigen::MatrixXd Restrict(const Eigen::MatrixXd& full) const {
    Eigen::MatrixXd m(size(), size());
    for (int i = 0; i < size(); ++i)
      for (int j = 0; j < size(); ++j) m(i, j) = full(global[i], global[j]);
    return m;
  }
};

}  // namespace radreg

#endif  // RADREG_ANALYSIS_PARAMETER_SPACE_H_
