// Bad bytes never crash the readers: a valid exported capture and NMEA
// file, cut at every length and with random bytes overwritten (fixed
// seed), are either read (what is wrong counted) or refused with an
// InputError. Every decoded value stays within its field's range.
#include <gtest/gtest.h>

#include <random>
#include <sstream>

#include "util/input_error.h"
#include "io/sensors_io.h"
#include "recording/asterix.h"
#include "recording/export.h"
#include "recording/nmea.h"
#include "recording/pcap.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using testing::ReadBytes;
using testing::SourcePath;
using testing::TempDir;

struct Recording {
  std::vector<uint8_t> capture;
  std::string nmea;
};

const Recording& Exported() {
  static const Recording r = [] {
    const std::string dir = std::filesystem::temp_directory_path() / ("radreg_mutation_" + std::to_string(::getpid()));
    const Problem p = ReadProblem(SourcePath("problems/chen2012_adsb.json"));
    SimulatedRun run = Simulate(p, 0, SimulationOptions{});
    // A short sortie keeps the test fast: the first 60 plots and reports.
    run.plots.plots.resize(60);
    run.reference.reports.resize(60);
    WriteRunFolder(dir + "/run", run);
    ExportOptions o;
    o.run_dir = dir + "/run";
    o.radars = ParseRadarSources("R1=25/1,R2=25/2");
    o.out_dir = dir + "/out";
    std::ostringstream summary;
    ExportRun(o, summary);
    const std::string capture = ReadBytes(dir + "/out/capture.pcap");
    Recording rec{std::vector<uint8_t>(capture.begin(), capture.end()), ReadBytes(dir + "/out/R1.nmea")};
    std::filesystem::remove_all(dir);
    return rec;
  }();
  return r;
}

// Reads a capture and decodes its ASTERIX; false if refused.
bool ReadAll(const std::vector<uint8_t>& bytes, AsterixContents* a) {
  try {
    const CaptureContents c = ReadCaptureBytes("m.pcap", bytes.data(), bytes.size());
    for (const UdpDatagram& d : c.datagrams) DecodeAsterix(d.payload.data(), d.payload.size(), "m.pcap", a);
    return true;
  } catch (const InputError&) {
    return false;
  }
}

void CheckRanges(const AsterixContents& a) {
  for (const Cat048Report& r : a.cat048) {
    EXPECT_LT(r.time_of_day_128, 1u << 24);
    EXPECT_LT(r.mode3a, 1u << 12);
    EXPECT_LT(r.track, 1u << 12);
    EXPECT_LT(r.address, 1u << 24);
    EXPECT_GE(r.height_25ft, -8192);
    EXPECT_LE(r.height_25ft, 8191);
  }
  for (const Cat021Report& r : a.cat021) {
    EXPECT_LT(r.nacp, 16);
    EXPECT_LT(r.gva, 4);
    EXPECT_LT(r.address, 1u << 24);
  }
}

TEST(Mutation, CaptureCutAtEveryLength) {
  const std::vector<uint8_t>& whole = Exported().capture;
  AsterixContents full;
  ASSERT_TRUE(ReadAll(whole, &full));
  ASSERT_EQ(full.cat048.size(), 60u);
  for (size_t cut = 0; cut < whole.size(); ++cut) {
    AsterixContents a;
    const bool read = ReadAll(std::vector<uint8_t>(whole.begin(), whole.begin() + static_cast<long>(cut)), &a);
    EXPECT_EQ(read, cut >= 24) << cut;  // shorter than the header: refused; else the frames before the cut
    EXPECT_LE(a.cat048.size(), full.cat048.size());
    CheckRanges(a);
  }
}

TEST(Mutation, CaptureWithRandomBytes) {
  const std::vector<uint8_t>& whole = Exported().capture;
  std::mt19937_64 rng(15);
  long refused = 0, counted = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    std::vector<uint8_t> bytes = whole;
    const int changes = 1 + static_cast<int>(rng() % 8);
    for (int k = 0; k < changes; ++k) bytes[rng() % bytes.size()] = static_cast<uint8_t>(rng());
    AsterixContents a;
    if (!ReadAll(bytes, &a)) {
      ++refused;
      continue;
    }
    if (a.skipped.Total() > 0) ++counted;
    CheckRanges(a);
  }
  // Both outcomes occur (a header or a length hit: refused; a payload octet: counted or a changed value).
  EXPECT_GT(refused, 0);
  EXPECT_GT(counted, 0);
}

TEST(Mutation, NmeaCutAndCorrupted) {
  const std::string& text = Exported().nmea;
  const NavTrack full = ParseNmea("m.nmea", text);
  ASSERT_EQ(full.skipped.Total(), 0);
  std::mt19937_64 rng(15);
  long skipped = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::string t = text.substr(0, rng() % (text.size() + 1));
    const int changes = static_cast<int>(rng() % 4);
    for (int k = 0; k < changes && !t.empty(); ++k) t[rng() % t.size()] = static_cast<char>(rng() % 128);
    try {
      const NavTrack track = ParseNmea("m.nmea", t);
      skipped += track.skipped.Total();
      EXPECT_LE(track.positions.size(), full.positions.size() + 1);
      for (size_t i = 1; i < track.positions.size(); ++i) EXPECT_GT(track.positions[i].utc_s, track.positions[i - 1].utc_s);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("ZDA"), std::string::npos) << e.what();  // only a file without a ZDA
    }
  }
  EXPECT_GT(skipped, 0);
}

}  // namespace
}  // namespace radreg
