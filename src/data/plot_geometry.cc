#include "data/plot_geometry.h"

#include <algorithm>
#include <exception>
#include <vector>

#include <glog/logging.h>

#include "util/parallel_for.h"
#include "geodesy/geodesy.h"
#include "util/input_error.h"

namespace radreg {

CalibrationData PrepareCalibrationData(const PlotLog& log, const Sensors& sensors, std::vector<int> group_order) {
  CalibrationData data;
  data.plots_source = log.source;
  data.target_ids = log.target_ids;

  // Radars: those of the sensors file that have plots, in sensors order.
  std::vector<int> log_to_radar(log.radar_ids.size(), -1);
  std::vector<long> first_line(log.radar_ids.size(), 0);
  for (const Plot& p : log.plots)
    if (first_line[p.radar] == 0) first_line[p.radar] = p.line;
  for (size_t i = 0; i < log.radar_ids.size(); ++i) {
    if (sensors.RadarIndex(log.radar_ids[i]) < 0) {
      throw InputError(InputErrorMessage(
          log.source, first_line[i], "radar",
          "radar \"" + log.radar_ids[i] + "\" is not in the sensors file " + sensors.source));
    }
  }
  for (size_t s = 0; s < sensors.radars.size(); ++s) {
    const int in_log = log.RadarIndex(sensors.radars[s].id);
    if (in_log < 0) {
      data.sensors_without_plots.push_back(sensors.radars[s].id);
      LOG(WARNING) << sensors.source << ": radar " << sensors.radars[s].id << " has no plots in "
                   << log.source << "; its biases are not estimated";
      continue;
    }
    const RadarSensor& rs = sensors.radars[s];
    const double sigmas[3] = {rs.sigma_range_m, rs.sigma_azimuth_rad, rs.sigma_elevation_rad};
    const char* keys[3] = {"range_m", "azimuth_deg", "elevation_deg"};
    for (int k = 0; k < 3; ++k) {
      if (!(sigmas[k] > 0.0)) {
        throw InputError(InputErrorMessage(
            sensors.source, 0, "radars[" + std::to_string(s) + "].noise." + keys[k],
            "must be > 0 to weight the plots of radar " + rs.id));
      }
    }
    log_to_radar[in_log] = static_cast<int>(data.radar_ids.size());
    data.radar_ids.push_back(sensors.radars[s].id);
    data.sensor_index.push_back(static_cast<int>(s));
  }

  // The per-plot constants, on the loading threads, each thread into its
  // own range (pre-faulted by it: the kernel's zeroing of ~400 bytes a
  // plot is shared too).
  const int threads = LoadingThreads();
  const int n = static_cast<int>(log.plots.size());
  constexpr int kChunk = 1 << 15;
  const int chunks = ChunkCount(n, kChunk);
  ResizeForWriting(&data.plots, log.plots.size(), threads);
  ParallelForChunks(chunks, threads, [&](int c) {
    // A radar's plots of one scan share its position (all of them, for a
    // radar on land): the last position's ECEF and T(L, λ) are reused when
    // the next plot's position has the same bits.
    const PlotGeometry* last = nullptr;
    for (int i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i) {
      const Plot& p = log.plots[i];
      const int radar = log_to_radar[p.radar];
      const RadarSensor& sensor = sensors.radars[data.sensor_index[radar]];
      PlotGeometry& g = data.plots[i];
      g.plot = i;
      g.radar = radar;
      g.target = p.target;
      g.time_s = p.time_s;
      g.line = p.line;
      g.measured = p.measured;
      g.sigma[0] = sensor.sigma_range_m;
      g.sigma[1] = sensor.sigma_azimuth_rad;
      g.sigma[2] = sensor.sigma_elevation_rad;
      if (last != nullptr && SameBits(log.plots[last->plot].radar_position, p.radar_position)) {
        g.radar_ecef = last->radar_ecef;
        g.ecef_from_enu = last->ecef_from_enu;
      } else {
        g.radar_ecef = EcefFromGeodetic(p.radar_position);
        g.ecef_from_enu = EcefFromEnuRotation(p.radar_position);
      }
      last = &g;
      g.attitude = p.attitude;
      g.abcm = MakeAbcmFrame(p.measured, p.attitude);
    }
  });
  // r̄ summed in plot order, as before (the same bits).
  std::vector<double> range_sum(data.radar_ids.size(), 0.0);
  std::vector<int> range_count(data.radar_ids.size(), 0);
  for (const PlotGeometry& g : data.plots) {
    range_sum[g.radar] += g.measured.range;
    ++range_count[g.radar];
  }
  for (size_t r = 0; r < data.radar_ids.size(); ++r) {
    data.mean_range_m.push_back(range_count[r] ? range_sum[r] / range_count[r] : 0.0);
  }

  // Groups: sort by (target, time), ties by index (a stable sort: keys of
  // the index last, all distinct), cut where the time moves on by more
  // than the window from the group's first stamp.
  const auto before = [&](int a, int b) {
    const PlotGeometry &ga = data.plots[a], &gb = data.plots[b];
    if (ga.target != gb.target) return ga.target < gb.target;
    if (ga.time_s != gb.time_s) return ga.time_s < gb.time_s;
    return a < b;
  };
  const bool order_given = !group_order.empty();
  std::vector<int> order = std::move(group_order);
  if (!order_given) {
    struct Key {
      int target;
      double time_s;
      int index;
    };
    std::vector<Key> keys(data.plots.size());
    ParallelForChunks(chunks, threads, [&](int c) {
      for (int i = c * kChunk; i < std::min(n, (c + 1) * kChunk); ++i)
        keys[i] = {data.plots[i].target, data.plots[i].time_s, i};
    });
    std::vector<Key> scratch;
    SortIntoGroupOrder(&keys, &scratch, static_cast<int>(log.target_ids.size()), threads);
    order.resize(keys.size());
    for (size_t k = 0; k < keys.size(); ++k) order[k] = keys[k].index;
  } else {
    // A given order must be that one: each index in range here, and each
    // step strictly forward in (target, time, index) as the groups are
    // formed below, hence a permutation.
    CHECK_EQ(order.size(), data.plots.size()) << "group order of another plot log";
    for (const int i : order) CHECK(i >= 0 && i < n) << "group order: index " << i << " out of range";
  }
  // The sorted plots cut into one part per thread where the target
  // changes (a group never spans two targets); each part's groups are
  // formed on its own thread and the parts joined in order, and the first
  // part's error is the one thrown: those of one pass in order.
  const size_t parts = order.size() < (size_t{1} << 15) ? 1 : static_cast<size_t>(threads);
  std::vector<size_t> cut(parts + 1, order.size());
  cut[0] = 0;
  for (size_t t = 1; t < parts; ++t) {
    size_t k = std::max(cut[t - 1], order.size() / parts * t);
    while (k > 0 && k < order.size() && data.plots[order[k]].target == data.plots[order[k - 1]].target) ++k;
    cut[t] = k;
  }
  // Room for a group per plot (address space only: the pages are touched
  // as groups are written), so that no part's vector grows by copying;
  // the first part's, room for all, becomes the result.
  std::vector<std::vector<PlotGroup>> part_groups(parts);
  part_groups[0].reserve(order.size());
  for (size_t t = 1; t < parts; ++t) part_groups[t].reserve(cut[t + 1] - cut[t]);
  std::vector<std::exception_ptr> part_error(parts);
  ParallelForChunks(static_cast<int>(parts), threads, [&](int t) {
    try {
      std::vector<PlotGroup>& groups = part_groups[t];
      for (size_t k = cut[t]; k < cut[t + 1];) {
        PlotGroup group;
        const PlotGeometry& first = data.plots[order[k]];
        group.target = first.target;
        group.time_s = first.time_s;
        size_t end = k;
        while (end < cut[t + 1] && data.plots[order[end]].target == first.target &&
               data.plots[order[end]].time_s - first.time_s <= kSimultaneousWindowS) {
          ++end;
        }
        if (order_given) {
          for (size_t j = std::max<size_t>(k, 1); j < std::min(end + 1, order.size()); ++j)
            CHECK(before(order[j - 1], order[j])) << "group order: not by target, time and index at " << j;
        }
        group.members.assign(order.begin() + static_cast<long>(k), order.begin() + static_cast<long>(end));
        std::sort(group.members.begin(), group.members.end(), [&](int a, int b) {
          return data.plots[a].radar < data.plots[b].radar;
        });
        for (size_t m = 1; m < group.members.size(); ++m) {
          const PlotGeometry& a = data.plots[group.members[m - 1]];
          const PlotGeometry& b = data.plots[group.members[m]];
          if (a.radar == b.radar) {
            throw InputError(InputErrorMessage(
                log.source, log.plots[b.plot].line, "time_s",
                "radar " + data.radar_ids[a.radar] + " has two plots of target " +
                    log.target_ids[a.target] + " at the same time (lines " +
                    std::to_string(log.plots[a.plot].line) + " and " +
                    std::to_string(log.plots[b.plot].line) + ")"));
          }
        }
        groups.push_back(std::move(group));
        k = end;
      }
    } catch (...) {
      part_error[t] = std::current_exception();
    }
  });
  size_t total = 0;
  for (size_t t = 0; t < parts; ++t) {
    if (part_error[t]) std::rethrow_exception(part_error[t]);
    total += part_groups[t].size();
  }
  data.groups = std::move(part_groups[0]);
  for (size_t t = 1; t < parts; ++t) {
    for (PlotGroup& g : part_groups[t]) data.groups.push_back(std::move(g));
  }
  CHECK_EQ(data.groups.size(), total);
  return data;
}

}  // namespace radreg
