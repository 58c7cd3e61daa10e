// ASTERIX decoding on hand-built bytes (FSPEC extensions, every length
// rule, unknown categories, several blocks per datagram, truncations) and
// the encoder's round trip.
#include "recording/asterix.h"

#include <gtest/gtest.h>

#include <vector>

namespace radreg {
namespace {

using Bytes = std::vector<uint8_t>;

Bytes Cat(std::initializer_list<Bytes> parts) {
  Bytes out;
  for (const Bytes& p : parts) out.insert(out.end(), p.begin(), p.end());
  return out;
}

Bytes Block(uint8_t cat, const Bytes& records) {
  Bytes b = {cat, static_cast<uint8_t>((records.size() + 3) >> 8), static_cast<uint8_t>(records.size() + 3)};
  b.insert(b.end(), records.begin(), records.end());
  return b;
}

AsterixContents Decode(const Bytes& b) {
  AsterixContents out;
  DecodeAsterix(b.data(), b.size(), "test", &out);
  return out;
}

// A CAT048 record with every FSPEC octet (FRN 1..28) and one item of every
// length rule between the items SPEC reads:
//   FSPEC  FRN 1,2,3,4,5,6,7 | 8,9,10,11,14 | 16,19,20 | 27,28
Bytes FullCat048Record() {
  return Cat({
      {0xFF, 0xF3, 0x4D, 0x06},                   // FSPEC: 4 octets
      {25, 7},                                    // I048/010 SAC 25 SIC 7
      {0x01, 0x00, 0x80},                         // I048/140 65664/128 s = 513 s
      {0x31, 0x81, 0x00},                         // I048/020 TYP 1 SIM, ext 1 TST, ext 2
      {0x4E, 0x20, 0x40, 0x00},                   // I048/040 rho 20000/256 NM, theta 0x4000 = 90 deg
      {0x81, 0x2A},                               // I048/070 V set, code 0452 octal
      {0x05, 0xDC},                               // I048/090 flight level (skipped)
      {0xA2, 0x11, 0x22, 0x33},                   // I048/130 compound: SRL, SAM, APD present
      {0x4C, 0xA2, 0xB1},                         // I048/220 address 4CA2B1
      {1, 2, 3, 4, 5, 6},                         // I048/240 identification (skipped)
      {0x02, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16},  // I048/250 REP 2 x 8
      {0x0F, 0xFF},                               // I048/161 track 4095
      {0x41, 0x02},                               // I048/170 extended, 2 octets
      {0x03, 0x05, 0x08},                         // I048/030 repetitive FX, 3 octets
      {0x3F, 0xFF},                               // I048/110 -1 (x 25 ft), spare bits 0
      {0xC0, 0x80, 0x10, 0x02, 0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11},  // I048/120 CAL + RDS REP 2 x 6
      {0x03, 0xAA, 0xBB},                         // SP explicit, LEN 3
      {0x02, 0xCC},                               // RE explicit, LEN 2
  });
}

TEST(Asterix, DecodesEveryLengthRuleOfCat048) {
  const AsterixContents c = Decode(Block(48, FullCat048Record()));
  ASSERT_EQ(c.cat048.size(), 1u) << (c.skipped.Total() ? c.skipped.first_message.begin()->second : "");
  EXPECT_EQ(c.skipped.Total(), 0);
  const Cat048Report& r = c.cat048[0];
  EXPECT_TRUE(r.has_source);
  EXPECT_EQ(r.sac, 25);
  EXPECT_EQ(r.sic, 7);
  EXPECT_DOUBLE_EQ(Cat048TimeOfDayS(r), 513.0);
  EXPECT_EQ(r.typ, 1);
  EXPECT_TRUE(r.sim);
  EXPECT_TRUE(r.tst);
  EXPECT_DOUBLE_EQ(Cat048RangeM(r), 20000.0 / 256.0 * 1852.0);
  EXPECT_DOUBLE_EQ(Cat048AzimuthDeg(r), 90.0);
  EXPECT_TRUE(r.has_mode3a);
  EXPECT_TRUE(r.mode3a_v);
  EXPECT_EQ(r.mode3a, 0452);
  EXPECT_EQ(r.address, 0x4CA2B1u);
  EXPECT_EQ(r.track, 4095);
  EXPECT_TRUE(r.has_height);
  EXPECT_EQ(r.height_25ft, -1);
  EXPECT_DOUBLE_EQ(Cat048HeightM(r), -25.0 * 0.3048);
  EXPECT_EQ(c.records.at(48), 1);
}

TEST(Asterix, HeightIsFourteenBitTwosComplement) {
  for (const int h : {-8192, -1, 0, 1, 8191}) {
    Cat048Report r;
    r.has_height = true;
    r.height_25ft = static_cast<int16_t>(h);
    const AsterixContents c = Decode(AsterixBlock(48, {EncodeCat048Record(r)}));
    ASSERT_EQ(c.cat048.size(), 1u);
    EXPECT_EQ(c.cat048[0].height_25ft, h);
  }
}

TEST(Asterix, SeveralRecordsAndBlocksPerDatagramOtherCategoriesSkipped) {
  Cat048Report a;
  a.has_source = true;
  a.sac = 1;
  a.sic = 2;
  a.has_polar = true;
  a.rho_256 = 1234;
  a.theta_16 = 65535;
  Cat048Report b = a;
  b.rho_256 = 4321;
  b.has_track = true;
  b.track = 17;
  Cat021Report adsb;
  adsb.has_address = true;
  adsb.address = 0xABCDEF;
  const Bytes cat034 = Block(34, {0x80, 1, 2});  // a North marker of a radar service: not read
  const Bytes datagram = Cat({AsterixBlock(48, {EncodeCat048Record(a), EncodeCat048Record(b)}), cat034,
                              AsterixBlock(21, {EncodeCat021Record(adsb)}), AsterixBlock(48, {EncodeCat048Record(a)})});
  const AsterixContents c = Decode(datagram);
  ASSERT_EQ(c.cat048.size(), 3u);
  EXPECT_EQ(c.cat048[0].rho_256, 1234);
  EXPECT_FALSE(c.cat048[0].has_track);
  EXPECT_EQ(c.cat048[1].rho_256, 4321);
  EXPECT_EQ(c.cat048[1].track, 17);
  EXPECT_EQ(c.cat048[2].theta_16, 65535);
  ASSERT_EQ(c.cat021.size(), 1u);
  EXPECT_EQ(c.cat021[0].address, 0xABCDEFu);
  EXPECT_EQ(c.blocks.at(48), 2);
  EXPECT_EQ(c.blocks.at(34), 1);
  EXPECT_EQ(c.skipped.Count("category_not_read"), 1);
  EXPECT_EQ(c.skipped.Total(), 1);
}

TEST(Asterix, Cat021ItemsAndEveryLengthRule) {
  // FSPEC: FRN 1,2,5,7 | 11 | 16,17,19 | 29,31 | 34 | 42 | 48,49
  const Bytes record = Cat({
      {0xCB, 0x11, 0x69, 0x01, 0xA5, 0x03, 0x06},
      {10, 20},                        // I021/010
      {0x61, 0x24},                    // I021/040 ATP 3; ext 1: SIM, CL 2
      {0x00, 0x00, 0x81},              // I021/071 129/128 s
      {0x1C, 0x71, 0xC7, 0x1C, 0xE3, 0x8E, 0x38, 0xE4},  // I021/131
      {0x12, 0x34, 0x56},              // I021/080
      {0x03, 0x20},                    // I021/140 800 x 6.25 ft
      {0x01, 0x15, 0x04},              // I021/090 NACp 10, GVA 2
      {0x0A, 0xBC},                    // I021/070 (skipped)
      {1, 2, 3, 4, 5, 6},              // I021/170 (skipped)
      {0xF0, 1, 2, 3, 4, 5, 6, 7},     // I021/220 compound WS WD TMP TRB
      {0xC0, 0x81, 0x00, 0x01, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15},  // I021/110 TIS ext + TID 1 x 15
      {0x81, 0x01, 0x80, 9, 9},        // I021/295 compound: primary 3 octets, subfields 1 and 15
      {0x02, 0xEE},                    // RE
      {0x01},                          // SP (LEN 1: empty)
  });
  const AsterixContents c = Decode(Block(21, record));
  ASSERT_EQ(c.cat021.size(), 1u) << (c.skipped.Total() ? c.skipped.first_message.begin()->second : "");
  EXPECT_EQ(c.skipped.Total(), 0);
  const Cat021Report& r = c.cat021[0];
  EXPECT_EQ(r.sac, 10);
  EXPECT_EQ(r.sic, 20);
  EXPECT_EQ(r.atp, 3);
  EXPECT_TRUE(r.sim);   // 0x24: bit 6 SIM
  EXPECT_FALSE(r.tst);  // bit 5 clear
  EXPECT_DOUBLE_EQ(Cat021TimeOfDayS(r), 129.0 / 128.0);
  EXPECT_EQ(r.lat_hr, 0x1C71C71C);
  EXPECT_DOUBLE_EQ(Cat021LatDeg(r), 0x1C71C71C * 180.0 / 1073741824.0);
  EXPECT_EQ(r.lon_hr, static_cast<int32_t>(0xE38E38E4u));
  EXPECT_LT(Cat021LonDeg(r), 0.0);
  EXPECT_EQ(r.address, 0x123456u);
  EXPECT_DOUBLE_EQ(Cat021HeightM(r), 800 * 6.25 * 0.3048);
  EXPECT_TRUE(r.has_nacp);
  EXPECT_EQ(r.nacp, 10);
  EXPECT_TRUE(r.has_gva);
  EXPECT_EQ(r.gva, 2);
}

TEST(Asterix, BlockLengthPastTheDatagramIsCounted) {
  Bytes datagram = AsterixBlock(48, {FullCat048Record()});
  const Bytes good = datagram;
  datagram[2] = static_cast<uint8_t>(datagram[2] + 5);  // LEN 5 octets too long
  datagram = Cat({good, datagram});
  const AsterixContents c = Decode(datagram);
  EXPECT_EQ(c.cat048.size(), 1u);  // the first block
  EXPECT_EQ(c.skipped.Count("block_past_datagram"), 1);
  EXPECT_NE(c.skipped.first_message.at("block_past_datagram").find("test: byte " + std::to_string(good.size() + 1)),
            std::string::npos)
      << c.skipped.first_message.at("block_past_datagram");
}

TEST(Asterix, BlockLengthBelowThreeAndShortHeaderAreCounted) {
  EXPECT_EQ(Decode({48, 0, 2, 1, 2}).skipped.Count("block_length_invalid"), 1);
  EXPECT_EQ(Decode({48, 0}).skipped.Count("block_length_invalid"), 1);
}

TEST(Asterix, FspecRunningOffItsBlockIsCounted) {
  Cat048Report a;
  a.has_source = true;
  const Bytes good = EncodeCat048Record(a);
  const AsterixContents c = Decode(Block(48, Cat({good, {0xFF, 0xFF}})));  // FX set on the block's last octet
  EXPECT_EQ(c.cat048.size(), 1u);
  EXPECT_EQ(c.skipped.Count("record_fspec_past_block"), 1);
}

TEST(Asterix, ItemRunningOffItsBlockIsCounted) {
  Bytes record = FullCat048Record();
  for (size_t cut = 5; cut < record.size(); ++cut) {
    const AsterixContents c = Decode(Block(48, Bytes(record.begin(), record.begin() + cut)));
    EXPECT_EQ(c.cat048.size(), 0u) << cut;
    EXPECT_EQ(c.skipped.Total(), 1) << cut;
    EXPECT_EQ(c.skipped.Count("record_item_past_block"), 1) << cut;
  }
  // A repetitive item (FRN 10, I048/250) whose REP claims 5 x 8 octets.
  const AsterixContents c = Decode(Block(48, {0x01, 0x20, 0x05, 1, 2, 3}));
  EXPECT_EQ(c.cat048.size(), 0u);
  EXPECT_EQ(c.skipped.Count("record_item_past_block"), 1);
  // An explicit item (FRN 27, SP) with LEN 0.
  const AsterixContents d = Decode(Block(48, {0x01, 0x01, 0x01, 0x04, 0x00}));
  EXPECT_EQ(d.skipped.Count("record_item_past_block"), 1);
}

TEST(Asterix, UndefinedFrnIsCounted) {
  // CAT021 FRN 43 (spare in edition 2.6): FSPEC 01 01 01 01 01 01 80.
  const AsterixContents c = Decode(Block(21, {0x01, 0x01, 0x01, 0x01, 0x01, 0x01, 0x80, 0x00}));
  EXPECT_EQ(c.cat021.size(), 0u);
  EXPECT_EQ(c.skipped.Count("record_undefined_item"), 1);
  EXPECT_NE(c.skipped.first_message.at("record_undefined_item").find("FRN 43"), std::string::npos);
  // CAT048 beyond FRN 28.
  const AsterixContents d = Decode(Block(48, {0x01, 0x01, 0x01, 0x01, 0x80, 0x00}));
  EXPECT_EQ(d.skipped.Count("record_undefined_item"), 1);
}

TEST(Asterix, EmptyFspecIsCounted) {
  const AsterixContents c = Decode(Block(48, {0x00, 0x00}));
  EXPECT_EQ(c.skipped.Count("record_empty"), 2);
}

TEST(Asterix, EncoderRoundTripsEveryField) {
  Cat048Report r;
  r.has_source = r.has_time = r.has_descriptor = r.has_polar = r.has_mode3a = r.has_height = r.has_address =
      r.has_track = true;
  r.sac = 255;
  r.sic = 0;
  r.time_of_day_128 = 86400 * 128 - 1;
  r.typ = 1;
  r.sim = true;
  r.rho_256 = 65535;
  r.theta_16 = 12345;
  r.mode3a = 07777;
  r.height_25ft = 4000;
  r.address = 0xFFFFFF;
  r.track = 1;
  const AsterixContents c = Decode(AsterixBlock(48, {EncodeCat048Record(r)}));
  ASSERT_EQ(c.cat048.size(), 1u);
  const Cat048Report& d = c.cat048[0];
  EXPECT_EQ(d.sac, 255);
  EXPECT_EQ(d.time_of_day_128, r.time_of_day_128);
  EXPECT_TRUE(d.sim);
  EXPECT_FALSE(d.tst);
  EXPECT_EQ(d.rho_256, 65535);
  EXPECT_EQ(d.theta_16, 12345);
  EXPECT_EQ(d.mode3a, 07777);
  EXPECT_EQ(d.height_25ft, 4000);
  EXPECT_EQ(d.address, 0xFFFFFFu);
  EXPECT_EQ(d.track, 1);

  Cat021Report a;
  a.has_source = a.has_descriptor = a.has_time_position = a.has_position_hr = a.has_address =
      a.has_geometric_height = a.has_quality = a.has_nacp = a.has_gva = true;
  a.sim = true;
  a.time_position_128 = 777;
  a.lat_hr = -536870912;  // -90 deg
  a.lon_hr = 1073741823;
  a.address = 0x000001;
  a.geometric_height = -100;
  a.nacp = 11;
  a.gva = 1;
  const AsterixContents e = Decode(AsterixBlock(21, {EncodeCat021Record(a)}));
  ASSERT_EQ(e.cat021.size(), 1u);
  const Cat021Report& f = e.cat021[0];
  EXPECT_TRUE(f.sim);
  EXPECT_EQ(f.time_position_128, 777u);
  EXPECT_DOUBLE_EQ(Cat021LatDeg(f), -90.0);
  EXPECT_EQ(f.lon_hr, 1073741823);
  EXPECT_EQ(f.geometric_height, -100);
  EXPECT_EQ(f.nacp, 11);
  EXPECT_EQ(f.gva, 1);
}

}  // namespace
}  // namespace radreg
