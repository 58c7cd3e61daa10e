#include "recording/asterix.h"

#include <glog/logging.h>

namespace radreg {
namespace {

// The length rule of an item or of a compound item's subfield.
enum class Rule {
  kNone,          // spare FRN: no item defined
  kFixed,         // `size` octets
  kExtended,      // 1-octet parts, bit 1 (FX) set: another part follows
  kRepetitive,    // REP (1 octet) then REP elements of `size` octets
  kExplicit,      // LEN (1 octet, counting itself) then LEN - 1 octets
  kCompound,      // primary subfield (FX-extended presence bits) then the subfields present
};

struct Subfield {
  Rule rule;
  int size;
};

struct Item {
  const char* name;  // "I048/040" ...
  Rule rule;
  int size;
  std::vector<Subfield> subfields;  // kCompound only, in presence-bit order
};

const Subfield kSub1{Rule::kFixed, 1};
const Subfield kSub2{Rule::kFixed, 2};

// CAT048 edition 1.31 UAP (EUROCONTROL-SPEC-0149-4, Part 4, ed. 1.31, 2023;
// asterix-specs specs/cat048/cat-1.31.ast), FRN 1..28.
const std::vector<Item>& Cat048Uap() {
  static const std::vector<Item> uap = {
      {"I048/010", Rule::kFixed, 2, {}},       // 1 Data Source Identifier
      {"I048/140", Rule::kFixed, 3, {}},       // 2 Time-of-Day
      {"I048/020", Rule::kExtended, 1, {}},    // 3 Target Report Descriptor
      {"I048/040", Rule::kFixed, 4, {}},       // 4 Measured Position in Polar Co-ordinates
      {"I048/070", Rule::kFixed, 2, {}},       // 5 Mode-3/A Code in Octal Representation
      {"I048/090", Rule::kFixed, 2, {}},       // 6 Flight Level in Binary Representation
      {"I048/130", Rule::kCompound, 0,         // 7 Radar Plot Characteristics:
       {kSub1, kSub1, kSub1, kSub1, kSub1, kSub1, kSub1}},  //   SRL SRR SAM PRL PAM RPD APD
      {"I048/220", Rule::kFixed, 3, {}},       // 8 Aircraft Address
      {"I048/240", Rule::kFixed, 6, {}},       // 9 Aircraft Identification
      {"I048/250", Rule::kRepetitive, 8, {}},  // 10 BDS Register Data
      {"I048/161", Rule::kFixed, 2, {}},       // 11 Track Number
      {"I048/042", Rule::kFixed, 4, {}},       // 12 Calculated Position in Cartesian Co-ordinates
      {"I048/200", Rule::kFixed, 4, {}},       // 13 Calculated Track Velocity in Polar Co-ordinates
      {"I048/170", Rule::kExtended, 1, {}},    // 14 Track Status
      {"I048/210", Rule::kFixed, 4, {}},       // 15 Track Quality
      {"I048/030", Rule::kExtended, 1, {}},    // 16 Warning/Error Conditions (repetitive FX: the same rule)
      {"I048/080", Rule::kFixed, 2, {}},       // 17 Mode-3/A Code Confidence Indicator
      {"I048/100", Rule::kFixed, 4, {}},       // 18 Mode-C Code and Code Confidence Indicator
      {"I048/110", Rule::kFixed, 2, {}},       // 19 Height Measured by a 3D Radar
      {"I048/120", Rule::kCompound, 0,         // 20 Radial Doppler Speed: CAL (2), RDS (1 + 6n)
       {kSub2, {Rule::kRepetitive, 6}}},
      {"I048/230", Rule::kFixed, 2, {}},       // 21 Communications/ACAS Capability and Flight Status
      {"I048/260", Rule::kFixed, 7, {}},       // 22 ACAS Resolution Advisory Report
      {"I048/055", Rule::kFixed, 1, {}},       // 23 Mode-1 Code in Octal Representation
      {"I048/050", Rule::kFixed, 2, {}},       // 24 Mode-2 Code in Octal Representation
      {"I048/065", Rule::kFixed, 1, {}},       // 25 Mode-1 Code Confidence Indicator
      {"I048/060", Rule::kFixed, 2, {}},       // 26 Mode-2 Code Confidence Indicator
      {"I048/SP", Rule::kExplicit, 0, {}},     // 27 Special Purpose Field
      {"I048/RE", Rule::kExplicit, 0, {}},     // 28 Reserved Expansion Field
  };
  return uap;
}

// CAT021 edition 2.6 UAP (EUROCONTROL-SPEC-0149-12, ed. 2.6, 2021;
// asterix-specs specs/cat021/cat-2.6.ast), FRN 1..49 (43-47 spare).
const std::vector<Item>& Cat021Uap() {
  static const std::vector<Item> uap = {
      {"I021/010", Rule::kFixed, 2, {}},       // 1 Data Source Identification
      {"I021/040", Rule::kExtended, 1, {}},    // 2 Target Report Descriptor
      {"I021/161", Rule::kFixed, 2, {}},       // 3 Track Number
      {"I021/015", Rule::kFixed, 1, {}},       // 4 Service Identification
      {"I021/071", Rule::kFixed, 3, {}},       // 5 Time of Applicability for Position
      {"I021/130", Rule::kFixed, 6, {}},       // 6 Position in WGS-84 Co-ordinates
      {"I021/131", Rule::kFixed, 8, {}},       // 7 High-Resolution Position in WGS-84 Co-ordinates
      {"I021/072", Rule::kFixed, 3, {}},       // 8 Time of Applicability for Velocity
      {"I021/150", Rule::kFixed, 2, {}},       // 9 Air Speed
      {"I021/151", Rule::kFixed, 2, {}},       // 10 True Airspeed
      {"I021/080", Rule::kFixed, 3, {}},       // 11 Target Address
      {"I021/073", Rule::kFixed, 3, {}},       // 12 Time of Message Reception for Position
      {"I021/074", Rule::kFixed, 4, {}},       // 13 ... for Position, High Precision
      {"I021/075", Rule::kFixed, 3, {}},       // 14 Time of Message Reception for Velocity
      {"I021/076", Rule::kFixed, 4, {}},       // 15 ... for Velocity, High Precision
      {"I021/140", Rule::kFixed, 2, {}},       // 16 Geometric Height
      {"I021/090", Rule::kExtended, 1, {}},    // 17 Quality Indicators
      {"I021/210", Rule::kFixed, 1, {}},       // 18 MOPS Version
      {"I021/070", Rule::kFixed, 2, {}},       // 19 Mode 3/A Code in Octal Representation
      {"I021/230", Rule::kFixed, 2, {}},       // 20 Roll Angle
      {"I021/145", Rule::kFixed, 2, {}},       // 21 Flight Level
      {"I021/152", Rule::kFixed, 2, {}},       // 22 Magnetic Heading
      {"I021/200", Rule::kFixed, 1, {}},       // 23 Target Status
      {"I021/155", Rule::kFixed, 2, {}},       // 24 Barometric Vertical Rate
      {"I021/157", Rule::kFixed, 2, {}},       // 25 Geometric Vertical Rate
      {"I021/160", Rule::kFixed, 4, {}},       // 26 Airborne Ground Vector
      {"I021/165", Rule::kFixed, 2, {}},       // 27 Track Angle Rate
      {"I021/077", Rule::kFixed, 3, {}},       // 28 Time of ASTERIX Report Transmission
      {"I021/170", Rule::kFixed, 6, {}},       // 29 Target Identification
      {"I021/020", Rule::kFixed, 1, {}},       // 30 Emitter Category
      {"I021/220", Rule::kCompound, 0,         // 31 Met Information: WS WD TMP (2 each), TRB (1)
       {kSub2, kSub2, kSub2, kSub1}},
      {"I021/146", Rule::kFixed, 2, {}},       // 32 Selected Altitude
      {"I021/148", Rule::kFixed, 2, {}},       // 33 Final State Selected Altitude
      {"I021/110", Rule::kCompound, 0,         // 34 Trajectory Intent: TIS (extended), TID (1 + 15n)
       {{Rule::kExtended, 1}, {Rule::kRepetitive, 15}}},
      {"I021/016", Rule::kFixed, 1, {}},       // 35 Service Management
      {"I021/008", Rule::kFixed, 1, {}},       // 36 Aircraft Operational Status
      {"I021/271", Rule::kExtended, 1, {}},    // 37 Surface Capabilities and Characteristics
      {"I021/132", Rule::kFixed, 1, {}},       // 38 Message Amplitude
      {"I021/250", Rule::kRepetitive, 8, {}},  // 39 Mode S MB Data
      {"I021/260", Rule::kFixed, 7, {}},       // 40 ACAS Resolution Advisory Report
      {"I021/400", Rule::kFixed, 1, {}},       // 41 Receiver ID
      {"I021/295", Rule::kCompound, 0,         // 42 Data Ages: 23 subfields of 1 octet
       std::vector<Subfield>(23, kSub1)},
      {"spare", Rule::kNone, 0, {}},           // 43
      {"spare", Rule::kNone, 0, {}},           // 44
      {"spare", Rule::kNone, 0, {}},           // 45
      {"spare", Rule::kNone, 0, {}},           // 46
      {"spare", Rule::kNone, 0, {}},           // 47
      {"I021/RE", Rule::kExplicit, 0, {}},     // 48 Reserved Expansion Field
      {"I021/SP", Rule::kExplicit, 0, {}},     // 49 Special Purpose Field
  };
  return uap;
}

// Length of an element with a simple rule starting at p (avail octets
// left in the block), or 0 when it runs off the block.
size_t SimpleLength(Rule rule, int size, const uint8_t* p, size_t avail) {
  switch (rule) {
    case Rule::kFixed:
      return static_cast<size_t>(size) <= avail ? static_cast<size_t>(size) : 0;
    case Rule::kExtended: {
      for (size_t n = 0; n < avail; ++n) {
        if ((p[n] & 1) == 0) return n + 1;
      }
      return 0;
    }
    case Rule::kRepetitive: {
      if (avail < 1) return 0;
      const size_t n = 1 + static_cast<size_t>(p[0]) * static_cast<size_t>(size);
      return n <= avail ? n : 0;
    }
    case Rule::kExplicit: {
      if (avail < 1 || p[0] < 1) return 0;  // LEN counts itself: 0 is malformed
      return p[0] <= avail ? p[0] : 0;
    }
    default:
      return 0;
  }
}

size_t ItemLength(const Item& item, const uint8_t* p, size_t avail) {
  if (item.rule != Rule::kCompound) return SimpleLength(item.rule, item.size, p, avail);
  // Primary subfield: presence bits 8..2 of each octet, FX in bit 1.
  size_t primary = 0;
  while (true) {
    if (primary >= avail) return 0;
    if ((p[primary++] & 1) == 0) break;
  }
  size_t pos = primary;
  for (size_t octet = 0; octet < primary; ++octet) {
    for (int bit = 7; bit >= 1; --bit) {
      if ((p[octet] >> bit & 1) == 0) continue;
      const size_t index = octet * 7 + static_cast<size_t>(7 - bit);
      if (index >= item.subfields.size()) return 0;  // undefined subfield: cannot be skipped
      const size_t n = SimpleLength(item.subfields[index].rule, item.subfields[index].size, p + pos, avail - pos);
      if (n == 0) return 0;
      pos += n;
    }
  }
  return pos;
}

uint32_t Be(const uint8_t* p, int n) {
  uint32_t v = 0;
  for (int i = 0; i < n; ++i) v = v << 8 | p[i];
  return v;
}

// The items SPEC §7 reads, by FRN (CAT048 1.31: 1 I010, 2 I140, 3 I020,
// 4 I040, 5 I070, 8 I220, 11 I161, 19 I110).
void Take048(size_t frn, const uint8_t* p, size_t n, Cat048Report* r) {
  if (frn == 1) {
    r->has_source = true;
    r->sac = p[0];
    r->sic = p[1];
  } else if (frn == 2) {
    r->has_time = true;
    r->time_of_day_128 = Be(p, 3);
  } else if (frn == 3) {
    r->has_descriptor = true;
    r->typ = static_cast<uint8_t>(p[0] >> 5);
    r->sim = (p[0] >> 4 & 1) != 0;
    r->tst = n >= 2 && (p[1] >> 7 & 1) != 0;
  } else if (frn == 4) {
    r->has_polar = true;
    r->rho_256 = static_cast<uint16_t>(Be(p, 2));
    r->theta_16 = static_cast<uint16_t>(Be(p + 2, 2));
  } else if (frn == 5) {
    r->has_mode3a = true;
    r->mode3a_v = (p[0] >> 7 & 1) != 0;
    r->mode3a_g = (p[0] >> 6 & 1) != 0;
    r->mode3a_l = (p[0] >> 5 & 1) != 0;
    r->mode3a = static_cast<uint16_t>(Be(p, 2) & 0x0FFF);
  } else if (frn == 19) {
    r->has_height = true;
    const uint16_t raw = static_cast<uint16_t>(Be(p, 2) & 0x3FFF);
    r->height_25ft = static_cast<int16_t>(raw & 0x2000 ? static_cast<int>(raw) - 0x4000 : static_cast<int>(raw));
  } else if (frn == 8) {
    r->has_address = true;
    r->address = Be(p, 3);
  } else if (frn == 11) {
    r->has_track = true;
    r->track = static_cast<uint16_t>(Be(p, 2) & 0x0FFF);
  }
}

// By FRN (CAT021 2.6: 1 I010, 2 I040, 5 I071, 7 I131, 11 I080, 16 I140, 17 I090).
void Take021(size_t frn, const uint8_t* p, size_t n, Cat021Report* r) {
  if (frn == 1) {
    r->has_source = true;
    r->sac = p[0];
    r->sic = p[1];
  } else if (frn == 2) {
    r->has_descriptor = true;
    r->atp = static_cast<uint8_t>(p[0] >> 5);
    r->sim = n >= 2 && (p[1] >> 5 & 1) != 0;
    r->tst = n >= 2 && (p[1] >> 4 & 1) != 0;
  } else if (frn == 11) {
    r->has_address = true;
    r->address = Be(p, 3);
  } else if (frn == 5) {
    r->has_time_position = true;
    r->time_position_128 = Be(p, 3);
  } else if (frn == 7) {
    r->has_position_hr = true;
    r->lat_hr = static_cast<int32_t>(Be(p, 4));
    r->lon_hr = static_cast<int32_t>(Be(p + 4, 4));
  } else if (frn == 16) {
    r->has_geometric_height = true;
    r->geometric_height = static_cast<int16_t>(Be(p, 2));
  } else if (frn == 17) {
    r->has_quality = true;
    if (n >= 2) {
      r->has_nacp = true;
      r->nacp = static_cast<uint8_t>(p[1] >> 1 & 0x0F);
    }
    if (n >= 3) {
      r->has_gva = true;
      r->gva = static_cast<uint8_t>(p[2] >> 1 & 0x03);
    }
  }
}

std::string At(const std::string& where, size_t offset) {
  return where + ": byte " + std::to_string(offset);
}

// Decodes the records of one block (records from `begin` to `end` of `data`).
template <typename Report>
void DecodeRecords(int cat, const std::vector<Item>& uap, const uint8_t* data, size_t begin, size_t end,
                   const std::string& where, AsterixContents* out, std::vector<Report>* reports,
                   void (*take)(size_t, const uint8_t*, size_t, Report*)) {
  const char* category = cat == 48 ? "CAT048" : "CAT021";
  size_t pos = begin;
  while (pos < end) {
    const size_t record = pos;
    // FSPEC.
    size_t fspec = 0;
    while (true) {
      if (pos + fspec >= end) {
        out->skipped.Add("record_fspec_past_block", At(where, record) + ": " + category +
                                                        " FSPEC: its FX runs off the block (rest of the block skipped)");
        return;
      }
      if ((data[pos + fspec++] & 1) == 0) break;
    }
    Report report;
    report.offset = record;
    size_t item_pos = pos + fspec;
    bool any = false;
    for (size_t octet = 0; octet < fspec; ++octet) {
      for (int bit = 7; bit >= 1; --bit) {
        if ((data[pos + octet] >> bit & 1) == 0) continue;
        any = true;
        const size_t frn = octet * 7 + static_cast<size_t>(8 - bit);  // 1-based
        if (frn > uap.size() || uap[frn - 1].rule == Rule::kNone) {
          out->skipped.Add("record_undefined_item",
                           At(where, pos + octet) + ": " + category + " FSPEC: FRN " + std::to_string(frn) +
                               " is not an item of the UAP (rest of the block skipped)");
          return;
        }
        const Item& item = uap[frn - 1];
        const size_t n = ItemLength(item, data + item_pos, end - item_pos);
        if (n == 0) {
          out->skipped.Add("record_item_past_block", At(where, item_pos) + ": " + item.name +
                                                         ": runs off the block or is malformed (rest of the block skipped)");
          return;
        }
        take(frn, data + item_pos, n, &report);
        item_pos += n;
      }
    }
    pos = item_pos;
    if (!any) {
      out->skipped.Add("record_empty", At(where, record) + ": " + category + " FSPEC without items");
      continue;
    }
    ++out->records[cat];
    reports->push_back(report);
  }
}

class Writer {
 public:
  void Item(int frn, std::initializer_list<uint8_t> bytes) {
    CHECK_GT(frn, last_frn_) << "items in FRN order";
    last_frn_ = frn;
    const size_t octet = static_cast<size_t>(frn - 1) / 7;
    if (fspec_.size() <= octet) fspec_.resize(octet + 1, 0);
    fspec_[octet] |= static_cast<uint8_t>(1u << (7 - (frn - 1) % 7));
    items_.insert(items_.end(), bytes);
  }
  std::vector<uint8_t> Record() const {
    std::vector<uint8_t> out = fspec_;
    CHECK(!out.empty()) << "a record without items";
    for (size_t i = 0; i + 1 < out.size(); ++i) out[i] |= 1;  // FX
    out.insert(out.end(), items_.begin(), items_.end());
    return out;
  }

 private:
  int last_frn_ = 0;
  std::vector<uint8_t> fspec_;
  std::vector<uint8_t> items_;
};

uint8_t B(uint32_t v, int shift) { return static_cast<uint8_t>(v >> shift); }

}  // namespace

void DecodeAsterix(const uint8_t* data, size_t size, const std::string& where, AsterixContents* out) {
  size_t pos = 0;
  while (pos < size) {
    if (size - pos < 3) {
      out->skipped.Add("block_length_invalid", At(where, pos) + ": data block header: " + std::to_string(size - pos) +
                                                   " octets left, 3 needed (rest of the datagram skipped)");
      return;
    }
    const int cat = data[pos];
    const size_t len = static_cast<size_t>(data[pos + 1]) << 8 | data[pos + 2];
    if (len < 3) {
      out->skipped.Add("block_length_invalid", At(where, pos + 1) + ": CAT" + std::to_string(cat) + " LEN: " +
                                                   std::to_string(len) + " < 3 (rest of the datagram skipped)");
      return;
    }
    if (len > size - pos) {
      out->skipped.Add("block_past_datagram", At(where, pos + 1) + ": CAT" + std::to_string(cat) + " LEN: " +
                                                  std::to_string(len) + " runs past the datagram (" +
                                                  std::to_string(size - pos) +
                                                  " octets left; rest of the datagram skipped)");
      return;
    }
    ++out->blocks[cat];
    if (cat == 48) {
      DecodeRecords<Cat048Report>(48, Cat048Uap(), data, pos + 3, pos + len, where, out, &out->cat048, Take048);
    } else if (cat == 21) {
      DecodeRecords<Cat021Report>(21, Cat021Uap(), data, pos + 3, pos + len, where, out, &out->cat021, Take021);
    } else {
      out->skipped.Add("category_not_read", At(where, pos) + ": CAT" + std::to_string(cat) +
                                                " block (only CAT048 and CAT021 are read)");
    }
    pos += len;
  }
}

std::vector<uint8_t> EncodeCat048Record(const Cat048Report& r) {
  Writer w;
  if (r.has_source) w.Item(1, {r.sac, r.sic});
  if (r.has_time) {
    CHECK_LT(r.time_of_day_128, 1u << 24);
    w.Item(2, {B(r.time_of_day_128, 16), B(r.time_of_day_128, 8), B(r.time_of_day_128, 0)});
  }
  if (r.has_descriptor) {
    CHECK_LT(r.typ, 8);
    const uint8_t first = static_cast<uint8_t>(r.typ << 5 | (r.sim ? 0x10 : 0) | (r.tst ? 1 : 0));
    if (r.tst) {
      w.Item(3, {first, 0x80});
    } else {
      w.Item(3, {first});
    }
  }
  if (r.has_polar) w.Item(4, {B(r.rho_256, 8), B(r.rho_256, 0), B(r.theta_16, 8), B(r.theta_16, 0)});
  if (r.has_mode3a) {
    CHECK_LT(r.mode3a, 1u << 12);
    const uint16_t v = static_cast<uint16_t>((r.mode3a_v ? 0x8000 : 0) | (r.mode3a_g ? 0x4000 : 0) |
                                             (r.mode3a_l ? 0x2000 : 0) | r.mode3a);
    w.Item(5, {B(v, 8), B(v, 0)});
  }
  if (r.has_address) {
    CHECK_LT(r.address, 1u << 24);
    w.Item(8, {B(r.address, 16), B(r.address, 8), B(r.address, 0)});
  }
  if (r.has_track) {
    CHECK_LT(r.track, 1u << 12);
    w.Item(11, {B(r.track, 8), B(r.track, 0)});
  }
  if (r.has_height) {
    CHECK(r.height_25ft >= -8192 && r.height_25ft <= 8191) << r.height_25ft;
    const uint16_t v = static_cast<uint16_t>(r.height_25ft) & 0x3FFF;
    w.Item(19, {B(v, 8), B(v, 0)});
  }
  return w.Record();
}

std::vector<uint8_t> EncodeCat021Record(const Cat021Report& r) {
  Writer w;
  if (r.has_source) w.Item(1, {r.sac, r.sic});
  if (r.has_descriptor) {
    CHECK_LT(r.atp, 8);
    const uint8_t first = static_cast<uint8_t>(r.atp << 5);
    if (r.sim || r.tst) {
      w.Item(2, {static_cast<uint8_t>(first | 1), static_cast<uint8_t>((r.sim ? 0x20 : 0) | (r.tst ? 0x10 : 0))});
    } else {
      w.Item(2, {first});
    }
  }
  if (r.has_time_position) {
    CHECK_LT(r.time_position_128, 1u << 24);
    w.Item(5, {B(r.time_position_128, 16), B(r.time_position_128, 8), B(r.time_position_128, 0)});
  }
  if (r.has_position_hr) {
    const uint32_t lat = static_cast<uint32_t>(r.lat_hr), lon = static_cast<uint32_t>(r.lon_hr);
    w.Item(7, {B(lat, 24), B(lat, 16), B(lat, 8), B(lat, 0), B(lon, 24), B(lon, 16), B(lon, 8), B(lon, 0)});
  }
  if (r.has_address) {
    CHECK_LT(r.address, 1u << 24);
    w.Item(11, {B(r.address, 16), B(r.address, 8), B(r.address, 0)});
  }
  if (r.has_geometric_height) {
    const uint16_t v = static_cast<uint16_t>(r.geometric_height);
    w.Item(16, {B(v, 8), B(v, 0)});
  }
  if (r.has_quality) {
    CHECK_LT(r.nacp, 16);
    CHECK_LT(r.gva, 4);
    CHECK(r.has_nacp || !r.has_gva) << "I021/090's GVA is in its second extension";
    if (r.has_gva) {
      w.Item(17, {0x01, static_cast<uint8_t>(r.nacp << 1 | 1), static_cast<uint8_t>(r.gva << 1)});
    } else if (r.has_nacp) {
      w.Item(17, {0x01, static_cast<uint8_t>(r.nacp << 1)});
    } else {
      w.Item(17, {0x00});
    }
  }
  return w.Record();
}

std::vector<uint8_t> AsterixBlock(uint8_t cat, const std::vector<std::vector<uint8_t>>& records) {
  std::vector<uint8_t> out = {cat, 0, 0};
  for (const auto& r : records) out.insert(out.end(), r.begin(), r.end());
  CHECK_LE(out.size(), 65535u) << "an ASTERIX data block holds at most 65535 octets";
  out[1] = static_cast<uint8_t>(out.size() >> 8);
  out[2] = static_cast<uint8_t>(out.size());
  return out;
}

}  // namespace radreg
