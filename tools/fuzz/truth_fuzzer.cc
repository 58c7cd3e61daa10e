// libFuzzer target: the truth.json reader (SPEC §5.5, io/truth_io.h).
// ReadTruth either returns or throws InputError; what it returns,
// WriteTruth writes, and reading that back gives the same biases.
#include <cstdint>
#include <string>

#include "io/truth_io.h"
#include "tools/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radreg::fuzz;
  const std::string path = WriteInput("truth.json", data, size);
  radreg::Truth truth;
  if (!AcceptsOrRejects("ReadTruth", [&] { truth = radreg::ReadTruth(path); })) return 0;
  const std::string copy = ScratchDir() + "/copy.json";
  MustNotThrow("WriteTruth of a truth ReadTruth accepted", [&] { radreg::WriteTruth(copy, truth); });
  radreg::Truth back;
  MustNotThrow("ReadTruth of WriteTruth's output", [&] { back = radreg::ReadTruth(copy); });
  if (back.problem != truth.problem || back.run != truth.run || back.seed != truth.seed ||
      back.radar_ids != truth.radar_ids) {
    Finding("round trip changed problem, run, seed or radar ids");
  }
  for (size_t r = 0; r < truth.biases.size(); ++r) {
    for (int i = 0; i < radreg::kNumBiases; ++i) {
      ExpectClose(truth.biases[r][i], back.biases[r][i], radreg::BiasFullName(truth.radar_ids[r], i));
    }
  }
  return 0;
}
