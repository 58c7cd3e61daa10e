// The zenith branch of the estimators that invert a plot on its own (the
// pairwise formulation, the recursive filters): residuals/zenith_branch.h,
// docs/zenith.md. A target passing within its elevation bias of straight
// over R1: the reports there are folded, and the plain inversion of such a
// report is the target's mirror image across the zenith, 2Δε·r ≈ 350 m
// away; noise-free data must be recovered as if nothing were folded.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "batch/calibrate.h"
#include "residuals/zenith_branch.h"
#include "filters/filter_runner.h"
#include "io/plot_log.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "model/direction.h"
#include "model/measurement.h"
#include "sim/simulator.h"

namespace radreg {
namespace {

// The model level: a raw elevation above 90° folded by the radar; the
// plain inversion (reported minus bias) is the mirror image, the unfolded
// reading's is the target.
TEST(ZenithBranch, UnfoldedReadingInvertsToTheTarget) {
  const double az_p = DegToRad(30.0), el_p = DegToRad(89.5), r = 5000.0;
  double bias[kNumBiases] = {0, 0, DegToRad(1.0), DegToRad(2.0), 0, 0, 0};
  double az = az_p + bias[kAzimuth], el = el_p + bias[kElevation];  // 91.5°: folded
  FoldDirection(&az, &el);
  ASSERT_LT(el, kPi / 2);
  const Vec3<double> target = CartesianFromPolar(r, az_p, el_p);
  const Vec3<double> plain = PlatformFromMeasurement(Polar<double>{r, az, el}, bias);
  double raw_az, raw_el;
  UnfoldedReading(az, el, &raw_az, &raw_el);
  const Vec3<double> unfolded = PlatformFromMeasurement(Polar<double>{r, raw_az, raw_el}, bias);
  EXPECT_LT((unfolded - target).norm(), 1e-9 * r);
  // The mirror image: 2Δε r apart (to first order, the chord of 4°).
  EXPECT_NEAR((plain - target).norm(), 2 * r * std::sin(bias[kElevation]), 1e-6 * r);
  // The same line of sight as reported.
  EXPECT_LT((CartesianFromPolar(1.0, raw_az, raw_el) - CartesianFromPolar(1.0, az, el)).norm(), 1e-15);
  // Which readings are possible at this bias: both within Δε of the
  // zenith, only the plain one farther away (no margin here).
  EXPECT_EQ(AdmissibleReadings(el, bias[kElevation], 0.0), DirectionReadings::kBoth);
  EXPECT_EQ(AdmissibleReadings(DegToRad(87.9), bias[kElevation], 0.0), DirectionReadings::kPlain);
  EXPECT_EQ(AdmissibleReadings(DegToRad(87.9), bias[kElevation], DegToRad(0.2)), DirectionReadings::kBoth);
  // With a negative bias the unfolded reading is never possible; a report
  // above 90° + Δε is possible on neither (beyond the margin): plain.
  EXPECT_EQ(AdmissibleReadings(DegToRad(89.5), DegToRad(-2.0), 0.0), DirectionReadings::kPlain);
  EXPECT_EQ(AdmissibleReadings(DegToRad(89.9), DegToRad(-0.2), 0.0), DirectionReadings::kPlain);
  // The nadir alike.
  UnfoldedReading(0.0, DegToRad(-89.0), &raw_az, &raw_el);
  EXPECT_NEAR(RadToDeg(raw_el), -91.0, 1e-12);
}

Problem Chen2012() { return ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json"); }

// chen2012 with the radars at rest and the target passing 40 m from
// straight over R1, 5 km up, at 150 m/s (true elevation up to 89.5°; with
// R1's elevation offset of 2° the reports of about 2.4 s of the pass are
// folded, 4 scans a second), as tests/sim/zenith_test.cc.
Problem OverheadProblem() {
  Problem p = Chen2012();
  for (auto& r : p.radars) {
    r.platform.enu_velocity_mps = {0, 0, 0};
    r.platform.accel_noise_mps2 = {0, 0, 0};
    r.scan_interval_s = 0.25;
  }
  p.targets[0].enu_state = {-30000, 150, 40, 0, 5000, 0};
  p.targets[0].accel_noise_mps2 = {0, 0, 0};
  p.scan_interval_s = 0.25;
  p.scans = 1600;
  return p;
}

SimulatedRun NoiseFree(const Problem& p) {
  SimulationOptions quiet;
  quiet.measurement_noise = false;
  quiet.process_noise = false;
  return Simulate(p, 0, quiet);
}

// The sensors the estimators are told: the attitude biases held at the
// truth (one straight track does not determine them), noise σ scaled by
// noise_scale (the weights of noise-free data: they set how far apart the
// two readings are in the other radar's spread).
Sensors TheSensors(const Problem& p, double noise_scale, bool priors) {
  Sensors s = p.ToSensors();
  for (size_t r = 0; r < s.radars.size(); ++r) {
    if (!priors) s.radars[r].prior_std.fill(std::nullopt);
    for (int b : {kYaw, kPitch, kRoll}) {
      s.radars[r].fixed[b] = true;
      s.radars[r].prior_mean[b] = p.radars[r].bias[b];
    }
    s.radars[r].sigma_range_m *= noise_scale;
    s.radars[r].sigma_azimuth_rad *= noise_scale;
    s.radars[r].sigma_elevation_rad *= noise_scale;
  }
  return s;
}

// The plots of R1 that need a branch at the true biases, and among them
// those the radar folded (raw elevation above 90°).
void CountBandPlots(const Problem& p, const CalibrationData& data, int* in_band, int* folded) {
  *in_band = *folded = 0;
  for (const PlotGeometry& g : data.plots) {
    if (g.radar != 0) continue;
    if (!NeedsZenithBranch(g, p.radars[0].bias.data())) continue;
    ++*in_band;
    // Folded: the plain inversion is not where the target is, i.e. the
    // reported azimuth minus the bias points away from the track's side.
    const double east = -30000 + 150 * g.time_s;
    const double az = g.measured.azimuth - p.radars[0].bias[kAzimuth];
    if (std::sin(az) * east < 0) ++*folded;
  }
}

double WorstRelativeError(const Problem& p, const std::vector<BiasVector>& biases) {
  double worst = 0;
  for (int k = 0; k < 2; ++k)
    for (int b : {kRange, kRangeGain, kAzimuth, kElevation})
      worst = std::max(worst, std::abs(biases[k][b] - p.radars[k].bias[b]) / std::abs(p.radars[k].bias[b]));
  return worst;
}

std::vector<BiasVector> Start(const Problem& p) {
  std::vector<BiasVector> start(2, BiasVector{});
  for (int k = 0; k < 2; ++k) {
    start[k] = p.radars[k].bias;
    for (int b : {kRange, kRangeGain, kAzimuth, kElevation}) start[k][b] *= 0.8;
  }
  return start;
}

struct PairwiseVariant {
  const char* name;
  PairwiseGeometry geometry;
  bool reference_autodiff;
  bool cauchy;
};

constexpr PairwiseVariant kVariants[] = {
    {"fused", PairwiseGeometry::kFused, false, false},
    {"measured", PairwiseGeometry::kMeasured, false, false},
    {"fused, reference", PairwiseGeometry::kFused, true, false},
    {"fused, cauchy", PairwiseGeometry::kFused, false, true},
};

BatchOptions PairwiseOptions(const PairwiseVariant& v) {
  BatchOptions o;
  o.formulation = Formulation::kPairwise;
  o.model = ModelKind::kRotation;
  o.pairwise_geometry = v.geometry;
  o.reference_autodiff = v.reference_autodiff;
  if (v.cauchy) o.loss = LossKind::kCauchy;
  return o;
}

// Noise-free, the other radar's view decisive (σ 1e-4 of chen2012's: R2's
// spread 4 cm, the two readings 350 m apart): every folded plot is read on
// its branch and every bias is recovered to rounding. (The fused geometry
// subtracts the mean the noise would give the inversion, ~r σ² (docs/
// pairwise.md), absent from noise-free data: with chen2012's σ / 100 that
// alone is 8e-7 of the biases; at 1e-4 it is below 1e-10.)
TEST(ZenithBranch, PairwiseRecoversFoldedPlotsNoiseFree) {
  const Problem p = OverheadProblem();
  const SimulatedRun run = NoiseFree(p);
  const Sensors s = TheSensors(p, 1e-4, false);
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  int in_band = 0, folded = 0;
  CountBandPlots(p, data, &in_band, &folded);
  ASSERT_GT(folded, 0) << "no folded plot: the test would not test the fold";
  for (const PairwiseVariant& v : kVariants) {
    const CalibrationResult r = RunBatch(data, s, PairwiseOptions(v), true, Start(p));
    ASSERT_TRUE(r.converged) << v.name << ": " << r.termination;
    EXPECT_EQ(r.zenith_undecidable_groups, 0) << v.name;
    const double worst = WorstRelativeError(p, r.biases);
    EXPECT_LT(worst, 1e-9) << v.name;
    std::printf("%s: %d plots in the band, %d folded, worst relative error %.2e, cost %.2e\n", v.name, in_band,
                folded, worst, r.cost);
  }
}

// With chen2012's own σ (0.5°: R2's spread ~420 m at 48 km, the readings
// 350 m apart) the branch of the plots in the band cannot be told: their
// groups are left out, counted and warned about. The estimate is then the
// one of the same log without those plots: to rounding for both geometries
// (and, measured, the truth to rounding; the fused geometry's estimate of
// noise-free data is off by its noise-mean correction, see above).
TEST(ZenithBranch, UndecidableGroupsExcludedAndCounted) {
  const Problem p = OverheadProblem();
  const SimulatedRun run = NoiseFree(p);
  const Sensors s = TheSensors(p, 1.0, false);
  const CalibrationData data = PrepareCalibrationData(run.plots, s);
  int in_band = 0, folded = 0;
  CountBandPlots(p, data, &in_band, &folded);
  ASSERT_GT(folded, 0);
  for (const PairwiseVariant& v : kVariants) {
    const CalibrationResult r = RunBatch(data, s, PairwiseOptions(v), true, Start(p));
    ASSERT_TRUE(r.converged) << v.name << ": " << r.termination;
    // Every folded plot's group is undecidable (the plain and the unfolded
    // readings both within the spread), at most every plot in the band.
    EXPECT_GE(r.zenith_undecidable_groups, folded) << v.name;
    EXPECT_LE(r.zenith_undecidable_groups, in_band) << v.name;
    const bool warned = std::any_of(r.warnings.begin(), r.warnings.end(), [](const std::string& w) {
      return w.find("groups left out") != std::string::npos && w.find("zenith") != std::string::npos;
    });
    EXPECT_TRUE(warned) << v.name;
    if (v.geometry == PairwiseGeometry::kMeasured) {
      EXPECT_LT(WorstRelativeError(p, r.biases), 1e-9) << v.name;
    }
    // The same log without R1's plots in the band at the solution.
    PlotLog reduced = run.plots;
    reduced.plots.clear();
    int removed = 0;
    for (size_t i = 0; i < run.plots.plots.size(); ++i) {
      const PlotGeometry& g = data.plots[i];
      ASSERT_EQ(g.plot, static_cast<int>(i));
      if (g.radar == 0 && NeedsZenithBranch(g, r.biases[0].data())) {
        ++removed;
        continue;
      }
      reduced.plots.push_back(run.plots.plots[i]);
    }
    EXPECT_EQ(removed, r.zenith_undecidable_groups) << v.name;
    const CalibrationData reduced_data = PrepareCalibrationData(reduced, s);
    const CalibrationResult without = RunBatch(reduced_data, s, PairwiseOptions(v), true, Start(p));
    ASSERT_TRUE(without.converged) << v.name;
    EXPECT_EQ(without.zenith_undecidable_groups, 0) << v.name;
    double worst = 0;
    for (int k = 0; k < 2; ++k)
      for (int b : {kRange, kRangeGain, kAzimuth, kElevation}) {
        const double rel = std::abs(r.biases[k][b] - without.biases[k][b]) / std::abs(p.radars[k].bias[b]);
        worst = std::max(worst, rel);
        EXPECT_LT(rel, 1e-9) << v.name << " " << BiasFullName(p.radars[k].sensor.id, b);
      }
    std::printf("%s: %d of %d plots in the band left out; vs the log without them %.2e\n", v.name,
                r.zenith_undecidable_groups, in_band, worst);
  }
}

// The filters (the rotation model's; the ABCM's leave out every plot above
// 80°) on the same noise-free pass, σ such that the branch is decided (R1
// 0.2°: 17 m at 5 km, R2 0.02°: 17 m at 48 km, against 350 m) and the
// filters are consistent (with σ 1/100 of chen2012's they are not, fold or
// no fold: their one linearisation per scan leaves errors of tens of σ on
// a pass nowhere near the zenith): their estimates are those of the same
// data with the fold not triggered (every folded report given as the raw
// measurement, elevation above 90°; the plain inversion of the folded
// report is 350 m off, so without the branch they differ), no group is left
// out, and they are within 3σ of the truth (noise-free: the filters' own
// linearisation error, 1.3σ at most here).
TEST(ZenithBranch, FiltersUnaffectedByTheFold) {
  const Problem p = OverheadProblem();
  const SimulatedRun run = NoiseFree(p);
  Sensors s = TheSensors(p, 0.4, true);
  s.radars[1].sigma_range_m *= 0.1;
  s.radars[1].sigma_azimuth_rad *= 0.1;
  s.radars[1].sigma_elevation_rad *= 0.1;
  const CalibrationData folded_data = PrepareCalibrationData(run.plots, s);
  CalibrationData raw_data = folded_data;
  int unfolded = 0;
  for (PlotGeometry& g : raw_data.plots) {
    if (g.radar != 0) continue;
    const double east = -30000 + 150 * g.time_s;
    if (g.measured.elevation > DegToRad(85.0) && std::sin(g.measured.azimuth - p.radars[0].bias[kAzimuth]) * east < 0) {
      g = UnfoldedPlot(g);
      ++unfolded;
    }
  }
  ASSERT_GT(unfolded, 0);
  for (FilterMethod m : {FilterMethod::kAamSrukf, FilterMethod::kAamKf}) {
    for (GeometryKind geometry : {GeometryKind::kFused, GeometryKind::kMeasured}) {
      FilterOptions o;
      o.method = m;
      o.geometry = geometry;
      o.log_per_solve = false;
      const FilterResult folded = RunFilter(folded_data, s, o);
      const FilterResult raw = RunFilter(raw_data, s, o);
      const std::string name = std::string(FilterMethodName(m)) + " " + GeometryName(geometry);
      EXPECT_EQ(folded.zenith_undecidable_groups, 0) << name;
      double worst_shift = 0, worst_error = 0;
      for (int i = 0; i < folded.layout.size(); ++i) {
        const double sd = std::sqrt(folded.covariance(i, i));
        worst_shift = std::max(worst_shift, std::abs(folded.state[i] - raw.state[i]) / sd);
        const StateElement& e = folded.layout.elements()[i];
        const BiasVector& bias = p.radars[e.radar].bias;
        const double truth = e.azimuth_minus_yaw ? bias[kAzimuth] - bias[kYaw] : bias[e.bias];
        worst_error = std::max(worst_error, std::abs(folded.state[i] - truth) / sd);
        EXPECT_LT(std::abs(folded.state[i] - raw.state[i]), 1e-6 * sd) << name << " " << e.name;
        EXPECT_LT(std::abs(folded.state[i] - truth), 3.0 * sd) << name << " " << e.name;
      }
      std::printf("%s: folded vs raw %.2eσ, vs the truth %.2fσ, %d undecidable\n", name.c_str(), worst_shift,
                  worst_error, folded.zenith_undecidable_groups);
    }
  }
}

}  // namespace
}  // namespace radreg
