// Hostile input and output paths, as a user meets them on the command line:
// an output over an input or over another output, a symbolic link as an
// output, endless files, unclear messages, integer flags that overflow, a
// Monte Carlo folder of another study, a truth file for other radars.
#include <filesystem>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/test_support.h"

namespace radreg {
namespace {

namespace fs = std::filesystem;
using ::radreg::testing::Exit;
using ::radreg::testing::ReadBytes;
using ::radreg::testing::RunRadreg;
using ::radreg::testing::SourcePath;
using ::radreg::testing::TempDir;
using ::radreg::testing::WriteText;
using ::testing::HasSubstr;
using nlohmann::json;

const std::string kRun = SourcePath("data/chen2012_run0");

// Copies the sample run's plots, sensors and truth into tmp, so that a test
// can check that an input is left as it was.
struct Inputs {
  explicit Inputs(const TempDir& tmp)
      : plots(tmp.Sub("plots.csv")), sensors(tmp.Sub("sensors.json")), truth(tmp.Sub("truth.json")) {
    fs::copy_file(kRun + "/plots.csv", plots);
    fs::copy_file(kRun + "/sensors.json", sensors);
    fs::copy_file(kRun + "/truth.json", truth);
  }
  std::string plots, sensors, truth;
  std::string Flags() const { return " --plots " + plots + " --sensors " + sensors; }
};

// The expectations of a refused output: usage error (exit 2), the message,
// the inputs unchanged and nothing written.
void ExpectRefused(const Exit& e, const std::string& message) {
  EXPECT_EQ(e.code, 2) << e.err;
  EXPECT_THAT(e.err, HasSubstr(message));
}

TEST(OutputsOverInputs, CalibrateRefusesAReportOrRectifiedOverAnInput) {
  TempDir tmp;
  const Inputs in(tmp);
  const std::string plots = ReadBytes(in.plots), sensors = ReadBytes(in.sensors), truth = ReadBytes(in.truth);
  ExpectRefused(RunRadreg("calibrate" + in.Flags() + " --report " + in.plots, tmp),
                "--report would replace the input --plots " + in.plots + ": an output may not be an input");
  // Another spelling of the same path.
  ExpectRefused(RunRadreg("calibrate" + in.Flags() + " --rectified " + tmp.path() + "/./x/../sensors.json", tmp),
                "--rectified would replace the input --sensors");
  ExpectRefused(RunRadreg("calibrate" + in.Flags() + " --truth " + in.truth + " --report " + in.truth, tmp),
                "--report would replace the input --truth");
  // Through a symbolic link and a hard link.
  fs::create_symlink(in.plots, tmp.Sub("link.csv"));
  ExpectRefused(RunRadreg("calibrate" + in.Flags() + " --rectified " + tmp.Sub("link.csv"), tmp),
                "--rectified would replace the input --plots");
  fs::create_hard_link(in.sensors, tmp.Sub("hard.json"));
  ExpectRefused(RunRadreg("calibrate" + in.Flags() + " --report " + tmp.Sub("hard.json"), tmp),
                "--report would replace the input --sensors");
  // Two outputs in one file.
  ExpectRefused(RunRadreg("calibrate" + in.Flags() + " --report " + tmp.Sub("r.json") + " --rectified " +
                              tmp.Sub("r.json"),
                          tmp),
                "--rectified and --report are one file");
  EXPECT_FALSE(fs::exists(tmp.Sub("r.json")));
  // observe --report over --at.
  ExpectRefused(RunRadreg("observe" + in.Flags() + " --at " + in.truth + " --report " + in.truth, tmp),
                "--report would replace the input --at");
  EXPECT_EQ(ReadBytes(in.plots), plots);
  EXPECT_EQ(ReadBytes(in.sensors), sensors);
  EXPECT_EQ(ReadBytes(in.truth), truth);
}

TEST(OutputsOverInputs, FilterSimulateAndMonteCarloRefuseToo) {
  TempDir tmp;
  const Inputs in(tmp);
  const std::string plots = ReadBytes(in.plots);
  ExpectRefused(RunRadreg("filter --method aam-kf" + in.Flags() + " --history " + in.plots, tmp),
                "--history would replace the input --plots");
  EXPECT_EQ(ReadBytes(in.plots), plots);
  // simulate --out DIR writes DIR/sensors.json: the problem may not be it.
  fs::create_directories(tmp.Sub("run"));
  fs::copy_file(SourcePath("problems/chen2012.json"), tmp.Sub("run/sensors.json"));
  ExpectRefused(RunRadreg("simulate --problem " + tmp.Sub("run/sensors.json") + " --out " + tmp.Sub("run"), tmp),
                "--out " + tmp.Sub("run") + " (its sensors.json) would replace the input --problem");
  EXPECT_FALSE(fs::exists(tmp.Sub("run/plots.csv")));
  // montecarlo: a problem inside the study's runs/ or named like its summary.
  fs::create_directories(tmp.Sub("mc/runs"));
  fs::copy_file(SourcePath("problems/chen2012.json"), tmp.Sub("mc/runs/p.json"));
  ExpectRefused(RunRadreg("montecarlo --problem " + tmp.Sub("mc/runs/p.json") + " --out " + tmp.Sub("mc") +
                              " --runs 1 --figures=false",
                          tmp),
                "(its runs/) would replace the input --problem " + tmp.Sub("mc/runs/p.json") + " (inside it)");
  fs::copy_file(SourcePath("problems/chen2012.json"), tmp.Sub("mc/summary.md"));
  ExpectRefused(RunRadreg("montecarlo --problem " + tmp.Sub("mc/summary.md") + " --out " + tmp.Sub("mc") +
                              " --runs 1 --figures=false",
                          tmp),
                "(its summary.md) would replace the input --problem");
  // montecarlo-merge a b --out a.
  fs::create_directories(tmp.Sub("a/runs"));
  fs::create_directories(tmp.Sub("b/runs"));
  ExpectRefused(RunRadreg("montecarlo-merge " + tmp.Sub("a") + " " + tmp.Sub("b") + " --out " + tmp.Sub("a/"), tmp),
                "is the shard folder " + tmp.Sub("a") + ": a merge writes its summary into a folder of its own");
  ExpectRefused(RunRadreg("montecarlo-merge " + tmp.Sub("a") + " --out " + tmp.Sub("b"), tmp),
                "holds a study's runs/");
}

TEST(OutputsOverInputs, AReportThatIsASymbolicLinkIsWrittenThrough) {
  TempDir tmp;
  const Inputs in(tmp);
  fs::create_directories(tmp.Sub("reports"));
  fs::create_symlink("reports/latest.json", tmp.Sub("report.json"));
  const Exit e = RunRadreg("calibrate" + in.Flags() + " --report " + tmp.Sub("report.json"), tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_TRUE(fs::is_symlink(tmp.Sub("report.json")));
  EXPECT_EQ(json::parse(ReadBytes(tmp.Sub("reports/latest.json")))["converged"], true);
}

TEST(EndlessInput, JsonAndCsvReadersStopAtTheirBounds) {
  TempDir tmp;
  const Inputs in(tmp);
  Exit e = RunRadreg("calibrate --plots " + in.plots + " --sensors /dev/zero", tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("/dev/zero: larger than the 256 MiB a radreg JSON file may have (or endless"));
  e = RunRadreg("calibrate --plots /dev/zero --sensors " + in.sensors, tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("/dev/zero:1: a line longer than 16 MiB"));
  e = RunRadreg("calibrate --plots " + in.plots + " --sensors " + in.sensors + " --truth /dev/zero", tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("/dev/zero: larger than the 256 MiB"));
}

// A problem whose plot count exceeds the limit is refused before anything
// is allocated, naming the key; --max_plots raises the limit.
TEST(EndlessInput, SimulateRefusesAProblemWithTooManyPlots) {
  TempDir tmp;
  json p = json::parse(ReadBytes(SourcePath("problems/chen2012.json")));
  p["radars"][1]["scan_interval_s"] = 1e-9;
  WriteText(tmp.Sub("p.json"), p.dump());
  Exit e = RunRadreg("simulate --problem " + tmp.Sub("p.json") + " --out " + tmp.Sub("run"), tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("p.json: radars[1].scan_interval_s: 1e-09 s over 1000 s (200 scans of "
                               "scan_interval_s 5 s) and 1 targets make 1000000000200 plots, more than the "
                               "limit of 1e+07 (radreg simulate --max_plots raises it)"));
  EXPECT_FALSE(fs::exists(tmp.Sub("run")));
  json q = json::parse(ReadBytes(SourcePath("problems/chen2012.json")));
  q["scans"] = 2000000000;
  WriteText(tmp.Sub("q.json"), q.dump());
  e = RunRadreg("simulate --problem " + tmp.Sub("q.json") + " --out " + tmp.Sub("run"), tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("q.json: scans: 2000000000 scans need as many track samples, more than the limit"));
  // Under a lowered limit the shipped problem (400 plots) is refused, at
  // the limit it simulates.
  e = RunRadreg("simulate --problem " + SourcePath("problems/chen2012.json") + " --out " + tmp.Sub("run") +
                    " --max_plots 399",
                tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("scan_interval_s: 5 s over 1000 s (200 scans of scan_interval_s 5 s) and 1 targets "
                               "make 400 plots, more than the limit of 399"));
  e = RunRadreg("simulate --problem " + SourcePath("problems/chen2012.json") + " --out " + tmp.Sub("run") +
                    " --max_plots 400",
                tmp);
  EXPECT_EQ(e.code, 0) << e.err;
}

TEST(UnclearMessages, SayWhatIsWrong) {
  TempDir tmp;
  const Inputs in(tmp);
  // CR-only line ends.
  std::string cr = ReadBytes(in.plots);
  for (char& c : cr)
    if (c == '\n') c = '\r';
  WriteText(tmp.Sub("cr.csv"), cr);
  Exit e = RunRadreg("calibrate --plots " + tmp.Sub("cr.csv") + " --sensors " + in.sensors, tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("cr.csv:1: a carriage return inside a line: CR-only line endings are not supported"));
  // CRLF is fine.
  std::string crlf;
  for (char c : ReadBytes(in.plots)) crlf += c == '\n' ? std::string("\r\n") : std::string(1, c);
  WriteText(tmp.Sub("crlf.csv"), crlf);
  e = RunRadreg("observe --plots " + tmp.Sub("crlf.csv") + " --sensors " + in.sensors + " --report " +
                    tmp.Sub("o.json"),
                tmp);
  EXPECT_EQ(e.code, 0) << e.err;
  // A folder as --plots.
  e = RunRadreg("calibrate --plots " + tmp.path() + " --sensors " + in.sensors, tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr(tmp.path() + ": cannot open: is a directory, not a CSV file"));
  // σ 1e-300 and a prior mean 1e300 are named at reading.
  json s = json::parse(ReadBytes(in.sensors));
  s["radars"][0]["noise"]["range_m"] = 1e-300;
  WriteText(tmp.Sub("tiny.json"), s.dump());
  e = RunRadreg("calibrate --plots " + in.plots + " --sensors " + tmp.Sub("tiny.json"), tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("tiny.json: radars[0].noise.range_m: must be > 0: a number in [1e-06, 1e+07] m"));
  EXPECT_THAT(e.err, ::testing::Not(HasSubstr("did not converge")));
  s = json::parse(ReadBytes(in.sensors));
  s["radars"][1]["prior"]["mean"]["elevation_deg"] = 1e300;
  WriteText(tmp.Sub("huge.json"), s.dump());
  e = RunRadreg("calibrate --plots " + in.plots + " --sensors " + tmp.Sub("huge.json"), tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("huge.json: radars[1].prior.mean.elevation_deg: must be a number in [-360, 360] deg"));
  // A duplicate key.
  WriteText(tmp.Sub("dup.json"), R"({"radars": [{"id": "R1", "noise": {"range_m": 50, "azimuth_deg": 0.5,
      "elevation_deg": 0.5, "azimuth_deg": 5}}]})");
  e = RunRadreg("calibrate --plots " + in.plots + " --sensors " + tmp.Sub("dup.json"), tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("dup.json: radars[0].noise.azimuth_deg: duplicate key"));
}

TEST(UnclearMessages, IntegerFlagsDoNotOverflow) {
  TempDir tmp;
  const std::string problem = SourcePath("problems/chen2012.json");
  Exit e = RunRadreg("montecarlo --problem " + problem + " --out " + tmp.Sub("mc") +
                         " --first_run 2147483647 --runs 2 --figures=false",
                     tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--first_run 2147483647 with --runs 2: the last run index exceeds 2147483647"));
  EXPECT_FALSE(fs::exists(tmp.Sub("mc")));
  e = RunRadreg("montecarlo --problem " + problem + " --out " + tmp.Sub("mc") + " --threads 2147483647", tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--threads must be in [1, 1024], got 2147483647"));
  const Inputs in(tmp);
  e = RunRadreg("calibrate" + in.Flags() + " --threads 2147483647", tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--threads must be in [1, 1024], got 2147483647"));
  // Beyond an int: gflags refuses the value itself.
  e = RunRadreg("montecarlo --problem " + problem + " --out " + tmp.Sub("mc") + " --first_run 2147483648", tmp);
  EXPECT_NE(e.code, 0);
  EXPECT_THAT(e.err, HasSubstr("first_run"));
  e = RunRadreg("simulate --problem " + problem + " --out " + tmp.Sub("run") + " --run -1", tmp);
  EXPECT_EQ(e.code, 2);
  EXPECT_THAT(e.err, HasSubstr("--run must be >= 0"));
  // The largest run index simulates (the seed derivation does not overflow).
  e = RunRadreg("simulate --problem " + problem + " --out " + tmp.Sub("run") + " --run 2147483647", tmp);
  EXPECT_EQ(e.code, 0) << e.err;
}

TEST(CalibrateTruth, ATruthFileForOtherRadarsIsRefused) {
  TempDir tmp;
  const Inputs in(tmp);
  json t = json::parse(ReadBytes(in.truth));
  json biases = json::object();
  for (auto it = t["biases"].begin(); it != t["biases"].end(); ++it) {
    std::string key = it.key();
    key[1] = key[1] == '1' ? '7' : '8';  // R1 -> R7, R2 -> R8
    biases[key] = it.value();
  }
  t["biases"] = biases;
  WriteText(tmp.Sub("other.json"), t.dump());
  const Exit e = RunRadreg("calibrate" + in.Flags() + " --truth " + tmp.Sub("other.json") + " --report " +
                               tmp.Sub("r.json"),
                           tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("other.json: biases: no truth for radars R1, R2 (it holds R7, R8): a truth file "
                               "must cover the calibrated radars"));
  EXPECT_FALSE(fs::exists(tmp.Sub("r.json")));
}

// A small study: chen2012 cut to 20 scans, one estimator, one run a shard.
std::string SmallProblem(const TempDir& tmp, const std::string& name, double r1_range_bias, int indent) {
  json p = json::parse(ReadBytes(SourcePath("problems/chen2012.json")));
  p["scans"] = 20;
  p["radars"][0]["bias"]["range_m"] = r1_range_bias;
  WriteText(tmp.Sub(name), p.dump(indent));
  return tmp.Sub(name);
}

Exit MonteCarlo(const std::string& problem, const std::string& out, int first_run, const TempDir& tmp) {
  return RunRadreg("montecarlo --problem " + problem + " --out " + out + " --first_run " + std::to_string(first_run) +
                       " --runs 1 --checkpoint_every 20 --estimators batch-ml-rotation --figures=false --threads 1",
                   tmp);
}

TEST(MonteCarloIdentity, AStudyIsItsProblemFilesContent) {
  TempDir tmp;
  const std::string p = SmallProblem(tmp, "p.json", 300, 2);
  const std::string edited = SmallProblem(tmp, "edited.json", 301, 2);  // same name and seed
  const std::string reformatted = SmallProblem(tmp, "reformatted.json", 300, -1);
  Exit e = MonteCarlo(p, tmp.Sub("a"), 0, tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  const json study = json::parse(ReadBytes(tmp.Sub("a/study.json")));
  ASSERT_TRUE(study["problem_sha256"].is_string());
  EXPECT_EQ(study["problem_sha256"].get<std::string>().size(), 64u);
  // Another study's runs in the folder: refused, nothing changed.
  const std::string before = ReadBytes(tmp.Sub("a/runs/run_000000.csv"));
  e = MonteCarlo(edited, tmp.Sub("a"), 1, tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("a/study.json: this folder holds 1 run files of a different study (they differ in "
                               "problem_sha256: the problem files' contents differ); use a new --out"));
  EXPECT_FALSE(fs::exists(tmp.Sub("a/runs/run_000001.csv")));
  EXPECT_EQ(ReadBytes(tmp.Sub("a/study.json")), study.dump(2) + "\n");
  // The same content, laid out differently: the same study, extended.
  e = MonteCarlo(reformatted, tmp.Sub("a"), 1, tmp);
  ASSERT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(ReadBytes(tmp.Sub("a/runs/run_000000.csv")), before);
  EXPECT_TRUE(fs::exists(tmp.Sub("a/runs/run_000001.csv")));
  // Merge: a shard of the edited problem is refused.
  ASSERT_EQ(MonteCarlo(edited, tmp.Sub("b"), 2, tmp).code, 0);
  e = RunRadreg("montecarlo-merge " + tmp.Sub("a") + " " + tmp.Sub("b") + " --out " + tmp.Sub("m") +
                    " --figures=false",
                tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("b/study.json: a different study from " + tmp.Sub("a") +
                               "/study.json (they differ in problem_sha256: the problem files' contents differ): "
                               "shards merge only within one study"));
  EXPECT_FALSE(fs::exists(tmp.Sub("m/summary.csv")));
  // Runs without a study.json: refused.
  fs::create_directories(tmp.Sub("c/runs"));
  fs::copy_file(tmp.Sub("a/runs/run_000000.csv"), tmp.Sub("c/runs/run_000005.csv"));
  e = MonteCarlo(p, tmp.Sub("c"), 0, tmp);
  EXPECT_EQ(e.code, 1);
  EXPECT_THAT(e.err, HasSubstr("c/runs: holds 1 run files of a study that no readable study.json describes"));
  // A study.json of another study with no runs beside it is an old output:
  // replaced.
  fs::create_directories(tmp.Sub("d"));
  fs::copy_file(tmp.Sub("b/study.json"), tmp.Sub("d/study.json"));
  e = MonteCarlo(p, tmp.Sub("d"), 0, tmp);
  EXPECT_EQ(e.code, 0) << e.err;
  EXPECT_EQ(ReadBytes(tmp.Sub("d/study.json")), study.dump(2) + "\n");
}

}  // namespace
}  // namespace radreg
