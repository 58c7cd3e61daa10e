#include "recording/import.h"

#include <glog/logging.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numeric>
#include <unordered_map>
#include <sstream>

#include "geodesy/geodesy.h"
#include "io/atomic_file.h"
#include "io/csv_util.h"
#include "util/input_error.h"
#include "io/plot_log.h"
#include "io/reference_io.h"
#include "model/angles.h"
#include "recording/asterix.h"
#include "recording/association.h"
#include "recording/nmea.h"
#include "recording/pcap.h"

namespace radreg {
namespace {

namespace fs = std::filesystem;
using ordered_json = nlohmann::ordered_json;

constexpr double kSecondsPerDay = 86400.0;

// Wall time of the import's phases, logged at --v=1.
class PhaseClock {
 public:
  void Lap(const char* phase) {
    const auto now = std::chrono::steady_clock::now();
    VLOG(1) << "import: " << phase << " " << std::chrono::duration<double>(now - last_).count() << " s";
    last_ = now;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

// EPU (m) by NACp and VEPU (m) by GVA (SPEC §7, DO-260B); 0: unusable.
double EpuOfNacp(int nacp) {
  static const double kEpu[12] = {0, 18520, 7408, 3704, 1852, 926, 555.6, 185.2, 92.6, 30, 10, 3};
  return nacp >= 1 && nacp <= 11 ? kEpu[nacp] : 0.0;
}
double VepuOfGva(int gva) { return gva == 1 ? 150.0 : gva == 2 ? 45.0 : 0.0; }

// UTC seconds since 1970 of a time of day, on the day nearest the frame's
// timestamp.
double UtcNearFrame(double time_of_day_s, int64_t frame_ns) {
  const double frame_s = static_cast<double>(frame_ns) * 1e-9;
  const double day = std::round((frame_s - time_of_day_s) / kSecondsPerDay);
  return day * kSecondsPerDay + time_of_day_s;
}

std::string Hex6(uint32_t address) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%06X", address & 0xFFFFFFu);
  return buf;
}
std::string Octal4(uint16_t code) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04o", code & 0xFFFu);
  return buf;
}

// A record and where it was: capture `capture` (index in --asterix), its
// frame `frame` (messages say "<file>: frame <n>", made only when needed).
struct Record048 {
  Cat048Report r;
  int64_t frame_ns = 0;
  int capture = 0;
  long frame = 0;
};
struct Record021 {
  Cat021Report r;
  int64_t frame_ns = 0;
  int capture = 0;
  long frame = 0;
};

}  // namespace

std::vector<std::pair<std::string, std::string>> ParseNavSources(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> out;
  std::stringstream list(text);
  std::string entry;
  while (std::getline(list, entry, ',')) {
    const size_t eq = entry.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == entry.size()) {
      throw InputError("--nav: '" + entry + "': malformed (expected ID=FILE, e.g. R1=ship1.nmea)");
    }
    const std::string radar = entry.substr(0, eq);
    for (const auto& o : out) {
      if (o.first == radar) throw InputError("--nav: radar " + radar + " named twice");
    }
    out.emplace_back(radar, entry.substr(eq + 1));
  }
  if (out.empty()) throw InputError("--nav: no navigation given (expected ID=FILE,...)");
  return out;
}

ImportedSortie ImportRecording(const ImportOptions& options) {
  if (!(options.earth_radius_factor > 0.0) || !std::isfinite(options.earth_radius_factor)) {
    throw InputError("--earth_radius_factor: must be > 0");
  }
  if (!(options.max_nav_gap_s > 0.0) || !std::isfinite(options.max_nav_gap_s)) {
    throw InputError("--max_nav_gap_s: must be > 0");
  }
  if (options.pashr_roll_sign != 1.0 && options.pashr_roll_sign != -1.0) {
    throw InputError("--pashr_roll_sign: must be -1 or 1");
  }
  for (const double s : {options.adsb_sigma_h_m, options.adsb_sigma_v_m}) {
    if (!(s >= 0.0) || !std::isfinite(s) || (s > 0 && (s < 1e-6 || s > 1e7))) {
      throw InputError("--adsb_sigma_h_m/--adsb_sigma_v_m: must be in [1e-6, 1e7] m (or 0: not given)");
    }
  }
  if (options.captures.empty()) throw InputError("--asterix: no capture given");

  // Radars, their sources and navigation.
  const size_t n_radars = options.radars.size();
  std::vector<std::string> radar_ids;
  std::map<std::pair<int, int>, int> radar_of_source;
  for (const RadarSource& s : options.radars) {
    if (!IsIdentifier(s.radar)) {
      throw InputError("--radar: radar id " + Quoted(s.radar) + " is not an identifier ([A-Za-z0-9_.-]+)");
    }
    if (!radar_of_source.emplace(std::make_pair(s.sac, s.sic), static_cast<int>(radar_ids.size())).second) {
      throw InputError("--radar: SAC/SIC " + std::to_string(s.sac) + "/" + std::to_string(s.sic) +
                       " given to two radars");
    }
    radar_ids.push_back(s.radar);
  }
  const auto radar_index = [&](const std::string& id) {
    return static_cast<int>(std::find(radar_ids.begin(), radar_ids.end(), id) - radar_ids.begin());
  };
  for (const std::string& u : options.unstabilised) {
    if (radar_index(u) == static_cast<int>(n_radars)) throw InputError("--unstabilised: " + u + " is not in --radar");
  }
  std::vector<std::string> nav_path(n_radars);
  for (const auto& [radar, path] : options.nav) {
    const int i = radar_index(radar);
    if (i == static_cast<int>(n_radars)) throw InputError("--nav: " + radar + " is not in --radar");
    nav_path[static_cast<size_t>(i)] = path;
  }
  for (size_t i = 0; i < n_radars; ++i) {
    if (nav_path[i].empty()) throw InputError("--nav: radar " + radar_ids[i] + " has no navigation file");
  }

  PhaseClock clock;
  SkipCounts skipped;
  std::vector<NavTrack> nav(n_radars);
  NmeaOptions nmea_options;
  nmea_options.pashr_roll_sign = options.pashr_roll_sign;
  int64_t epoch_day = 0;
  for (size_t i = 0; i < n_radars; ++i) {
    nav[i] = ReadNmea(nav_path[i], nmea_options);
    skipped.Merge(nav[i].skipped);
    if (i == 0 || nav[i].first_zda_day < epoch_day) epoch_day = nav[i].first_zda_day;
    if (options.unstabilised.count(radar_ids[i]) && nav[i].attitudes.empty()) {
      throw InputError(nav_path[i] + ": no PASHR line: radar " + radar_ids[i] +
                       " is --unstabilised and needs the INS attitude");
    }
  }
  const double epoch_utc_s = static_cast<double>(epoch_day) * kSecondsPerDay;

  clock.Lap("navigation read");
  // Captures.
  std::vector<Record048> cat048;
  std::vector<Record021> cat021;
  std::map<std::string, long> records_by_category;
  long frames = 0, datagrams = 0;
  for (size_t capture_index = 0; capture_index < options.captures.size(); ++capture_index) {
    const std::string& path = options.captures[capture_index];
    const CaptureContents capture = ReadCapture(path);
    skipped.Merge(capture.skipped);
    frames += capture.frames;
    datagrams += static_cast<long>(capture.datagrams.size());
    AsterixContents contents;
    for (const UdpDatagram& d : capture.datagrams) {
      const size_t n48 = contents.cat048.size(), n21 = contents.cat021.size();
      const std::string where = path + ": frame " + std::to_string(d.frame);
      DecodeAsterix(d.payload.data(), d.payload.size(), where, &contents);
      const int c = static_cast<int>(capture_index);
      for (size_t k = n48; k < contents.cat048.size(); ++k) cat048.push_back({contents.cat048[k], d.time_ns, c, d.frame});
      for (size_t k = n21; k < contents.cat021.size(); ++k) cat021.push_back({contents.cat021[k], d.time_ns, c, d.frame});
      contents.cat048.clear();
      contents.cat021.clear();
    }
    skipped.Merge(contents.skipped);
    for (const auto& [cat, n] : contents.records) {
      char name[16];
      std::snprintf(name, sizeof name, "CAT%03d", cat);
      records_by_category[name] += n;
    }
    for (const auto& [cat, n] : contents.blocks) {
      if (cat == 48 || cat == 21) continue;
      char name[24];
      std::snprintf(name, sizeof name, "CAT%03d_blocks", cat);
      records_by_category[name] += n;
    }
  }

  clock.Lap("captures read and decoded");
  // "<file>: frame <n>: byte <offset>: " of a record (for a skip's message).
  const auto where_of = [&](int capture, long frame, size_t offset) {
    return options.captures[static_cast<size_t>(capture)] + ": frame " + std::to_string(frame) + ": byte " +
           std::to_string(offset) + ": ";
  };

  // CAT048 -> plots (and their identities before the association).
  std::vector<Plot> kept;
  std::vector<std::string> kept_id;
  std::vector<int> kept_track;  // I048/161, -1 when absent
  kept.reserve(cat048.size());
  kept_id.reserve(cat048.size());
  long simulated = 0, elevation_clamped = 0;
  for (const Record048& rec : cat048) {
    const Cat048Report& r = rec.r;
    const auto at_text = [&] { return where_of(rec.capture, rec.frame, r.offset); };
    if (!r.has_source) {
      skipped.Add("cat048_no_source", at_text() + "I048/010: absent");
      continue;
    }
    const auto source = radar_of_source.find({r.sac, r.sic});
    if (source == radar_of_source.end()) {
      skipped.Add("cat048_unknown_source", at_text() + "I048/010: SAC/SIC " + std::to_string(r.sac) + "/" +
                                               std::to_string(r.sic) + " is not in --radar");
      continue;
    }
    if (!r.has_time) {
      skipped.Add("cat048_no_time", at_text() + "I048/140: absent");
      continue;
    }
    if (r.has_descriptor && r.tst) {
      skipped.Add("cat048_test_target", at_text() + "I048/020: TST set (test target)");
      continue;
    }
    if (!r.has_polar) {
      skipped.Add("cat048_no_position", at_text() + "I048/040: absent");
      continue;
    }
    if (!r.has_height) {
      skipped.Add("cat048_no_height", at_text() + "I048/110: absent (not a 3-D plot)");
      continue;
    }
    if (r.rho_256 == 0) {
      skipped.Add("cat048_zero_range", at_text() + "I048/040: RHO 0 (no elevation at zero range)");
      continue;
    }
    const int radar = source->second;
    std::string id;
    if (r.has_address) {
      id = "S:" + Hex6(r.address);
    } else if (r.has_mode3a) {  // SPEC §7: any I048/070 (its V, G, L bits are not a reason to drop it)
      id = "A:" + Octal4(r.mode3a);
    } else if (r.has_track) {
      id = radar_ids[static_cast<size_t>(radar)] + ":T" + std::to_string(r.track);
    } else {
      skipped.Add("cat048_no_identity", at_text() + "I048/220, I048/070, I048/161: none");
      continue;
    }
    const double utc = UtcNearFrame(Cat048TimeOfDayS(r), rec.frame_ns);
    const PoseAt pose = InterpolatePose(nav[static_cast<size_t>(radar)], utc, options.max_nav_gap_s);
    if (!pose.position) {
      const bool gap = pose.position_status == NavStatus::kGap;
      skipped.Add(gap ? "plot_in_navigation_gap" : "plot_outside_navigation",
                  at_text() + "I048/140: " + FormatDouble(Cat048TimeOfDayS(r)) + " s of day is " +
                      (gap ? "in a gap longer than --max_nav_gap_s of " : "outside the GGA records of ") +
                      nav_path[static_cast<size_t>(radar)]);
      continue;
    }
    const bool unstabilised = options.unstabilised.count(radar_ids[static_cast<size_t>(radar)]) != 0;
    if (unstabilised && !pose.attitude) {
      const bool gap = pose.attitude_status == NavStatus::kGap;
      skipped.Add(gap ? "plot_in_attitude_gap" : "plot_outside_attitude",
                  at_text() + "I048/140: " + FormatDouble(Cat048TimeOfDayS(r)) + " s of day is " +
                      (gap ? "in a gap longer than --max_nav_gap_s of " : "outside the PASHR records of ") +
                      nav_path[static_cast<size_t>(radar)]);
      continue;
    }
    if (r.has_descriptor && r.sim) ++simulated;
    Plot plot;
    plot.time_s = utc - epoch_utc_s;
    plot.radar = radar;
    plot.line = 0;
    const double range = Cat048RangeM(r);
    double s = SinElevationFromHeight(range, Cat048HeightM(r), pose.position->height_m, options.earth_radius_factor);
    if (s > 1.0 || s < -1.0) {
      ++elevation_clamped;
      s = s > 1.0 ? 1.0 : -1.0;
    }
    plot.measured = {range, WrapTwoPi(DegToRad(Cat048AzimuthDeg(r))), std::asin(s)};
    plot.radar_position = *pose.position;
    if (unstabilised) {
      plot.attitude.stabilized = false;
      plot.attitude.heading = DegToRad(pose.attitude->heading_deg);
      plot.attitude.pitch = DegToRad(pose.attitude->pitch_deg);
      plot.attitude.roll = DegToRad(pose.attitude->roll_deg);
    }
    kept.push_back(plot);
    kept_id.push_back(std::move(id));
    kept_track.push_back(r.has_track ? static_cast<int>(r.track) : -1);
  }
  const size_t cat048_read = cat048.size();
  std::vector<Record048>().swap(cat048);
  if (kept.empty()) {
    throw InputError("--asterix: no CAT048 plot of the --radar sources could be used (" +
                     std::to_string(cat048_read) + " CAT048 records read; see the skip reasons: " +
                     [&] {
                       std::string s;
                       for (const auto& [reason, n] : skipped.counts) {
                         s += (s.empty() ? "" : "; ") + reason + " " + std::to_string(n) + ": " +
                              skipped.first_message.at(reason);
                       }
                       return s.empty() ? std::string("none") : s;
                     }() + ")");
  }
  clock.Lap("plots converted");
  // In time order, then radar (stable: capture order within).
  std::vector<size_t> order(kept.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return kept[a].time_s < kept[b].time_s || (kept[a].time_s == kept[b].time_s && kept[a].radar < kept[b].radar);
  });

  // Association.
  std::vector<AssociationPlot> assoc;
  assoc.reserve(kept.size());
  for (size_t k = 0; k < order.size(); ++k) {
    const Plot& plot = kept[order[k]];
    AssociationPlot& a = assoc.emplace_back();
    a.radar = plot.radar;
    a.time_s = plot.time_s;
    a.id = std::move(kept_id[order[k]]);
    a.track = kept_track[order[k]];
    a.measured = plot.measured;
    a.attitude = plot.attitude;
    a.radar_ecef = EcefFromGeodetic(plot.radar_position);
    a.ecef_from_enu = EcefFromEnuRotation(plot.radar_position);
  }
  std::vector<std::string>().swap(kept_id);
  AssociationResult association = AssociatePlots(assoc, static_cast<int>(n_radars), radar_ids);
  std::vector<AssociationPlot>().swap(assoc);
  clock.Lap("association");

  ImportedSortie out;
  out.plots.radar_ids = radar_ids;
  std::unordered_map<std::string, int> target_index;
  std::vector<std::map<int, long>> plots_per_radar;
  out.plots.plots.reserve(kept.size());
  for (size_t k = 0; k < order.size(); ++k) {
    Plot plot = kept[order[k]];
    const std::string& id = association.plot_ids[k];
    auto it = target_index.find(id);
    if (it == target_index.end()) {
      it = target_index.emplace(id, static_cast<int>(out.plots.target_ids.size())).first;
      out.plots.target_ids.push_back(id);
      plots_per_radar.emplace_back();
    }
    plot.target = it->second;
    ++plots_per_radar[static_cast<size_t>(it->second)][plot.radar];
    out.plots.plots.push_back(plot);
  }
  std::vector<Plot>().swap(kept);
  std::vector<std::string>().swap(association.plot_ids);
  // Radars without a plot are not in the log (a plot log names its radars by their plots).
  {
    std::vector<int> new_index(n_radars, -1);
    std::vector<std::string> used;
    for (const Plot& p : out.plots.plots) {
      if (new_index[static_cast<size_t>(p.radar)] < 0) {
        new_index[static_cast<size_t>(p.radar)] = 0;
      }
    }
    for (size_t i = 0; i < n_radars; ++i) {
      if (new_index[i] >= 0) {
        new_index[i] = static_cast<int>(used.size());
        used.push_back(radar_ids[i]);
      }
    }
    for (Plot& p : out.plots.plots) p.radar = new_index[static_cast<size_t>(p.radar)];
    out.plots.radar_ids = used;
  }

  // CAT021 -> reference reports.
  long adsb_kept = 0;
  for (const Record021& rec : cat021) {
    const Cat021Report& r = rec.r;
    const std::string at = where_of(rec.capture, rec.frame, r.offset);
    if (!r.has_address) {
      skipped.Add("adsb_no_address", at + "I021/080: absent");
      continue;
    }
    if (!r.has_time_position) {
      skipped.Add("adsb_no_time", at + "I021/071: absent");
      continue;
    }
    if (!r.has_position_hr) {
      skipped.Add("adsb_no_position", at + "I021/131: absent");
      continue;
    }
    if (!r.has_geometric_height) {
      skipped.Add("adsb_no_height", at + "I021/140: absent");
      continue;
    }
    if (r.has_descriptor && r.tst) {
      skipped.Add("adsb_test_target", at + "I021/040: TST set (test target)");
      continue;
    }
    double sigma_h = 0.0, sigma_v = 0.0;
    if (r.has_quality && r.has_nacp) {
      const double epu = EpuOfNacp(r.nacp);
      if (epu == 0.0) {
        skipped.Add("adsb_nacp_unusable", at + "I021/090: NACp " + std::to_string(r.nacp) + " (usable: 1..11)");
        continue;
      }
      sigma_h = epu / 2.448;
    } else if (options.adsb_sigma_h_m > 0) {
      sigma_h = options.adsb_sigma_h_m;
    } else {
      skipped.Add("adsb_no_quality", at + "I021/090: no NACp and no --adsb_sigma_h_m");
      continue;
    }
    if (r.has_quality && r.has_gva) {
      const double vepu = VepuOfGva(r.gva);
      if (vepu == 0.0) {
        skipped.Add("adsb_gva_unusable", at + "I021/090: GVA " + std::to_string(r.gva) + " (usable: 1, 2)");
        continue;
      }
      sigma_v = vepu / 1.96;
    } else if (options.adsb_sigma_v_m > 0) {
      sigma_v = options.adsb_sigma_v_m;
    } else {
      skipped.Add("adsb_no_quality", at + "I021/090: no GVA and no --adsb_sigma_v_m");
      continue;
    }
    const std::string id = "S:" + Hex6(r.address);
    if (!target_index.count(id)) {
      skipped.Add("adsb_address_without_plots", at + "I021/080: address " + Hex6(r.address) +
                                                    " is carried by no radar plot");
      continue;
    }
    ReferenceReport rep;
    rep.time_s = UtcNearFrame(Cat021TimeOfDayS(r), rec.frame_ns) - epoch_utc_s;
    rep.target = id;
    rep.position = Geodetic{Cat021LatDeg(r), Cat021LonDeg(r), Cat021HeightM(r)};
    rep.sigma_horizontal_m = sigma_h;
    rep.sigma_vertical_m = sigma_v;
    out.reference.reports.push_back(rep);
    ++adsb_kept;
  }
  std::stable_sort(out.reference.reports.begin(), out.reference.reports.end(),
                   [](const ReferenceReport& a, const ReferenceReport& b) { return a.time_s < b.time_s; });

  clock.Lap("plot log and reference reports");
  // import.json.
  ordered_json& j = out.summary;
  ordered_json inputs;
  inputs["asterix"] = options.captures;
  ordered_json radars = ordered_json::object();
  for (const RadarSource& s : options.radars) {
    const size_t i = static_cast<size_t>(radar_index(s.radar));
    radars[s.radar] = {{"sac", s.sac},
                       {"sic", s.sic},
                       {"nav", nav_path[i]},
                       {"unstabilised", options.unstabilised.count(s.radar) != 0},
                       {"nav_lines", nav[i].lines},
                       {"gga", nav[i].positions.size()},
                       {"hdt", nav[i].headings.size()},
                       {"pashr", nav[i].attitudes.size()}};
  }
  inputs["radars"] = radars;
  int y = 0, m = 0, d = 0;
  CivilFromDays(epoch_day, &y, &m, &d);
  char date[16];
  std::snprintf(date, sizeof date, "%04d-%02d-%02d", y, m, d);
  inputs["time_zero_utc"] = std::string(date) + "T00:00:00Z";
  inputs["frames"] = frames;
  inputs["udp_datagrams"] = datagrams;
  inputs["max_nav_gap_s"] = options.max_nav_gap_s;
  inputs["earth_radius_factor"] = options.earth_radius_factor;
  inputs["pashr_roll_sign"] = options.pashr_roll_sign;
  j["inputs"] = inputs;
  ordered_json records = ordered_json::object();
  records["CAT048"] = records_by_category.count("CAT048") ? records_by_category.at("CAT048") : 0;
  records["CAT021"] = records_by_category.count("CAT021") ? records_by_category.at("CAT021") : 0;
  for (const auto& [name, n] : records_by_category) {
    if (name != "CAT048" && name != "CAT021") records[name] = n;
  }
  j["records"] = records;
  ordered_json skip = ordered_json::object();
  for (const auto& [reason, n] : skipped.counts) skip[reason] = n;
  j["skipped"] = skip;
  ordered_json first = ordered_json::object();
  for (const auto& [reason, message] : skipped.first_message) first[reason] = message;
  j["skipped_first"] = first;
  j["counted"] = {{"simulated", simulated},
                  {"elevation_clamped", elevation_clamped},
                  {"mode_3a_splits", association.mode3a_splits},
                  {"mode_3a_unresolved", association.mode3a_unresolved},
                  {"ambiguous_track_pairs", association.ambiguous_pairs},
                  {"conflicting_merges", association.conflicting_merges}};
  j["plots"] = static_cast<long>(out.plots.plots.size());
  j["reference_reports"] = adsb_kept;
  ordered_json targets = ordered_json::array();
  for (const AssociatedTarget& t : association.targets) {
    const auto it = target_index.find(t.id);
    if (it == target_index.end()) continue;
    ordered_json e;
    e["id"] = t.id;
    e["kind"] = t.kind;
    ordered_json per = ordered_json::object();
    for (const auto& [radar, n] : plots_per_radar[static_cast<size_t>(it->second)]) {
      per[radar_ids[static_cast<size_t>(radar)]] = n;
    }
    e["plots"] = per;
    if (t.kind == "associated") {
      e["margin"] = t.margin;
      e["members"] = t.members;
    }
    targets.push_back(e);
  }
  j["targets"] = targets;
  return out;
}

ImportedSortie RunImportRecording(const ImportOptions& options, std::ostream& summary) {
  ImportedSortie sortie = ImportRecording(options);
  EnsureDirectory(options.out_dir);
  const std::string plots_path = (fs::path(options.out_dir) / "plots.csv").string();
  const std::string reference_path = (fs::path(options.out_dir) / "reference.csv").string();
  const std::string json_path = (fs::path(options.out_dir) / "import.json").string();
  WritePlotLog(plots_path, sortie.plots);
  if (!sortie.reference.reports.empty()) {
    WriteReferenceLog(reference_path, sortie.reference);
  } else if (fs::exists(reference_path)) {
    // A reference.csv of an earlier import would not describe these plots.
    fs::remove(reference_path);
  }
  WriteFileAtomically(json_path, [&](std::ostream& out) { out << sortie.summary.dump(2) << "\n"; });
  const auto& j = sortie.summary;
  summary << "imported " << j["records"]["CAT048"].get<long>() << " CAT048 and " << j["records"]["CAT021"].get<long>()
          << " CAT021 records into " << options.out_dir << ": " << j["plots"].get<long>() << " plots of "
          << j["targets"].size() << " targets";
  if (!sortie.reference.reports.empty()) summary << ", " << sortie.reference.reports.size() << " reference reports";
  summary << "\n";
  for (const auto& [reason, n] : j["skipped"].items()) {
    summary << "  skipped " << n.get<long>() << " " << reason << " (first: " << j["skipped_first"][reason].get<std::string>()
            << ")\n";
  }
  return sortie;
}

}  // namespace radreg
