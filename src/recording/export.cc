#include "recording/export.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include <glog/logging.h>

#include "data/plot.h"
#include "data/reference.h"
#include "geodesy/geodesy.h"
#include "io/atomic_file.h"
#include "util/input_error.h"
#include "io/plot_log.h"
#include "io/reference_io.h"
#include "model/angles.h"
#include "recording/asterix.h"
#include "recording/nmea.h"
#include "recording/pcap.h"

namespace radreg {
namespace {

constexpr size_t kMaxBlockOctets = 1400;  // one data block per datagram, below an Ethernet MTU
constexpr uint16_t kAsterixPort = 8600;   // Wireshark's default ASTERIX port
constexpr uint32_t kDestinationIp = 0xEFFF3001;  // 239.255.48.1
constexpr double kSecondsPerDay = 86400.0;
constexpr double kMaxNavGapS = 2.0;

// SPEC §7: EPU (m) by NACp 11..1, VEPU (m) by GVA 2..1.
const std::vector<std::pair<int, double>> kEpuByNacp = {{11, 3.0},   {10, 10.0},  {9, 30.0},   {8, 92.6},
                                                         {7, 185.2},  {6, 555.6},  {5, 926.0},  {4, 1852.0},
                                                         {3, 3704.0}, {2, 7408.0}, {1, 18520.0}};
const std::vector<std::pair<int, double>> kVepuByGva = {{2, 45.0}, {1, 150.0}};

int BestCategory(const std::vector<std::pair<int, double>>& table, double bound_m) {
  for (const auto& [category, limit] : table) {
    if (limit >= bound_m) return category;
  }
  return 0;
}

bool IsDigits(const std::string& s, int base) {
  if (s.empty()) return false;
  for (const char c : s) {
    const bool ok = base == 8 ? (c >= '0' && c <= '7') : base == 10 ? (c >= '0' && c <= '9') : std::isxdigit(static_cast<unsigned char>(c));
    if (!ok) return false;
  }
  return true;
}

// b - a in degrees, wrapped to (-180, 180].
double AngleDiffDeg(double a, double b) {
  double d = std::fmod(b - a, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

// A platform record of the plot log (one per distinct stamp of a radar).
struct PlatformRecord {
  double time_s;
  Geodetic position;
  ReportedAttitude attitude;
};

// The platform at time t (run time): position on the cubic Hermite curve
// through the records, attitude linear between them; linear beyond the ends.
NavSample SampleAt(const std::vector<PlatformRecord>& r, double t, double epoch_utc_s, bool unstabilised) {
  size_t i = 0;
  if (r.size() >= 2) {
    const auto it = std::upper_bound(r.begin(), r.end(), t, [](double v, const PlatformRecord& p) { return v < p.time_s; });
    const size_t k = static_cast<size_t>(it - r.begin());  // first record after t
    i = k == 0 ? 0 : std::min(k - 1, r.size() - 2);
  }
  const PlatformRecord& a = r[i];
  const PlatformRecord& b = r[std::min(i + 1, r.size() - 1)];
  const double span = b.time_s - a.time_s;
  const double w = span > 0.0 ? (t - a.time_s) / span : 0.0;
  auto lerp = [w](double x, double y) { return x + w * (y - x); };
  auto lerp_angle_deg = [w](double x, double y) {
    double d = std::fmod(y - x, 360.0);
    if (d > 180.0) d -= 360.0;
    if (d <= -180.0) d += 360.0;
    return x + w * d;
  };
  NavSample s;
  s.utc_s = epoch_utc_s + t;
  s.position.lat_deg = lerp(a.position.lat_deg, b.position.lat_deg);
  s.position.lon_deg = lerp_angle_deg(a.position.lon_deg, b.position.lon_deg);
  s.position.height_m = lerp(a.position.height_m, b.position.height_m);
  if (r.size() >= 3 && w > 0.0 && w < 1.0) {
    // Between two records: the cubic Hermite curve through them with the
    // Catmull-Rom tangents of their neighbours (non-uniform spacing), which
    // follows a ship's smooth track far closer than the chord.
    const size_t i0 = i == 0 ? 0 : i - 1, i3 = std::min(i + 2, r.size() - 1);
    const auto tangent = [&](size_t lo, size_t hi, auto get) { return (get(r[hi]) - get(r[lo])) / (r[hi].time_s - r[lo].time_s); };
    const double h = span, s2 = w * w, s3 = s2 * w;
    const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + w, h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
    // Longitudes unwrapped relative to record i.
    const double lon0 = a.position.lon_deg;
    const auto lon = [&](const PlatformRecord& p) { return lon0 + AngleDiffDeg(lon0, p.position.lon_deg); };
    const auto lat = [](const PlatformRecord& p) { return p.position.lat_deg; };
    const auto height = [](const PlatformRecord& p) { return p.position.height_m; };
    const auto hermite = [&](auto get) {
      const double m1 = tangent(i0, i + 1, get), m2 = tangent(i, i3, get);
      return h00 * get(a) + h10 * h * m1 + h01 * get(b) + h11 * h * m2;
    };
    s.position.lat_deg = hermite(lat);
    s.position.lon_deg = hermite(lon);
    s.position.height_m = hermite(height);
  }
  if (s.position.lon_deg > 180.0) s.position.lon_deg -= 360.0;
  if (s.position.lon_deg <= -180.0) s.position.lon_deg += 360.0;
  if (unstabilised) {
    s.has_attitude = true;
    s.heading_deg = lerp_angle_deg(RadToDeg(a.attitude.heading), RadToDeg(b.attitude.heading));
    s.pitch_deg = lerp_angle_deg(RadToDeg(a.attitude.pitch), RadToDeg(b.attitude.pitch));
    s.roll_deg = lerp_angle_deg(RadToDeg(a.attitude.roll), RadToDeg(b.attitude.roll));
  } else {
    // Course over ground of the segment (a stand-in for the ship's heading).
    const double north = b.position.lat_deg - a.position.lat_deg;
    double east = b.position.lon_deg - a.position.lon_deg;
    if (east > 180.0) east -= 360.0;
    if (east < -180.0) east += 360.0;
    east *= std::cos(DegToRad(s.position.lat_deg));
    s.heading_deg = north == 0.0 && east == 0.0 ? 0.0 : RadToDeg(std::atan2(east, north));
  }
  return s;
}

// Distance (m) between two geodetic points, through ECEF (GeographicLib).
double DistanceM(const Geodetic& a, const Geodetic& b) {
  return (EcefFromGeodetic(b) - EcefFromGeodetic(a)).norm();
}

double AbsAngleDiffDeg(double a, double b) {
  double d = std::fmod(b - a, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return std::fabs(d);
}

// Time of day (1/128 s) and day offset of a run time rounded to 1/128 s.
void QuantiseTime(double time_s, double* quantised_s, uint32_t* tod_128) {
  const long long ticks = std::llround(time_s * 128.0);
  *quantised_s = ticks / 128.0;
  const long long per_day = 86400LL * 128;
  long long t = ticks % per_day;
  if (t < 0) t += per_day;
  *tod_128 = static_cast<uint32_t>(t);
}

int64_t Nanoseconds(double utc_s) { return std::llround(utc_s * 1e9); }

std::string Hex6(uint32_t a) {
  std::ostringstream s;
  s << std::uppercase << std::hex << std::setw(6) << std::setfill('0') << a;
  return s.str();
}

// The records of one instant packed into data blocks of at most
// kMaxBlockOctets (3 octets of CAT and LEN each), then sent as one UDP
// datagram per block.
class BlockPacker {
 public:
  void Add(std::vector<uint8_t> record) {
    if (octets_ + record.size() > kMaxBlockOctets) {
      blocks_.emplace_back();
      octets_ = 3;
    }
    octets_ += record.size();
    blocks_.back().push_back(std::move(record));
  }
  void Emit(int category, int64_t time_ns, uint32_t src_ip, std::vector<UdpDatagram>* datagrams) const {
    for (const auto& block : blocks_) {
      UdpDatagram d;
      d.time_ns = time_ns;
      d.src_ip = src_ip;
      d.dst_ip = kDestinationIp;
      d.src_port = d.dst_port = kAsterixPort;
      d.payload = AsterixBlock(category, block);
      datagrams->push_back(std::move(d));
    }
  }

 private:
  std::vector<std::vector<std::vector<uint8_t>>> blocks_ = std::vector<std::vector<std::vector<uint8_t>>>(1);
  size_t octets_ = 3;
};

}  // namespace

uint32_t ModeSAddressOfId(const std::string& id, bool* ok) {
  *ok = id.size() == 8 && id.compare(0, 2, "S:") == 0 && IsDigits(id.substr(2), 16);
  return *ok ? static_cast<uint32_t>(std::stoul(id.substr(2), nullptr, 16)) : 0;
}

uint16_t Mode3aOfId(const std::string& id, bool* ok) {
  *ok = false;
  if (id.size() < 6 || id.compare(0, 2, "A:") != 0 || !IsDigits(id.substr(2, 4), 8)) return 0;
  if (id.size() > 6 && !(id[6] == '.' && IsDigits(id.substr(7), 10))) return 0;
  *ok = true;
  return static_cast<uint16_t>(std::stoul(id.substr(2, 4), nullptr, 8));
}

std::vector<RadarSource> ParseRadarSources(const std::string& text) {
  std::vector<RadarSource> out;
  std::stringstream list(text);
  std::string entry;
  while (std::getline(list, entry, ',')) {
    const size_t eq = entry.find('='), slash = entry.find('/');
    const auto bad = [&](const std::string& what) {
      throw InputError("--radar: '" + entry + "': " + what + " (expected ID=SAC/SIC, e.g. R1=25/1)");
    };
    if (eq == std::string::npos || slash == std::string::npos || slash < eq || eq == 0) bad("malformed");
    RadarSource s;
    s.radar = entry.substr(0, eq);
    const std::string sac = entry.substr(eq + 1, slash - eq - 1), sic = entry.substr(slash + 1);
    if (!IsDigits(sac, 10) || !IsDigits(sic, 10) || sac.size() > 3 || sic.size() > 3) bad("SAC and SIC are decimal");
    s.sac = std::stoi(sac);
    s.sic = std::stoi(sic);
    if (s.sac > 255 || s.sic > 255) bad("SAC and SIC are 0..255");
    for (const RadarSource& o : out) {
      if (o.radar == s.radar) bad("radar " + s.radar + " named twice");
    }
    out.push_back(s);
  }
  if (out.empty()) throw InputError("--radar: no radar given (expected ID=SAC/SIC,...)");
  return out;
}

int64_t ParseDate(const std::string& text) {
  int y = 0, m = 0, d = 0;
  char tail = 0;
  if (text.size() != 10 || std::sscanf(text.c_str(), "%4d-%2d-%2d%c", &y, &m, &d, &tail) != 3 || text[4] != '-' ||
      text[7] != '-' || m < 1 || m > 12 || d < 1 || d > 31) {
    throw InputError("--date: '" + text + "' is not a date YYYY-MM-DD");
  }
  const int64_t days = DaysFromCivil(y, m, d);
  int yy = 0, mm = 0, dd = 0;
  CivilFromDays(days, &yy, &mm, &dd);
  if (yy != y || mm != m || dd != d) throw InputError("--date: '" + text + "' is not a date of the calendar");
  return days;
}

void ExportRun(const ExportOptions& options, std::ostream& summary) {
  namespace fs = std::filesystem;
  const std::string plots_path = (fs::path(options.run_dir) / "plots.csv").string();
  const std::string reference_path = (fs::path(options.run_dir) / "reference.csv").string();
  const PlotLog log = ReadPlotLog(plots_path);
  ReferenceLog reference;
  const bool has_reference = fs::exists(reference_path);
  if (has_reference) reference = ReadReferenceLog(reference_path);
  const double epoch_utc_s = static_cast<double>(ParseDate(options.date)) * kSecondsPerDay;
  if (!(options.earth_radius_factor > 0.0) || !std::isfinite(options.earth_radius_factor)) {
    throw InputError("--earth_radius_factor: must be > 0");
  }

  // Radars: every radar of the log needs a source, every source a radar.
  std::vector<RadarSource> source_of(log.radar_ids.size());
  std::set<std::pair<int, int>> codes;
  for (const RadarSource& s : options.radars) {
    const int index = log.RadarIndex(s.radar);
    if (index < 0) throw InputError("--radar: " + s.radar + " has no plots in " + plots_path);
    if (!codes.insert({s.sac, s.sic}).second) {
      throw InputError("--radar: SAC/SIC " + std::to_string(s.sac) + "/" + std::to_string(s.sic) +
                       " given to two radars");
    }
    source_of[static_cast<size_t>(index)] = s;
  }
  for (size_t i = 0; i < log.radar_ids.size(); ++i) {
    if (source_of[i].radar.empty()) {
      throw InputError("--radar: radar " + log.radar_ids[i] + " of " + plots_path + " has no SAC/SIC");
    }
  }

  // Addresses: S: targets keep theirs; reference targets without one get
  // the lowest free ones, in order of first report.
  std::map<std::string, uint32_t> address_of;
  std::set<uint32_t> used_addresses;
  auto note_address = [&](const std::string& id) {
    bool ok = false;
    const uint32_t a = ModeSAddressOfId(id, &ok);
    if (ok) {
      address_of[id] = a;
      used_addresses.insert(a);
    }
  };
  for (const std::string& id : log.target_ids) note_address(id);
  for (const ReferenceReport& r : reference.reports) note_address(r.target);
  uint32_t next_address = 1;
  for (const ReferenceReport& r : reference.reports) {
    if (address_of.count(r.target)) continue;
    while (used_addresses.count(next_address)) ++next_address;
    address_of[r.target] = next_address;
    used_addresses.insert(next_address++);
  }

  // Track numbers per radar.
  std::vector<std::map<int, uint16_t>> track_of(log.radar_ids.size());  // radar -> target index -> number
  for (size_t radar = 0; radar < log.radar_ids.size(); ++radar) {
    std::set<uint16_t> used;
    std::set<int> explicit_number;  // targets "<radar>:T<n>" that keep n
    std::vector<int> order;
    for (const Plot& p : log.plots) {
      if (p.radar != static_cast<int>(radar) || track_of[radar].count(p.target)) continue;
      track_of[radar][p.target] = 0;
      order.push_back(p.target);
      const std::string& id = log.target_ids[static_cast<size_t>(p.target)];
      const std::string prefix = log.radar_ids[radar] + ":T";
      if (id.compare(0, prefix.size(), prefix) == 0 && IsDigits(id.substr(prefix.size()), 10) &&
          id.size() - prefix.size() <= 4) {
        const int n = std::stoi(id.substr(prefix.size()));
        if (n <= 4095 && !used.count(static_cast<uint16_t>(n))) {
          track_of[radar][p.target] = static_cast<uint16_t>(n);
          used.insert(static_cast<uint16_t>(n));
          explicit_number.insert(p.target);
        }
      }
    }
    uint16_t next = 1;
    for (const int target : order) {
      if (explicit_number.count(target)) continue;
      while (used.count(next)) ++next;
      if (next > 4095) {
        throw InputError(plots_path + ": radar " + log.radar_ids[radar] +
                         ": more than 4095 targets (I048/161 has 12 bits)");
      }
      track_of[radar][target] = next;
      used.insert(next++);
    }
  }

  // Navigation per radar: the plot log's platform records, resampled at
  // whole seconds, written, and read back as the import will read them.
  std::vector<NavTrack> tracks(log.radar_ids.size());
  std::vector<std::string> nmea_text(log.radar_ids.size());
  std::vector<bool> unstabilised(log.radar_ids.size(), false);
  for (size_t radar = 0; radar < log.radar_ids.size(); ++radar) {
    std::vector<PlatformRecord> records;
    bool any_stabilised = false;
    for (const Plot& p : log.plots) {
      if (p.radar != static_cast<int>(radar)) continue;
      if (p.attitude.stabilized) {
        any_stabilised = true;
      } else {
        unstabilised[radar] = true;
      }
      records.push_back({p.time_s, p.radar_position, p.attitude});
    }
    if (any_stabilised && unstabilised[radar]) {
      throw InputError(plots_path + ": radar " + log.radar_ids[radar] +
                       ": plots with and without heading/pitch/roll (one platform is either stabilised or not)");
    }
    std::stable_sort(records.begin(), records.end(),
                     [](const PlatformRecord& a, const PlatformRecord& b) { return a.time_s < b.time_s; });
    records.erase(std::unique(records.begin(), records.end(),
                              [](const PlatformRecord& a, const PlatformRecord& b) { return a.time_s == b.time_s; }),
                  records.end());
    // Whole seconds covering every stamp, raw and rounded to 1/128 s.
    const double first = std::floor(std::min(records.front().time_s, std::round(records.front().time_s * 128.0) / 128.0));
    const double last = std::ceil(std::max(records.back().time_s, std::round(records.back().time_s * 128.0) / 128.0));
    std::vector<NavSample> samples;
    for (double t = first; t <= last; t += 1.0) samples.push_back(SampleAt(records, t, epoch_utc_s, unstabilised[radar]));
    nmea_text[radar] = NmeaText(samples);
    const std::string nmea_path = (fs::path(options.out_dir) / (log.radar_ids[radar] + ".nmea")).string();
    tracks[radar] = ParseNmea(nmea_path, nmea_text[radar]);
    CHECK_EQ(tracks[radar].skipped.Total(), 0) << "the NMEA writer wrote what its reader skips";
  }

  // CAT048 records, datagrams by (radar, stamp).
  std::vector<UdpDatagram> datagrams;
  double max_position_deviation_m = 0.0, max_attitude_deviation_deg = 0.0;
  size_t i = 0;
  while (i < log.plots.size()) {
    size_t j = i;
    while (j < log.plots.size() && log.plots[j].radar == log.plots[i].radar &&
           log.plots[j].time_s == log.plots[i].time_s) {
      ++j;
    }
    const size_t radar = static_cast<size_t>(log.plots[i].radar);
    const RadarSource& source = source_of[radar];
    BlockPacker blocks;
    for (size_t k = i; k < j; ++k) {
      const Plot& p = log.plots[k];
      const std::string at = plots_path + ":" + std::to_string(p.line);
      Cat048Report r;
      r.has_source = true;
      r.sac = static_cast<uint8_t>(source.sac);
      r.sic = static_cast<uint8_t>(source.sic);
      double stamp_q = 0.0;
      r.has_time = true;
      QuantiseTime(p.time_s, &stamp_q, &r.time_of_day_128);
      r.has_descriptor = true;
      r.typ = 1;  // single PSR detection
      r.sim = true;
      const long long rho = std::llround(p.measured.range / kMetresPerNauticalMile * 256.0);
      if (rho < 0 || rho > 65535) {
        throw InputError(at + ": range_m: " + FormatDouble(p.measured.range) +
                         " m is beyond I048/040's 256 NM (474 km)");
      }
      r.has_polar = true;
      r.rho_256 = static_cast<uint16_t>(rho);
      r.theta_16 = static_cast<uint16_t>(std::llround(RadToDeg(p.measured.azimuth) / 360.0 * 65536.0) & 0xFFFF);
      const PoseAt pose = InterpolatePose(tracks[radar], epoch_utc_s + stamp_q, kMaxNavGapS);
      CHECK(pose.position) << "the written navigation covers every stamp";
      const double height_m =
          HeightFromElevation(Cat048RangeM(r), p.measured.elevation, pose.position->height_m,
                              options.earth_radius_factor);
      const long long height = std::llround(height_m / (25.0 * kMetresPerFoot));
      if (height < -8192 || height > 8191) {
        throw InputError(at + ": elevation_deg: the 3-D height " + FormatDouble(height_m) +
                         " m is beyond I048/110's +-204800 ft");
      }
      r.has_height = true;
      r.height_25ft = static_cast<int16_t>(height);
      const std::string& id = log.target_ids[static_cast<size_t>(p.target)];
      bool ok = false;
      const uint16_t code = Mode3aOfId(id, &ok);
      if (ok) {
        r.has_mode3a = true;
        r.mode3a = code;
      }
      const auto address = address_of.find(id);
      if (address != address_of.end()) {
        r.has_address = true;
        r.address = address->second;
      }
      r.has_track = true;
      r.track = track_of[radar].at(p.target);
      // The resampled navigation at the raw stamp against the log's record.
      const PoseAt raw = InterpolatePose(tracks[radar], epoch_utc_s + p.time_s, kMaxNavGapS);
      CHECK(raw.position);
      max_position_deviation_m = std::max(max_position_deviation_m, DistanceM(*raw.position, p.radar_position));
      if (unstabilised[radar]) {
        CHECK(raw.attitude);
        max_attitude_deviation_deg = std::max(
            {max_attitude_deviation_deg, AbsAngleDiffDeg(raw.attitude->heading_deg, RadToDeg(p.attitude.heading)),
             AbsAngleDiffDeg(raw.attitude->pitch_deg, RadToDeg(p.attitude.pitch)),
             AbsAngleDiffDeg(raw.attitude->roll_deg, RadToDeg(p.attitude.roll))});
      }
      blocks.Add(EncodeCat048Record(r));
    }
    blocks.Emit(48, Nanoseconds(epoch_utc_s + log.plots[i].time_s),
                0x0A000000u | static_cast<uint32_t>(source.sac) << 8 | static_cast<uint32_t>(source.sic), &datagrams);
    i = j;
  }

  // CAT021 records, datagrams by report time.
  long nacp_zero = 0, gva_zero = 0;
  std::map<int, long> nacp_count, gva_count;
  i = 0;
  while (i < reference.reports.size()) {
    size_t j = i;
    while (j < reference.reports.size() && reference.reports[j].time_s == reference.reports[i].time_s) ++j;
    BlockPacker blocks;
    for (size_t k = i; k < j; ++k) {
      const ReferenceReport& rep = reference.reports[k];
      const std::string at = reference_path + ":" + std::to_string(rep.line);
      Cat021Report r;
      r.has_source = true;
      r.has_descriptor = true;
      r.atp = 0;
      r.sim = true;
      double unused = 0.0;
      r.has_time_position = true;
      QuantiseTime(rep.time_s, &unused, &r.time_position_128);
      r.has_position_hr = true;
      r.lat_hr = static_cast<int32_t>(std::llround(rep.position.lat_deg / 180.0 * 1073741824.0));
      double lon = std::fmod(rep.position.lon_deg, 360.0);
      if (lon >= 180.0) lon -= 360.0;
      if (lon < -180.0) lon += 360.0;
      const long long lon_hr = std::llround(lon / 180.0 * 1073741824.0);
      r.lon_hr = static_cast<int32_t>(lon_hr >= 1073741824LL ? lon_hr - 2147483648LL : lon_hr);
      const long long height = std::llround(rep.position.height_m / kMetresPerFoot / 6.25);
      if (height < -32768 || height > 32767) {
        throw InputError(at + ": height_m: " + FormatDouble(rep.position.height_m) +
                         " m is beyond I021/140's +-204800 ft");
      }
      r.has_geometric_height = true;
      r.geometric_height = static_cast<int16_t>(height);
      r.has_address = true;
      r.address = address_of.at(rep.target);
      r.has_quality = r.has_nacp = r.has_gva = true;
      r.nacp = static_cast<uint8_t>(BestCategory(kEpuByNacp, 2.448 * rep.sigma_horizontal_m));
      r.gva = static_cast<uint8_t>(BestCategory(kVepuByGva, 1.96 * rep.sigma_vertical_m));
      ++nacp_count[r.nacp];
      ++gva_count[r.gva];
      if (r.nacp == 0) ++nacp_zero;
      if (r.gva == 0) ++gva_zero;
      blocks.Add(EncodeCat021Record(r));
    }
    blocks.Emit(21, Nanoseconds(epoch_utc_s + reference.reports[i].time_s), 0x0A000000u, &datagrams);
    i = j;
  }
  std::stable_sort(datagrams.begin(), datagrams.end(),
                   [](const UdpDatagram& a, const UdpDatagram& b) { return a.time_ns < b.time_ns; });
  for (size_t k = 0; k < datagrams.size(); ++k) datagrams[k].frame = static_cast<long>(k + 1);

  // Everything is built: write.
  EnsureDirectory(options.out_dir);
  const std::string capture_path = (fs::path(options.out_dir) / "capture.pcap").string();
  WritePcap(capture_path, datagrams);
  for (size_t radar = 0; radar < log.radar_ids.size(); ++radar) {
    WriteFileAtomically(tracks[radar].source, [&](std::ostream& out) { out << nmea_text[radar]; });
  }

  // Summary.
  summary << "exported " << options.run_dir << " to " << options.out_dir << " (run time 0 = " << options.date
          << " 00:00:00 UTC)\n";
  summary << "  capture.pcap: " << datagrams.size() << " UDP datagrams to 239.255.48.1:" << kAsterixPort << ", "
          << log.plots.size() << " CAT048 records";
  if (has_reference) summary << ", " << reference.reports.size() << " CAT021 records (SAC 0 SIC 0)";
  summary << "\n";
  for (size_t radar = 0; radar < log.radar_ids.size(); ++radar) {
    summary << "  " << log.radar_ids[radar] << " (SAC " << source_of[radar].sac << " SIC " << source_of[radar].sic
            << "): " << log.radar_ids[radar] << ".nmea, " << tracks[radar].positions.size()
            << " s of ZDA/GGA/HDT" << (unstabilised[radar] ? "/PASHR" : "") << "; tracks";
    for (const auto& [target, number] : track_of[radar]) {
      summary << " " << log.target_ids[static_cast<size_t>(target)] << "=" << number;
    }
    summary << "\n";
  }
  for (const auto& [id, address] : address_of) summary << "  " << id << ": address " << Hex6(address) << "\n";
  if (has_reference) {
    summary << "  CAT021 NACp";
    for (const auto& [category, n] : nacp_count) summary << " " << category << ": " << n;
    summary << ", GVA";
    for (const auto& [category, n] : gva_count) summary << " " << category << ": " << n;
    summary << "\n";
    if (nacp_zero > 0 || gva_zero > 0) {
      LOG(WARNING) << nacp_zero << " reports too coarse for NACp 1 and " << gva_zero
                   << " for GVA 1 were written with 0: an import skips them";
    }
  }
  summary << "  navigation resampled at whole seconds: largest deviation at a plot's stamp "
          << FormatDouble(std::round(max_position_deviation_m * 1000.0) / 1000.0) << " m";
  if (max_attitude_deviation_deg > 0.0) {
    summary << ", " << FormatDouble(std::round(max_attitude_deviation_deg * 1000.0) / 1000.0) << " deg of attitude";
  }
  summary << "\n";
}

}  // namespace radreg
