#include "report/quantities.h"

#include "model/angles.h"

namespace radreg {

std::vector<ReportedQuantity> ReportedQuantities(const CalibrationResult& r) {
  std::vector<ReportedQuantity> out;
  const auto parameter_std = [&](int i) -> std::optional<double> {
    if (i < 0) return 0.0;  // held
    const auto s = r.posterior.Std(i);
    if (!s) return std::nullopt;
    return *s * r.space.FileScale(i);
  };
  for (size_t k = 0; k < r.radar_ids.size(); ++k) {
    const std::string& id = r.radar_ids[k];
    for (int b = 0; b < kNumBiases; ++b) {
      const int i = r.space.Find(k, b);
      ReportedQuantity q;
      q.name = BiasFullName(id, b);
      q.short_name = kBiasNames[b];
      q.radar = id;
      q.value = r.biases[k][b] * BiasFileScale(b);
      q.std = parameter_std(i);
      q.determined_by = i < 0 ? "fixed" : DeterminedByName(r.determined_by[i]);
      out.push_back(q);
    }
    const int i = r.space.Find(k, kTimeOffset);
    const double dt = k < r.time_offsets_s.size() ? r.time_offsets_s[k] : 0.0;
    if (i >= 0 || dt != 0.0) {
      ReportedQuantity q;
      q.name = id + "." + kTimeOffsetFileName;
      q.short_name = kTimeOffsetFileName;
      q.radar = id;
      q.value = dt;
      q.std = parameter_std(i);
      q.determined_by = i < 0 ? "fixed" : DeterminedByName(r.determined_by[i]);
      out.push_back(q);
    }
  }
  const int n = r.space.size();
  for (size_t k = 0; k < r.radar_ids.size(); ++k) {
    const BiasVector& b = r.biases[k];
    const double rbar = r.mean_range_m[k];
    struct Term {
      int bias;
      double coefficient;  // internal units -> file units
    };
    const auto add = [&](const char* short_name, double value, std::initializer_list<Term> terms) {
      ReportedQuantity q;
      q.short_name = short_name;
      q.name = r.radar_ids[k] + "." + short_name;
      q.radar = r.radar_ids[k];
      q.value = value;
      q.derived = true;
      Eigen::VectorXd c = Eigen::VectorXd::Zero(n);
      bool any_free = false;
      for (const Term& t : terms) {
        if (const int i = r.space.Find(k, t.bias); i >= 0) c[i] = t.coefficient, any_free = true;
      }
      if (!any_free) {
        q.std = 0.0;
        q.determined_by = "fixed";
      } else {
        q.std = r.posterior.Std(c);
        q.determined_by = r.data_only.Std(c) ? "data" : "prior";
      }
      out.push_back(q);
    };
    add("azimuth_minus_yaw_deg", RadToDeg(b[kAzimuth] - b[kYaw]), {{kAzimuth, kRadToDeg}, {kYaw, -kRadToDeg}});
    add("gross_range_m", b[kRange] + b[kRangeGain] * rbar, {{kRange, 1.0}, {kRangeGain, rbar}});
  }
  return out;
}

}  // namespace radreg
