// Straight-flying aircraft for synthetic registration geometries: the
// sorties of the benchmarks (tools/bench/bench_support.h) and of the
// accuracy tests (ML against pairwise, the ML bias correction).
#ifndef RADREG_SIM_STRAIGHT_AIRCRAFT_H_
#define RADREG_SIM_STRAIGHT_AIRCRAFT_H_

#include <cmath>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

#include "data/problem.h"
#include "model/angles.h"

namespace radreg {

// `count` targets T1, T2, ... placed by a generator seeded with `seed`:
// 20-150 km from the fusion centre on a uniform bearing, at 2-10 km
// altitude, flying level and straight (no motion noise) at 100-300 m/s on a
// uniform heading. The same seed gives the same aircraft.
inline std::vector<ProblemTarget> StraightAircraft(int count, std::uint64_t seed = 20120406) {
  std::vector<ProblemTarget> targets;
  targets.reserve(count > 0 ? count : 0);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int j = 0; j < count; ++j) {
    ProblemTarget t;
    t.id = "T" + std::to_string(j + 1);
    const double bearing = 2.0 * kPi * unit(rng), distance = 20000.0 + 130000.0 * unit(rng);
    const double heading = 2.0 * kPi * unit(rng), speed = 100.0 + 200.0 * unit(rng);
    const double height = 2000.0 + 8000.0 * unit(rng);
    t.enu_state = {distance * std::sin(bearing), speed * std::sin(heading),
                   distance * std::cos(bearing), speed * std::cos(heading), height, 0.0};
    t.accel_noise_mps2 = {0.0, 0.0, 0.0};
    targets.push_back(t);
  }
  return targets;
}

}  // namespace radreg

#endif  // RADREG_SIM_STRAIGHT_AIRCRAFT_H_
