// libFuzzer target: the sensors JSON reader (SPEC §5.2, io/sensors_io.h),
// through ReadSensors (ParseJsonFile, then SensorsFromJson). It either
// returns or throws InputError; what it returns, SensorsToJson writes and
// SensorsFromJson reads back to the same sensors.
#include <cmath>
#include <cstdint>
#include <string>

#include "io/sensors_io.h"
#include "tools/fuzz/fuzz_support.h"

namespace radreg::fuzz {
namespace {

void ExpectSame(const Sensors& a, const Sensors& b) {
  if (a.radars.size() != b.radars.size()) Finding("round trip changed the number of radars");
  for (size_t k = 0; k < a.radars.size(); ++k) {
    const RadarSensor &x = a.radars[k], &y = b.radars[k];
    const std::string at = "radars[" + std::to_string(k) + "].";
    if (x.id != y.id) Finding(at + "id changed");
    ExpectClose(x.sigma_range_m, y.sigma_range_m, at + "noise.range_m");
    ExpectClose(x.sigma_azimuth_rad, y.sigma_azimuth_rad, at + "noise.azimuth_deg");
    ExpectClose(x.sigma_elevation_rad, y.sigma_elevation_rad, at + "noise.elevation_deg");
    for (int i = 0; i < kNumBiases; ++i) {
      ExpectClose(x.prior_mean[i], y.prior_mean[i], at + "prior.mean." + kBiasNames[i]);
      if (x.prior_std[i].has_value() != y.prior_std[i].has_value()) Finding(at + "prior.std presence changed");
      if (x.prior_std[i]) ExpectClose(*x.prior_std[i], *y.prior_std[i], at + "prior.std." + kBiasNames[i]);
      if (x.fixed[i] != y.fixed[i]) Finding(at + "fixed changed");
    }
    if (x.time_offset_estimated != y.time_offset_estimated) Finding(at + "time offset estimated changed");
    ExpectClose(x.time_offset_prior_mean_s, y.time_offset_prior_mean_s, at + "prior.mean.time_offset_s");
    if (x.time_offset_prior_std_s.has_value() != y.time_offset_prior_std_s.has_value()) {
      Finding(at + "prior.std.time_offset_s presence changed");
    }
  }
  if (a.target_motion.size() != b.target_motion.size()) Finding("round trip changed the targets");
  for (const auto& [id, m] : a.target_motion) {
    const auto it = b.target_motion.find(id);
    if (it == b.target_motion.end() || it->second.accel_noise_mps2 != m.accel_noise_mps2) {
      Finding("round trip changed target " + id);
    }
  }
}

// SPEC §5.2's strictness holds for whatever the reader accepts: every
// noise σ within its bounds (> 0), every prior std > 0, no prior mean
// without a std unless the bias is fixed.
void ExpectStrict(const Sensors& s) {
  for (const RadarSensor& r : s.radars) {
    const std::string at = r.id + ": ";
    if (!(r.sigma_range_m >= 1e-6 && r.sigma_range_m <= 1e7)) Finding(at + "range noise outside its bounds accepted");
    for (const double a : {r.sigma_azimuth_rad, r.sigma_elevation_rad}) {
      if (!(a > 0.0 && a <= 2 * M_PI * (1 + 1e-15))) Finding(at + "angle noise outside its bounds accepted");
    }
    for (int i = 0; i < kNumBiases; ++i) {
      if (r.prior_std[i] && !(*r.prior_std[i] > 0.0)) Finding(at + "prior std <= 0 accepted");
      if (r.prior_mean[i] != 0.0 && !r.prior_std[i] && !r.fixed[i]) Finding(at + "prior mean without a std accepted");
    }
    if (r.time_offset_estimated && r.time_offset_prior_mean_s != 0.0 && !r.time_offset_prior_std_s) {
      Finding(at + "time offset prior mean without a std accepted");
    }
  }
}

}  // namespace
}  // namespace radreg::fuzz

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radreg::fuzz;
  const std::string path = WriteInput("sensors.json", data, size);
  radreg::Sensors sensors;
  if (!AcceptsOrRejects("ReadSensors", [&] { sensors = radreg::ReadSensors(path); })) return 0;
  ExpectStrict(sensors);
  nlohmann::json j;
  MustNotThrow("SensorsToJson of sensors ReadSensors accepted", [&] { j = radreg::SensorsToJson(sensors); });
  // Through the text, as WriteSensors writes it.
  radreg::Sensors back;
  MustNotThrow("SensorsFromJson of SensorsToJson's output",
               [&] { back = radreg::SensorsFromJson(nlohmann::json::parse(j.dump(2)), "copy.json"); });
  ExpectSame(sensors, back);
  return 0;
}
