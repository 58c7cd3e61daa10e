// Semantic checks of a plot log against a sensors file (io/validation.h).
#include "io/validation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <Eigen/Core>
#include <glog/logging.h>

#include "util/parallel_for.h"
#include "data/plot_geometry.h"
#include "geodesy/geodesy.h"
#include "io/atomic_file.h"
#include "util/input_error.h"
#include "io/plot_where.h"

namespace radreg {
namespace {

constexpr const char* kPositionFields = "lat_deg/lon_deg/height_m";

std::string Printf(const char* format, double x) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, format, x);
  return buffer;
}

// A distance (m) or speed (m/s) for messages: one decimal below 10, whole
// units above.
std::string Rounded(double x) { return Printf(x < 10.0 ? "%.1f" : "%.0f", x); }

std::string Join(const std::vector<std::string>& items) {
  std::string s;
  for (size_t i = 0; i < items.size(); ++i) s += (i ? ", " : "") + items[i];
  return s;
}

// A finding of one check: the two lines involved and the message; the one
// to report is the one whose later line comes first in the file.
struct Finding {
  long line = 0;  // the later of the two lines
  std::string field;
  std::string what;
};

// Keeps the earliest finding and counts the others.
class Findings {
 public:
  void Add(long line, std::string field, std::string what) {
    ++count_;
    if (count_ == 1 || line < first_.line) first_ = {line, std::move(field), std::move(what)};
  }
  // Throws the earliest finding, if any, with the count of the others.
  void ThrowIfAny(const PlotLog& log, const std::string& file, const std::string& others) const {
    if (count_ == 0) return;
    std::string what = first_.what;
    if (count_ > 1) what += " (and " + std::to_string(count_ - 1) + " more " + others + ")";
    throw InputError(PlotWhere(log, file, first_.line, first_.field, what));
  }

 private:
  long count_ = 0;
  Finding first_;
};

std::string Lines(const PlotLog& log, long a, long b) { return PlotLines(log, a, b); }

}  // namespace

ValidationReport ValidatePlotLog(const PlotLog& log, const Sensors& sensors, const ValidationOptions& options) {
  const std::string plots_file = log.source.empty() ? "plot log" : log.source;
  const std::string sensors_file = sensors.source.empty() ? "sensors" : sensors.source;
  const size_t n_radars = log.radar_ids.size();
  const std::vector<Plot>& plots = log.plots;

  ValidationReport report;
  report.plots = static_cast<long>(plots.size());

  // Per radar of the log: its plots and its first line.
  std::vector<long> count(n_radars, 0), first_line(n_radars, 0);
  std::vector<bool> target_seen(log.target_ids.size(), false);
  for (const Plot& p : plots) {
    CHECK(p.radar >= 0 && static_cast<size_t>(p.radar) < n_radars) << "plot radar index out of range";
    CHECK(p.target >= 0 && static_cast<size_t>(p.target) < log.target_ids.size())
        << "plot target index out of range";
    // The readers never let these through; a log built in memory might,
    // and a NaN would break the sorts below.
    if (!std::isfinite(p.time_s)) throw InputError(PlotWhere(log, plots_file, p.line, "time_s", "not finite"));
    if (!std::isfinite(p.radar_position.lat_deg) || !std::isfinite(p.radar_position.lon_deg) ||
        !std::isfinite(p.radar_position.height_m)) {
      throw InputError(PlotWhere(log, plots_file, p.line, kPositionFields, "not finite"));
    }
    if (count[p.radar]++ == 0 || p.line < first_line[p.radar]) first_line[p.radar] = p.line;
    target_seen[p.target] = true;
  }
  report.targets = static_cast<int>(std::count(target_seen.begin(), target_seen.end(), true));

  // 1. Every radar of the log is in the sensors file.
  {
    int unknown = -1;
    for (size_t r = 0; r < n_radars; ++r) {
      if (count[r] == 0 || sensors.RadarIndex(log.radar_ids[r]) >= 0) continue;
      if (unknown < 0 || first_line[r] < first_line[unknown]) unknown = static_cast<int>(r);
    }
    if (unknown >= 0) {
      std::vector<std::string> known;
      for (const RadarSensor& s : sensors.radars) known.push_back(s.id);
      throw InputError(PlotWhere(log, plots_file, first_line[unknown], "radar",
                                         "radar \"" + log.radar_ids[unknown] + "\" is not in the sensors file " +
                                             sensors_file + " (its radars: " + Join(known) + ")"));
    }
  }

  // 2. Every radar of the sensors file has plots.
  {
    std::vector<std::string> missing;
    size_t first_missing = 0;
    for (size_t s = 0; s < sensors.radars.size(); ++s) {
      const int r = log.RadarIndex(sensors.radars[s].id);
      if (r >= 0 && count[r] > 0) continue;
      if (missing.empty()) first_missing = s;
      missing.push_back(sensors.radars[s].id);
    }
    if (!missing.empty() && !options.allow_radars_without_plots) {
      throw InputError(InputErrorMessage(
          sensors_file, 0, "radars[" + std::to_string(first_missing) + "].id",
          std::string(missing.size() == 1 ? "radar " : "radars ") + Join(missing) +
              (missing.size() == 1 ? " has" : " have") + " no plots in " + plots_file +
              ": its biases cannot be estimated (remove it from the sensors file)"));
    }
    report.radars_without_plots = missing;
    for (const std::string& id : missing) {
      report.messages.push_back(sensors_file + ": radar " + id + " has no plots in " + plots_file +
                                "; its biases are not estimated");
    }
  }

  // 3. At least two radars.
  std::vector<int> with_plots;
  for (size_t r = 0; r < n_radars; ++r)
    if (count[r] > 0) with_plots.push_back(static_cast<int>(r));
  report.radars = static_cast<int>(with_plots.size());
  if (with_plots.size() < 2) {
    const std::string what =
        with_plots.empty() ? "no plots" : "only radar " + log.radar_ids[with_plots[0]] + " has plots";
    throw InputError(InputErrorMessage(plots_file, 0, "radar",
                                       what + ": registration needs at least two radars"));
  }
  for (const int r : with_plots) report.plots_per_radar[log.radar_ids[r]] = count[r];

  // The orders below are sorts of compact keys (the plot's index last, so
  // no two keys are equal and the order is the one std::sort of the
  // indices with the same comparison gives), on the loading threads; the
  // scans over them read the keys, and a plot only for a finding.
  const int threads = LoadingThreads();
  const int n = static_cast<int>(plots.size());
  constexpr int kChunk = 1 << 16;
  const int chunks = ChunkCount(n, kChunk);
  struct Key {
    int radar, target;
    double time_s;
    int index;
  };
  std::vector<Key> keys, scratch;
  ResizeForWriting(&keys, plots.size(), threads);
  const auto fill_keys = [&](bool with_target) {
    ParallelForChunks(chunks, threads, [&](int c) {
      for (int i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i)
        keys[i] = {plots[i].radar, with_target ? plots[i].target : 0, plots[i].time_s, i};
    });
  };

  // One order serves checks 4 and 6 and the groups of
  // data/plot_geometry: by target, time and index (the stable order by
  // target and time).
  fill_keys(true);
  SortIntoGroupOrder(&keys, &scratch, static_cast<int>(log.target_ids.size()), threads);
  ResizeForWriting(&report.group_order, keys.size(), threads);
  ParallelForChunks(chunks, threads, [&](int c) {
    for (int k = c * kChunk; k < std::min(n, (c + 1) * kChunk); ++k) report.group_order[k] = keys[k].index;
  });

  // 4. Duplicates: one radar, one target, time_s within the window. In
  // this order a radar's plots of one target follow each other by time
  // (ties by index), as in an order by radar, target and time: each plot
  // is compared with the radar's previous plot of the same target.
  {
    Findings duplicates;
    std::vector<size_t> previous(n_radars, 0);  // position + 1 of the radar's last plot of this target; 0: none
    size_t target_start = 0;
    for (size_t k = 0; k < keys.size(); ++k) {
      if (k > 0 && keys[k].target != keys[k - 1].target) target_start = k;
      size_t& last = previous[keys[k].radar];
      if (last > target_start) {
        const Key &ka = keys[last - 1], &kb = keys[k];
        if (kb.time_s - ka.time_s <= kSimultaneousWindowS) {
          const Plot &a = plots[ka.index], &b = plots[kb.index];
          duplicates.Add(std::max(a.line, b.line), "time_s",
                         "radar " + log.radar_ids[a.radar] + " has two plots of target " + log.target_ids[a.target] +
                             " at the same time (" + Lines(log, a.line, b.line) + ", time_s " +
                             FormatDouble(a.time_s) + " and " + FormatDouble(b.time_s) +
                             "; plots within 1 ms are simultaneous)");
        }
      }
      last = k + 1;
    }
    duplicates.ThrowIfAny(log, plots_file, "such pairs");
  }

  // 6. Simultaneous groups, formed as data/plot_geometry forms them (the
  // order above), counted now; check 6's findings come after check 5's.
  report.groups_by_radars.assign(static_cast<size_t>(report.radars) + 1, 0);
  {
    std::vector<long> radar_in_group(n_radars, -1);  // the last group that had a plot of the radar
    for (size_t k = 0; k < keys.size();) {
      const Key& first = keys[k];
      size_t radars = 0;  // distinct radars of the group
      size_t end = k;
      while (end < keys.size() && keys[end].target == first.target &&
             keys[end].time_s - first.time_s <= kSimultaneousWindowS) {
        long& seen = radar_in_group[keys[end].radar];
        if (seen != static_cast<long>(k)) {
          seen = static_cast<long>(k);
          ++radars;
        }
        ++end;
      }
      ++report.groups;
      ++report.groups_by_radars[radars];
      if (radars >= 2) {
        ++report.simultaneous_groups;
      } else {
        report.plots_unpaired += static_cast<long>(end - k);
      }
      k = end;
    }
  }

  // 5. Platform motion: consecutive plots of one radar, by time.
  {
    fill_keys(false);
    BucketSortDistinctKeys(
        &keys, &scratch, static_cast<int>(n_radars), threads, [](const Key& k) { return k.radar; },
        [](const Key& a, const Key& b) {
          if (a.radar != b.radar) return a.radar < b.radar;
          if (a.time_s != b.time_s) return a.time_s < b.time_s;
          return a.index < b.index;
        });
    // Each plot's platform position in ECEF, in the sorted order.
    std::vector<Eigen::Vector3d> ecef;
    ResizeForWriting(&ecef, plots.size(), threads);
    ParallelForChunks(chunks, threads, [&](int c) {
      const Geodetic* last = nullptr;  // a scan's plots share the position: reused on the same bits
      for (int k = c * kChunk; k < std::min(n, (c + 1) * kChunk); ++k) {
        const Geodetic& at = plots[keys[k].index].radar_position;
        ecef[k] = last != nullptr && SameBits(*last, at) ? ecef[k - 1] : EcefFromGeodetic(at);
        last = &at;
      }
    });
    Findings jumps;
    for (size_t k = 1; k < keys.size(); ++k) {
      if (keys[k - 1].radar != keys[k].radar) continue;
      const double dt = keys[k].time_s - keys[k - 1].time_s;
      const double distance = (ecef[k] - ecef[k - 1]).norm();
      // The message's parts, made only for a finding.
      const auto radar = [&] { return log.radar_ids[keys[k].radar]; };
      const auto where = [&] {
        const Plot &a = plots[keys[k - 1].index], &b = plots[keys[k].index];
        return " (" + Lines(log, a.line, b.line) + ", time_s " + FormatDouble(a.time_s) + " and " +
               FormatDouble(b.time_s) + ")";
      };
      const auto later_line = [&] { return std::max(plots[keys[k - 1].index].line, plots[keys[k].index].line); };
      if (dt <= kSimultaneousWindowS) {
        if (distance > kSameInstantPositionToleranceM) {
          jumps.Add(later_line(), kPositionFields,
                    "radar " + radar() + " is at two positions " + Rounded(distance) + " m apart at the same time" +
                        where() + ": plots of one radar within 1 ms must give the same platform position (to " +
                        Rounded(kSameInstantPositionToleranceM) + " m)");
        }
        continue;
      }
      // Allowing the same position tolerance, the platform would have to
      // move faster than any radar platform does.
      if (distance - kSameInstantPositionToleranceM > kMaxPlatformSpeedMps * dt) {
        jumps.Add(later_line(), kPositionFields,
                  "radar " + radar() + "'s platform moves " + Rounded(distance) + " m in " + Printf("%.6g", dt) +
                      " s" + where() + ", " + Rounded(distance / dt) + " m/s, faster than any radar platform (limit " +
                      Rounded(kMaxPlatformSpeedMps) + " m/s): a corrupted position or time_s");
      }
    }
    jumps.ThrowIfAny(log, plots_file, "impossible platform moves");
  }

  scratch = {};
  keys = {};
  // Whether two radars share a target id at all (at any times).
  std::vector<int> first_radar_of(log.target_ids.size(), -1);
  bool share = false;
  for (const Plot& p : plots) {
    int& r = first_radar_of[p.target];
    if (r < 0) r = p.radar;
    share = share || r != p.radar;
  }
  const std::string counts = std::to_string(report.plots) + " plots of " + std::to_string(report.targets) +
                             " targets by " + std::to_string(report.radars) + " radars";
  if (!share) {
    throw InputError(InputErrorMessage(plots_file, 0, "target",
                                       "no target is seen by more than one radar: registration is impossible (" +
                                           counts + ")"));
  }
  for (const std::string& m : report.messages) LOG(WARNING) << m;
  if (options.require_simultaneous) RequireSimultaneous(plots_file, &report);
  return report;
}

void RequireSimultaneous(const std::string& plots_file, ValidationReport* report) {
  const std::string counts = std::to_string(report->plots) + " plots of " + std::to_string(report->targets) +
                             " targets by " + std::to_string(report->radars) + " radars";
  if (report->simultaneous_groups == 0) {
    throw InputError(InputErrorMessage(
        plots_file, 0, "time_s",
        "no pair of radars saw a common target at the same time: registration is impossible with "
        "simultaneous plots (" +
            counts +
            "; the radars share target ids but never with time_s within 1 ms of each other: for radars "
            "that do not scan together use the trajectory formulation, README)"));
  }
  if (report->plots_unpaired > 0) {
    const std::string m = plots_file + ": " + std::to_string(report->plots_unpaired) + " of " +
                          std::to_string(report->plots) +
                          " plots are of a target no other radar saw at the same time (within 1 ms): "
                          "they carry no registration information";
    report->messages.push_back(m);
    LOG(WARNING) << m;
  }
}

}  // namespace radreg
