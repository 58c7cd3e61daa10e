#include "filters/registration_models.h"

#include <algorithm>
#include <cmath>

#include "util/input_error.h"
#include "model/angles.h"

namespace radreg {

const char* FilterMethodName(FilterMethod method) {
  switch (method) {
    case FilterMethod::kAbcmSrukf: return "abcm-srukf";
    case FilterMethod::kAamSrukf: return "aam-srukf";
    case FilterMethod::kAamKf: return "aam-kf";
    case FilterMethod::kAbcmKf: return "abcm-kf";
    case FilterMethod::kObemKf: return "obem-kf";
  }
  return "?";
}

std::optional<FilterMethod> FilterMethodFromName(const std::string& name) {
  for (const FilterMethod m : kFilterMethods)
    if (name == FilterMethodName(m)) return m;
  return std::nullopt;
}

std::string FilterMethodNames() {
  std::string s;
  for (const FilterMethod m : kFilterMethods) s += (s.empty() ? "" : "|") + std::string(FilterMethodName(m));
  return s;
}

FilterMethodTraits TraitsOf(FilterMethod method) {
  switch (method) {
    case FilterMethod::kAbcmSrukf: return {true, ModelKind::kAbcm, false, true, "eq. 1"};
    case FilterMethod::kAamSrukf: return {true, ModelKind::kRotation, false, true, "eq. 1"};
    case FilterMethod::kAamKf: return {false, ModelKind::kRotation, true, true, "eq. 2"};
    case FilterMethod::kAbcmKf: return {false, ModelKind::kAbcm, false, true, "eq. 1"};
    case FilterMethod::kObemKf:
      return {false, ModelKind::kRotation, true, false, "eq. 2 without pitch and roll (OBEM)"};
  }
  return {};
}

int StateLayout::Find(int radar, int bias, bool azimuth_minus_yaw) const {
  for (int i = 0; i < size(); ++i) {
    const StateElement& e = elements_[i];
    if (e.radar == radar && e.bias == bias && e.azimuth_minus_yaw == azimuth_minus_yaw) return i;
  }
  return -1;
}

StateLayout StateLayout::ForMethod(FilterMethod method, const CalibrationData& data,
                                   const Sensors& sensors) {
  const FilterMethodTraits traits = TraitsOf(method);
  StateLayout layout;
  const int radars = static_cast<int>(data.radar_ids.size());
  std::vector<double> mean, variance;

  auto sensor_of = [&](int r) -> const RadarSensor& { return sensors.radars[data.sensor_index[r]]; };
  auto key = [&](int r, const std::string& what) {
    return "radars[" + std::to_string(data.sensor_index[r]) + "]." + what;
  };
  auto prior_std = [&](int r, int b) {
    const auto& s = sensor_of(r).prior_std[b];
    if (!s) {
      throw InputError(InputErrorMessage(
          sensors.source, 0, key(r, std::string("prior.std.") + kBiasNames[b]),
          std::string("method ") + FilterMethodName(method) +
              " starts from the prior: an estimated bias needs a prior std (give one, or fix the "
              "bias)"));
    }
    return *s;
  };
  auto add = [&](int r, int b, bool combined) {
    StateElement e;
    e.radar = r;
    e.bias = b;
    e.azimuth_minus_yaw = combined;
    e.name = combined ? data.radar_ids[r] + ".azimuth_minus_yaw_deg" : BiasFullName(data.radar_ids[r], b);
    e.file_scale = BiasFileScale(b);
    const RadarSensor& s = sensor_of(r);
    if (combined) {
      double v = 0.0;
      for (const int c : {kAzimuth, kYaw})
        if (!s.fixed[c]) v += std::pow(prior_std(r, c), 2);
      mean.push_back(s.prior_mean[kAzimuth] - s.prior_mean[kYaw]);
      variance.push_back(v);
    } else {
      mean.push_back(s.prior_mean[b]);
      variance.push_back(std::pow(prior_std(r, b), 2));
    }
    layout.elements_.push_back(e);
  };

  for (int r = 0; r < radars; ++r) {
    const RadarSensor& s = sensor_of(r);
    if (s.time_offset_estimated || s.time_offset_prior_mean_s != 0.0) {
      throw InputError(InputErrorMessage(
          sensors.source, 0, key(r, "prior.time_offset_s"),
          "the recursive filters do not model clock offsets (SPEC §6): hold time_offset_s at 0"));
    }
  }
  // Offsets of every radar, then attitudes of every radar (eqs. 1, 2).
  for (int r = 0; r < radars; ++r) {
    const RadarSensor& s = sensor_of(r);
    for (const int b : {kRange, kRangeGain, kAzimuth, kElevation}) {
      if (b == kAzimuth && traits.azimuth_minus_yaw) {
        if (!s.fixed[kAzimuth] || !s.fixed[kYaw]) add(r, kAzimuth, true);
      } else if (!s.fixed[b]) {
        add(r, b, false);
      }
    }
  }
  if (traits.attitude) {
    for (int r = 0; r < radars; ++r) {
      const RadarSensor& s = sensor_of(r);
      for (const int b : {kYaw, kPitch, kRoll}) {
        if (b == kYaw && traits.azimuth_minus_yaw) continue;
        if (!s.fixed[b]) add(r, b, false);
      }
    }
  }

  const int n = layout.size();
  layout.prior_mean_ = Eigen::Map<const Eigen::VectorXd>(mean.data(), n);
  layout.prior_std_ = Eigen::Map<const Eigen::VectorXd>(variance.data(), n).cwiseSqrt();
  for (int r = 0; r < radars; ++r) {
    layout.held_.push_back(sensor_of(r).prior_mean);
    layout.block_jacobian_.push_back(Eigen::MatrixXd::Zero(kNumBiases, n));
  }
  for (int i = 0; i < n; ++i) {
    const StateElement& e = layout.elements_[i];
    layout.held_[e.radar][e.bias] = 0.0;
    layout.block_jacobian_[e.radar](e.bias, i) = 1.0;
    // Δθ = (Δθ − Δϕ) + μϕ with Δϕ held at μϕ.
    if (e.azimuth_minus_yaw) layout.held_[e.radar][kAzimuth] = layout.held_[e.radar][kYaw];
  }
  for (int i = 0; i < n; ++i) {
    if (!(layout.prior_std_[i] > 0.0) || !std::isfinite(layout.prior_std_[i])) {
      throw InputError(InputErrorMessage(sensors.source, 0, key(layout.elements_[i].radar, "prior.std"),
                                         layout.elements_[i].name +
                                             ": the filters need a finite prior std > 0"));
    }
  }
  return layout;
}

std::vector<BiasVector> StateLayout::Blocks(const Eigen::VectorXd& x) const {
  std::vector<BiasVector> blocks = held_;
  for (int i = 0; i < size(); ++i) blocks[elements_[i].radar][elements_[i].bias] += x[i];
  return blocks;
}

namespace {

// The batch's rule (model/measurement.h AbcmUsable, as BatchProblem applies it).
bool AbcmUsable(const PlotGeometry& g) {
  return radreg::AbcmUsable(g.abcm, DegToRad(kDefaultAbcmMaxElevationDeg));
}

}  // namespace

std::vector<Scan> ScansOf(const CalibrationData& data, ModelKind model) {
  std::vector<int> order(data.groups.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = static_cast<int>(i);
  std::stable_sort(order.begin(), order.end(),
                   [&](int a, int b) { return data.groups[a].time_s < data.groups[b].time_s; });
  std::vector<Scan> scans;
  for (const int gi : order) {
    const PlotGroup& g = data.groups[gi];
    if (scans.empty() || g.time_s - scans.back().time_s > kSimultaneousWindowS) {
      Scan s;
      s.time_s = g.time_s;
      scans.push_back(s);
    }
    Scan& scan = scans.back();
    std::vector<int> usable;
    for (const int p : g.members) {
      if (model == ModelKind::kAbcm && !AbcmUsable(data.plots[p])) {
        ++scan.abcm_excluded_plots;
        continue;
      }
      usable.push_back(p);
    }
    if (usable.size() >= 2) {
      scan.groups.push_back(std::move(usable));
    } else {
      ++scan.single_radar_groups;
    }
  }
  return scans;
}

ScanMeasurement::ScanMeasurement(const CalibrationData& data, const Scan& scan) {
  for (const std::vector<int>& members : scan.groups) {
    std::vector<PlotGeometry> group;
    for (const int p : members) group.push_back(data.plots[p]);
    groups_.push_back(std::move(group));
  }
  SetDifferencesAndNoise();
}

void ScanMeasurement::SetDifferencesAndNoise() {
  int m = 0, q = 0;
  for (const std::vector<PlotGeometry>& group : groups_) {
    m += 3 * (static_cast<int>(group.size()) - 1);
    q += 3 * static_cast<int>(group.size());
  }
  z_.resize(m);
  noise_std_.resize(q);
  int row = 0, noise = 0;
  for (const std::vector<PlotGeometry>& group : groups_) {
    for (size_t j = 0; j < group.size(); ++j) {
      const PlotGeometry& g = group[j];
      for (int c = 0; c < 3; ++c) noise_std_[noise++] = g.sigma[c];
      if (j == 0) continue;
      z_.segment<3>(row) = g.radar_ecef - group[0].radar_ecef;
      row += 3;
    }
  }
}

}  // namespace radreg
