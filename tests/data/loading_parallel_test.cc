// The loading steps on two threads (util/parallel_for.h SortDistinctKeys,
// io/validation.cc, data/plot_geometry.cc): the same orders, groups,
// counts and errors as one sequential pass, on logs large enough for the
// parallel paths (more than 2^15 plots), in a shuffled plot order.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "util/parallel_for.h"
#include "data/plot_geometry.h"
#include "io/validation.h"
#include "data/plot.h"
#include "data/sensors.h"
#include "geodesy/geodesy.h"
#include "util/input_error.h"
#include "model/angles.h"

namespace radreg {
namespace {

struct Key {
  int a;
  double t;
  int index;
};
bool Less(const Key& x, const Key& y) {
  if (x.a != y.a) return x.a < y.a;
  if (x.t != y.t) return x.t < y.t;
  return x.index < y.index;
}

// ResizeForWriting is resize(): the old elements kept, the new ones
// value-initialised, on every thread count, growing across its 4 MB
// pre-faulting chunks and shrinking.
TEST(ResizeForWriting, IsResize) {
  for (int threads : {1, 2, 3, 8}) {
    std::vector<double> v(1000);
    std::iota(v.begin(), v.end(), 1.0);
    const size_t big = (size_t{1} << 20) + 12345;  // 8.1 MB of doubles: three chunks
    ResizeForWriting(&v, big, threads);
    ASSERT_EQ(v.size(), big);
    for (size_t i = 0; i < 1000; ++i) ASSERT_EQ(v[i], static_cast<double>(i + 1)) << i;
    for (size_t i = 1000; i < big; ++i) ASSERT_EQ(v[i], 0.0) << i;
    struct Key {
      int a;
      double b;
    };
    std::vector<Key> keys(3, Key{7, 2.5});
    ResizeForWriting(&keys, 5, threads);
    ASSERT_EQ(keys.size(), 5u);
    EXPECT_EQ(keys[2].a, 7);
    EXPECT_EQ(keys[4].a, 0);
    EXPECT_EQ(keys[4].b, 0.0);
    ResizeForWriting(&v, 10, threads);
    ASSERT_EQ(v.size(), 10u);
    EXPECT_EQ(v[9], 10.0);
  }
}

TEST(SortDistinctKeys, IsStdSortOnEveryThreadCountAndSize) {
  std::mt19937_64 rng(7);
  for (const size_t n : {size_t{0}, size_t{1}, size_t{5}, size_t{1} << 15, (size_t{1} << 15) + 1, size_t{100001}}) {
    std::vector<Key> keys(n);
    // Few distinct (a, t): long runs of ties broken by the index; signed
    // zeros compare equal.
    for (size_t i = 0; i < n; ++i)
      keys[i] = {static_cast<int>(rng() % 7), (rng() % 3 == 0 ? -0.0 : 0.0) + static_cast<double>(rng() % 5),
                 static_cast<int>(i)};
    std::shuffle(keys.begin(), keys.end(), rng);
    std::vector<Key> expected = keys;
    std::sort(expected.begin(), expected.end(), Less);
    for (const int threads : {1, 2, 3}) {
      std::vector<Key> sorted = keys, scratch(3);
      SortDistinctKeys(&sorted, &scratch, threads, Less);
      ASSERT_EQ(sorted.size(), n);
      for (size_t i = 0; i < n; ++i) ASSERT_EQ(sorted[i].index, expected[i].index) << n << " " << threads << " " << i;
    }
  }
}

// The bucket sort gives std::sort's order: buckets empty, in order, out of
// order (shuffled) and all in one, on every thread count.
TEST(BucketSortDistinctKeys, IsStdSortOnEveryThreadCountAndSize) {
  std::mt19937_64 rng(8);
  for (const size_t n : {size_t{0}, size_t{1}, size_t{5}, size_t{1} << 15, size_t{100001}}) {
    for (const int buckets : {1, 3, 50}) {
      for (const bool in_order : {true, false}) {
        std::vector<Key> keys(n);
        for (size_t i = 0; i < n; ++i)
          keys[i] = {static_cast<int>(rng() % buckets), static_cast<double>(rng() % 5), static_cast<int>(i)};
        if (in_order) {
          // Times non-decreasing in index order within each bucket, as a
          // log in time order fills them.
          std::vector<double> last(buckets, 0.0);
          for (Key& k : keys) k.t = last[k.a] += static_cast<double>(rng() % 2);
        } else {
          std::shuffle(keys.begin(), keys.end(), rng);
        }
        std::vector<Key> expected = keys;
        std::sort(expected.begin(), expected.end(), Less);
        for (const int threads : {1, 2, 3}) {
          std::vector<Key> sorted = keys, scratch(7);
          BucketSortDistinctKeys(&sorted, &scratch, buckets, threads, [](const Key& k) { return k.a; }, Less);
          ASSERT_EQ(sorted.size(), n);
          for (size_t i = 0; i < n; ++i)
            ASSERT_EQ(sorted[i].index, expected[i].index) << n << " " << buckets << " " << in_order << " " << i;
        }
      }
    }
  }
}

// A log of 3 radars and 60 targets, 1000 scans, in shuffled order: each
// radar sees each target on most scans, stamps jittered within 1 ms or
// just beyond, so that groups are of 1, 2 and 3 radars and some stamps of
// one scan fall into two groups.
PlotLog BigLog(unsigned seed) {
  PlotLog log;
  log.source = "big.csv";
  log.radar_ids = {"R1", "R2", "R3"};
  for (int j = 0; j < 60; ++j) log.target_ids.push_back("T" + std::to_string(j));
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int scan = 0; scan < 1000; ++scan) {
    for (int target = 0; target < 60; ++target) {
      for (int radar = 0; radar < 3; ++radar) {
        if (unit(rng) < 0.2) continue;
        Plot p;
        p.time_s = scan * 5.0 + (unit(rng) < 0.1 ? 0.0015 : 0.0009 * unit(rng));
        p.radar = radar;
        p.target = target;
        p.measured = {60000.0 + 1000.0 * unit(rng), DegToRad(360.0 * unit(rng)), DegToRad(10.0 * unit(rng))};
        // Platforms drift slowly (well under any speed limit).
        p.radar_position = {40.0 + 0.1 * radar + 1e-6 * scan, 116.0 - 0.1 * radar, 10.0};
        log.plots.push_back(p);
      }
    }
  }
  std::shuffle(log.plots.begin(), log.plots.end(), rng);
  for (size_t i = 0; i < log.plots.size(); ++i) log.plots[i].line = static_cast<long>(i) + 2;
  return log;
}

Sensors ThreeRadars() {
  Sensors s;
  s.source = "sensors.json";
  for (const char* id : {"R1", "R2", "R3"}) {
    RadarSensor r;
    r.id = id;
    r.sigma_range_m = 50.0;
    r.sigma_azimuth_rad = DegToRad(0.5);
    r.sigma_elevation_rad = DegToRad(0.5);
    s.radars.push_back(r);
  }
  return s;
}

// The groups as one sequential pass forms them: stable sort by (target,
// time), cut at the window from each group's first stamp, members by radar.
std::vector<std::vector<int>> SequentialGroups(const PlotLog& log) {
  std::vector<int> order(log.plots.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) {
    if (log.plots[a].target != log.plots[b].target) return log.plots[a].target < log.plots[b].target;
    return log.plots[a].time_s < log.plots[b].time_s;
  });
  std::vector<std::vector<int>> groups;
  for (size_t k = 0; k < order.size();) {
    size_t end = k;
    while (end < order.size() && log.plots[order[end]].target == log.plots[order[k]].target &&
           log.plots[order[end]].time_s - log.plots[order[k]].time_s <= kSimultaneousWindowS)
      ++end;
    std::vector<int> members(order.begin() + static_cast<long>(k), order.begin() + static_cast<long>(end));
    std::stable_sort(members.begin(), members.end(),
                     [&](int a, int b) { return log.plots[a].radar < log.plots[b].radar; });
    groups.push_back(members);
    k = end;
  }
  return groups;
}

TEST(LoadingParallel, GroupsAndCountsAreThoseOfOneSequentialPass) {
  const PlotLog log = BigLog(11);
  ASSERT_GT(log.plots.size(), size_t{1} << 17);
  const Sensors sensors = ThreeRadars();
  const std::vector<std::vector<int>> expected = SequentialGroups(log);

  ValidationOptions options;
  const ValidationReport report = ValidatePlotLog(log, sensors, options);
  long simultaneous = 0, unpaired = 0;
  std::vector<long> by_radars(4, 0);
  for (const std::vector<int>& g : expected) {
    std::set<int> radars;
    for (const int i : g) radars.insert(log.plots[i].radar);
    ++by_radars[radars.size()];
    if (radars.size() >= 2) ++simultaneous;
    else unpaired += static_cast<long>(g.size());
  }
  EXPECT_EQ(report.groups, static_cast<long>(expected.size()));
  EXPECT_EQ(report.simultaneous_groups, simultaneous);
  EXPECT_EQ(report.plots_unpaired, unpaired);
  EXPECT_EQ(report.groups_by_radars, by_radars);
  EXPECT_GT(by_radars[1], 0);
  EXPECT_GT(by_radars[2], 0);
  EXPECT_GT(by_radars[3], 0);

  const CalibrationData data = PrepareCalibrationData(log, sensors);
  ASSERT_EQ(data.groups.size(), expected.size());
  for (size_t g = 0; g < expected.size(); ++g) {
    ASSERT_EQ(data.groups[g].members, expected[g]) << g;
    EXPECT_EQ(data.groups[g].target, log.plots[expected[g][0]].target);
  }
  ASSERT_EQ(data.plots.size(), log.plots.size());
  double sum[3] = {0, 0, 0};
  int count[3] = {0, 0, 0};
  for (size_t i = 0; i < log.plots.size(); ++i) {
    const Plot& p = log.plots[i];
    const PlotGeometry& g = data.plots[i];
    ASSERT_EQ(g.plot, static_cast<int>(i));
    ASSERT_EQ(g.radar, p.radar);  // the sensors' order is the log's
    ASSERT_EQ(g.line, p.line);
    ASSERT_EQ(g.radar_ecef, EcefFromGeodetic(p.radar_position));
    ASSERT_EQ(g.ecef_from_enu, EcefFromEnuRotation(p.radar_position));
    sum[p.radar] += p.measured.range;
    ++count[p.radar];
  }
  for (int r = 0; r < 3; ++r) EXPECT_EQ(data.mean_range_m[r], sum[r] / count[r]);  // same order: same bits

  // The validation's order handed on: the same groups, without a sort.
  std::vector<int> sorted(log.plots.size());
  std::iota(sorted.begin(), sorted.end(), 0);
  std::stable_sort(sorted.begin(), sorted.end(), [&](int a, int b) {
    if (log.plots[a].target != log.plots[b].target) return log.plots[a].target < log.plots[b].target;
    return log.plots[a].time_s < log.plots[b].time_s;
  });
  EXPECT_EQ(report.group_order, sorted);
  const CalibrationData handed = PrepareCalibrationData(log, sensors, report.group_order);
  ASSERT_EQ(handed.groups.size(), expected.size());
  for (size_t g = 0; g < expected.size(); ++g) ASSERT_EQ(handed.groups[g].members, expected[g]) << g;
}

// An order that is not the groups' (two plots swapped, an index out of
// range, a short one) is a programming error: refused, never grouped.
TEST(LoadingParallelDeathTest, AHandedOrderThatIsNotTheGroupsOrderIsRefused) {
  const PlotLog log = BigLog(13);
  const Sensors sensors = ThreeRadars();
  const std::vector<int> order = ValidatePlotLog(log, sensors, ValidationOptions{}).group_order;
  std::vector<int> swapped = order;
  std::swap(swapped[1000], swapped[90000]);
  EXPECT_DEATH(PrepareCalibrationData(log, sensors, swapped), "not by target, time and index");
  std::vector<int> outside = order;
  outside[5] = static_cast<int>(order.size());
  EXPECT_DEATH(PrepareCalibrationData(log, sensors, outside), "out of range");
  std::vector<int> shorter(order.begin(), order.end() - 1);
  EXPECT_DEATH(PrepareCalibrationData(log, sensors, shorter), "another plot log");
}

// The duplicate check read from the groups' order (by target, time) finds
// what a comparison of each radar's consecutive plots of a target (an
// order by radar, target, time) finds: the same earliest later line and
// the same count, on logs dense with near-simultaneous stamps.
TEST(LoadingParallel, DuplicatesAreThoseOfEachRadarsConsecutivePlotsOfATarget) {
  for (unsigned seed = 0; seed < 30; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    PlotLog log;
    log.source = "dense.csv";
    log.radar_ids = {"R1", "R2", "R3"};
    log.target_ids = {"T0", "T1", "T2", "T3"};
    const int n = seed < 20 ? 40 : 50000;  // the last ones on the parallel sorts
    for (int i = 0; i < n; ++i) {
      Plot p;
      p.radar = static_cast<int>(rng() % 3);
      p.target = static_cast<int>(rng() % 4);
      // Stamps on a 0.4 ms grid with ties: some within 1 ms, some not.
      p.time_s = (seed < 20 ? 0.0004 : 0.004) * static_cast<double>(rng() % (seed < 20 ? 60 : 400000));
      p.measured = {60000.0, 0.5, 0.05};
      p.radar_position = {40.0 + 0.1 * p.radar, 116.0, 10.0};
      p.line = i + 2;
      log.plots.push_back(p);
    }
    // The reference: sort by (radar, target, time, index), compare neighbours.
    std::vector<int> order(log.plots.size());
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](int a, int b) {
      const Plot &x = log.plots[a], &y = log.plots[b];
      if (x.radar != y.radar) return x.radar < y.radar;
      if (x.target != y.target) return x.target < y.target;
      if (x.time_s != y.time_s) return x.time_s < y.time_s;
      return a < b;
    });
    long count = 0, first_line = 0, first_other = 0;
    for (size_t k = 1; k < order.size(); ++k) {
      const Plot &a = log.plots[order[k - 1]], &b = log.plots[order[k]];
      if (a.radar != b.radar || a.target != b.target || b.time_s - a.time_s > kSimultaneousWindowS) continue;
      const long later = std::max(a.line, b.line);
      if (++count == 1 || later < first_line) {
        first_line = later;
        first_other = std::min(a.line, b.line);
      }
    }
    std::string what;
    try {
      ValidatePlotLog(log, ThreeRadars(), ValidationOptions{});
    } catch (const InputError& e) {
      what = e.what();
    }
    if (count == 0) {
      EXPECT_EQ(what.find("at the same time"), std::string::npos) << seed << ": " << what;
      continue;
    }
    const std::string at = "dense.csv:" + std::to_string(first_line) + ": time_s: ";
    EXPECT_EQ(what.rfind(at, 0), 0u) << seed << ": " << what;
    EXPECT_NE(what.find("(lines " + std::to_string(first_other) + " and " + std::to_string(first_line)),
              std::string::npos)
        << seed << ": " << what;
    if (count > 1) {
      EXPECT_NE(what.find("(and " + std::to_string(count - 1) + " more such pairs)"), std::string::npos)
          << seed << ": " << what;
    } else {
      EXPECT_EQ(what.find("more such pairs"), std::string::npos) << seed << ": " << what;
    }
  }
}

// Plots that share a position (a scan, a radar on land) reuse its ECEF
// and T(L, λ): the same bits as computing them, also where the positions
// differ only in a zero's sign, and in the validation's platform check.
TEST(LoadingParallel, SharedPositionsGiveTheSameBits) {
  PlotLog log = BigLog(14);
  ASSERT_GT(log.plots.size(), size_t{1} << 16);
  for (size_t i = 0; i < log.plots.size(); ++i) {
    Plot& p = log.plots[i];
    // Each radar at one position for runs of 21 plots of the log, its
    // longitude's zero signed by runs of 7: neighbours of one radar share
    // the bits or differ in a sign or in the height.
    p.radar_position = {40.0 + 0.1 * p.radar, (i / 7) % 2 == 0 ? 0.0 : -0.0, 10.0 + 1e-9 * static_cast<double>(i / 21)};
  }
  const CalibrationData data = PrepareCalibrationData(log, ThreeRadars());
  long shared = 0;
  for (size_t i = 1; i < log.plots.size(); ++i)
    shared += std::memcmp(&log.plots[i].radar_position, &log.plots[i - 1].radar_position, sizeof(Geodetic)) == 0;
  EXPECT_GT(shared, static_cast<long>(log.plots.size() / 10));  // the reuse is exercised
  for (size_t i = 0; i < log.plots.size(); ++i) {
    const Eigen::Vector3d x = EcefFromGeodetic(log.plots[i].radar_position);
    const Eigen::Matrix3d t = EcefFromEnuRotation(log.plots[i].radar_position);
    ASSERT_EQ(std::memcmp(data.plots[i].radar_ecef.data(), x.data(), sizeof(double) * 3), 0) << i;
    ASSERT_EQ(std::memcmp(data.plots[i].ecef_from_enu.data(), t.data(), sizeof(double) * 9), 0) << i;
  }
}

// Two plots of one radar and target within 1 ms, once near the start of the
// sorted order and once near its end (the other thread's part): the error
// names the first of the sorted order, as one pass does.
TEST(LoadingParallel, FirstDuplicateOfTheSortedOrderIsReported) {
  PlotLog log = BigLog(12);
  const Sensors sensors = ThreeRadars();
  const auto add_duplicate = [&](int target) {
    for (const Plot& p : log.plots) {
      if (p.target != target) continue;
      Plot d = p;
      d.time_s += 0.0001;
      d.line = static_cast<long>(log.plots.size()) + 2;
      log.plots.push_back(d);
      return;
    }
  };
  add_duplicate(58);
  add_duplicate(1);
  const std::vector<std::vector<int>> groups = SequentialGroups(log);
  std::string expected;
  for (const std::vector<int>& g : groups) {
    for (size_t m = 1; m < g.size() && expected.empty(); ++m) {
      const Plot &a = log.plots[g[m - 1]], &b = log.plots[g[m]];
      if (a.radar == b.radar)
        expected = InputErrorMessage(log.source, b.line, "time_s",
                                     "radar " + log.radar_ids[a.radar] + " has two plots of target " +
                                         log.target_ids[a.target] + " at the same time (lines " +
                                         std::to_string(a.line) + " and " + std::to_string(b.line) + ")");
    }
    if (!expected.empty()) break;
  }
  ASSERT_NE(expected.find("target T1 "), std::string::npos) << expected;
  try {
    PrepareCalibrationData(log, sensors);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), expected);
  }
  // ValidatePlotLog finds both (its duplicate check), reporting the earlier line.
  try {
    ValidatePlotLog(log, sensors, ValidationOptions{});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("(and 1 more such pairs)"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace radreg
