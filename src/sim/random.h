// Reproducible random numbers for the simulator, independent of the C++
// library: every draw is a function of the problem's seed and of where it is
// used, and is the same on every conforming implementation.
//
// Engine: std::mt19937_64, whose output sequence and single-integer seeding
// are fully specified by the C++ standard ([rand.eng.mers], [rand.predef]:
// the 10000th output of a default-constructed engine is
// 9981545732273789042). The standard's distributions are NOT used: their
// algorithms are implementation-defined, so std::normal_distribution gives
// different numbers under libstdc++ and libc++.
//
// Uniform: the top 53 bits of one engine output, times 2^-53, so a value in
// [0, 1) on the grid k 2^-53 (every such value exact in a double).
//
// Gaussian: Marsaglia's polar method (Marsaglia & Bray, "A convenient method
// for generating normal variables", SIAM Review 6(3), 1964,
// doi 10.1137/1006063). u = 2U1 - 1 and v = 2U2 - 1 from two uniforms;
// (u, v) is rejected unless 0 < s = u^2 + v^2 < 1; then u m and v m with
// m = sqrt(-2 ln(s) / s) are two independent N(0, 1) draws. Both are used:
// the first is returned, the second kept for the next call. Besides the
// engine only sqrt (correctly rounded by IEEE 754) and log enter.
//
// Seeding scheme (the simulator's streams, sim/simulator.h):
//   run_seed    = SplitMix64First(SplitMix64First(problem_seed) ^ run)
//   stream_seed = SplitMix64First(SplitMix64First(run_seed ^ purpose) ^ entity)
// where SplitMix64First(x) is the first output of SplitMix64 seeded with x
// (Steele, Lea & Flood, "Fast splittable pseudorandom number generators",
// OOPSLA 2014, doi 10.1145/2660193.2660195; Vigna's splitmix64.c), and each
// stream is an mt19937_64 seeded with stream_seed. SplitMix64First is a
// bijection of the 64-bit integers, so for one problem seed distinct runs
// give distinct run seeds, and within a run distinct (purpose, entity) give
// distinct stream seeds. Run k thus depends only on (problem seed, k), and
// each platform's process noise, each target's process noise and each
// radar's measurement noise (and each reference target's report errors)
// has a stream of its own: switching one off, or
// drawing more from it, leaves every other stream's draws unchanged.
#ifndef RADREG_SIM_RANDOM_H_
#define RADREG_SIM_RANDOM_H_

#include <cstdint>
#include <random>

namespace radreg {

// SplitMix64 (splitmix64.c): state += 0x9e3779b97f4a7c15, then the output
// mix of the new state. Seeded with 1234567 its first outputs are
// 6457827717110365317, 3203168211198807973, 9817491932198370423.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t state) : state_(state) {}
  std::uint64_t Next();

 private:
  std::uint64_t state_;
};

// The first output of SplitMix64 seeded with x: a bijective 64-bit mix.
std::uint64_t SplitMix64First(std::uint64_t x);

// What a random stream of a simulated run is used for. The numeric values
// enter the seeds: never renumber them (that would change every run).
enum class NoisePurpose : std::uint64_t {
  kPlatformMotion = 1,  // a ship's white-acceleration process noise
  kTargetMotion = 2,    // a target's white-acceleration process noise
  kMeasurement = 3,     // a radar's range/azimuth/elevation noise
  kTruthFromPrior = 4,  // a radar's true biases drawn from its prior (Monte Carlo)
  kReference = 5,       // a reference target's report errors (SPEC §6, reference.csv)
};

// The seed of run `run` (>= 0) of a problem whose "seed" is problem_seed.
// This is the "seed" written to truth.json (SPEC §5.5).
std::uint64_t RunSeed(std::uint64_t problem_seed, int run);

// The seed of one stream of a run: `entity` is the radar index (problem
// order) for kPlatformMotion and kMeasurement, the target index (problem
// order) for kTargetMotion and kReference.
std::uint64_t StreamSeed(std::uint64_t run_seed, NoisePurpose purpose, int entity);

// Uniform and standard normal draws from one mt19937_64 stream (see the top
// of this file for the exact algorithms).
class GaussianGenerator {
 public:
  explicit GaussianGenerator(std::uint64_t seed) : engine_(seed) {}

  // A uniform draw in [0, 1): (engine() >> 11) * 2^-53.
  double Uniform();

  // A standard normal draw, N(0, 1) (Marsaglia polar, both outputs used).
  double Gaussian();

 private:
  std::mt19937_64 engine_;
  bool has_spare_ = false;
  double spare_ = 0.0;
};

}  // namespace radreg

#endif  // RADREG_SIM_RANDOM_H_
