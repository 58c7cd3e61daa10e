// libFuzzer target: the NMEA 0183 reader (SPEC §7, recording/nmea.h).
// ParseNmea either returns or throws InputError (a file without a ZDA);
// its records are in increasing time, and the pose interpolates at any time
// without throwing.
#include <cstdint>
#include <string>

#include "recording/nmea.h"
#include "tools/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radreg;
  using namespace radreg::fuzz;
  const std::string text(reinterpret_cast<const char*>(data), size);
  NavTrack t;
  if (!AcceptsOrRejects("ParseNmea", [&] { t = ParseNmea("fuzz.nmea", text); })) return 0;
  for (size_t i = 1; i < t.positions.size(); ++i) {
    if (!(t.positions[i].utc_s > t.positions[i - 1].utc_s)) Finding("GGA records not in increasing time");
  }
  for (size_t i = 1; i < t.attitudes.size(); ++i) {
    if (!(t.attitudes[i].utc_s > t.attitudes[i - 1].utc_s)) Finding("PASHR records not in increasing time");
  }
  for (const NavPosition& p : t.positions) {
    if (std::fabs(p.position.lat_deg) > 90.0 || std::fabs(p.position.lon_deg) > 180.0 || !std::isfinite(p.position.height_m)) {
      Finding("GGA position out of range");
    }
    MustNotThrow("InterpolatePose", [&] {
      const PoseAt pose = InterpolatePose(t, p.utc_s + 0.5, 2.0);
      if (pose.position && !std::isfinite(pose.position->lat_deg)) Finding("interpolated NaN");
    });
  }
  return 0;
}
