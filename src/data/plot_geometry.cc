#include "data/plot_geometry.h"

#include <algorithm>
#include <numeric>

#include <glog/logging.h>

#include "geodesy/geodesy.h"
#include "util/input_error.h"

namespace radreg {

CalibrationData PrepareCalibrationData(const PlotLog& log, const Sensors& sensors) {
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

  data.plots.reserve(log.plots.size());
  std::vector<double> range_sum(data.radar_ids.size(), 0.0);
  std::vector<int> range_count(data.radar_ids.size(), 0);
  for (size_t i = 0; i < log.plots.size(); ++i) {
    const Plot& p = log.plots[i];
    const int radar = log_to_radar[p.radar];
    const RadarSensor& sensor = sensors.radars[data.sensor_index[radar]];
    PlotGeometry g;
    g.plot = static_cast<int>(i);
    g.radar = radar;
    g.target = p.target;
    g.time_s = p.time_s;
    g.line = p.line;
    g.measured = p.measured;
    g.sigma[0] = sensor.sigma_range_m;
    g.sigma[1] = sensor.sigma_azimuth_rad;
    g.sigma[2] = sensor.sigma_elevation_rad;
    g.radar_ecef = EcefFromGeodetic(p.radar_position);
    g.ecef_from_enu = EcefFromEnuRotation(p.radar_position);
    g.attitude = p.attitude;
    g.abcm = MakeAbcmFrame(p.measured, p.attitude);
    range_sum[radar] += p.measured.range;
    ++range_count[radar];
    data.plots.push_back(g);
  }
  for (size_t r = 0; r < data.radar_ids.size(); ++r) {
    data.mean_range_m.push_back(range_count[r] ? range_sum[r] / range_count[r] : 0.0);
  }

  // Groups: sort by (target, time), cut where the time moves on by more
  // than the window from the group's first stamp.
  std::vector<int> order(data.plots.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    const PlotGeometry &pa = data.plots[a], &pb = data.plots[b];
    if (pa.target != pb.target) return pa.target < pb.target;
    return pa.time_s < pb.time_s;
  });
  for (size_t k = 0; k < order.size();) {
    PlotGroup group;
    const PlotGeometry& first = data.plots[order[k]];
    group.target = first.target;
    group.time_s = first.time_s;
    size_t end = k;
    while (end < order.size() && data.plots[order[end]].target == first.target &&
           data.plots[order[end]].time_s - first.time_s <= kSimultaneousWindowS) {
      group.members.push_back(order[end]);
      ++end;
    }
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
    data.groups.push_back(std::move(group));
    k = end;
  }
  return data;
}

}  // namespace radreg
