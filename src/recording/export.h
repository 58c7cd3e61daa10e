// `radreg export` (SPEC §7): a simulated run folder (SPEC §5.5, §6) as the
// recording a real sortie would leave: DIR/capture.pcap (CAT048 for every
// plot, SIM set; CAT021 for the reference reports when the run has
// reference.csv) and DIR/<radar>.nmea per radar.
//
// CAT048, one record per plot (plots.csv order; the plots of one radar
// with one stamp share a UDP datagram, a data block of at most 1400
// octets each): I048/010 the radar's SAC/SIC (--radar); I048/140 the stamp
// time_s rounded to 1/128 s, as UTC time of day (the day is --date plus
// whole days of time_s); I048/020 TYP 1 (single PSR detection), SIM;
// I048/040 ρ = range_m rounded to 1/256 NM and θ = azimuth rounded to
// 360/2^16 °; I048/070 for a target `A:<4 octal digits>[.k]`; I048/220 for
// a target `S:<6 hex digits>` and for a reference target (of reference.csv)
// with another id, which gets the address 000001, 000002, ... in order of
// first report (skipping the addresses of `S:` targets), so that its plots
// and its ADS-B reports share it; I048/161 the target's track number on
// that radar: n for a target `<radar>:T<n>`, else 1, 2, ... in order of
// first plot (skipping numbers taken); I048/110 the height of the 4/3-earth
// model (recording/height_model.h) from the elevation, the quantised ρ and
// the antenna height h_a the import will see: the written navigation
// interpolated at the quantised stamp; rounded to 25 ft.
//
// CAT021, one record per reference report (reports of one time share a
// datagram): I021/010 SAC 0 SIC 0; I021/040 ATP 0 (24-bit ICAO) and SIM;
// I021/071 time_s (true time) to 1/128 s; I021/131 latitude/longitude to
// 180/2^30 °; I021/080 the address above; I021/140 height_m to 6.25 ft;
// I021/090 NACp = the best (highest) category whose EPU bound is at least
// 2.448 σ_h and GVA the best whose VEPU bound is at least 1.96 σ_v (SPEC
// §7's table; 0 when none is, counted: an import skips those reports).
//
// NMEA, per radar (recording/nmea.h): ZDA + GGA + HDT at every whole second
// of run time from its first stamp (rounded down) to its last (rounded up),
// and PASHR for an unstabilised radar (one whose plots have heading/pitch/
// roll). The platform position at those seconds is on the cubic Hermite
// curve through the plots' own records (Catmull-Rom tangents), the attitude
// linear between them, both linear beyond the first and last record; HDT is the INS heading of an unstabilised radar and the course
// over ground of a stabilised one. An import interpolating them back at a
// stamp that is not a whole second sees the resampling's deviation, which
// the summary states (zero, to the NMEA decimals, when every stamp is a
// whole second).
//
// Errors (InputError, nothing written): a bad run folder, a radar of the
// plots without --radar or a --radar entry without plots, two radars with
// one SAC/SIC, a value that does not fit its ASTERIX field (a range beyond
// 256 NM, a height beyond ±62 km, ...), more than 4095 targets on a radar.
#ifndef RADREG_RECORDING_EXPORT_H_
#define RADREG_RECORDING_EXPORT_H_

#include <cstdint>
#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "recording/height_model.h"

namespace radreg {

struct RadarSource {
  std::string radar;  // plot-log radar id
  int sac = 0;        // 0..255
  int sic = 0;        // 0..255
};

// "R1=25/1,R2=25/2" (SAC and SIC decimal). InputError "--radar: ..." for a
// malformed entry, a value beyond 0..255 or a radar named twice.
std::vector<RadarSource> ParseRadarSources(const std::string& text);

// "YYYY-MM-DD" -> days since 1970-01-01; InputError "--date: ..." otherwise.
int64_t ParseDate(const std::string& text);

struct ExportOptions {
  std::string run_dir;                 // SPEC §5.5 run folder
  std::vector<RadarSource> radars;     // --radar
  std::string date = "2026-01-01";     // --date: the UTC day of run time 0
  std::string out_dir;                 // --out
  double earth_radius_factor = kDefaultEarthRadiusFactor;  // --earth_radius_factor
};

// Writes the capture and the NMEA files; prints a short summary (counts,
// the id each target was given, the navigation resampling's largest
// deviation at the plots' stamps) to `summary`.
void ExportRun(const ExportOptions& options, std::ostream& summary);

// The address of a target id "S:<6 hex digits>" and the code of an id
// "A:<4 octal digits>[.k]" (12 bits, digit A in bits 12-10); *ok false
// for any other id.
uint32_t ModeSAddressOfId(const std::string& id, bool* ok);  // "S:4CA2B1"
uint16_t Mode3aOfId(const std::string& id, bool* ok);        // "A:0452" or "A:0452.2"

}  // namespace radreg

#endif  // RADREG_RECORDING_EXPORT_H_
