// Reading recordings (SPEC §7): 10^6 CAT048 records (30 per datagram, the
// items radreg export writes) from a pcap in memory, and their decoding.
//   cmake -B build -DRADREG_BUILD_BENCHMARKS=ON && cmake --build build --target recording_benchmark
//   build/recording_benchmark
#include <benchmark/benchmark.h>

#include <vector>

#include "recording/asterix.h"
#include "recording/pcap.h"

namespace radreg {
namespace {

const std::vector<uint8_t>& Capture() {
  static const std::vector<uint8_t> bytes = [] {
    const int n = 1000000, per = 30;
    std::vector<UdpDatagram> datagrams;
    for (int i = 0; i < n; i += per) {
      std::vector<std::vector<uint8_t>> records;
      for (int k = 0; k < per && i + k < n; ++k) {
        Cat048Report r;
        r.has_source = r.has_time = r.has_descriptor = r.has_polar = r.has_height = r.has_track = r.has_address = true;
        r.sac = 25;
        r.sic = 1;
        r.time_of_day_128 = static_cast<uint32_t>((i + k) % (86400 * 128));
        r.typ = 1;
        r.sim = true;
        r.rho_256 = static_cast<uint16_t>((i + k) % 65536);
        r.theta_16 = static_cast<uint16_t>((i * 7 + k) % 65536);
        r.height_25ft = 100;
        r.track = static_cast<uint16_t>(k);
        r.address = static_cast<uint32_t>(i % (1 << 24));
        records.push_back(EncodeCat048Record(r));
      }
      UdpDatagram d;
      d.time_ns = 1767225600000000000LL + i * 1000LL;
      d.src_port = d.dst_port = 8600;
      d.payload = AsterixBlock(48, records);
      datagrams.push_back(std::move(d));
    }
    return PcapBytes(datagrams);
  }();
  return bytes;
}

void BM_ReadAndDecodeMillionCat048(benchmark::State& state) {
  const std::vector<uint8_t>& bytes = Capture();
  for (auto _ : state) {
    const CaptureContents c = ReadCaptureBytes("bench.pcap", bytes.data(), bytes.size());
    AsterixContents a;
    for (const UdpDatagram& d : c.datagrams) DecodeAsterix(d.payload.data(), d.payload.size(), "bench", &a);
    if (a.cat048.size() != 1000000u) state.SkipWithError("records lost");
    benchmark::DoNotOptimize(a.cat048.data());
  }
  state.SetItemsProcessed(state.iterations() * 1000000);
}
BENCHMARK(BM_ReadAndDecodeMillionCat048)->Unit(benchmark::kMillisecond)->Iterations(3);

}  // namespace
}  // namespace radreg

BENCHMARK_MAIN();
