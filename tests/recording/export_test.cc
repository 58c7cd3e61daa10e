// radreg export (SPEC §7): simulate -> export -> decode gives every plot's
// field back within its quantisation, the reference reports too, and the
// navigation within the NMEA decimals; bad options are errors with nothing
// written.
#include "recording/export.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>

#include "io/plot_log.h"
#include "io/reference_io.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "recording/asterix.h"
#include "recording/nmea.h"
#include "recording/pcap.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using testing::SourcePath;
using testing::TempDir;
using testing::ThrowsInputError;

const double kEpoch2026 = 20454.0 * 86400.0;
const double kFoot = 0.3048;

void SimulateInto(const std::string& problem, const std::string& dir) {
  const Problem p = ReadProblem(SourcePath("problems/" + problem + ".json"));
  WriteRunFolder(dir, Simulate(p, 0, SimulationOptions{}));
}

ExportOptions Options(const std::string& run, const std::string& out) {
  ExportOptions o;
  o.run_dir = run;
  o.radars = ParseRadarSources("R1=25/1,R2=25/2");
  o.out_dir = out;
  return o;
}

double WrappedDiffDeg(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180.0) d -= 360.0;
  if (d <= -180.0) d += 360.0;
  return d;
}

class ExportRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(ExportRoundTrip, EveryFieldWithinItsQuantisation) {
  TempDir tmp;
  const std::string run = tmp.Sub("run"), out = tmp.Sub("out");
  SimulateInto(GetParam(), run);
  std::ostringstream summary;
  ExportRun(Options(run, out), summary);
  const PlotLog log = ReadPlotLog(run + "/plots.csv");
  const bool has_reference = std::filesystem::exists(run + "/reference.csv");

  const CaptureContents capture = ReadCapture(out + "/capture.pcap");
  EXPECT_EQ(capture.skipped.Total(), 0);
  AsterixContents asterix;
  for (const UdpDatagram& d : capture.datagrams) {
    EXPECT_EQ(d.dst_port, 8600);
    DecodeAsterix(d.payload.data(), d.payload.size(), "capture", &asterix);
  }
  EXPECT_EQ(asterix.skipped.Total(), 0);
  ASSERT_EQ(asterix.cat048.size(), log.plots.size());

  std::vector<NavTrack> nav;
  for (const std::string& radar : log.radar_ids) {
    nav.push_back(ReadNmea(out + "/" + radar + ".nmea"));
    EXPECT_EQ(nav.back().skipped.Total(), 0);
    EXPECT_EQ(nav.back().first_zda_day, 20454);  // --date's default, 2026-01-01
  }
  const double r_eff = EffectiveEarthRadiusM(kDefaultEarthRadiusFactor);
  std::map<std::pair<int, int>, int> track_of;  // (radar, target) -> track number
  for (size_t i = 0; i < log.plots.size(); ++i) {
    const Plot& p = log.plots[i];
    const Cat048Report& r = asterix.cat048[i];
    SCOPED_TRACE("plot " + std::to_string(i) + " (line " + std::to_string(p.line) + ")");
    ASSERT_TRUE(r.has_source && r.has_time && r.has_descriptor && r.has_polar && r.has_height && r.has_track);
    EXPECT_EQ(r.sac, 25);
    EXPECT_EQ(r.sic, p.radar + 1);
    EXPECT_EQ(r.typ, 1);
    EXPECT_TRUE(r.sim);
    EXPECT_FALSE(r.tst);
    EXPECT_FALSE(r.has_mode3a);  // the shipped problems' ids are neither A: nor S:
    // Time of day: 1/128 s, rounded (run time 0 = midnight).
    ASSERT_GE(p.time_s, 0.0);
    EXPECT_LE(std::fabs(Cat048TimeOfDayS(r) - p.time_s), 1.0 / 256.0 + 1e-9);
    // rho: 1/256 NM rounded; theta: 360/2^16 deg rounded.
    EXPECT_LE(std::fabs(Cat048RangeM(r) - p.measured.range), 1852.0 / 512.0 + 1e-9);
    EXPECT_LE(std::fabs(WrappedDiffDeg(Cat048AzimuthDeg(r), RadToDeg(p.measured.azimuth))), 360.0 / 131072.0 + 1e-12);
    // Elevation back from the 25-ft height with the antenna height the
    // navigation gives at the quantised stamp: the height's rounding (12.5 ft)
    // over dh/de = r (R' + h_a) cos e / (R' + h), with 1 % for the second order.
    const PoseAt pose = InterpolatePose(nav[static_cast<size_t>(p.radar)], kEpoch2026 + Cat048TimeOfDayS(r), 2.0);
    ASSERT_TRUE(pose.position);
    const double h_a = pose.position->height_m, h = Cat048HeightM(r), range = Cat048RangeM(r);
    const double e = std::asin(SinElevationFromHeight(range, h, h_a, kDefaultEarthRadiusFactor));
    const double dh_de = range * (r_eff + h_a) * std::cos(p.measured.elevation) / (r_eff + h);
    EXPECT_LE(std::fabs(e - p.measured.elevation), 1.01 * 12.5 * kFoot / dh_de + 1e-12);
    // One track number per (radar, target), different targets different numbers.
    const auto key = std::make_pair(p.radar, p.target);
    const auto [it, inserted] = track_of.emplace(key, r.track);
    EXPECT_EQ(it->second, r.track);
    // I048/220 exactly for the reference targets' plots.
    const bool reference_target = has_reference && log.target_ids[static_cast<size_t>(p.target)] == "T1";
    EXPECT_EQ(r.has_address, reference_target);
    if (reference_target) {
      EXPECT_EQ(r.address, 1u);
    }
  }
  for (const auto& [a, na] : track_of) {
    for (const auto& [b, nb] : track_of) {
      if (a.first == b.first && a.second != b.second) {
        EXPECT_NE(na, nb);
      }
    }
  }

  // Navigation: a synchronous problem stamps whole seconds, where the NMEA
  // gives the log's own records back to its decimals (lat/lon minutes to
  // 1e-6: 0.5e-6/60 deg; heights 0.005 m; angles 0.005 deg).
  const Problem problem = ReadProblem(SourcePath(std::string("problems/") + GetParam() + ".json"));
  if (!problem.HasSection6Features()) {
    for (const Plot& p : log.plots) {
      const PoseAt pose = InterpolatePose(nav[static_cast<size_t>(p.radar)], kEpoch2026 + p.time_s, 2.0);
      ASSERT_TRUE(pose.position);
      EXPECT_NEAR(pose.position->lat_deg, p.radar_position.lat_deg, 0.5e-6 / 60.0 + 1e-12);
      EXPECT_NEAR(pose.position->lon_deg, p.radar_position.lon_deg, 0.5e-6 / 60.0 + 1e-12);
      EXPECT_NEAR(pose.position->height_m, p.radar_position.height_m, 0.005 + 1e-9);
      if (!p.attitude.stabilized) {
        ASSERT_TRUE(pose.attitude);
        EXPECT_LE(std::fabs(WrappedDiffDeg(pose.attitude->heading_deg, RadToDeg(p.attitude.heading))), 0.005 + 1e-9);
        EXPECT_NEAR(pose.attitude->pitch_deg, RadToDeg(p.attitude.pitch), 0.005 + 1e-9);
        EXPECT_NEAR(pose.attitude->roll_deg, RadToDeg(p.attitude.roll), 0.005 + 1e-9);
      } else {
        EXPECT_FALSE(pose.attitude);
      }
    }
  }

  // CAT021: every reference report, in order.
  if (!has_reference) {
    EXPECT_TRUE(asterix.cat021.empty());
    return;
  }
  const ReferenceLog reference = ReadReferenceLog(run + "/reference.csv");
  ASSERT_EQ(asterix.cat021.size(), reference.reports.size());
  for (size_t i = 0; i < reference.reports.size(); ++i) {
    const ReferenceReport& ref = reference.reports[i];
    const Cat021Report& r = asterix.cat021[i];
    SCOPED_TRACE("reference report " + std::to_string(i));
    ASSERT_TRUE(r.has_source && r.has_descriptor && r.has_time_position && r.has_position_hr && r.has_address &&
                r.has_geometric_height && r.has_quality && r.has_nacp && r.has_gva);
    EXPECT_TRUE(r.sim);
    EXPECT_EQ(r.atp, 0);
    EXPECT_EQ(r.address, 1u);
    EXPECT_LE(std::fabs(Cat021TimeOfDayS(r) - ref.time_s), 1.0 / 256.0 + 1e-9);
    EXPECT_LE(std::fabs(Cat021LatDeg(r) - ref.position.lat_deg), 90.0 / 1073741824.0 + 1e-12);
    EXPECT_LE(std::fabs(WrappedDiffDeg(Cat021LonDeg(r), ref.position.lon_deg)), 90.0 / 1073741824.0 + 1e-12);
    EXPECT_LE(std::fabs(Cat021HeightM(r) - ref.position.height_m), 3.125 * kFoot + 1e-9);
    // sigma_h 10 m: EPU 24.5 m < 30 m -> NACp 9; sigma_v 20 m: VEPU 39.2 m < 45 m -> GVA 2.
    EXPECT_EQ(r.nacp, 9);
    EXPECT_EQ(r.gva, 2);
  }
}

INSTANTIATE_TEST_SUITE_P(ShippedProblems, ExportRoundTrip,
                         ::testing::Values("chen2012", "chen2012_adsb", "chen2012_sway", "chen2012_async"));

TEST(Export, BadOptionsAreErrorsAndWriteNothing) {
  TempDir tmp;
  const std::string run = tmp.Sub("run"), out = tmp.Sub("out");
  SimulateInto("chen2012", run);
  std::ostringstream summary;
  ExportOptions missing = Options(run, out);
  missing.radars.pop_back();
  EXPECT_TRUE(ThrowsInputError([&] { ExportRun(missing, summary); }, {"--radar: radar R2 of", "has no SAC/SIC"}));
  ExportOptions extra = Options(run, out);
  extra.radars.push_back({"R9", 1, 1});
  EXPECT_TRUE(ThrowsInputError([&] { ExportRun(extra, summary); }, {"--radar: R9 has no plots"}));
  ExportOptions same = Options(run, out);
  same.radars[1].sic = 1;
  EXPECT_TRUE(ThrowsInputError([&] { ExportRun(same, summary); }, {"SAC/SIC 25/1 given to two radars"}));
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_TRUE(ThrowsInputError([&] { ExportRun(Options(tmp.Sub("nothing"), out), summary); }, {"plots.csv"}));
  EXPECT_FALSE(std::filesystem::exists(out));
}

TEST(Export, RangeBeyondTheFieldIsAnErrorNamingTheLine) {
  TempDir tmp;
  const std::string run = tmp.Sub("run"), out = tmp.Sub("out");
  SimulateInto("chen2012", run);
  PlotLog log = ReadPlotLog(run + "/plots.csv");
  log.plots[3].measured.range = 500000.0;
  WritePlotLog(run + "/plots.csv", log);
  std::ostringstream summary;
  EXPECT_TRUE(ThrowsInputError([&] { ExportRun(Options(run, out), summary); },
                               {"plots.csv:5: range_m", "beyond I048/040's 256 NM"}));
  EXPECT_FALSE(std::filesystem::exists(out + "/capture.pcap"));
}

TEST(Export, OptionParsers) {
  const std::vector<RadarSource> s = ParseRadarSources("R1=25/1,ship-2.r=0/255");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s[1].radar, "ship-2.r");
  EXPECT_EQ(s[1].sac, 0);
  EXPECT_EQ(s[1].sic, 255);
  for (const char* bad : {"R1=25", "R1=25/256", "R1=0x1/2", "=1/2", "R1=1/2,R1=3/4", ""}) {
    EXPECT_THROW(ParseRadarSources(bad), InputError) << bad;
  }
  EXPECT_EQ(ParseDate("2026-03-14"), 20526);
  for (const char* bad : {"2026-02-30", "2026-3-14", "14.03.2026", "2026-03-14x"}) {
    EXPECT_THROW(ParseDate(bad), InputError) << bad;
  }
  bool ok = false;
  EXPECT_EQ(ModeSAddressOfId("S:4CA2B1", &ok), 0x4CA2B1u);
  EXPECT_TRUE(ok);
  ModeSAddressOfId("S:4CA2B", &ok);
  EXPECT_FALSE(ok);
  EXPECT_EQ(Mode3aOfId("A:0452", &ok), 0452);
  EXPECT_TRUE(ok);
  EXPECT_EQ(Mode3aOfId("A:0452.2", &ok), 0452);
  EXPECT_TRUE(ok);
  Mode3aOfId("A:0482", &ok);
  EXPECT_FALSE(ok);
  Mode3aOfId("R1:T17", &ok);
  EXPECT_FALSE(ok);
}

TEST(Export, CommandLine) {
  TempDir tmp;
  const std::string run = tmp.Sub("run"), out = tmp.Sub("out");
  SimulateInto("chen2012", run);
  const auto ok = testing::RunRadreg("export " + run + " --radar R1=25/1,R2=25/2 --date 2026-03-14 --out " + out, tmp);
  EXPECT_EQ(ok.code, 0) << ok.err;
  EXPECT_THAT(ok.out, ::testing::HasSubstr("400 CAT048 records"));
  EXPECT_EQ(ReadNmea(out + "/R1.nmea").first_zda_day, 20526);
  const auto no_run = testing::RunRadreg("export --radar R1=25/1,R2=25/2 --out " + out, tmp);
  EXPECT_EQ(no_run.code, 2);
  const auto bad_radar = testing::RunRadreg("export " + run + " --radar R1=25 --out " + out, tmp);
  EXPECT_EQ(bad_radar.code, 2);
  EXPECT_THAT(bad_radar.err, ::testing::HasSubstr("--radar: 'R1=25'"));
  const auto foreign = testing::RunRadreg("export " + run + " --radar R1=25/1,R2=25/2 --plots x --out " + out, tmp);
  EXPECT_EQ(foreign.code, 2);
  // An output that is an input (here through a symbolic link) is refused
  // before anything is read or written, as in every command.
  const std::string linked = tmp.Sub("linked");
  std::filesystem::create_directories(linked);
  const std::string plots_before = testing::ReadAll(run + "/plots.csv");
  std::filesystem::create_symlink(run + "/plots.csv", linked + "/capture.pcap");
  const auto over_input = testing::RunRadreg("export " + run + " --radar R1=25/1,R2=25/2 --out " + linked, tmp);
  EXPECT_EQ(over_input.code, 2);
  EXPECT_THAT(over_input.err, ::testing::HasSubstr("--out DIR (capture.pcap)"));
  EXPECT_THAT(over_input.err, ::testing::HasSubstr("RUN_DIR (plots.csv)"));
  EXPECT_EQ(testing::ReadAll(run + "/plots.csv"), plots_before);
  std::filesystem::create_symlink(run + "/reference.csv", linked + "/R2.nmea");
  std::filesystem::remove(linked + "/capture.pcap");
  const auto over_reference = testing::RunRadreg("export " + run + " --radar R1=25/1,R2=25/2 --out " + linked, tmp);
  EXPECT_EQ(over_reference.code, 2);
  EXPECT_THAT(over_reference.err, ::testing::HasSubstr("RUN_DIR (reference.csv)"));
}

}  // namespace
}  // namespace radreg
