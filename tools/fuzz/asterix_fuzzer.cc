// libFuzzer target: the ASTERIX decoder (SPEC §7, recording/asterix.h) on a
// UDP payload. DecodeAsterix never throws: bad octets are counted. Every
// record it returns re-encodes (the items radreg writes) to a record that
// decodes to the same fields.
#include <cstdint>
#include <string>

#include "recording/asterix.h"
#include "tools/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radreg;
  using namespace radreg::fuzz;
  AsterixContents a;
  MustNotThrow("DecodeAsterix", [&] { DecodeAsterix(data, size, "fuzz", &a); });
  long records = 0;
  for (const auto& [cat, n] : a.records) records += n;
  if (records != static_cast<long>(a.cat048.size() + a.cat021.size())) Finding("record counts disagree");
  for (const Cat048Report& r : a.cat048) {
    if (!(r.has_source || r.has_time || r.has_descriptor || r.has_polar || r.has_mode3a || r.has_height ||
          r.has_address || r.has_track)) {
      continue;  // a record of other items only: nothing to re-encode
    }
    AsterixContents b;
    const std::vector<uint8_t> block = AsterixBlock(48, {EncodeCat048Record(r)});
    DecodeAsterix(block.data(), block.size(), "again", &b);
    if (b.cat048.size() != 1) Finding("a re-encoded CAT048 record does not decode");
    const Cat048Report& s = b.cat048[0];
    if (s.sac != r.sac || s.sic != r.sic || s.time_of_day_128 != r.time_of_day_128 || s.typ != r.typ ||
        s.sim != r.sim || s.tst != r.tst || s.rho_256 != r.rho_256 || s.theta_16 != r.theta_16 ||
        s.mode3a != r.mode3a || s.height_25ft != r.height_25ft || s.address != r.address || s.track != r.track) {
      Finding("CAT048 re-encoding changed a field");
    }
  }
  return 0;
}
