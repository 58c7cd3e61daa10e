// libFuzzer target: the pcap/pcapng reader (SPEC §7, recording/pcap.h) and
// the ASTERIX decoder on what it finds. ReadCaptureBytes either returns or
// throws InputError; its datagrams are within the input; what it returns,
// PcapBytes writes and reading that back gives the same payloads.
#include <cstdint>
#include <string>

#include "recording/asterix.h"
#include "recording/pcap.h"
#include "tools/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace radreg;
  using namespace radreg::fuzz;
  CaptureContents c;
  if (!AcceptsOrRejects("ReadCaptureBytes", [&] { c = ReadCaptureBytes("fuzz.pcap", data, size); })) return 0;
  size_t bytes = 0;
  for (const UdpDatagram& d : c.datagrams) bytes += d.payload.size();
  if (bytes > size) Finding("more payload than input");
  AsterixContents a;
  for (const UdpDatagram& d : c.datagrams) {
    MustNotThrow("DecodeAsterix", [&] { DecodeAsterix(d.payload.data(), d.payload.size(), "fuzz", &a); });
  }
  std::vector<UdpDatagram> kept;
  for (const UdpDatagram& d : c.datagrams) {
    if (d.time_ns >= 0 && d.time_ns < (int64_t{1} << 32) * 1000000000) kept.push_back(d);
  }
  std::vector<uint8_t> written;
  MustNotThrow("PcapBytes of what ReadCaptureBytes read", [&] { written = PcapBytes(kept); });
  CaptureContents back;
  MustNotThrow("ReadCaptureBytes of PcapBytes' output",
               [&] { back = ReadCaptureBytes("again.pcap", written.data(), written.size()); });
  if (back.datagrams.size() != kept.size()) Finding("pcap round trip changed the number of datagrams");
  for (size_t i = 0; i < kept.size(); ++i) {
    if (back.datagrams[i].payload != kept[i].payload) Finding("pcap round trip changed a payload");
  }
  return 0;
}
