#include "report/quantities.h"

#include "model/angles.h"

namespace radreg {

std::vector<DerivedQuantity> DerivedQuantities(const CalibrationResult& r) {
  std::vector<DerivedQuantity> out;
  const int n = r.space.size();
  for (size_t k = 0; k < r.radar_ids.size(); ++k) {
    const BiasVector& b = r.biases[k];
    const auto make = [&](const char* short_name, double value) {
      DerivedQuantity d;
      d.short_name = short_name;
      d.radar = r.radar_ids[k];
      d.name = d.radar + "." + short_name;
      d.value = value;
      d.c = Eigen::VectorXd::Zero(n);
      return d;
    };
    const auto term = [&](DerivedQuantity* d, int bias, double coefficient) {
      if (const int i = r.space.Find(k, bias); i >= 0) d->c[i] = coefficient, d->any_free = true;
    };
    DerivedQuantity a = make("azimuth_minus_yaw_deg", RadToDeg(b[kAzimuth] - b[kYaw]));
    term(&a, kAzimuth, kRadToDeg);
    term(&a, kYaw, -kRadToDeg);
    out.push_back(a);
    const double rbar = r.mean_range_m[k];
    DerivedQuantity g = make("gross_range_m", b[kRange] + b[kRangeGain] * rbar);
    g.at_range_m = rbar;
    term(&g, kRange, 1.0);
    term(&g, kRangeGain, rbar);
    out.push_back(g);
  }
  return out;
}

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
  for (const DerivedQuantity& d : DerivedQuantities(r)) {
    ReportedQuantity q;
    q.name = d.name;
    q.short_name = d.short_name;
    q.radar = d.radar;
    q.value = d.value;
    q.derived = true;
    q.std = d.Std(r.posterior);
    q.determined_by = !d.any_free ? "fixed" : d.Std(r.data_only) ? "data" : "prior";
    out.push_back(q);
  }
  return out;
}

}  // namespace radreg
