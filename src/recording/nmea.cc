#include "recording/nmea.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "util/input_error.h"
#include "io/regular_file.h"

namespace radreg {
namespace {

constexpr double kDayS = 86400.0;

// Wraps degrees to [0, 360).
double Wrap360(double deg) {
  double w = std::fmod(deg, 360.0);
  if (w < 0.0) w += 360.0;
  if (w >= 360.0) w = 0.0;
  return w;
}
// b - a wrapped to (-180, 180].
double AngleDiff(double a, double b) {
  double d = std::fmod(b - a, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

std::vector<std::string> SplitFields(const std::string& body) {
  std::vector<std::string> fields;
  size_t start = 0;
  while (true) {
    const size_t comma = body.find(',', start);
    fields.push_back(body.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
    if (comma == std::string::npos) break;
    start = comma + 1;
  }
  return fields;
}

bool ParseDouble(const std::string& s, double* v) {
  if (s.empty()) return false;
  const char* begin = s.data();
  if (*begin == '+') ++begin;
  const auto [ptr, ec] = std::from_chars(begin, s.data() + s.size(), *v);
  return ec == std::errc() && ptr == s.data() + s.size() && std::isfinite(*v);
}

bool ParseInt(const std::string& s, int* v) {
  if (s.empty()) return false;
  const auto [ptr, ec] = std::from_chars(s.data(), s.data() + s.size(), *v);
  return ec == std::errc() && ptr == s.data() + s.size();
}

// "hhmmss[.sss]" -> seconds of the day.
bool ParseTimeOfDay(const std::string& s, double* tod) {
  if (s.size() < 6) return false;
  int hh = 0, mm = 0;
  double ss = 0.0;
  if (!ParseInt(s.substr(0, 2), &hh) || !ParseInt(s.substr(2, 2), &mm) || !ParseDouble(s.substr(4), &ss)) return false;
  if (hh < 0 || hh > 23 || mm < 0 || mm > 59 || ss < 0.0 || ss >= 61.0) return false;
  *tod = hh * 3600.0 + mm * 60.0 + ss;
  return true;
}

// "ddmm.mmmm" (degree_digits = 2) or "dddmm.mmmm" (3) with its hemisphere.
bool ParseLatLon(const std::string& value, const std::string& hemisphere, int degree_digits, double* deg) {
  if (value.size() < static_cast<size_t>(degree_digits) + 2) return false;
  int d = 0;
  double m = 0.0;
  if (!ParseInt(value.substr(0, degree_digits), &d) || !ParseDouble(value.substr(degree_digits), &m)) return false;
  if (d < 0 || m < 0.0 || m >= 60.0) return false;
  double v = d + m / 60.0;
  if (v > (degree_digits == 2 ? 90.0 : 180.0)) return false;
  if (hemisphere == (degree_digits == 2 ? "S" : "W")) {
    v = -v;
  } else if (hemisphere != (degree_digits == 2 ? "N" : "E")) {
    return false;
  }
  *deg = v;
  return true;
}

enum class Kind { kZda, kGga, kHdt, kPashr };
struct Event {
  Kind kind = Kind::kZda;
  long line = 0;
  double tod = 0.0;       // ZDA, GGA, PASHR
  int64_t day = 0;        // ZDA
  Geodetic position;      // GGA
  bool fix = true;        // GGA
  double heading = 0.0, pitch = 0.0, roll = 0.0;
};

std::string Fixed(double v, int decimals) {
  const double scale = std::pow(10.0, decimals);
  double r = std::round(v * scale) / scale;
  if (r == 0.0) r = 0.0;  // no "-0.00"
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, r);
  return buffer;
}

// "ddmm.mmmmmm,N" / "dddmm.mmmmmm,E", minutes to 6 decimals, carry handled.
std::string LatLonText(double deg, int degree_digits) {
  const bool negative = deg < 0.0;
  const long long micro_minutes = std::llround(std::fabs(deg) * 60.0 * 1e6);
  const long long d = micro_minutes / 60000000LL, mu = micro_minutes % 60000000LL;
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%0*lld%02lld.%06lld,%s", degree_digits, d, mu / 1000000LL, mu % 1000000LL,
                degree_digits == 2 ? (negative ? "S" : "N") : (negative ? "W" : "E"));
  return buffer;
}

// Time of day text "hhmmss.ss" (decimals 2) or "hhmmss.sss" (3) of a UTC
// time, and its day.
std::string TimeText(double utc_s, int decimals, int64_t* day) {
  const long long scale = decimals == 2 ? 100 : 1000;
  const long long ticks = std::llround(utc_s * scale);
  const long long per_day = 86400LL * scale;
  long long d = ticks / per_day, t = ticks % per_day;
  if (t < 0) {
    t += per_day;
    --d;
  }
  *day = d;
  const long long s = t / scale, frac = t % scale;
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%02lld%02lld%02lld.%0*lld", s / 3600, s / 60 % 60, s % 60, decimals, frac);
  return buffer;
}

template <typename Record>
bool Increasing(const std::vector<Record>& records, double utc_s) {
  return records.empty() || utc_s > records.back().utc_s;
}

// Finds i with t[i] <= utc < t[i+1] (or the last pair at utc = t.back()).
template <typename Record>
NavStatus Bracket(const std::vector<Record>& records, double utc_s, double max_gap_s, size_t* i, double* w) {
  if (records.empty() || utc_s < records.front().utc_s || utc_s > records.back().utc_s) return NavStatus::kOutside;
  if (records.size() == 1) {
    *i = 0;
    *w = 0.0;
    return NavStatus::kOk;  // utc_s equals the only record's time
  }
  size_t lo = 0, hi = records.size() - 1;  // records[lo].utc_s <= utc_s <= records[hi].utc_s
  while (hi - lo > 1) {
    const size_t mid = (lo + hi) / 2;
    if (records[mid].utc_s <= utc_s) {
      lo = mid;
    } else {
      hi = mid;
    }
  }
  const double span = records[hi].utc_s - records[lo].utc_s;
  if (utc_s == records[lo].utc_s) {
    *i = lo;
    *w = 0.0;
    return NavStatus::kOk;
  }
  if (utc_s == records[hi].utc_s) {
    *i = lo;
    *w = 1.0;
    return NavStatus::kOk;
  }
  if (span > max_gap_s) return NavStatus::kGap;
  *i = lo;
  *w = (utc_s - records[lo].utc_s) / span;
  return NavStatus::kOk;
}

double Lerp(double a, double b, double w) { return a + w * (b - a); }
double LerpAngle(double a, double b, double w) { return a + w * AngleDiff(a, b); }

}  // namespace

int64_t DaysFromCivil(int year, int month, int day) {
  const int64_t y = static_cast<int64_t>(year) - (month <= 2 ? 1 : 0);
  const int64_t era = (y >= 0 ? y : y - 399) / 400;
  const int64_t yoe = y - era * 400;
  const int64_t doy = (153 * (month + (month > 2 ? -3 : 9)) + 2) / 5 + day - 1;
  const int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

void CivilFromDays(int64_t z, int* year, int* month, int* day) {
  z += 719468;
  const int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const int64_t doe = z - era * 146097;
  const int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const int64_t y = yoe + era * 400;
  const int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const int64_t mp = (5 * doy + 2) / 153;
  const int64_t d = doy - (153 * mp + 2) / 5 + 1;
  const int64_t m = mp < 10 ? mp + 3 : mp - 9;
  *year = static_cast<int>(y + (m <= 2 ? 1 : 0));
  *month = static_cast<int>(m);
  *day = static_cast<int>(d);
}

std::string NmeaSentence(const std::string& body) {
  unsigned sum = 0;
  for (const char c : body) sum ^= static_cast<unsigned char>(c);
  char tail[8];
  std::snprintf(tail, sizeof tail, "*%02X", sum);
  return "$" + body + tail;
}

NavTrack ParseNmea(const std::string& source, const std::string& text, const NmeaOptions& options) {
  NavTrack track;
  track.source = source;
  std::vector<Event> events;
  std::istringstream in(text);
  std::string raw;
  long line_number = 0;
  bool have_zda = false;
  while (std::getline(in, raw)) {
    ++line_number;
    while (!raw.empty() && (raw.back() == '\r' || raw.back() == '\n' || raw.back() == ' ')) raw.pop_back();
    if (raw.empty()) continue;
    const std::string at = source + ":" + std::to_string(line_number);
    if (raw[0] != '$') {
      track.skipped.Add("nmea_not_a_sentence", at + ": not an NMEA sentence (no leading '$')");
      continue;
    }
    const size_t star = raw.rfind('*');
    if (star == std::string::npos) {
      track.skipped.Add("nmea_no_checksum", at + ": checksum: missing ('*hh')");
      continue;
    }
    const std::string body = raw.substr(1, star - 1);
    unsigned sum = 0;
    for (const char c : body) sum ^= static_cast<unsigned char>(c);
    unsigned given = 0;
    const std::string hex = raw.substr(star + 1);
    const auto [ptr, ec] = std::from_chars(hex.data(), hex.data() + hex.size(), given, 16);
    if (hex.size() != 2 || ec != std::errc() || ptr != hex.data() + hex.size() || given != sum) {
      char expected[8];
      std::snprintf(expected, sizeof expected, "%02X", sum);
      track.skipped.Add("nmea_bad_checksum", at + ": checksum: '" + hex + "', the sentence's is " + expected);
      continue;
    }
    const std::vector<std::string> f = SplitFields(body);
    const std::string& address = f[0];
    const std::string type = address == "PASHR" ? "PASHR" : address.size() == 5 ? address.substr(2) : "";
    auto bad = [&](const std::string& field, const std::string& what) {
      track.skipped.Add("nmea_bad_field", at + ": " + address + " " + field + ": " + what);
    };
    Event e;
    e.kind = Kind::kZda;
    e.line = line_number;
    if (type == "ZDA") {
      int day = 0, month = 0, year = 0;
      if (f.size() < 5 || !ParseTimeOfDay(f[1], &e.tod)) {
        bad("time", "not hhmmss.ss");
        continue;
      }
      if (!ParseInt(f[2], &day) || !ParseInt(f[3], &month) || !ParseInt(f[4], &year) || month < 1 || month > 12 ||
          day < 1 || day > 31 || year < 1900 || year > 9999) {
        bad("date", "not a valid dd,mm,yyyy");
        continue;
      }
      e.kind = Kind::kZda;
      e.day = DaysFromCivil(year, month, day);
      if (!have_zda || e.day < track.first_zda_day) track.first_zda_day = e.day;
      have_zda = true;
    } else if (type == "GGA") {
      e.kind = Kind::kGga;
      if (f.size() < 12 || !ParseTimeOfDay(f[1], &e.tod)) {
        bad("time", "not hhmmss.ss");
        continue;
      }
      int quality = 0;
      if (!ParseInt(f[6], &quality)) {
        bad("fix quality", "not an integer '" + f[6] + "'");
        continue;
      }
      e.fix = quality != 0;
      if (e.fix) {
        double altitude = 0.0, separation = 0.0;
        if (!ParseLatLon(f[2], f[3], 2, &e.position.lat_deg)) {
          bad("latitude", "'" + f[2] + "," + f[3] + "' is not ddmm.mmmm,N|S");
          continue;
        }
        if (!ParseLatLon(f[4], f[5], 3, &e.position.lon_deg)) {
          bad("longitude", "'" + f[4] + "," + f[5] + "' is not dddmm.mmmm,E|W");
          continue;
        }
        if (!ParseDouble(f[9], &altitude)) {
          bad("altitude", "not a number '" + f[9] + "'");
          continue;
        }
        if (!ParseDouble(f[11], &separation)) {
          bad("geoid separation", "not a number '" + f[11] + "'");
          continue;
        }
        e.position.height_m = altitude + separation;
      }
    } else if (type == "HDT") {
      e.kind = Kind::kHdt;
      if (f.size() < 2 || !ParseDouble(f[1], &e.heading)) {
        bad("heading", "not a number");
        continue;
      }
    } else if (type == "PASHR") {
      e.kind = Kind::kPashr;
      if (f.size() < 6 || !ParseTimeOfDay(f[1], &e.tod)) {
        bad("time", "not hhmmss.sss");
        continue;
      }
      if (!ParseDouble(f[2], &e.heading)) {
        bad("heading", "not a number '" + f[2] + "'");
        continue;
      }
      if (!ParseDouble(f[4], &e.roll) || std::fabs(e.roll) > 180.0) {
        bad("roll", "not a number in [-180, 180] '" + f[4] + "'");
        continue;
      }
      if (!ParseDouble(f[5], &e.pitch) || std::fabs(e.pitch) > 90.0) {
        bad("pitch", "not a number in [-90, 90] '" + f[5] + "'");
        continue;
      }
    } else {
      track.skipped.Add("nmea_sentence_not_used", at + ": " + address + " (read: ZDA, GGA, HDT, PASHR)");
      continue;
    }
    events.push_back(e);
  }
  track.lines = line_number;
  if (!have_zda) {
    throw InputError(InputErrorMessage(source, 0, "ZDA", "no valid $--ZDA sentence: the date is unknown"));
  }
  // Date the events: the latest ZDA before each (the first ZDA for those
  // before any), moved by a day when that brings it nearer.
  const Event* zda = nullptr;
  for (const Event& e : events) {
    if (e.kind == Kind::kZda) {
      zda = &e;
      break;
    }
  }
  bool have_time = false;
  double last_time = 0.0;
  for (const Event& e : events) {
    const std::string at = source + ":" + std::to_string(e.line);
    double utc = 0.0;
    if (e.kind == Kind::kZda) {
      zda = &e;
      utc = e.day * kDayS + e.tod;
    } else if (e.kind != Kind::kHdt) {
      const double reference = zda->day * kDayS + zda->tod;
      utc = zda->day * kDayS + e.tod;
      if (utc - reference > kDayS / 2) utc -= kDayS;
      if (utc - reference < -kDayS / 2) utc += kDayS;
    }
    switch (e.kind) {
      case Kind::kZda:
        have_time = true;
        last_time = utc;
        break;
      case Kind::kGga:
        have_time = true;
        last_time = utc;
        if (!e.fix) {
          track.skipped.Add("gga_no_fix", at + ": GGA fix quality: 0 (no fix)");
        } else if (!Increasing(track.positions, utc)) {
          track.skipped.Add("nav_time_not_increasing", at + ": GGA time: not after the previous GGA's");
        } else {
          track.positions.push_back({utc, e.position, e.line});
        }
        break;
      case Kind::kHdt:
        if (!have_time) {
          track.skipped.Add("hdt_without_time", at + ": HDT before any GGA or ZDA: it has no time");
        } else if (!Increasing(track.headings, last_time)) {
          track.skipped.Add("nav_time_not_increasing", at + ": HDT time: not after the previous HDT's");
        } else {
          track.headings.push_back({last_time, Wrap360(e.heading), e.line});
        }
        break;
      case Kind::kPashr:
        if (!Increasing(track.attitudes, utc)) {
          track.skipped.Add("nav_time_not_increasing", at + ": PASHR time: not after the previous PASHR's");
        } else {
          track.attitudes.push_back(
              {utc, Wrap360(e.heading), e.pitch, options.pashr_roll_sign * e.roll, e.line});
        }
        break;
    }
  }
  return track;
}

NavTrack ReadNmea(const std::string& path, const NmeaOptions& options) {
  RequireRegularFile(path, "an NMEA log");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(InputErrorMessage(path, 0, "", "cannot open"));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(InputErrorMessage(path, 0, "", "read error"));
  return ParseNmea(path, text.str(), options);
}

PoseAt InterpolatePose(const NavTrack& track, double utc_s, double max_gap_s) {
  PoseAt pose;
  size_t i = 0;
  double w = 0.0;
  pose.position_status = Bracket(track.positions, utc_s, max_gap_s, &i, &w);
  if (pose.position_status == NavStatus::kOk) {
    const Geodetic& a = track.positions[i].position;
    const Geodetic& b = track.positions[std::min(i + 1, track.positions.size() - 1)].position;
    Geodetic g;
    g.lat_deg = Lerp(a.lat_deg, b.lat_deg, w);
    g.lon_deg = LerpAngle(a.lon_deg, b.lon_deg, w);
    if (g.lon_deg > 180.0) g.lon_deg -= 360.0;
    if (g.lon_deg <= -180.0) g.lon_deg += 360.0;
    g.height_m = Lerp(a.height_m, b.height_m, w);
    pose.position = g;
  }
  if (Bracket(track.headings, utc_s, max_gap_s, &i, &w) == NavStatus::kOk) {
    const auto& a = track.headings[i];
    const auto& b = track.headings[std::min(i + 1, track.headings.size() - 1)];
    pose.heading_deg = Wrap360(LerpAngle(a.heading_deg, b.heading_deg, w));
  }
  pose.attitude_status = Bracket(track.attitudes, utc_s, max_gap_s, &i, &w);
  if (pose.attitude_status == NavStatus::kOk) {
    const auto& a = track.attitudes[i];
    const auto& b = track.attitudes[std::min(i + 1, track.attitudes.size() - 1)];
    NavAttitude att;
    att.utc_s = utc_s;
    att.heading_deg = Wrap360(LerpAngle(a.heading_deg, b.heading_deg, w));
    att.pitch_deg = LerpAngle(a.pitch_deg, b.pitch_deg, w);
    att.roll_deg = LerpAngle(a.roll_deg, b.roll_deg, w);
    pose.attitude = att;
  }
  return pose;
}

std::string NmeaText(const std::vector<NavSample>& samples, const NmeaOptions& options) {
  std::string out;
  for (const NavSample& s : samples) {
    int64_t day = 0;
    const std::string time2 = TimeText(s.utc_s, 2, &day);
    int year = 0, month = 0, dd = 0;
    CivilFromDays(day, &year, &month, &dd);
    char date[32];
    std::snprintf(date, sizeof date, "%02d,%02d,%04d", dd, month, year);
    out += NmeaSentence("GPZDA," + time2 + "," + date + ",00,00") + "\r\n";
    out += NmeaSentence("GPGGA," + time2 + "," + LatLonText(s.position.lat_deg, 2) + "," +
                        LatLonText(s.position.lon_deg, 3) + ",1,12,1.0," + Fixed(s.position.height_m, 2) +
                        ",M,0.00,M,,") +
           "\r\n";
    std::string heading = Fixed(Wrap360(s.heading_deg), 2);
    if (heading == "360.00") heading = "0.00";
    out += NmeaSentence("GPHDT," + heading + ",T") + "\r\n";
    if (s.has_attitude) {
      int64_t unused = 0;
      out += NmeaSentence("PASHR," + TimeText(s.utc_s, 3, &unused) + "," + heading + ",T," +
                          Fixed(s.roll_deg / options.pashr_roll_sign, 2) + "," + Fixed(s.pitch_deg, 2) +
                          ",0.00,,,,1,1") +
             "\r\n";
    }
  }
  return out;
}

}  // namespace radreg
