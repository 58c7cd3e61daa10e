// Packet captures (SPEC §7): the UDP datagrams of a pcap or pcapng file,
// and a pcap writer.
//
// Reading. The format is told by the first four bytes:
//  - pcap (libpcap, https://www.ietf.org/archive/id/draft-ietf-opsawg-pcap-04.html):
//    magic 0xA1B2C3D4 (microsecond stamps) or 0xA1B23C4D (nanosecond), in
//    either byte order; one link type for the file.
//  - pcapng (draft-ietf-opsawg-pcapng): Section Header Block (either byte
//    order, per section), Interface Description Blocks (link type, snap
//    length, if_tsresol and if_tsoffset per interface), Enhanced Packet
//    Blocks, Simple Packet Blocks and the obsolete Packet Block. Other
//    block types (name resolution, statistics, ...) are counted and skipped.
// Link types: Ethernet (1; with up to two 802.1Q / 802.1ad VLAN tags),
// Linux cooked capture (113), raw IPv4 (101, 228). Then IPv4 (options
// allowed) and UDP on any port. Counted and skipped (SkipCounts reasons):
// `frame_not_ipv4` (ARP, IPv6, ...), `frame_not_udp`, `ipv4_fragment`
// (fragmented datagrams are not reassembled), `frame_truncated` (the
// captured bytes end before the headers or the datagram they announce),
// `link_type_unsupported`, `pcapng_block_ignored`, and `capture_truncated`
// (the file ends inside a record or block: what came before is kept).
// Errors (InputError "<file>: byte <offset> (frame <n>): <field>: <what>"):
// an unknown magic, a record or block length beyond its bound (256 MiB for
// a block, 256 KiB or the snap length for a packet), a pcapng block whose
// trailing length differs from its leading one, a packet of an interface
// that was never described, a bad if_tsresol.
//
// Writing: WritePcap writes a microsecond pcap (native byte order, link type
// Ethernet) of Ethernet/IPv4/UDP frames, checksums computed, atomically
// (io/atomic_file.h).
#ifndef RADREG_RECORDING_PCAP_H_
#define RADREG_RECORDING_PCAP_H_

#include <cstdint>
#include <string>
#include <vector>

#include "recording/skip_counts.h"

namespace radreg {

struct UdpDatagram {
  long frame = 0;           // 1-based frame (packet) number in its file
  int64_t time_ns = 0;      // capture timestamp, ns since 1970-01-01 00:00:00 UTC
  uint32_t src_ip = 0;      // IPv4 addresses, host order (10.0.0.1 = 0x0A000001)
  uint32_t dst_ip = 0;
  uint16_t src_port = 0;
  uint16_t dst_port = 0;
  std::vector<uint8_t> payload;  // the UDP payload
};

struct CaptureContents {
  std::string source;               // file path, for messages
  long frames = 0;                  // packets read (every link type)
  std::vector<UdpDatagram> datagrams;  // in file order
  SkipCounts skipped;
};

// Reads a pcap or pcapng file. InputError for the errors above and for a
// file that cannot be read.
CaptureContents ReadCapture(const std::string& path);

// The same on bytes in memory; `source` names them in messages.
CaptureContents ReadCaptureBytes(const std::string& source, const uint8_t* data, size_t size);

// Writes the datagrams as Ethernet/IPv4/UDP frames (source MAC
// 02:00:<src_ip>, destination MAC the IPv4 multicast MAC for a multicast
// destination, else 02:00:<dst_ip>; TTL 64, DF set, IPv4 and UDP checksums
// filled), stamped with time_ns rounded to the microsecond. InputError if a
// payload exceeds 65507 bytes or the file cannot be written.
void WritePcap(const std::string& path, const std::vector<UdpDatagram>& datagrams);

// The bytes WritePcap writes (for tests and the fuzzer's seeds).
std::vector<uint8_t> PcapBytes(const std::vector<UdpDatagram>& datagrams);

}  // namespace radreg

#endif  // RADREG_RECORDING_PCAP_H_
