#include "recording/pcap.h"

#include <array>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "io/atomic_file.h"
#include "util/input_error.h"
#include "io/regular_file.h"

namespace radreg {
namespace {

constexpr uint32_t kPcapMagicUs = 0xA1B2C3D4u;
constexpr uint32_t kPcapMagicNs = 0xA1B23C4Du;
constexpr uint32_t kPcapngShb = 0x0A0D0D0Au;
constexpr uint32_t kPcapngByteOrderMagic = 0x1A2B3C4Du;
constexpr size_t kMaxPacketBytes = 256 * 1024;        // libpcap's MAXIMUM_SNAPLEN
constexpr size_t kMaxBlockBytes = 256 * 1024 * 1024;  // a pcapng block, any type

constexpr uint16_t kLinkEthernet = 1;
constexpr uint16_t kLinkRaw = 101;
constexpr uint16_t kLinkLinuxSll = 113;
constexpr uint16_t kLinkIpv4 = 228;

uint16_t Be16(const uint8_t* p) { return static_cast<uint16_t>(p[0] << 8 | p[1]); }
uint32_t Be32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) << 24 | static_cast<uint32_t>(p[1]) << 16 |
         static_cast<uint32_t>(p[2]) << 8 | p[3];
}

// A byte reader of one file's bytes with the current section's byte order.
class Bytes {
 public:
  Bytes(const std::string& source, const uint8_t* data, size_t size)
      : source_(source), data_(data), size_(size) {}
  size_t size() const { return size_; }
  const uint8_t* at(size_t offset) const { return data_ + offset; }
  void set_swapped(bool swapped) { swapped_ = swapped; }
  bool swapped() const { return swapped_; }
  uint16_t U16(size_t offset) const {
    const uint8_t* p = data_ + offset;
    return swapped_ ? static_cast<uint16_t>(p[0] << 8 | p[1]) : static_cast<uint16_t>(p[1] << 8 | p[0]);
  }
  uint32_t U32(size_t offset) const {
    const uint8_t* p = data_ + offset;
    return swapped_ ? Be32(p)
                    : static_cast<uint32_t>(p[3]) << 24 | static_cast<uint32_t>(p[2]) << 16 |
                          static_cast<uint32_t>(p[1]) << 8 | p[0];
  }
  std::string Where(size_t offset, long frame) const {
    std::string s = source_ + ": byte " + std::to_string(offset);
    if (frame > 0) s += " (frame " + std::to_string(frame) + ")";
    return s;
  }
  [[noreturn]] void Fail(size_t offset, long frame, const std::string& field, const std::string& what) const {
    throw InputError(Where(offset, frame) + ": " + field + ": " + what);
  }

 private:
  std::string source_;
  const uint8_t* data_;
  size_t size_;
  bool swapped_ = false;  // the file's byte order is big-endian (we read as little-endian)
};

// Takes one captured frame of `link_type` (`captured` bytes at `frame_data`)
// and appends its UDP datagram, or counts why there is none.
void TakeFrame(const Bytes& bytes, size_t frame_offset, long frame, uint16_t link_type,
               const uint8_t* p, size_t captured, int64_t time_ns, CaptureContents* out) {
  const std::string where = bytes.Where(frame_offset, frame);
  size_t pos = 0;
  uint16_t ethertype = 0;
  switch (link_type) {
    case kLinkEthernet: {
      if (captured < 14) {
        out->skipped.Add("frame_truncated", where + ": Ethernet header: " + std::to_string(captured) +
                                                " bytes captured, 14 needed");
        return;
      }
      ethertype = Be16(p + 12);
      pos = 14;
      for (int tags = 0; (ethertype == 0x8100 || ethertype == 0x88A8 || ethertype == 0x9100) && tags < 2; ++tags) {
        if (captured < pos + 4) {
          out->skipped.Add("frame_truncated", where + ": 802.1Q tag: the frame ends inside it");
          return;
        }
        ethertype = Be16(p + pos + 2);
        pos += 4;
      }
      break;
    }
    case kLinkLinuxSll:
      if (captured < 16) {
        out->skipped.Add("frame_truncated", where + ": Linux cooked header: " + std::to_string(captured) +
                                                " bytes captured, 16 needed");
        return;
      }
      ethertype = Be16(p + 14);
      pos = 16;
      break;
    case kLinkRaw:
    case kLinkIpv4:
      ethertype = captured > 0 && (p[0] >> 4) == 4 ? 0x0800 : 0;
      break;
    default:
      out->skipped.Add("link_type_unsupported", where + ": link type " + std::to_string(link_type) +
                                                    " (read: Ethernet 1, Linux cooked 113, raw IPv4 101/228)");
      return;
  }
  if (ethertype != 0x0800) {
    out->skipped.Add("frame_not_ipv4", where + ": EtherType 0x" + [&] {
      std::ostringstream s;
      s << std::hex << ethertype;
      return s.str();
    }() + " is not IPv4");
    return;
  }
  const size_t ip = pos;
  if (captured < ip + 20) {
    out->skipped.Add("frame_truncated", where + ": IPv4 header: the frame ends inside it");
    return;
  }
  const unsigned version = p[ip] >> 4, ihl = (p[ip] & 0x0F) * 4u;
  const size_t total = Be16(p + ip + 2);
  if (version != 4 || ihl < 20 || total < ihl) {
    out->skipped.Add("frame_not_ipv4", where + ": IPv4 header: version " + std::to_string(version) +
                                           ", header length " + std::to_string(ihl) + ", total length " +
                                           std::to_string(total) + " is not a valid IPv4 header");
    return;
  }
  if (captured < ip + total) {
    out->skipped.Add("frame_truncated", where + ": IPv4 total length " + std::to_string(total) + " but " +
                                            std::to_string(captured - ip) + " bytes captured");
    return;
  }
  const uint16_t flags_offset = Be16(p + ip + 6);
  if ((flags_offset & 0x2000) != 0 || (flags_offset & 0x1FFF) != 0) {
    out->skipped.Add("ipv4_fragment", where + ": IPv4 fragment (fragments are not reassembled)");
    return;
  }
  if (p[ip + 9] != 17) {
    out->skipped.Add("frame_not_udp", where + ": IPv4 protocol " + std::to_string(p[ip + 9]) + " is not UDP");
    return;
  }
  const size_t udp = ip + ihl;
  if (total < ihl + 8) {
    out->skipped.Add("frame_truncated", where + ": UDP header: the IPv4 datagram ends inside it");
    return;
  }
  const size_t udp_length = Be16(p + udp + 4);
  if (udp_length < 8 || udp_length > total - ihl) {
    out->skipped.Add("frame_truncated", where + ": UDP length " + std::to_string(udp_length) + " but the IPv4 datagram holds " +
                                            std::to_string(total - ihl) + " bytes");
    return;
  }
  UdpDatagram d;
  d.frame = frame;
  d.time_ns = time_ns;
  d.src_ip = Be32(p + ip + 12);
  d.dst_ip = Be32(p + ip + 16);
  d.src_port = Be16(p + udp);
  d.dst_port = Be16(p + udp + 2);
  d.payload.assign(p + udp + 8, p + udp + udp_length);
  out->datagrams.push_back(std::move(d));
}

void ReadPcap(Bytes& bytes, CaptureContents* out) {
  if (bytes.size() < 24) {
    bytes.Fail(0, 0, "pcap header", "the file ends inside the 24-byte header");
  }
  bytes.set_swapped(false);
  uint32_t magic = bytes.U32(0);
  if (magic != kPcapMagicUs && magic != kPcapMagicNs) {
    bytes.set_swapped(true);
    magic = bytes.U32(0);
  }
  const bool nanoseconds = magic == kPcapMagicNs;
  const uint32_t snaplen = bytes.U32(16);
  const uint16_t link_type = static_cast<uint16_t>(bytes.U32(20) & 0xFFFF);
  const size_t bound = std::max<size_t>(kMaxPacketBytes, std::min<size_t>(snaplen, kMaxBlockBytes));
  size_t offset = 24;
  long frame = 0;
  while (offset < bytes.size()) {
    ++frame;
    if (bytes.size() - offset < 16) {
      out->skipped.Add("capture_truncated", bytes.Where(offset, frame) +
                                                ": record header: the file ends inside it (frame dropped)");
      return;
    }
    const uint32_t seconds = bytes.U32(offset), fraction = bytes.U32(offset + 4);
    const uint32_t incl_len = bytes.U32(offset + 8);
    if (incl_len > bound) {
      bytes.Fail(offset + 8, frame, "incl_len",
                 std::to_string(incl_len) + " bytes exceeds the bound of " + std::to_string(bound));
    }
    if ((nanoseconds && fraction >= 1000000000u) || (!nanoseconds && fraction >= 1000000u)) {
      bytes.Fail(offset + 4, frame, nanoseconds ? "ts_nsec" : "ts_usec",
                 std::to_string(fraction) + " is not below one second");
    }
    if (bytes.size() - offset - 16 < incl_len) {
      out->skipped.Add("capture_truncated", bytes.Where(offset, frame) + ": packet data: " +
                                                std::to_string(incl_len) + " bytes announced, " +
                                                std::to_string(bytes.size() - offset - 16) +
                                                " left in the file (frame dropped)");
      return;
    }
    const int64_t time_ns =
        static_cast<int64_t>(seconds) * 1000000000 + (nanoseconds ? fraction : int64_t{fraction} * 1000);
    ++out->frames;
    TakeFrame(bytes, offset, frame, link_type, bytes.at(offset + 16), incl_len, time_ns, out);
    offset += 16 + incl_len;
  }
}

struct Interface {
  uint16_t link_type = 0;
  uint32_t snaplen = 0;
  bool decimal = true;  // if_tsresol: 10^-exponent (true) or 2^-exponent
  int exponent = 6;     // default: microseconds
  int64_t offset_s = 0;  // if_tsoffset
};

int64_t TicksToNs(uint64_t ticks, const Interface& i) {
  __int128 t = ticks;
  if (i.decimal) {
    if (i.exponent <= 9) {
      for (int k = i.exponent; k < 9; ++k) t *= 10;
    } else {
      for (int k = 9; k < i.exponent; ++k) t /= 10;
    }
  } else {
    t = (t * 1000000000) >> i.exponent;
  }
  return static_cast<int64_t>(t) + i.offset_s * 1000000000;
}

// Options of an IDB (from `begin` to `end`): if_tsresol (9) and if_tsoffset (14).
void ReadInterfaceOptions(const Bytes& bytes, size_t begin, size_t end, Interface* iface) {
  size_t pos = begin;
  while (pos + 4 <= end) {
    const uint16_t code = bytes.U16(pos), length = bytes.U16(pos + 2);
    if (code == 0) break;  // opt_endofopt
    const size_t padded = (static_cast<size_t>(length) + 3) & ~size_t{3};
    if (end - pos - 4 < padded) bytes.Fail(pos + 2, 0, "IDB option length", std::to_string(length) + " runs past the block");
    if (code == 9) {
      if (length != 1) bytes.Fail(pos + 2, 0, "if_tsresol", "length " + std::to_string(length) + ", 1 expected");
      const uint8_t v = *bytes.at(pos + 4);
      iface->decimal = (v & 0x80) == 0;
      iface->exponent = v & 0x7F;
      if ((iface->decimal && iface->exponent > 18) || (!iface->decimal && iface->exponent > 63)) {
        bytes.Fail(pos + 4, 0, "if_tsresol", "resolution " + std::string(iface->decimal ? "10" : "2") + "^-" +
                                                 std::to_string(iface->exponent) + " is not supported");
      }
    } else if (code == 14) {
      if (length != 8) bytes.Fail(pos + 2, 0, "if_tsoffset", "length " + std::to_string(length) + ", 8 expected");
      // A 64-bit integer in the section's byte order.
      const uint64_t first = bytes.U32(pos + 4), second = bytes.U32(pos + 8);
      iface->offset_s = static_cast<int64_t>(bytes.swapped() ? first << 32 | second : second << 32 | first);
    }
    pos += 4 + padded;
  }
}

void ReadPcapng(Bytes& bytes, CaptureContents* out) {
  std::vector<Interface> interfaces;
  size_t offset = 0;
  long frame = 0;
  bool section = false;
  while (offset < bytes.size()) {
    if (bytes.size() - offset < 12) {
      out->skipped.Add("capture_truncated", bytes.Where(offset, 0) + ": block header: the file ends inside it");
      return;
    }
    const uint32_t raw_type = Be32(bytes.at(offset));
    if (raw_type == kPcapngShb) {
      // The byte-order magic decides the section's byte order.
      const uint32_t bom = Be32(bytes.at(offset + 8));
      if (bom == kPcapngByteOrderMagic) {
        bytes.set_swapped(true);
      } else if (bom == 0x4D3C2B1Au) {
        bytes.set_swapped(false);
      } else {
        bytes.Fail(offset + 8, 0, "SHB byte-order magic", "not 0x1A2B3C4D in either byte order");
      }
      interfaces.clear();
      section = true;
    } else if (!section) {
      bytes.Fail(offset, 0, "block type", "the file does not begin with a Section Header Block");
    }
    const uint32_t type = bytes.U32(offset);
    const uint32_t length = bytes.U32(offset + 4);
    if (length < 12 || length % 4 != 0 || length > kMaxBlockBytes) {
      bytes.Fail(offset + 4, 0, "block total length",
                 std::to_string(length) + " (a multiple of 4, at least 12 and at most 256 MiB expected)");
    }
    if (bytes.size() - offset < length) {
      out->skipped.Add("capture_truncated", bytes.Where(offset, 0) + ": block of " + std::to_string(length) +
                                                " bytes: the file ends after " +
                                                std::to_string(bytes.size() - offset));
      return;
    }
    if (bytes.U32(offset + length - 4) != length) {
      bytes.Fail(offset + length - 4, 0, "block trailing total length",
                 std::to_string(bytes.U32(offset + length - 4)) + " differs from the leading " + std::to_string(length));
    }
    const size_t body = offset + 8, end = offset + length - 4;
    switch (type) {
      case kPcapngShb:
        if (end - body < 16) bytes.Fail(offset, 0, "SHB", "block too short (" + std::to_string(length) + " bytes)");
        if (bytes.U16(body + 4) != 1) {
          bytes.Fail(body + 4, 0, "SHB major version", std::to_string(bytes.U16(body + 4)) + ", 1 expected");
        }
        break;
      case 1: {  // Interface Description Block
        if (end - body < 8) bytes.Fail(offset, 0, "IDB", "block too short (" + std::to_string(length) + " bytes)");
        Interface iface;
        iface.link_type = bytes.U16(body);
        iface.snaplen = bytes.U32(body + 4);
        ReadInterfaceOptions(bytes, body + 8, end, &iface);
        interfaces.push_back(iface);
        break;
      }
      case 6:    // Enhanced Packet Block
      case 2: {  // Packet Block (obsolete)
        ++frame;
        if (end - body < 20) bytes.Fail(offset, frame, type == 6 ? "EPB" : "PB", "block too short");
        const uint32_t id = type == 6 ? bytes.U32(body) : bytes.U16(body);
        if (id >= interfaces.size()) {
          bytes.Fail(body, frame, "interface id",
                     std::to_string(id) + " but " + std::to_string(interfaces.size()) + " interfaces described");
        }
        const uint64_t ticks = static_cast<uint64_t>(bytes.U32(body + 4)) << 32 | bytes.U32(body + 8);
        const uint32_t caplen = bytes.U32(body + 12);
        if (caplen > end - body - 20) {
          bytes.Fail(body + 12, frame, "captured packet length",
                     std::to_string(caplen) + " runs past the block (" + std::to_string(end - body - 20) + " bytes)");
        }
        ++out->frames;
        TakeFrame(bytes, offset, frame, interfaces[id].link_type, bytes.at(body + 20), caplen,
                  TicksToNs(ticks, interfaces[id]), out);
        break;
      }
      case 3: {  // Simple Packet Block: interface 0, no timestamp
        ++frame;
        if (interfaces.empty()) bytes.Fail(offset, frame, "SPB", "no interface described before it");
        if (end - body < 4) bytes.Fail(offset, frame, "SPB", "block too short");
        const uint32_t original = bytes.U32(body);
        size_t caplen = std::min<size_t>(original, end - body - 4);
        if (interfaces[0].snaplen > 0) caplen = std::min<size_t>(caplen, interfaces[0].snaplen);
        ++out->frames;
        TakeFrame(bytes, offset, frame, interfaces[0].link_type, bytes.at(body + 4), caplen, 0, out);
        break;
      }
      default:
        out->skipped.Add("pcapng_block_ignored", bytes.Where(offset, 0) + ": block type 0x" + [&] {
          std::ostringstream s;
          s << std::hex << type;
          return s.str();
        }() + " (not a packet block)");
    }
    offset += length;
  }
}

void Put16(std::vector<uint8_t>& v, uint16_t x) {
  v.push_back(static_cast<uint8_t>(x >> 8));
  v.push_back(static_cast<uint8_t>(x));
}
void Put32(std::vector<uint8_t>& v, uint32_t x) {
  Put16(v, static_cast<uint16_t>(x >> 16));
  Put16(v, static_cast<uint16_t>(x));
}
void PutLe32(std::vector<uint8_t>& v, uint32_t x) {
  for (int i = 0; i < 4; ++i) v.push_back(static_cast<uint8_t>(x >> (8 * i)));
}
void PutLe16(std::vector<uint8_t>& v, uint16_t x) {
  v.push_back(static_cast<uint8_t>(x));
  v.push_back(static_cast<uint8_t>(x >> 8));
}

// The ones'-complement sum of RFC 1071 over `n` bytes, added to `sum`.
uint32_t OnesSum(const uint8_t* p, size_t n, uint32_t sum) {
  for (size_t i = 0; i + 1 < n; i += 2) sum += static_cast<uint32_t>(p[i] << 8 | p[i + 1]);
  if (n % 2) sum += static_cast<uint32_t>(p[n - 1] << 8);
  return sum;
}
uint16_t Fold(uint32_t sum) {
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  return static_cast<uint16_t>(~sum);
}

void PutMac(std::vector<uint8_t>& v, uint32_t ip) {
  if ((ip >> 28) == 0xE) {  // IPv4 multicast -> 01:00:5e + low 23 bits
    v.insert(v.end(), {0x01, 0x00, 0x5E});
    v.push_back(static_cast<uint8_t>((ip >> 16) & 0x7F));
    v.push_back(static_cast<uint8_t>(ip >> 8));
    v.push_back(static_cast<uint8_t>(ip));
  } else {
    v.insert(v.end(), {0x02, 0x00});
    Put32(v, ip);
  }
}

}  // namespace

CaptureContents ReadCaptureBytes(const std::string& source, const uint8_t* data, size_t size) {
  CaptureContents out;
  out.source = source;
  Bytes bytes(source, data, size);
  if (size < 4) bytes.Fail(0, 0, "magic", "the file holds " + std::to_string(size) + " bytes, not a capture");
  const uint32_t be = Be32(data);
  if (be == kPcapngShb) {
    ReadPcapng(bytes, &out);
  } else if (be == kPcapMagicUs || be == kPcapMagicNs || be == 0xD4C3B2A1u || be == 0x4D3CB2A1u) {
    ReadPcap(bytes, &out);
  } else {
    std::ostringstream s;
    s << "0x" << std::hex << be << " is neither pcap (0xa1b2c3d4, 0xa1b23c4d, either byte order) nor pcapng";
    bytes.Fail(0, 0, "magic", s.str());
  }
  return out;
}

CaptureContents ReadCapture(const std::string& path) {
  RequireRegularFile(path, "a capture file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(InputErrorMessage(path, 0, "", "cannot open"));
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0) throw InputError(InputErrorMessage(path, 0, "", "cannot tell its size"));
  std::vector<uint8_t> data(static_cast<size_t>(size));
  in.read(reinterpret_cast<char*>(data.data()), size);
  if (in.gcount() != size) throw InputError(InputErrorMessage(path, 0, "", "read error"));
  return ReadCaptureBytes(path, data.data(), data.size());
}

std::vector<uint8_t> PcapBytes(const std::vector<UdpDatagram>& datagrams) {
  std::vector<uint8_t> out;
  PutLe32(out, kPcapMagicUs);
  PutLe16(out, 2);
  PutLe16(out, 4);
  PutLe32(out, 0);       // thiszone
  PutLe32(out, 0);       // sigfigs
  PutLe32(out, 65535);   // snaplen
  PutLe32(out, kLinkEthernet);
  uint16_t ip_id = 0;
  for (const UdpDatagram& d : datagrams) {
    if (d.payload.size() > 65507) {
      throw InputError("pcap writer: a UDP payload of " + std::to_string(d.payload.size()) +
                       " bytes exceeds 65507");
    }
    std::vector<uint8_t> f;
    PutMac(f, d.dst_ip);
    PutMac(f, d.src_ip);
    Put16(f, 0x0800);
    const size_t ip = f.size();
    const uint16_t total = static_cast<uint16_t>(20 + 8 + d.payload.size());
    f.insert(f.end(), {0x45, 0x00});
    Put16(f, total);
    Put16(f, ip_id++);
    Put16(f, 0x4000);  // DF
    f.insert(f.end(), {64, 17, 0, 0});
    Put32(f, d.src_ip);
    Put32(f, d.dst_ip);
    const uint16_t ip_sum = Fold(OnesSum(f.data() + ip, 20, 0));
    f[ip + 10] = static_cast<uint8_t>(ip_sum >> 8);
    f[ip + 11] = static_cast<uint8_t>(ip_sum);
    const size_t udp = f.size();
    const uint16_t udp_length = static_cast<uint16_t>(8 + d.payload.size());
    Put16(f, d.src_port);
    Put16(f, d.dst_port);
    Put16(f, udp_length);
    Put16(f, 0);
    f.insert(f.end(), d.payload.begin(), d.payload.end());
    // UDP checksum over the pseudo-header and the datagram (0 sent as 0xFFFF).
    uint32_t sum = OnesSum(f.data() + ip + 12, 8, 0) + 17 + udp_length;
    uint16_t udp_sum = Fold(OnesSum(f.data() + udp, udp_length, sum));
    if (udp_sum == 0) udp_sum = 0xFFFF;
    f[udp + 6] = static_cast<uint8_t>(udp_sum >> 8);
    f[udp + 7] = static_cast<uint8_t>(udp_sum);
    // Microsecond stamp, rounded.
    int64_t us = d.time_ns >= 0 ? (d.time_ns + 500) / 1000 : -((-d.time_ns + 499) / 1000);
    if (us < 0) throw InputError("pcap writer: a frame stamped before 1970 cannot be written");
    PutLe32(out, static_cast<uint32_t>(us / 1000000));
    PutLe32(out, static_cast<uint32_t>(us % 1000000));
    PutLe32(out, static_cast<uint32_t>(f.size()));
    PutLe32(out, static_cast<uint32_t>(f.size()));
    out.insert(out.end(), f.begin(), f.end());
  }
  return out;
}

void WritePcap(const std::string& path, const std::vector<UdpDatagram>& datagrams) {
  const std::vector<uint8_t> bytes = PcapBytes(datagrams);
  WriteFileAtomically(path, [&](std::ostream& out) {
    out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  });
}

}  // namespace radreg
