// ASTERIX (EUROCONTROL surveillance data exchange) decoding and encoding
// for SPEC §7: CAT048 edition 1.31 (monoradar target reports) and CAT021
// edition 2.6 (ADS-B target reports).
//
// A UDP payload holds one or more data blocks: CAT (1 octet), LEN (2
// octets, big-endian, the whole block), then records, each an FSPEC (octets
// whose bit 1 is FX, "another octet follows"; bits 8..2 flag the items of
// the category's User Application Profile, FRN 1, 2, ...) followed by the
// flagged items in FRN order. Every item of the two UAPs is skipped by its
// length rule (fixed, extended, repetitive, repetitive-FX, explicit,
// compound; the tables in asterix.cc, from EUROCONTROL-SPEC-0149-4 ed. 1.31
// and EUROCONTROL-SPEC-0149-12 ed. 2.6, checked against the machine-readable
// definitions of github.com/zoranbosnjak/asterix-specs, specs/cat048/
// cat-1.31.ast and specs/cat021/cat-2.6.ast). Other categories are counted
// and skipped by their block length.
//
// The items SPEC §7 uses are decoded to their raw integers (the exact
// scalings are the accessor functions below). What cannot be decoded is
// counted (SkipCounts) with a message "<where>: byte <offset>: <field>:
// <what>", offsets in the UDP payload, and the reader goes on:
//   block_length_invalid   LEN < 3: the rest of the datagram is skipped
//   block_past_datagram    LEN runs past the datagram: rest skipped
//   record_fspec_past_block  an FSPEC whose FX runs off its block: rest of the block
//   record_item_past_block   an item that runs off its block: rest of the block
//   record_undefined_item  an FSPEC bit of an FRN the UAP does not define
//                          (spare or beyond it): rest of the block
//   record_empty           an FSPEC without items (e.g. zero padding)
//   category_not_read      a block of another category (counted per block)
// A record cut short loses only itself and what follows it in its block.
#ifndef RADREG_RECORDING_ASTERIX_H_
#define RADREG_RECORDING_ASTERIX_H_

#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "recording/skip_counts.h"

namespace radreg {

constexpr double kMetresPerNauticalMile = 1852.0;
constexpr double kMetresPerFoot = 0.3048;

// A CAT048 target report: the items SPEC §7 reads (each with its has_ flag).
struct Cat048Report {
  size_t offset = 0;  // of the record in its UDP payload
  bool has_source = false;  // I048/010
  uint8_t sac = 0, sic = 0;
  bool has_time = false;  // I048/140, 24 bits, LSB 1/128 s: UTC time of day
  uint32_t time_of_day_128 = 0;
  bool has_descriptor = false;  // I048/020
  uint8_t typ = 0;              // bits 8-6 of the first octet
  bool sim = false;             // bit 5: simulated
  bool tst = false;             // first extension, bit 8: test target
  bool has_polar = false;       // I048/040
  uint16_t rho_256 = 0;         // LSB 1/256 NM
  uint16_t theta_16 = 0;        // LSB 360/2^16 degrees
  bool has_mode3a = false;      // I048/070
  bool mode3a_v = false, mode3a_g = false, mode3a_l = false;  // not validated, garbled, not extracted
  uint16_t mode3a = 0;          // 12 bits, the 4 octal digits ABCD (A in bits 12-10)
  bool has_height = false;      // I048/110, 14 bits two's complement, LSB 25 ft
  int16_t height_25ft = 0;
  bool has_address = false;     // I048/220, 24 bits
  uint32_t address = 0;
  bool has_track = false;       // I048/161, 12 bits
  uint16_t track = 0;
};

// A CAT021 report: the items SPEC §7 reads.
struct Cat021Report {
  size_t offset = 0;
  bool has_source = false;  // I021/010
  uint8_t sac = 0, sic = 0;
  bool has_descriptor = false;  // I021/040
  uint8_t atp = 0;              // address type
  bool sim = false, tst = false;  // first extension, bits 6 and 5 (absent: false)
  bool has_address = false;     // I021/080
  uint32_t address = 0;
  bool has_time_position = false;  // I021/071, 24 bits, LSB 1/128 s
  uint32_t time_position_128 = 0;
  bool has_position_hr = false;    // I021/131, two 32-bit two's complement, LSB 180/2^30 deg
  int32_t lat_hr = 0, lon_hr = 0;
  bool has_geometric_height = false;  // I021/140, 16-bit two's complement, LSB 6.25 ft
  int16_t geometric_height = 0;
  bool has_quality = false;  // I021/090
  bool has_nacp = false;     // first extension present
  uint8_t nacp = 0;
  bool has_gva = false;      // second extension present
  uint8_t gva = 0;
};

// The exact scalings (SPEC §7).
inline double Cat048TimeOfDayS(const Cat048Report& r) { return r.time_of_day_128 / 128.0; }
inline double Cat048RangeM(const Cat048Report& r) { return r.rho_256 / 256.0 * kMetresPerNauticalMile; }
inline double Cat048AzimuthDeg(const Cat048Report& r) { return r.theta_16 * (360.0 / 65536.0); }
inline double Cat048HeightM(const Cat048Report& r) { return r.height_25ft * 25.0 * kMetresPerFoot; }
inline double Cat021TimeOfDayS(const Cat021Report& r) { return r.time_position_128 / 128.0; }
inline double Cat021LatDeg(const Cat021Report& r) { return r.lat_hr * (180.0 / 1073741824.0); }
inline double Cat021LonDeg(const Cat021Report& r) { return r.lon_hr * (180.0 / 1073741824.0); }
inline double Cat021HeightM(const Cat021Report& r) { return r.geometric_height * 6.25 * kMetresPerFoot; }

struct AsterixContents {
  std::map<int, long> records;  // category -> records decoded (048 and 021)
  std::map<int, long> blocks;   // category -> data blocks seen (every category)
  std::vector<Cat048Report> cat048;
  std::vector<Cat021Report> cat021;
  SkipCounts skipped;
};

// Decodes every data block of one UDP payload, appending to `out`. `where`
// names the datagram in messages (e.g. "capture.pcap: frame 17"). Never
// throws on bad bytes: it counts them.
void DecodeAsterix(const uint8_t* data, size_t size, const std::string& where, AsterixContents* out);

// Encoders for what `radreg export` writes. A record holds, in FRN order,
// the items whose has_ flag is set (CAT048: 010, 140, 020, 040, 070, 110,
// 220, 161 - I048/020 with its first extension only when tst is set;
// CAT021: 010, 040 (ATP, then SIM/TST), 071, 131, 080, 140, 090 (the first
// extension when has_nacp, the second when has_gva)). CHECK-fails on a
// value that does not fit its field (a bug of the caller).
std::vector<uint8_t> EncodeCat048Record(const Cat048Report& r);
std::vector<uint8_t> EncodeCat021Record(const Cat021Report& r);

// A data block of category `cat` holding `records` (each an encoded
// record); CHECK-fails past 65535 bytes.
std::vector<uint8_t> AsterixBlock(uint8_t cat, const std::vector<std::vector<uint8_t>>& records);

}  // namespace radreg

#endif  // RADREG_RECORDING_ASTERIX_H_
