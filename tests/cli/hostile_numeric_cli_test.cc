// Hostile numerical input, as a user gives it to `radreg calibrate` and
// `radreg observe`: every bias fixed, extreme trajectory intervals and
// fusion centres, a reference file off the plots' clock, a range of 0. Each
// either works or fails with a clear message naming the flag or the file,
// line and column; none crashes.
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace radreg {
namespace {

using ::radreg::testing::Exit;
using ::radreg::testing::ReadBytes;
using ::radreg::testing::RunRadreg;
using ::radreg::testing::SourcePath;
using ::radreg::testing::TempDir;
using ::radreg::testing::WriteText;
using ::testing::HasSubstr;

const std::string kRun = SourcePath("data/chen2012_run0");
const std::string kPlots = kRun + "/plots.csv";
const std::string kSensors = kRun + "/sensors.json";

// A crash (signal) shows as an exit code above 128 from the shell.
void ExpectNoCrash(const Exit& e, const std::string& what) {
  EXPECT_LT(e.code, 128) << what << "\n" << e.err;
  EXPECT_GE(e.code, 0) << what;
}

// The committed run's sensors with every bias of every radar fixed at its
// prior mean (at the truth for `truth`).
std::string AllFixedSensors(const TempDir& tmp) {
  auto j = nlohmann::json::parse(ReadBytes(kSensors));
  nlohmann::json all = nlohmann::json::array();
  for (const char* b : {"range_m", "range_gain", "azimuth_deg", "elevation_deg", "yaw_deg", "pitch_deg", "roll_deg"})
    all.push_back(b);
  for (auto& r : j["radars"]) r["fixed"] = all;
  return WriteText(tmp, "fixed.json", j.dump(2));
}

// Everything fixed: nothing to estimate, but the residuals at those biases
// are what a user asked for (it was SIGSEGV: Eigen's eigensolver on the
// empty information matrix). Every formulation gives a report whose every
// estimate is `fixed`, and says that nothing was estimated; so does observe.
TEST(HostileNumericCli, EveryBiasFixedIsAReportNotACrash) {
  TempDir tmp;
  const std::string sensors = AllFixedSensors(tmp);
  for (const std::string f : {"ml", "pairwise", "trajectory"}) {
    const std::string report = tmp.Sub("r_" + f + ".json");
    const Exit e = RunRadreg("calibrate --plots " + kPlots + " --sensors " + sensors + " --formulation " + f +
                                 " --report " + report,
                             tmp);
    ExpectNoCrash(e, f);
    ASSERT_EQ(e.code, 0) << f << "\n" << e.err;
    EXPECT_THAT(e.out + e.err, HasSubstr("nothing to estimate")) << f;
    const auto j = nlohmann::json::parse(ReadBytes(report));
    ASSERT_FALSE(j["estimates"].empty()) << f;
    ASSERT_TRUE(j["estimates"].is_object()) << f;
    for (auto it = j["estimates"].begin(); it != j["estimates"].end(); ++it) {
      ASSERT_TRUE(it.value().is_object()) << f << " " << it.key() << " " << it.value().dump();
      if (it.key().find("time_offset") != std::string::npos) continue;
      EXPECT_EQ(it.value().value("determined_by", ""), "fixed") << f << " " << it.key() << " " << it.value().dump();
    }
  }
  const std::string report = tmp.Sub("observe.json");
  const Exit e = RunRadreg("observe --plots " + kPlots + " --sensors " + sensors + " --report " + report, tmp);
  ExpectNoCrash(e, "observe");
  ASSERT_EQ(e.code, 0) << e.err;
  // observe's report: no estimates, the parameters (none free) and the warning.
  const auto j = nlohmann::json::parse(ReadBytes(report));
  EXPECT_TRUE(j["parameters"].empty());
  EXPECT_THAT(j["warnings"].dump(), HasSubstr("nothing to estimate"));
}

// An interval far shorter than the plots' spacing would allocate millions
// of accelerations (it was an uncaught bad_alloc): refused, naming the flag,
// before anything is allocated. The other extremes work or are refused.
TEST(HostileNumericCli, TrajectoryIntervalExtremes) {
  TempDir tmp;
  const std::string base = "calibrate --plots " + kPlots + " --sensors " + kSensors +
                           " --formulation trajectory --report " + tmp.Sub("r.json") + " --trajectory_interval_s ";
  for (const std::string t : {"0.001", "0.3", "1e-300"}) {
    const Exit e = RunRadreg(base + t, tmp);
    ExpectNoCrash(e, t);
    EXPECT_EQ(e.code, 1) << t;
    EXPECT_THAT(e.err, HasSubstr("--trajectory_interval_s")) << t;
    EXPECT_THAT(e.err, HasSubstr("acceleration intervals")) << t;
  }
  for (const std::string t : {"-1", "nan", "inf", "1e300", "1.000001e6"}) {
    const Exit e = RunRadreg(base + t, tmp);
    ExpectNoCrash(e, t);
    EXPECT_EQ(e.code, 2) << t;
    EXPECT_THAT(e.err, HasSubstr("--trajectory_interval_s")) << t;
  }
  // Longer than the whole log: one interval, constant velocity; it runs
  // (and misfits: exit 0 or 1, never a signal).
  for (const std::string t : {"1e6"}) {
    const Exit e = RunRadreg(base + t, tmp);
    ExpectNoCrash(e, t);
    EXPECT_LE(e.code, 1) << t << "\n" << e.err;
  }
}

TEST(HostileNumericCli, FusionCentreExtremes) {
  TempDir tmp;
  const std::string base = "calibrate --plots " + kPlots + " --sensors " + kSensors +
                           " --formulation trajectory --report " + tmp.Sub("r.json") + " --fusion_center ";
  for (const std::string c : {"40,116,1e300", "40,1e300,10", "91,116,10", "40,116,-2e7"}) {
    const Exit e = RunRadreg(base + c, tmp);
    ExpectNoCrash(e, c);
    EXPECT_EQ(e.code, 2) << c;
    EXPECT_THAT(e.err, HasSubstr("--fusion_center")) << c;
  }
  // A fusion centre at the pole, or on the other side of the Earth, is a
  // frame like any other.
  for (const std::string c : {"90,0,0", "-40,-64,10"}) {
    const Exit e = RunRadreg(base + c, tmp);
    ExpectNoCrash(e, c);
    EXPECT_EQ(e.code, 0) << c << "\n" << e.err;
  }
}

// chen2012_adsb shortened to 12 scans, simulated into tmp/run.
std::string SimulateShortAdsb(const TempDir& tmp) {
  auto problem = nlohmann::json::parse(ReadBytes(SourcePath("problems/chen2012_adsb.json")));
  problem["scans"] = 12;
  const std::string path = WriteText(tmp, "problem.json", problem.dump(2));
  const Exit e = RunRadreg("simulate --problem " + path + " --run 0 --out " + tmp.Sub("run"), tmp);
  EXPECT_EQ(e.code, 0) << e.err;
  return tmp.Sub("run");
}

// reference.csv with every stamp shifted by `shift_s` (rows with a stamp
// below `from_s` unshifted).
std::string ShiftedReference(const TempDir& tmp, const std::string& run, double shift_s, double from_s,
                             const std::string& name) {
  std::istringstream in(ReadBytes(run + "/reference.csv"));
  std::ostringstream out;
  std::string line;
  int time_column = -1;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#') {
      out << line << "\n";
      continue;
    }
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (time_column < 0) {
      for (size_t k = 0; k < f.size(); ++k)
        if (f[k] == "time_s") time_column = static_cast<int>(k);
    } else {
      const double t = std::stod(f[time_column]);
      if (t >= from_s) f[time_column] = std::to_string(t + shift_s);
    }
    for (size_t k = 0; k < f.size(); ++k) out << (k ? "," : "") << f[k];
    out << "\n";
  }
  return WriteText(tmp, name, out.str());
}

// A reference file stamped 1e5 s after the log (it was SIGABRT): no report
// lies near the plots, and the file is refused with the spans named. With
// only some reports beyond the plots' span, those are excluded, counted and
// warned about.
TEST(HostileNumericCli, ReferenceOffThePlotsClock) {
  TempDir tmp;
  const std::string run = SimulateShortAdsb(tmp);
  const std::string base = "calibrate --plots " + run + "/plots.csv --sensors " + run +
                           "/sensors.json --formulation trajectory --report " + tmp.Sub("r.json") + " --reference ";
  const Exit e = RunRadreg(base + ShiftedReference(tmp, run, 1e5, -1e300, "late.csv"), tmp);
  ExpectNoCrash(e, "1e5 s late");
  EXPECT_EQ(e.code, 1) << e.err;
  EXPECT_THAT(e.err, HasSubstr("--reference: none of the"));
  EXPECT_THAT(e.err, HasSubstr("clock does not match"));
  EXPECT_FALSE(::radreg::testing::fs::exists(tmp.Sub("r.json")));

  const Exit p = RunRadreg(base + ShiftedReference(tmp, run, 1e5, 30.0, "partly.csv"), tmp);
  ExpectNoCrash(p, "partly late");
  ASSERT_LE(p.code, 1) << p.err;
  const auto j = nlohmann::json::parse(ReadBytes(tmp.Sub("r.json")));
  EXPECT_GT(j["trajectory"]["reference_reports_excluded"].get<int>(), 0);
  EXPECT_GT(j["trajectory"]["reference_reports_used"].get<int>(), 0);
  EXPECT_THAT(p.out + p.err, HasSubstr("reference reports excluded"));
}

// One plot with range 0 (or -0, or a denormal) made the calibration
// "converge" with estimates 176σ off: an input error naming file, line
// and column.
TEST(HostileNumericCli, RangeZeroIsAnInputError) {
  TempDir tmp;
  std::istringstream in(ReadBytes(kPlots));
  for (const std::string r : {"0", "-0", "1e-320"}) {
    std::istringstream lines(ReadBytes(kPlots));
    std::ostringstream out;
    std::string line;
    int n = 0;
    while (std::getline(lines, line)) {
      ++n;
      if (n == 10) {
        // time_s,radar,target,range_m,...: replace the fourth field.
        std::vector<std::string> f;
        std::stringstream ss(line);
        for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
        f[3] = r;
        line.clear();
        for (size_t k = 0; k < f.size(); ++k) line += (k ? "," : "") + f[k];
      }
      out << line << "\n";
    }
    const std::string plots = WriteText(tmp, "plots.csv", out.str());
    const Exit e = RunRadreg("calibrate --plots " + plots + " --sensors " + kSensors + " --report " +
                                 tmp.Sub("r.json"),
                             tmp);
    EXPECT_EQ(e.code, 1) << r;
    EXPECT_THAT(e.err, HasSubstr(plots + ":10: range_m: range below 1 m \"" + r + "\"")) << r;
    EXPECT_FALSE(::radreg::testing::fs::exists(tmp.Sub("r.json")));
  }
}

// --loss cauchy on clean data listed every group (200 of 200 on the
// committed chen2012 run): Cauchy weighs every block below 1. Only weights
// below 0.5 are listed, i.e. a whitened group residual s beyond the scale²
// (9). A clean group's s after the fit is about χ² with 3 degrees of freedom
// (6 residuals, 3 target coordinates): P(s > 9) = 0.029, 6 of 200 expected,
// more than 20 is 6 binomial σ out.
TEST(HostileNumericCli, CauchyOnCleanDataListsFewGroups) {
  TempDir tmp;
  const std::string report = tmp.Sub("r.json");
  const Exit e = RunRadreg("calibrate --plots " + kPlots + " --sensors " + kSensors + " --loss cauchy --report " +
                               report,
                           tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  const auto j = nlohmann::json::parse(ReadBytes(report));
  EXPECT_LT(j["down_weighted"].size(), 20u);
  for (const auto& d : j["down_weighted"]) EXPECT_LT(d["weight"].get<double>(), 0.5);
}

}  // namespace
}  // namespace radreg
