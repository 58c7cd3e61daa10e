// libFuzzer target: the problem JSON reader (SPEC §5.3, §6;
// io/sensors_io.h), through ReadProblem (ParseJsonFile, then
// ProblemFromJson). It either returns or throws InputError; the sensors
// file of an accepted problem (Problem::ToSensors, what `radreg simulate`
// writes) must be writable and read back.
#include <cstdint>
#include <string>

#include "io/sensors_io.h"
#include "tools/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radreg::fuzz;
  const std::string path = WriteInput("problem.json", data, size);
  radreg::Problem problem;
  if (!AcceptsOrRejects("ReadProblem", [&] { problem = radreg::ReadProblem(path); })) return 0;
  const std::string copy = ScratchDir() + "/sensors.json";
  MustNotThrow("WriteSensors of an accepted problem's sensors",
               [&] { radreg::WriteSensors(copy, problem.ToSensors()); });
  radreg::Sensors back;
  MustNotThrow("ReadSensors of WriteSensors' output", [&] { back = radreg::ReadSensors(copy); });
  if (back.radars.size() != problem.radars.size()) Finding("the sensors file lost radars");
  return 0;
}
