// libFuzzer target: the truth_targets.csv reader (SPEC §5.5,
// io/truth_io.h). ReadTruthTargets either returns or throws InputError;
// what it returns, WriteTruthTargets writes and reads back bit for bit.
#include <cstdint>
#include <string>
#include <vector>

#include "io/truth_io.h"
#include "tools/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radreg::fuzz;
  const std::string path = WriteInput("truth_targets.csv", data, size);
  std::vector<radreg::TruthTarget> rows;
  if (!AcceptsOrRejects("ReadTruthTargets", [&] { rows = radreg::ReadTruthTargets(path); })) return 0;
  const std::string copy = ScratchDir() + "/copy.csv";
  MustNotThrow("WriteTruthTargets of rows ReadTruthTargets accepted", [&] { radreg::WriteTruthTargets(copy, rows); });
  std::vector<radreg::TruthTarget> back;
  MustNotThrow("ReadTruthTargets of WriteTruthTargets' output", [&] { back = radreg::ReadTruthTargets(copy); });
  if (back.size() != rows.size()) Finding("round trip changed the number of rows");
  for (size_t i = 0; i < rows.size(); ++i) {
    if (back[i].time_s != rows[i].time_s || back[i].target != rows[i].target || back[i].x_ecef != rows[i].x_ecef ||
        back[i].radar != rows[i].radar || back[i].true_time_s != rows[i].true_time_s) {
      Finding("round trip changed row " + std::to_string(i));
    }
  }
  return 0;
}
