// pcap / pcapng reading on hand-built files: both byte orders, micro- and
// nanosecond pcap, pcapng with two interfaces of different link types and
// timestamp resolutions, SPB, VLAN tags, IPv4 options, fragments, non-UDP
// frames, truncations (counted) and corrupt lengths (errors); and the
// writer's round trip.
#include "recording/pcap.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <functional>

#include "util/input_error.h"

namespace radreg {
namespace {

using Bytes = std::vector<uint8_t>;
using ::testing::HasSubstr;

void Be16(Bytes& b, uint16_t v) {
  b.push_back(static_cast<uint8_t>(v >> 8));
  b.push_back(static_cast<uint8_t>(v));
}
void Be32(Bytes& b, uint32_t v) {
  Be16(b, static_cast<uint16_t>(v >> 16));
  Be16(b, static_cast<uint16_t>(v));
}
// Little- or big-endian, as the file being built.
struct Order {
  bool big;
  void U16(Bytes& b, uint16_t v) const {
    if (big) {
      Be16(b, v);
    } else {
      b.push_back(static_cast<uint8_t>(v));
      b.push_back(static_cast<uint8_t>(v >> 8));
    }
  }
  void U32(Bytes& b, uint32_t v) const {
    if (big) {
      Be32(b, v);
    } else {
      for (int i = 0; i < 4; ++i) b.push_back(static_cast<uint8_t>(v >> (8 * i)));
    }
  }
};

struct IpOptions {
  int vlan_tags = 0;
  bool ip_options = false;
  uint16_t flags_offset = 0x4000;  // DF
  uint8_t protocol = 17;
  uint16_t ethertype = 0x0800;
};

// IPv4/UDP packet carrying `payload` (no link header).
Bytes Ipv4Udp(const Bytes& payload, const IpOptions& o = {}) {
  Bytes b;
  const uint8_t ihl = o.ip_options ? 6 : 5;
  b.push_back(static_cast<uint8_t>(0x40 | ihl));
  b.push_back(0);
  Be16(b, static_cast<uint16_t>(ihl * 4 + 8 + payload.size()));
  Be16(b, 1);
  Be16(b, o.flags_offset);
  b.push_back(64);
  b.push_back(o.protocol);
  Be16(b, 0);
  Be32(b, 0x0A000001);
  Be32(b, 0xEFFF3001);
  if (o.ip_options) Be32(b, 0x01010100);  // NOP NOP NOP EOL
  Be16(b, 4000);
  Be16(b, 8600);
  Be16(b, static_cast<uint16_t>(8 + payload.size()));
  Be16(b, 0);
  b.insert(b.end(), payload.begin(), payload.end());
  return b;
}

Bytes Ethernet(const Bytes& ip, const IpOptions& o = {}) {
  Bytes b = {1, 0, 0x5E, 0x7F, 0x30, 1, 2, 0, 10, 0, 0, 1};
  for (int i = 0; i < o.vlan_tags; ++i) {
    Be16(b, i == 0 && o.vlan_tags == 2 ? 0x88A8 : 0x8100);
    Be16(b, static_cast<uint16_t>(100 + i));
  }
  Be16(b, o.ethertype);
  b.insert(b.end(), ip.begin(), ip.end());
  while (b.size() < 60) b.push_back(0);  // Ethernet padding beyond the IPv4 total length
  return b;
}

Bytes Pcap(const std::vector<Bytes>& frames, bool big, bool nano, uint32_t link = 1) {
  const Order o{big};
  Bytes b;
  o.U32(b, nano ? 0xA1B23C4D : 0xA1B2C3D4);
  o.U16(b, 2);
  o.U16(b, 4);
  o.U32(b, 0);
  o.U32(b, 0);
  o.U32(b, 65535);
  o.U32(b, link);
  uint32_t k = 0;
  for (const Bytes& f : frames) {
    o.U32(b, 1767225600 + k);
    o.U32(b, nano ? 123456789 : 123456);
    o.U32(b, static_cast<uint32_t>(f.size()));
    o.U32(b, static_cast<uint32_t>(f.size()));
    b.insert(b.end(), f.begin(), f.end());
    ++k;
  }
  return b;
}

// A pcapng block: type, body, total lengths.
Bytes Block(const Order& o, uint32_t type, Bytes body) {
  while (body.size() % 4) body.push_back(0);
  Bytes b;
  o.U32(b, type);
  o.U32(b, static_cast<uint32_t>(body.size() + 12));
  b.insert(b.end(), body.begin(), body.end());
  o.U32(b, static_cast<uint32_t>(body.size() + 12));
  return b;
}
Bytes Shb(const Order& o) {
  Bytes body;
  o.U32(body, 0x1A2B3C4D);
  o.U16(body, 1);
  o.U16(body, 0);
  o.U32(body, 0xFFFFFFFF);
  o.U32(body, 0xFFFFFFFF);  // section length -1
  return Block(o, 0x0A0D0D0A, body);
}
Bytes Idb(const Order& o, uint16_t link, int tsresol /* -1: none */) {
  Bytes body;
  o.U16(body, link);
  o.U16(body, 0);
  o.U32(body, 0);
  if (tsresol >= 0) {
    o.U16(body, 9);
    o.U16(body, 1);
    body.insert(body.end(), {static_cast<uint8_t>(tsresol), 0, 0, 0});
    o.U16(body, 0);
    o.U16(body, 0);
  }
  return Block(o, 1, body);
}
Bytes Epb(const Order& o, uint32_t interface, uint64_t ticks, const Bytes& data) {
  Bytes body;
  o.U32(body, interface);
  o.U32(body, static_cast<uint32_t>(ticks >> 32));
  o.U32(body, static_cast<uint32_t>(ticks));
  o.U32(body, static_cast<uint32_t>(data.size()));
  o.U32(body, static_cast<uint32_t>(data.size()));
  body.insert(body.end(), data.begin(), data.end());
  return Block(o, 6, body);
}

CaptureContents Read(const Bytes& b) { return ReadCaptureBytes("t.pcap", b.data(), b.size()); }

const Bytes kPayload = {48, 0, 6, 0x80, 25, 1};

TEST(Pcap, ReadsBothByteOrdersMicroAndNanoseconds) {
  for (const bool big : {false, true}) {
    for (const bool nano : {false, true}) {
      const CaptureContents c = Read(Pcap({Ethernet(Ipv4Udp(kPayload)), Ethernet(Ipv4Udp({1, 2, 3}))}, big, nano));
      ASSERT_EQ(c.datagrams.size(), 2u) << big << nano;
      EXPECT_EQ(c.frames, 2);
      EXPECT_EQ(c.datagrams[0].payload, kPayload);
      EXPECT_EQ(c.datagrams[0].frame, 1);
      EXPECT_EQ(c.datagrams[1].frame, 2);
      EXPECT_EQ(c.datagrams[0].time_ns, 1767225600LL * 1000000000 + (nano ? 123456789 : 123456000));
      EXPECT_EQ(c.datagrams[1].time_ns - c.datagrams[0].time_ns, 1000000000);
      EXPECT_EQ(c.datagrams[0].src_ip, 0x0A000001u);
      EXPECT_EQ(c.datagrams[0].dst_ip, 0xEFFF3001u);
      EXPECT_EQ(c.datagrams[0].src_port, 4000);
      EXPECT_EQ(c.datagrams[0].dst_port, 8600);
      EXPECT_EQ(c.skipped.Total(), 0);
    }
  }
}

TEST(Pcap, VlanTagsIpOptionsAndRawLinkTypes) {
  IpOptions one, two, options;
  one.vlan_tags = 1;
  two.vlan_tags = 2;
  options.ip_options = true;
  const CaptureContents c = Read(Pcap({Ethernet(Ipv4Udp(kPayload, one), one), Ethernet(Ipv4Udp(kPayload, two), two),
                                       Ethernet(Ipv4Udp(kPayload, options), options)},
                                      false, false));
  ASSERT_EQ(c.datagrams.size(), 3u);
  for (const auto& d : c.datagrams) EXPECT_EQ(d.payload, kPayload);
  for (const uint32_t link : {101u, 228u}) {
    const CaptureContents r = Read(Pcap({Ipv4Udp(kPayload)}, true, false, link));
    ASSERT_EQ(r.datagrams.size(), 1u);
    EXPECT_EQ(r.datagrams[0].payload, kPayload);
  }
}

TEST(Pcap, FragmentsNonIpv4NonUdpAndUnsupportedLinksAreCounted) {
  IpOptions more_fragments, later_fragment, arp, tcp;
  more_fragments.flags_offset = 0x2000;
  later_fragment.flags_offset = 0x0010;
  arp.ethertype = 0x0806;
  tcp.protocol = 6;
  const CaptureContents c =
      Read(Pcap({Ethernet(Ipv4Udp(kPayload, more_fragments)), Ethernet(Ipv4Udp(kPayload, later_fragment)),
                 Ethernet(Ipv4Udp(kPayload, arp), arp), Ethernet(Ipv4Udp(kPayload, tcp)), Ethernet(Ipv4Udp(kPayload))},
                false, false));
  EXPECT_EQ(c.datagrams.size(), 1u);
  EXPECT_EQ(c.frames, 5);
  EXPECT_EQ(c.skipped.Count("ipv4_fragment"), 2);
  EXPECT_EQ(c.skipped.Count("frame_not_ipv4"), 1);
  EXPECT_EQ(c.skipped.Count("frame_not_udp"), 1);
  EXPECT_THAT(c.skipped.first_message.at("ipv4_fragment"), HasSubstr("t.pcap: byte 24 (frame 1)"));
  const CaptureContents u = Read(Pcap({Ipv4Udp(kPayload)}, false, false, 105));  // 802.11
  EXPECT_EQ(u.skipped.Count("link_type_unsupported"), 1);
}

// A directory or a device named as the capture is refused by name, not
// read (/dev/zero would report "0 bytes", its size, or never end).
TEST(Pcap, ADirectoryOrDeviceIsNotACapture) {
  try {
    ReadCapture("/dev/zero");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/zero: is not a regular file"), std::string::npos) << e.what();
  }
  try {
    ReadCapture("/tmp");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/tmp: is a directory, not a capture file"), std::string::npos) << e.what();
  }
}

TEST(Pcap, TruncatedFileKeepsWhatCameBefore) {
  const Bytes whole = Pcap({Ethernet(Ipv4Udp(kPayload)), Ethernet(Ipv4Udp(kPayload))}, false, false);
  const size_t second = 24 + 16 + 60;
  for (size_t cut = second + 1; cut < whole.size(); ++cut) {
    const CaptureContents c = Read(Bytes(whole.begin(), whole.begin() + static_cast<long>(cut)));
    EXPECT_EQ(c.datagrams.size(), 1u) << cut;
    EXPECT_EQ(c.skipped.Count("capture_truncated"), 1) << cut;
  }
  // A frame whose captured bytes end inside its IPv4 datagram (snap length).
  Bytes frame = Ethernet(Ipv4Udp(Bytes(100, 7)));
  frame.resize(50);
  EXPECT_EQ(Read(Pcap({frame}, false, false)).skipped.Count("frame_truncated"), 1);
}

TEST(Pcap, CorruptFilesAreErrorsNamingOffsetAndField) {
  EXPECT_THROW(
      {
        try {
          Read({1, 2, 3, 4, 5, 6});
        } catch (const InputError& e) {
          EXPECT_THAT(e.what(), HasSubstr("t.pcap: byte 0: magic"));
          throw;
        }
      },
      InputError);
  Bytes b = Pcap({Ethernet(Ipv4Udp(kPayload))}, false, false);
  b[24 + 8] = 0xFF;  // incl_len 0x...FF: 16 MiB + beyond the bound
  b[24 + 9] = 0xFF;
  b[24 + 10] = 0xFF;
  try {
    Read(b);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("t.pcap: byte 32 (frame 1): incl_len"));
  }
}

TEST(Pcapng, TwoInterfacesWithTheirLinkTypesAndResolutions) {
  for (const bool big : {false, true}) {
    const Order o{big};
    // Interface 0: Ethernet, microseconds (no if_tsresol). Interface 1: raw
    // IPv4, 2^-10 s. Interface 2: Ethernet, nanoseconds (10^-9).
    Bytes f = Shb(o);
    for (const Bytes& b : {Idb(o, 1, -1), Idb(o, 228, 0x80 | 10), Idb(o, 1, 9)}) f.insert(f.end(), b.begin(), b.end());
    const uint64_t us = 1767225600ULL * 1000000 + 250000;
    const uint64_t binary = (1767225601ULL << 10) + 512;  // + 0.5 s
    const uint64_t ns = 1767225602ULL * 1000000000 + 7;
    for (const Bytes& b : {Epb(o, 0, us, Ethernet(Ipv4Udp(kPayload))), Epb(o, 1, binary, Ipv4Udp({9, 9})),
                           Block(o, 4, {0, 0, 0, 0}),  // a Name Resolution Block: ignored, counted
                           Epb(o, 2, ns, Ethernet(Ipv4Udp({8})))}) {
      f.insert(f.end(), b.begin(), b.end());
    }
    // A Simple Packet Block (interface 0, no timestamp).
    Bytes spb_body;
    const Bytes frame = Ethernet(Ipv4Udp({5, 5, 5}));
    o.U32(spb_body, static_cast<uint32_t>(frame.size()));
    spb_body.insert(spb_body.end(), frame.begin(), frame.end());
    const Bytes spb = Block(o, 3, spb_body);
    f.insert(f.end(), spb.begin(), spb.end());
    // A second section in the other byte order.
    const Order other{!big};
    for (const Bytes& b : {Shb(other), Idb(other, 1, 3), Epb(other, 0, 1767225603000ULL, Ethernet(Ipv4Udp({4})))}) {
      f.insert(f.end(), b.begin(), b.end());
    }
    const CaptureContents c = Read(f);
    ASSERT_EQ(c.datagrams.size(), 5u) << big;
    EXPECT_EQ(c.datagrams[0].payload, kPayload);
    EXPECT_EQ(c.datagrams[0].time_ns, 1767225600250000000LL);
    EXPECT_EQ(c.datagrams[1].payload, Bytes({9, 9}));
    EXPECT_EQ(c.datagrams[1].time_ns, 1767225601500000000LL);
    EXPECT_EQ(c.datagrams[2].time_ns, 1767225602000000007LL);
    EXPECT_EQ(c.datagrams[3].payload, Bytes({5, 5, 5}));
    EXPECT_EQ(c.datagrams[4].time_ns, 1767225603000000000LL);
    EXPECT_EQ(c.datagrams[4].frame, 5);
    EXPECT_EQ(c.skipped.Count("pcapng_block_ignored"), 1);
    EXPECT_EQ(c.skipped.Total(), 1);
  }
}

TEST(Pcapng, BadBlocksAreErrorsOrCountedTruncations) {
  const Order o{false};
  Bytes f = Shb(o);
  const Bytes idb = Idb(o, 1, -1), epb = Epb(o, 0, 1, Ethernet(Ipv4Udp(kPayload)));
  f.insert(f.end(), idb.begin(), idb.end());
  const size_t epb_at = f.size();
  f.insert(f.end(), epb.begin(), epb.end());
  // Truncated at every byte of the EPB: counted, nothing decoded.
  for (size_t cut = epb_at + 1; cut < f.size(); ++cut) {
    const CaptureContents c = Read(Bytes(f.begin(), f.begin() + static_cast<long>(cut)));
    EXPECT_EQ(c.datagrams.size(), 0u);
    EXPECT_EQ(c.skipped.Count("capture_truncated"), 1) << cut;
  }
  // Trailing length differs from the leading one.
  Bytes bad = f;
  bad[bad.size() - 4] ^= 4;
  EXPECT_THROW(Read(bad), InputError);
  // An EPB of an interface never described.
  Bytes unknown = Shb(o);
  const Bytes epb1 = Epb(o, 1, 1, Ethernet(Ipv4Udp(kPayload)));
  unknown.insert(unknown.end(), idb.begin(), idb.end());
  unknown.insert(unknown.end(), epb1.begin(), epb1.end());
  try {
    Read(unknown);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("interface id: 1 but 1 interfaces described"));
  }
  // A block length that is not a multiple of 4.
  Bytes odd = f;
  odd[epb_at + 4] = static_cast<uint8_t>(odd[epb_at + 4] + 1);
  EXPECT_THROW(Read(odd), InputError);
}

TEST(Pcap, WriterRoundTrips) {
  std::vector<UdpDatagram> in(3);
  for (size_t i = 0; i < in.size(); ++i) {
    in[i].time_ns = 1767225600123456789LL + static_cast<int64_t>(i) * 1000;
    in[i].src_ip = 0x0A001901;
    in[i].dst_ip = i == 1 ? 0x0A000002u : 0xEFFF3001u;
    in[i].src_port = 8600;
    in[i].dst_port = static_cast<uint16_t>(8600 + i);
    in[i].payload = Bytes(1 + i * 700, static_cast<uint8_t>(i));
  }
  const Bytes bytes = PcapBytes(in);
  const CaptureContents c = Read(bytes);
  ASSERT_EQ(c.datagrams.size(), 3u);
  for (size_t i = 0; i < in.size(); ++i) {
    EXPECT_EQ(c.datagrams[i].payload, in[i].payload);
    EXPECT_EQ(c.datagrams[i].time_ns, (in[i].time_ns + 500) / 1000 * 1000);
    EXPECT_EQ(c.datagrams[i].src_ip, in[i].src_ip);
    EXPECT_EQ(c.datagrams[i].dst_ip, in[i].dst_ip);
    EXPECT_EQ(c.datagrams[i].dst_port, in[i].dst_port);
  }
  // The IPv4 header checksum verifies (the ones'-complement sum is 0xFFFF).
  const uint8_t* ip = bytes.data() + 24 + 16 + 14;
  uint32_t sum = 0;
  for (int i = 0; i < 20; i += 2) sum += static_cast<uint32_t>(ip[i] << 8 | ip[i + 1]);
  while (sum >> 16) sum = (sum & 0xFFFF) + (sum >> 16);
  EXPECT_EQ(sum, 0xFFFFu);
}

}  // namespace
}  // namespace radreg
