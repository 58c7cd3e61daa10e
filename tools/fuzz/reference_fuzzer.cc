// libFuzzer target: the reference.csv reader (SPEC §6, io/reference_io.h).
// ReadReferenceLog either returns or throws InputError; what it returns,
// WriteReferenceLog writes and reads back bit for bit.
#include <cstdint>
#include <string>

#include "io/reference_io.h"
#include "tools/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radreg::fuzz;
  const std::string path = WriteInput("reference.csv", data, size);
  radreg::ReferenceLog log;
  if (!AcceptsOrRejects("ReadReferenceLog", [&] { log = radreg::ReadReferenceLog(path); })) return 0;
  const std::string copy = ScratchDir() + "/copy.csv";
  MustNotThrow("WriteReferenceLog of a log ReadReferenceLog accepted", [&] { radreg::WriteReferenceLog(copy, log); });
  radreg::ReferenceLog back;
  MustNotThrow("ReadReferenceLog of WriteReferenceLog's output", [&] { back = radreg::ReadReferenceLog(copy); });
  if (back.reports.size() != log.reports.size()) Finding("round trip changed the number of reports");
  for (size_t i = 0; i < log.reports.size(); ++i) {
    const radreg::ReferenceReport &a = log.reports[i], &b = back.reports[i];
    if (a.time_s != b.time_s || a.target != b.target || a.position.lat_deg != b.position.lat_deg ||
        a.position.lon_deg != b.position.lon_deg || a.position.height_m != b.position.height_m ||
        a.sigma_horizontal_m != b.sigma_horizontal_m || a.sigma_vertical_m != b.sigma_vertical_m) {
      Finding("round trip changed report " + std::to_string(i));
    }
  }
  return 0;
}
