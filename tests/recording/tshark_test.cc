// The reference-decoder check (SPEC §7): Wireshark's ASTERIX dissector
// (tshark, Debian 12: Wireshark 4.0, CAT048 edition 1.31 and CAT021 edition
// 2.6 by default, the editions SPEC names) decodes the same captures as
// radreg, and every field radreg reads is compared, record by record:
//  - an exported simulated sortie (chen2012_adsb: CAT048 and CAT021);
//  - hand-built datagrams holding several blocks, an unknown category and
//    records with items of every length rule (FSPEC extensions, extended,
//    repetitive, compound, explicit items), so both decoders must skip the
//    same octets to agree on the fields after them.
// tshark comes from tools/install_deps.sh; without it the test fails.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/sensors_io.h"
#include "recording/asterix.h"
#include "recording/export.h"
#include "recording/pcap.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using json = nlohmann::json;
using Bytes = std::vector<uint8_t>;
using testing::SourcePath;
using testing::TempDir;

// Runs a shell command, returning its standard output; *status its exit code.
std::string Run(const std::string& command, int* status) {
  std::unique_ptr<FILE, int (*)(FILE*)> pipe(popen(command.c_str(), "r"), pclose);
  std::string out;
  if (!pipe) {
    *status = -1;
    return out;
  }
  char buffer[65536];
  size_t n = 0;
  while ((n = fread(buffer, 1, sizeof buffer, pipe.get())) > 0) out.append(buffer, n);
  *status = pclose(pipe.release());
  return out;
}

json AsArray(const json& j) { return j.is_array() ? j : json::array({j}); }

// A field of a tshark item: the string value, or "" when absent.
std::string Field(const json& message, const std::string& item, const std::string& field) {
  const std::string key = "asterix." + item;
  if (!message.contains(key)) return "";
  const json& i = message.at(key);
  const std::string f = "asterix." + item + "_" + field;
  if (!i.contains(f)) return "";
  return i.at(f).get<std::string>();
}
bool Has(const json& message, const std::string& item) { return message.contains("asterix." + item); }
long Integer(const std::string& s) { return std::stol(s, nullptr, 0); }  // "0x19", "298"
double Real(const std::string& s) { return std::stod(s); }

struct TsharkRecords {
  std::vector<json> cat048, cat021;
  std::map<int, long> blocks;
};

TsharkRecords Tshark(const std::string& capture) {
  int status = 0;
  Run("command -v tshark >/dev/null 2>&1", &status);
  if (status != 0) {
    ADD_FAILURE() << "tshark is not installed (tools/install_deps.sh installs it)";
    return {};
  }
  const std::string out = Run("tshark -r '" + capture + "' -d udp.port==8600,asterix -T json --no-duplicate-keys 2>/dev/null", &status);
  EXPECT_EQ(status, 0) << "tshark failed on " << capture;
  TsharkRecords r;
  for (const json& packet : json::parse(out)) {
    const json& layers = packet.at("_source").at("layers");
    if (!layers.contains("asterix")) continue;
    for (const json& block : AsArray(layers.at("asterix"))) {
      const int cat = static_cast<int>(Integer(block.at("asterix.category").get<std::string>()));
      ++r.blocks[cat];
      if (!block.contains("asterix.message")) continue;
      for (const json& m : AsArray(block.at("asterix.message"))) {
        if (cat == 48) r.cat048.push_back(m);
        if (cat == 21) r.cat021.push_back(m);
      }
    }
  }
  return r;
}

AsterixContents Radreg(const std::string& capture) {
  const CaptureContents c = ReadCapture(capture);
  EXPECT_EQ(c.skipped.Total(), 0);
  AsterixContents a;
  for (const UdpDatagram& d : c.datagrams) DecodeAsterix(d.payload.data(), d.payload.size(), capture, &a);
  return a;
}

// Every field radreg reads, against tshark's; returns the number compared.
long Compare048(const Cat048Report& r, const json& m) {
  long n = 0;
  auto check = [&](bool ok, const std::string& what) {
    EXPECT_TRUE(ok) << what << " differs: tshark " << m.dump();
    ++n;
  };
  check(r.has_source == Has(m, "048_010"), "I048/010 presence");
  if (r.has_source) {
    check(Integer(Field(m, "048_010", "SAC")) == r.sac, "SAC");
    check(Integer(Field(m, "048_010", "SIC")) == r.sic, "SIC");
  }
  check(r.has_time == Has(m, "048_140"), "I048/140 presence");
  if (r.has_time) check(std::fabs(Real(Field(m, "048_140", "VALUE")) - Cat048TimeOfDayS(r)) < 1e-9, "I048/140");
  check(r.has_descriptor == Has(m, "048_020"), "I048/020 presence");
  if (r.has_descriptor) {
    check(Integer(Field(m, "048_020", "TYP")) == r.typ, "TYP");
    check(Integer(Field(m, "048_020", "SIM")) == r.sim, "SIM");
    const std::string tst = Field(m, "048_020", "TST");
    check((tst.empty() ? 0 : Integer(tst)) == r.tst, "TST");
  }
  check(r.has_polar == Has(m, "048_040"), "I048/040 presence");
  if (r.has_polar) {
    // tshark prints up to 15 significant digits; the values are exact binary fractions.
    check(std::fabs(Real(Field(m, "048_040", "RHO")) * 1852.0 - Cat048RangeM(r)) < 1e-9, "RHO");
    check(std::fabs(Real(Field(m, "048_040", "THETA")) - Cat048AzimuthDeg(r)) < 1e-9, "THETA");
  }
  check(r.has_mode3a == Has(m, "048_070"), "I048/070 presence");
  if (r.has_mode3a) {
    check(Integer(Field(m, "048_070", "MODE3A")) == r.mode3a, "MODE3A");
    check(Integer(Field(m, "048_070", "V")) == r.mode3a_v, "V");
    check(Integer(Field(m, "048_070", "G")) == r.mode3a_g, "G");
    check(Integer(Field(m, "048_070", "L")) == r.mode3a_l, "L");
  }
  check(r.has_height == Has(m, "048_110"), "I048/110 presence");
  if (r.has_height) check(Real(Field(m, "048_110", "3DH")) == r.height_25ft * 25.0, "3DH");
  check(r.has_address == Has(m, "048_220"), "I048/220 presence");
  if (r.has_address) check(Integer(Field(m, "048_220", "VALUE")) == static_cast<long>(r.address), "I048/220");
  check(r.has_track == Has(m, "048_161"), "I048/161 presence");
  if (r.has_track) check(Integer(Field(m, "048_161", "TRN")) == r.track, "TRN");
  return n;
}

long Compare021(const Cat021Report& r, const json& m) {
  long n = 0;
  auto check = [&](bool ok, const std::string& what) {
    EXPECT_TRUE(ok) << what << " differs: tshark " << m.dump();
    ++n;
  };
  check(r.has_source == Has(m, "021_010"), "I021/010 presence");
  if (r.has_source) {
    check(Integer(Field(m, "021_010", "SAC")) == r.sac, "SAC");
    check(Integer(Field(m, "021_010", "SIC")) == r.sic, "SIC");
  }
  check(r.has_descriptor == Has(m, "021_040"), "I021/040 presence");
  if (r.has_descriptor) {
    check(Integer(Field(m, "021_040", "ATP")) == r.atp, "ATP");
    const std::string sim = Field(m, "021_040", "SIM"), tst = Field(m, "021_040", "TST");
    check((sim.empty() ? 0 : Integer(sim)) == r.sim, "SIM");
    check((tst.empty() ? 0 : Integer(tst)) == r.tst, "TST");
  }
  check(r.has_time_position == Has(m, "021_071"), "I021/071 presence");
  if (r.has_time_position) {
    check(std::fabs(Real(Field(m, "021_071", "VALUE")) - Cat021TimeOfDayS(r)) < 1e-9, "I021/071");
  }
  check(r.has_position_hr == Has(m, "021_131"), "I021/131 presence");
  if (r.has_position_hr) {
    // 15 significant digits of a value below 180: within 1e-12 deg (the LSB is 1.7e-7 deg).
    check(std::fabs(Real(Field(m, "021_131", "LAT")) - Cat021LatDeg(r)) < 1e-12, "LAT");
    check(std::fabs(Real(Field(m, "021_131", "LON")) - Cat021LonDeg(r)) < 1e-12, "LON");
  }
  check(r.has_address == Has(m, "021_080"), "I021/080 presence");
  if (r.has_address) check(Integer(Field(m, "021_080", "VALUE")) == static_cast<long>(r.address), "I021/080");
  check(r.has_geometric_height == Has(m, "021_140"), "I021/140 presence");
  if (r.has_geometric_height) check(Real(Field(m, "021_140", "VALUE")) == r.geometric_height * 6.25, "I021/140");
  check(r.has_quality == Has(m, "021_090"), "I021/090 presence");
  if (r.has_quality) {
    const std::string nacp = Field(m, "021_090", "NACP"), gva = Field(m, "021_090", "GVA");
    check(r.has_nacp == !nacp.empty(), "NACp presence");
    if (r.has_nacp) check(Integer(nacp) == r.nacp, "NACp");
    check(r.has_gva == !gva.empty(), "GVA presence");
    if (r.has_gva) check(Integer(gva) == r.gva, "GVA");
  }
  return n;
}

void CompareAll(const std::string& capture, size_t expected_048, size_t expected_021) {
  const TsharkRecords t = Tshark(capture);
  const AsterixContents a = Radreg(capture);
  ASSERT_EQ(a.cat048.size(), expected_048);
  ASSERT_EQ(a.cat021.size(), expected_021);
  ASSERT_EQ(t.cat048.size(), a.cat048.size());
  ASSERT_EQ(t.cat021.size(), a.cat021.size());
  EXPECT_EQ(t.blocks, a.blocks);
  long fields = 0;
  for (size_t i = 0; i < a.cat048.size(); ++i) fields += Compare048(a.cat048[i], t.cat048[i]);
  for (size_t i = 0; i < a.cat021.size(); ++i) fields += Compare021(a.cat021[i], t.cat021[i]);
  ::testing::Test::RecordProperty("fields_compared", static_cast<int>(fields));
  std::printf("%s: %zu CAT048 and %zu CAT021 records, %ld fields compared with tshark\n", capture.c_str(),
              a.cat048.size(), a.cat021.size(), fields);
}

TEST(Tshark, AgreesOnAnExportedSortie) {
  TempDir tmp;
  const Problem p = ReadProblem(SourcePath("problems/chen2012_adsb.json"));
  WriteRunFolder(tmp.Sub("run"), Simulate(p, 0, SimulationOptions{}));
  ExportOptions o;
  o.run_dir = tmp.Sub("run");
  o.radars = ParseRadarSources("R1=25/1,R2=25/2");
  o.out_dir = tmp.Sub("out");
  std::ostringstream summary;
  ExportRun(o, summary);
  CompareAll(tmp.Sub("out/capture.pcap"), 1381, 1000);
}

Bytes Cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}
Bytes RawBlock(uint8_t cat, const Bytes& records) {
  Bytes b = {cat, static_cast<uint8_t>((records.size() + 3) >> 8), static_cast<uint8_t>(records.size() + 3)};
  b.insert(b.end(), records.begin(), records.end());
  return b;
}

TEST(Tshark, AgreesOnHandBuiltRecordsWithEveryLengthRule) {
  // CAT048 with FRN 1-7 | 8-11, 14 | 16, 19, 20 | 27, 28 (as asterix_test.cc).
  const Bytes full048 = Cat({{0xFF, 0xF3, 0x4D, 0x06}, {25, 7}, {0x01, 0x00, 0x80}, {0x31, 0x81, 0x00},
                             {0x4E, 0x20, 0x40, 0x00}, {0x81, 0x2A}, {0x05, 0xDC}, {0xA2, 0x11, 0x22, 0x33},
                             {0x4C, 0xA2, 0xB1}, {1, 2, 3, 4, 5, 6},
                             {0x02, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16}, {0x0F, 0xFF},
                             {0x41, 0x02}, {0x03, 0x05, 0x08}, {0x3F, 0xFF},
                             {0xC0, 0x80, 0x10, 0x02, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11}, {0x03, 0xAA, 0xBB},
                             {0x02, 0xCC}});
  Cat048Report plain;
  plain.has_source = plain.has_time = plain.has_descriptor = plain.has_polar = plain.has_mode3a = plain.has_height =
      plain.has_track = true;
  plain.sac = 1;
  plain.sic = 200;
  plain.time_of_day_128 = 86400 * 128 - 1;
  plain.typ = 5;
  plain.tst = true;
  plain.rho_256 = 65535;
  plain.theta_16 = 1;
  plain.mode3a = 07700;
  plain.mode3a_g = true;
  plain.height_25ft = -8192;
  plain.track = 0;
  // CAT021 with FRN 1, 2, 5, 7 | 11 | 16, 17, 19 | - | 29, 31, 34 | 42 | 48, 49.
  const Bytes full021 = Cat({{0xCB, 0x11, 0x69, 0x01, 0xA5, 0x03, 0x06}, {10, 20}, {0x61, 0x24},
                             {0x00, 0x00, 0x81}, {0x1C, 0x71, 0xC7, 0x1C, 0xE3, 0x8E, 0x38, 0xE4},
                             {0x12, 0x34, 0x56}, {0x03, 0x20}, {0x01, 0x15, 0x04}, {0x0A, 0xBC},
                             {1, 2, 3, 4, 5, 6}, {0xF0, 1, 2, 3, 4, 5, 6, 7},
                             {0xC0, 0x81, 0x00, 0x01, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15},
                             {0x81, 0x01, 0x80, 9, 9}, {0x02, 0xEE}, {0x01}});
  Cat021Report adsb;
  adsb.has_source = adsb.has_descriptor = adsb.has_time_position = adsb.has_position_hr = adsb.has_address =
      adsb.has_geometric_height = adsb.has_quality = adsb.has_nacp = true;
  adsb.tst = true;
  adsb.time_position_128 = 12345678;
  adsb.lat_hr = -536870912;
  adsb.lon_hr = -1073741824;
  adsb.address = 0xFFFFFF;
  adsb.geometric_height = -1;
  adsb.nacp = 11;

  std::vector<UdpDatagram> datagrams(3);
  datagrams[0].payload = Cat({RawBlock(48, Cat({full048, EncodeCat048Record(plain), full048})),
                              RawBlock(34, {0x80, 1, 2}), AsterixBlock(48, {EncodeCat048Record(plain)})});
  datagrams[1].payload = Cat({RawBlock(21, Cat({full021, EncodeCat021Record(adsb)})), RawBlock(62, {0x00})});
  datagrams[2].payload = Cat({AsterixBlock(21, {EncodeCat021Record(adsb)}), RawBlock(48, full048)});
  for (size_t i = 0; i < datagrams.size(); ++i) {
    datagrams[i].time_ns = 1767225600000000000LL + static_cast<int64_t>(i) * 1000000;
    datagrams[i].src_ip = 0x0A000001;
    datagrams[i].dst_ip = 0xEFFF3001;
    datagrams[i].src_port = datagrams[i].dst_port = 8600;
  }
  TempDir tmp;
  WritePcap(tmp.Sub("hand.pcap"), datagrams);
  CompareAll(tmp.Sub("hand.pcap"), 5, 3);
}

}  // namespace
}  // namespace radreg
