// NMEA 0183 navigation (SPEC §7): a reader of one ship's file, the
// interpolation of the platform pose at a time, and a writer.
//
// Sentences read (any talker: $GPZDA, $INZDA, ...; checksum `*hh` verified):
//   $--ZDA,hhmmss.ss,dd,mm,yyyy,zh,zm   date and UTC time
//   $--GGA,hhmmss.ss,llll.ll,a,yyyyy.yy,a,q,nn,hdop,alt,M,sep,M,...
//                                        position; height = alt + sep (the
//                                        WGS-84 ellipsoidal height); q = 0 (no fix) skipped
//   $--HDT,x.x,T                         true heading; no time of its own: it
//                                        takes that of the latest GGA or ZDA before it
//   $PASHR,hhmmss.sss,hhh.hh,T,rrr.rr,ppp.pp,...  heading, roll, pitch; roll
//                                        positive starboard down, pitch bow up
//                                        (NovAtel SPAN / Trimble): SPEC §3's roll =
//                                        pashr_roll_sign * PASHR roll (default -1)
// GGA and PASHR carry a time of day only: each is dated by the latest ZDA
// before it (the first ZDA of the file for lines before any), moved by a
// day when that puts it nearer the ZDA (a midnight between them). A file
// without a ZDA is an error (the date is unknown), as is one that cannot
// be read. Counted and skipped (SkipCounts reasons, each message naming
// "<file>:<line>: <field>"): nmea_bad_checksum, nmea_no_checksum,
// nmea_not_a_sentence, nmea_sentence_not_used (RMC, VTG, ...),
// nmea_bad_field (a field that is not a number, out of range, or missing),
// gga_no_fix, hdt_without_time (before any GGA or ZDA),
// nav_time_not_increasing (a record not after the previous one of its
// kind). Blank lines are ignored.
#ifndef RADREG_RECORDING_NMEA_H_
#define RADREG_RECORDING_NMEA_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "geodesy/geodesy.h"
#include "recording/skip_counts.h"

namespace radreg {

// Days since 1970-01-01 of a proleptic Gregorian date, and back (H. Hinnant's
// days_from_civil / civil_from_days algorithms).
int64_t DaysFromCivil(int year, int month, int day);
void CivilFromDays(int64_t days, int* year, int* month, int* day);

// Times below are UTC seconds since 1970-01-01 00:00:00 (no leap seconds).
struct NavPosition {
  double utc_s = 0.0;
  Geodetic position;  // height above the WGS-84 ellipsoid
  long line = 0;
};
struct NavHeading {
  double utc_s = 0.0;
  double heading_deg = 0.0;  // true, [0, 360)
  long line = 0;
};
struct NavAttitude {  // from PASHR, in SPEC §3's convention (roll starboard up)
  double utc_s = 0.0;
  double heading_deg = 0.0, pitch_deg = 0.0, roll_deg = 0.0;
  long line = 0;
};

struct NavTrack {
  std::string source;
  int64_t first_zda_day = 0;  // days since 1970 of the file's earliest ZDA date
  long lines = 0;
  std::vector<NavPosition> positions;  // GGA, increasing time
  std::vector<NavHeading> headings;    // HDT, increasing time
  std::vector<NavAttitude> attitudes;  // PASHR, increasing time
  SkipCounts skipped;
};

struct NmeaOptions {
  double pashr_roll_sign = -1.0;  // SPEC §3 roll = sign * PASHR roll (--pashr_roll_sign)
};

NavTrack ReadNmea(const std::string& path, const NmeaOptions& options = {});
NavTrack ParseNmea(const std::string& source, const std::string& text, const NmeaOptions& options = {});

// The pose at a time, each part interpolated linearly between the records
// of its kind around `utc_s` (latitude, height linearly; longitude, heading,
// pitch and roll across their wrap). A part is absent (nullopt) when utc_s
// is outside its records or in a gap strictly longer than max_gap_s between
// them; `status` then says why for the position.
enum class NavStatus { kOk, kOutside, kGap };
struct PoseAt {
  NavStatus position_status = NavStatus::kOk;
  std::optional<Geodetic> position;
  std::optional<double> heading_deg;  // HDT
  NavStatus attitude_status = NavStatus::kOk;
  std::optional<NavAttitude> attitude;  // PASHR (utc_s = the time asked)
};
PoseAt InterpolatePose(const NavTrack& track, double utc_s, double max_gap_s);

// One line per record of the writer: ZDA, GGA (altitude = height, geoid
// separation 0), HDT, and PASHR when `attitude` is set (its roll written as
// roll / pashr_roll_sign, i.e. starboard down), with checksums. Decimals as
// SPEC §7: latitude/longitude minutes 6, heights 0.01 m, angles 0.01°,
// ZDA/GGA time 0.01 s, PASHR time 0.001 s.
struct NavSample {
  double utc_s = 0.0;
  Geodetic position;
  double heading_deg = 0.0;
  bool has_attitude = false;
  double pitch_deg = 0.0, roll_deg = 0.0;  // SPEC §3 convention
};
std::string NmeaText(const std::vector<NavSample>& samples, const NmeaOptions& options = {});

// "$" + body + "*hh" with the XOR checksum of body.
std::string NmeaSentence(const std::string& body);

}  // namespace radreg

#endif  // RADREG_RECORDING_NMEA_H_
