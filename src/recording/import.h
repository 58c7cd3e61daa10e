// `radreg import` (SPEC §7): a recorded sortie (pcap/pcapng captures of
// ASTERIX CAT048 and CAT021, NMEA navigation per radar) as the files every
// estimator reads: DIR/plots.csv (§5.1), DIR/reference.csv (§6, only when
// ADS-B reports are kept) and DIR/import.json (what was read, used, skipped
// and why, and how plots were associated).
//
// Per CAT048 record (in capture order; captures in the order given):
//   skipped and counted, by reason: cat048_no_source (no I048/010),
//   cat048_unknown_source (a SAC/SIC not in --radar), cat048_no_time (no
//   I048/140), cat048_test_target (I048/020 TST), cat048_no_position (no
//   I048/040), cat048_no_height (no I048/110), cat048_zero_range (ρ = 0:
//   no elevation), cat048_no_identity (no I048/220, I048/070 or
//   I048/161), plot_outside_navigation / plot_in_navigation_gap (position),
//   plot_outside_attitude / plot_in_attitude_gap (PASHR of an unstabilised
//   radar); kept and counted: simulated (I048/020 SIM), elevation_clamped
//   (a height that puts sin e_m beyond ±1: ±90°).
// The time: I048/140 is UTC seconds of the day; its day is the one that
// puts it nearest its pcap frame's timestamp; time_s = seconds since
// 00:00 UTC of the earliest ZDA date over the --nav files. The pose at
// time_s: recording/nmea.h InterpolatePose (gaps > --max_nav_gap_s).
// Elevation: the exact inverse of the 4/3-earth height model
// (recording/height_model.h) at the navigation's antenna height.
//
// Per CAT021 record: skipped and counted: adsb_no_address, adsb_no_time,
// adsb_no_position (no I021/131), adsb_no_height (no I021/140),
// adsb_test_target, adsb_no_quality (no I021/090 and no --adsb_sigma_h_m /
// --adsb_sigma_v_m), adsb_nacp_unusable (NACp 0 or >= 12),
// adsb_gva_unusable (GVA 0 or 3), adsb_address_without_plots (no radar
// plot carries its address).
//
// Association (recording/association.h): S:<address> (I048/220), else
// A:<code> (I048/070, split where worn by several aircraft at once), else
// <radar>:T<n> (I048/161); then tracks of different radars that are one
// target, under the unknown biases, as X<k>.
//
// Errors (InputError, nothing written): a capture or NMEA file that cannot
// be read (pcap.h, nmea.h), a --nav or --unstabilised radar not in
// --radar, a radar of --radar without --nav, nothing left to write (no
// plot). Outputs are built in memory first and each written atomically.
#ifndef RADREG_RECORDING_IMPORT_H_
#define RADREG_RECORDING_IMPORT_H_

#include <map>
#include <ostream>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "data/plot.h"
#include "data/reference.h"
#include "recording/export.h"
#include "recording/height_model.h"

namespace radreg {

struct ImportOptions {
  std::vector<std::string> captures;                       // --asterix
  std::vector<RadarSource> radars;                         // --radar
  std::vector<std::pair<std::string, std::string>> nav;    // --nav radar -> NMEA file
  std::set<std::string> unstabilised;                      // --unstabilised
  double max_nav_gap_s = 2.0;                              // --max_nav_gap_s
  double earth_radius_factor = kDefaultEarthRadiusFactor;  // --earth_radius_factor
  double pashr_roll_sign = -1.0;                           // --pashr_roll_sign
  double adsb_sigma_h_m = 0.0;  // --adsb_sigma_h_m: σ for reports without I021/090 (0: none)
  double adsb_sigma_v_m = 0.0;  // --adsb_sigma_v_m
  std::string out_dir;          // --out
};

struct ImportedSortie {
  PlotLog plots;
  ReferenceLog reference;  // empty when no ADS-B report was kept
  nlohmann::ordered_json summary;  // import.json
};

// Reads and associates; writes nothing.
ImportedSortie ImportRecording(const ImportOptions& options);

// ImportRecording, then writes DIR/plots.csv, DIR/reference.csv (when
// reports were kept) and DIR/import.json; prints a short summary; returns
// what it wrote.
ImportedSortie RunImportRecording(const ImportOptions& options, std::ostream& summary);

// "R1=a.nmea,R2=b.nmea" -> pairs; InputError "--nav: ..." for a malformed
// entry or a radar named twice.
std::vector<std::pair<std::string, std::string>> ParseNavSources(const std::string& text);

}  // namespace radreg

#endif  // RADREG_RECORDING_IMPORT_H_
