// The Monte Carlo pipeline on a ctest-sized study, its arithmetic on run
// files with a known answer, and sharding: merged shards give the bytes of
// one study computed at once.
#include "montecarlo/montecarlo.h"

#include <cmath>
#include <map>
#include <sstream>

#include <boost/math/distributions/chi_squared.hpp>
#include <gtest/gtest.h>

#include "batch/calibrate.h"
#include "batch/trajectory_problem.h"
#include "cli/calibrate.h"
#include "cli/command.h"
#include "io/csv_util.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "sim/simulator.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using ::radreg::testing::ReadBytes;
using ::radreg::testing::TempDir;
using ::radreg::testing::WriteText;

Problem Small() {
  Problem p = ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json");
  p.scans = 20;
  return p;
}

MonteCarloOptions Options(const std::string& dir, int first, int runs) {
  MonteCarloOptions o;
  o.problem_path = "in-memory";
  o.out_dir = dir;
  o.first_run = first;
  o.runs = runs;
  o.checkpoint_every = 10;
  o.progress = false;
  o.estimators = {"batch-ml-rotation", "batch-pairwise-abcm", "abcm-srukf", "obem-kf"};
  return o;
}

// Runs 0-2 as one study into tmp/all and as shards (0-1, 2) merged into
// tmp/merged; the summaries must be the same bytes.
template <class MakeOptions>
void ExpectShardsMergeToOneStudy(const Problem& p, MakeOptions options, TempDir& tmp, std::ostringstream& log) {
  ComputeMonteCarloRuns(p, options(tmp.Sub("all"), 0, 3), log);
  SummarizeMonteCarlo({tmp.Sub("all")}, tmp.Sub("all"));
  ComputeMonteCarloRuns(p, options(tmp.Sub("a"), 0, 2), log);
  ComputeMonteCarloRuns(p, options(tmp.Sub("b"), 2, 1), log);
  SummarizeMonteCarlo({tmp.Sub("b"), tmp.Sub("a")}, tmp.Sub("merged"));
  for (const char* f : {"summary.csv", "curves.csv", "summary.md", "study.json"}) {
    const std::string one = ReadBytes(tmp.Sub("all/") + f);
    EXPECT_FALSE(one.empty()) << f;
    EXPECT_EQ(one, ReadBytes(tmp.Sub("merged/") + f)) << f;
  }
}

TEST(MonteCarlo, TwoMergedShardsEqualOneStudy) {
  TempDir tmp;
  const Problem p = Small();
  std::ostringstream log;
  ExpectShardsMergeToOneStudy(p, Options, tmp, log);
  // Every requested estimator and the bound are in the summary; runs = 3.
  const std::string summary = ReadBytes(tmp.Sub("all/summary.csv"));
  for (const char* e : {"batch-ml-rotation,R1.azimuth_minus_yaw_deg,3,", "obem-kf,R2.pitch_deg,3,",
                        "abcm-srukf,fused.z_m,3,", "batch-pairwise-abcm,raw.x_m,3,"})
    EXPECT_NE(summary.find(e), std::string::npos) << e;
  // A run is a pure function of (problem, run): recomputing run 1 alone
  // gives the same file.
  ComputeMonteCarloRuns(p, Options(tmp.Sub("c"), 1, 1), log);
  EXPECT_EQ(ReadBytes(tmp.Sub("c/runs/run_000001.csv")), ReadBytes(tmp.Sub("all/runs/run_000001.csv")));
}

TEST(MonteCarlo, OverlappingOrForeignShardsAreRefused) {
  TempDir tmp;
  const Problem p = Small();
  std::ostringstream log;
  ComputeMonteCarloRuns(p, Options(tmp.Sub("a"), 0, 1), log);
  ComputeMonteCarloRuns(p, Options(tmp.Sub("b"), 0, 1), log);
  EXPECT_THROW(SummarizeMonteCarlo({tmp.Sub("a"), tmp.Sub("b")}, tmp.Sub("m")), InputError);
  MonteCarloOptions other = Options(tmp.Sub("c"), 1, 1);
  other.truth_from_prior = true;
  ComputeMonteCarloRuns(p, other, log);
  EXPECT_THROW(SummarizeMonteCarlo({tmp.Sub("a"), tmp.Sub("c")}, tmp.Sub("m")), InputError);
  // A folder holding another study is not overwritten.
  EXPECT_THROW(ComputeMonteCarloRuns(p, Options(tmp.Sub("c"), 0, 1), log), InputError);
}

// Run files with known errors: RMSE, mean error, NEES and the bound's RMS
// come out as computed by hand.
TEST(MonteCarlo, SummaryArithmeticOnAKnownAnswer) {
  TempDir tmp;
  const std::string dir = tmp.Sub("s");
  std::filesystem::create_directories(dir + "/runs");
  WriteText(dir + "/study.json", R"({"problem":"t","seed":"1","scans":2,"scan_interval_s":5,
    "checkpoint_every":1,"truth_from_prior":false,"estimators":["batch-ml-rotation"],"radars":["R1"]})");
  // Errors 1, -3 at scan 2 with std 1 and 3; bound variances 4 and 16.
  WriteText(dir + "/runs/run_000000.csv",
            "estimator,scan,parameter,error,std\ncrb,2,R1.elevation_deg,0,2\n"
            "batch-ml-rotation,2,R1.elevation_deg,1,1\nbatch-ml-rotation,1,R1.elevation_deg,5,\n");
  WriteText(dir + "/runs/run_000001.csv",
            "estimator,scan,parameter,error,std\ncrb,2,R1.elevation_deg,0,4\n"
            "batch-ml-rotation,2,R1.elevation_deg,-3,3\nbatch-ml-rotation,1,R1.elevation_deg,7,\n");
  SummarizeMonteCarlo({dir}, dir);
  const std::string summary = ReadBytes(dir + "/summary.csv");
  // rmse = sqrt((1 + 9)/2) = sqrt(5); mean = -1; crb = sqrt((4 + 16)/2) = sqrt(10);
  // nees = ((1/1)² + (3/3)²)/2 = 1.
  EXPECT_NE(summary.find("batch-ml-rotation,R1.elevation_deg,2,2.23606797749979,-1,3.1622776601683795,1\n"),
            std::string::npos)
      << summary;
  const std::string curves = ReadBytes(dir + "/curves.csv");
  // Scan 1: rmse sqrt((25 + 49)/2) = sqrt(37), no bound there.
  EXPECT_NE(curves.find("batch-ml-rotation,1,R1.elevation_deg,6.082762530298219,\n"), std::string::npos) << curves;
}

// A run file's std is a standard deviation or empty (not determined); a
// negative one is refused with the file, line and column (it was read as
// "undetermined" when -1 stood for that).
TEST(MonteCarlo, NegativeStdInARunFileIsRefused) {
  TempDir tmp;
  const std::string dir = tmp.Sub("s");
  std::filesystem::create_directories(dir + "/runs");
  WriteText(dir + "/study.json", R"({"problem":"t","seed":"1","scans":2,"scan_interval_s":5,
    "checkpoint_every":1,"truth_from_prior":false,"estimators":["batch-ml-rotation"],"radars":["R1"]})");
  WriteText(dir + "/runs/run_000000.csv",
            "estimator,scan,parameter,error,std\ncrb,2,R1.elevation_deg,0,-1\n");
  try {
    SummarizeMonteCarlo({dir}, dir);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("run_000000.csv:2: std: must be >= 0"), std::string::npos) << e.what();
  }
}

TEST(MonteCarlo, NeesIntervalMatchesChiSquareQuantiles) {
  // χ²(100) quantiles 74.222 and 129.561 (tables); Wilson-Hilferty is good
  // to ~0.1% here.
  const auto [lo, hi] = NeesInterval(100);
  EXPECT_NEAR(lo, 0.74222, 1e-3);
  EXPECT_NEAR(hi, 1.29561, 1e-3);
  const auto [lo10, hi10] = NeesInterval(10);  // χ²(10): 3.247, 20.483
  EXPECT_NEAR(lo10, 0.3247, 3e-3);
  EXPECT_NEAR(hi10, 2.0483, 3e-3);
}

// The batch (ML, rotation) on the exact model is efficient: over a few
// runs of a short scenario with the truth drawn from the prior, its
// Δθ − Δϕ and gross-range RMSE are near the bound (loose: 6 runs).
TEST(MonteCarlo, BatchIsNearTheBoundWithTruthFromThePrior) {
  TempDir tmp;
  Problem p = Small();
  p.scans = 40;
  MonteCarloOptions o = Options(tmp.Sub("s"), 0, 6);
  o.estimators = {"batch-ml-rotation"};
  o.truth_from_prior = true;
  std::ostringstream log;
  ComputeMonteCarloRuns(p, o, log);
  SummarizeMonteCarlo({tmp.Sub("s")}, tmp.Sub("s"));
  CsvReader r(tmp.Sub("s/summary.csv"));
  const int ip = r.RequireColumn("parameter"), ir = r.RequireColumn("rmse"), ic = r.RequireColumn("crb_std");
  int checked = 0;
  while (r.NextRow()) {
    const std::string p(r.Field(ip));
    if (p.find("azimuth_minus_yaw") == std::string::npos && p.find("gross_range") == std::string::npos) continue;
    const double ratio = r.Number(ir) / r.Number(ic);
    // 6 runs: the RMSE of N(0, σ²) errors is σ within a factor (0.45, 1.6)
    // at 99%.
    EXPECT_GT(ratio, 0.4) << p;
    EXPECT_LT(ratio, 1.7) << p;
    ++checked;
  }
  EXPECT_EQ(checked, 4);
}


// SPEC §6 (asynchronous radars, clock offsets, reference targets): a short
// chen2012_adsb (8 scans: ~50 plots, a few seconds a run).
Problem SmallSection6(const char* name = "chen2012_adsb.json") {
  Problem p = ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/" + name);
  p.scans = 8;
  return p;
}

MonteCarloOptions Section6Options(const std::string& dir, int first, int runs) {
  MonteCarloOptions o = Options(dir, first, runs);
  o.estimators.clear();  // the default: batch-ml-trajectory on a §6 problem
  return o;
}

std::map<std::string, std::pair<double, double>> RowsOf(const std::vector<RunRow>& rows, const std::string& est) {
  std::map<std::string, std::pair<double, double>> out;
  for (const RunRow& r : rows)
    if (r.estimator == est) out[r.parameter] = {r.error, r.std.value_or(std::nan(""))};  // NaN fails every > 0
  return out;
}

// On a §6 problem the default study is the trajectory estimator and its
// bound; the skipped estimators are named (count and why) in summary.md and
// on the log; shards merge to the bytes of one study.
TEST(MonteCarloSection6, DefaultStudyRunsTheTrajectoryEstimatorAndMergesByteIdentically) {
  TempDir tmp;
  const Problem p = SmallSection6();
  std::ostringstream log;
  ExpectShardsMergeToOneStudy(p, Section6Options, tmp, log);
  EXPECT_NE(log.str().find("skipping the 9 estimators of SPEC §5.7"), std::string::npos) << log.str();
  const std::string summary = ReadBytes(tmp.Sub("all/summary.csv"));
  EXPECT_EQ(summary.rfind("estimator,parameter,runs,rmse,mean_error,crb_std,nees\n", 0), 0u);
  CsvReader r(tmp.Sub("all/summary.csv"));
  const int ie = r.RequireColumn("estimator"), ip = r.RequireColumn("parameter"), in = r.RequireColumn("runs"),
            ic = r.RequireColumn("crb_std"), iv = r.RequireColumn("nees");
  std::vector<std::string> params;
  while (r.NextRow()) {
    EXPECT_EQ(r.Field(ie), "batch-ml-trajectory");
    EXPECT_EQ(r.Number(in), 3);
    // Every quantity is determined here (the offsets have a 1 s prior): a
    // bound and a NEES for each.
    EXPECT_FALSE(r.Field(ic).empty()) << r.Field(ip);
    EXPECT_FALSE(r.Field(iv).empty()) << r.Field(ip);
    params.emplace_back(r.Field(ip));
  }
  const std::vector<std::string> expected = {
      "R1.gross_range_m", "R1.azimuth_minus_yaw_deg", "R1.elevation_deg", "R1.pitch_deg", "R1.roll_deg",
      "R1.time_offset_s", "R2.gross_range_m", "R2.azimuth_minus_yaw_deg", "R2.elevation_deg", "R2.pitch_deg",
      "R2.roll_deg", "R2.time_offset_s", "R2.time_offset_difference_s"};
  EXPECT_EQ(params, expected);
  const std::string md = ReadBytes(tmp.Sub("all/summary.md"));
  EXPECT_NE(md.find("Skipped: the 9 estimators of SPEC §5.7"), std::string::npos) << md;
  EXPECT_NE(md.find("No `fused.*`/`raw.*` rows"), std::string::npos) << md;
  EXPECT_EQ(md.find("The paper's statements"), std::string::npos) << md;
}

// Asked for explicitly, an estimator that cannot run on the problem is a
// usage error, before any run is computed.
TEST(MonteCarloSection6, EstimatorsThatCannotRunAreRefused) {
  TempDir tmp;
  std::ostringstream log;
  MonteCarloOptions o = Options(tmp.Sub("a"), 0, 1);
  o.estimators = {"batch-ml-trajectory", "abcm-srukf"};
  EXPECT_THROW(ComputeMonteCarloRuns(SmallSection6("chen2012_async.json"), o, log), UsageError);
  o.estimators = {"batch-ml-rotation"};
  EXPECT_THROW(ComputeMonteCarloRuns(SmallSection6(), o, log), UsageError);
  o.estimators = {"batch-ml-trajectory"};
  EXPECT_THROW(ComputeMonteCarloRuns(Small(), o, log), UsageError);
  EXPECT_FALSE(std::filesystem::exists(tmp.Sub("a/runs")));
  o.estimators = {"no-such-estimator"};
  EXPECT_THROW(o.Check(), UsageError);
}

// The issue-8 criterion on both SPEC §6 problems, shortened to 30 scans:
// over 100 runs with the truth drawn from the prior (the case where the
// bound is strict), every quantity's RMSE within 20% of the bound of the
// same model, and every quantity's NEES inside the 95% interval of the mean
// of 100 χ²(1) variables, χ²(100)/100, taken jointly over the 26
// quantities tested (Šidák: each at 1 - 0.95^(1/26), [0.62, 1.50]): with
// the per-quantity interval (NeesInterval: [0.742, 1.296]) one of 26
// quantities of a consistent estimator would fall outside in 1 - 0.95^26 =
// 74% of studies. A ratio over n runs has a
// sampling std of ~1/sqrt(2n) = 7%, so 20% is ~3 of them (and the runs are
// seeded: the outcome is fixed; measured 0.85-1.19 and NEES 0.76-1.33
// here, 1.29 and 1.33 the gross ranges of chen2012_async, the only ones
// beyond the per-quantity interval; the full problems over 500 runs in
// README). With the common clock
// offset estimated instead of held, chen2012_async's single offsets were
// at 1.3-1.8 (TrajectoryProblem's header).
TEST(MonteCarloSection6, RmseWithinTwentyPercentOfTheBound) {
  for (const char* name : {"chen2012_async.json", "chen2012_adsb.json"}) {
    Problem p = ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/" + name);
    p.scans = 30;
    MonteCarloOptions mo;
    mo.truth_from_prior = true;
    std::map<std::string, double> e2, crb2, nees;
    const int runs = 100;
    for (int run = 0; run < runs; ++run) {
      const std::vector<RunRow> rows = MonteCarloRun(p, run, mo);
      const auto est = RowsOf(rows, "batch-ml-trajectory"), crb = RowsOf(rows, "crb");
      for (const auto& [q, v] : est) {
        ASSERT_TRUE(crb.count(q)) << q;
        ASSERT_GT(v.second, 0.0) << q;
        e2[q] += v.first * v.first / runs;
        crb2[q] += crb.at(q).second * crb.at(q).second / runs;
        nees[q] += (v.first / v.second) * (v.first / v.second) / runs;
      }
    }
    ASSERT_EQ(e2.size(), 13u) << name;
    const double per_quantity = 1.0 - std::pow(0.95, 1.0 / 26.0);
    const boost::math::chi_squared chi2(runs);
    const std::pair<double, double> interval = {
        boost::math::quantile(chi2, per_quantity / 2) / runs,
        boost::math::quantile(boost::math::complement(chi2, per_quantity / 2)) / runs};
    // The per-quantity 95% interval is NeesInterval's (checked below).
    ASSERT_LT(interval.first, NeesInterval(runs).first);
    for (const auto& [q, v] : e2) {
      const double ratio = std::sqrt(v / crb2[q]);
      std::printf("%s %-30s RMSE/CRB %.3f NEES %.3f\n", name, q.c_str(), ratio, nees[q]);
      EXPECT_NEAR(ratio, 1.0, 0.2) << name << " " << q;
      EXPECT_GE(nees[q], interval.first) << name << " " << q;
      EXPECT_LE(nees[q], interval.second) << name << " " << q;
    }
  }
}

// The bound is evaluated at the true trajectories: SetTrueTrajectories puts
// every target, at every plot's true time, where the simulator had it.
TEST(MonteCarloSection6, TrueTrajectoriesAreTheSimulatedOnes) {
  const Problem p = SmallSection6();
  const int run = 3;
  const SimulatedRun sim = Simulate(p, run, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(sim.plots, sim.sensors);
  BatchOptions o;
  o.formulation = Formulation::kTrajectory;
  o.trajectory.interval_s = p.scan_interval_s;
  o.trajectory.frame_origin = p.fusion_center;
  TrajectoryProblem tp(data, sim.sensors, o, PriorMeans(data, sim.sensors), {});
  SetTrueTrajectories(p, run, data, &tp);
  ASSERT_GT(tp.grid().origin_s(), -10.0);
  ASSERT_LT(tp.grid().origin_s(), 0.0);  // the grid starts before t = 0 (clock-offset margin)
  int checked = 0;
  for (const TruthTarget& t : sim.truth_targets) {
    int target = -1;
    for (size_t j = 0; j < data.target_ids.size(); ++j)
      if (data.target_ids[j] == t.target) target = static_cast<int>(j);
    Eigen::Vector3d x;
    if (target < 0 || !tp.TargetEcef(target, t.true_time_s, &x)) continue;
    // Rounding of ECEF coordinates of ~6e6 m, and of the grid's sums.
    EXPECT_LT((x - t.x_ecef).norm(), 1e-6) << t.target << " at " << t.true_time_s;
    ++checked;
  }
  EXPECT_GT(checked, 20);
}

// The bound's rows equal an independent computation of the same
// posterior (and the fast path's the joint problem's): the full Jacobian of every residual (plots, motion prior,
// reference reports, bias and clock-offset priors) over every parameter
// (biases, offsets and every trajectory entry), from Ceres at the true
// biases, offsets and trajectories, J^T J inverted densely, and each
// quantity's std from the bias/offset block of that inverse: no Schur
// complement, no BiasInformation, no PosteriorCovariance.
TEST(MonteCarloSection6, BoundMatchesAnIndependentComputation) {
  const Problem p = SmallSection6();
  const int run = 1;
  MonteCarloOptions mo;
  mo.estimators = {"batch-ml-trajectory"};
  const std::map<std::string, std::pair<double, double>> crb = RowsOf(MonteCarloRun(p, run, mo), "crb");

  const SimulatedRun sim = Simulate(p, run, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(sim.plots, sim.sensors);
  BatchOptions o;
  o.formulation = Formulation::kTrajectory;
  o.trajectory.interval_s = p.scan_interval_s;
  o.trajectory.frame_origin = p.fusion_center;
  o.trajectory.reference = ReferencePoints(sim.reference, data);
  ASSERT_FALSE(o.trajectory.reference.empty());
  // The joint problem (every trajectory a parameter block of its own), so
  // that Ceres' Jacobian holds every column; the Monte Carlo's bound comes
  // from the fast path, which eliminates the trajectories inside one cost
  // function (batch/reduced/trajectory_normal_equations.h).
  o.reference_autodiff = true;
  std::vector<BiasVector> truth;
  std::vector<double> offsets;
  for (const std::string& id : data.radar_ids)
    for (const ProblemRadar& r : p.radars)
      if (r.sensor.id == id) truth.push_back(r.bias), offsets.push_back(r.time_offset_s);
  TrajectoryProblem tp(data, sim.sensors, o, truth, offsets);
  SetTrueTrajectories(p, run, data, &tp);

  // Parameter blocks in the order [biases r, Δt r] per radar, then every
  // trajectory; columns in the tangent spaces (held entries dropped).
  ceres::Problem::EvaluateOptions eo;
  std::vector<int> column_of_parameter;  // ParameterSpace index of each bias/offset column
  const ParameterSpace space = ParameterSpace::Free(data.radar_ids, tp.fixed(), tp.time_offset_free());
  for (size_t r = 0; r < truth.size(); ++r) {
    eo.parameter_blocks.push_back(const_cast<double*>(tp.biases()[r].data()));
    eo.parameter_blocks.push_back(const_cast<double*>(&tp.time_offsets()[r]));
    for (int b = 0; b < kNumBiases; ++b)
      if (!tp.fixed()[r][b]) column_of_parameter.push_back(space.Find(static_cast<int>(r), b));
    ASSERT_TRUE(tp.time_offset_free()[r]);
    column_of_parameter.push_back(space.Find(static_cast<int>(r), kTimeOffset));
  }
  for (const auto& m : tp.targets()) eo.parameter_blocks.push_back(m.block);
  ceres::CRSMatrix crs;
  double cost = 0.0;
  ASSERT_TRUE(tp.problem().Evaluate(eo, &cost, nullptr, nullptr, &crs));
  Eigen::MatrixXd j = Eigen::MatrixXd::Zero(crs.num_rows, crs.num_cols);
  for (int row = 0; row < crs.num_rows; ++row)
    for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) j(row, crs.cols[k]) = crs.values[k];
  const Eigen::MatrixXd full_cov = (j.transpose() * j).inverse();
  const int nb = static_cast<int>(column_of_parameter.size());
  ASSERT_EQ(nb, space.size());
  Eigen::MatrixXd cov(nb, nb);
  for (int a = 0; a < nb; ++a)
    for (int b = 0; b < nb; ++b) cov(column_of_parameter[a], column_of_parameter[b]) = full_cov(a, b);
  auto std_of = [&](const std::vector<std::tuple<int, int, double>>& terms) {
    Eigen::VectorXd c = Eigen::VectorXd::Zero(nb);
    for (const auto& [r, b, w] : terms) c[space.Find(r, b)] = w;
    return std::sqrt(c.dot(cov * c));
  };
  const double rbar = data.mean_range_m[1];
  const std::map<std::string, double> independent = {
      {"R1.azimuth_minus_yaw_deg", std_of({{0, kAzimuth, kRadToDeg}, {0, kYaw, -kRadToDeg}})},
      {"R1.elevation_deg", std_of({{0, kElevation, kRadToDeg}})},
      {"R2.gross_range_m", std_of({{1, kRange, 1.0}, {1, kRangeGain, rbar}})},
      {"R2.pitch_deg", std_of({{1, kPitch, kRadToDeg}})},
      {"R1.time_offset_s", std_of({{0, kTimeOffset, 1.0}})},
      {"R2.time_offset_difference_s", std_of({{1, kTimeOffset, 1.0}, {0, kTimeOffset, -1.0}})}};
  for (const auto& [name, s] : independent) {
    ASSERT_TRUE(crb.count(name)) << name;
    // The crb rows carry the std (error 0: the truth against itself). The
    // two routes are the same algebra in another order: rounding, with the
    // information's condition number (~1e8 here) on ~1e-16.
    EXPECT_EQ(crb.at(name).first, 0.0) << name;
    EXPECT_NEAR(crb.at(name).second, s, 1e-6 * s) << name;
  }
}

// A run is a pure function of (problem, run): the same rows whatever the
// heap looks like (Ceres orders parameter blocks by address; see
// TrajectoryProblem's trajectory_storage_).
TEST(MonteCarloSection6, RunIsTheSameWhateverTheHeap) {
  const Problem p = SmallSection6();
  MonteCarloOptions o;
  o.estimators = {"batch-ml-trajectory"};
  const std::vector<RunRow> a = MonteCarloRun(p, 0, o);
  for (int i = 0; i < 6; ++i) {
    std::vector<std::vector<double>> junk(i + 1, std::vector<double>(97 * (i + 1), 1.0));
    const std::vector<RunRow> b = MonteCarloRun(p, 0, o);
    ASSERT_EQ(a.size(), b.size());
    for (size_t k = 0; k < a.size(); ++k) {
      EXPECT_EQ(a[k].error, b[k].error) << a[k].estimator << " " << a[k].parameter << " repeat " << i;
      EXPECT_EQ(a[k].std, b[k].std) << a[k].estimator << " " << a[k].parameter << " repeat " << i;
    }
  }
}

// The estimator on a §6 problem: each run's estimate within 4.5 of its own
// std of the truth (2 runs × 13 quantities: a false alarm has probability
// ~2e-4 for a consistent estimator), and its std near the bound's: the
// same information at a point a few σ from the truth (where the prior
// dominates, as here at 8 scans, within 6% measured; 25% allowed).
TEST(MonteCarloSection6, TrajectoryEstimatorIsWithinItsStdAndNearTheBound) {
  const Problem p = SmallSection6("chen2012_async.json");
  MonteCarloOptions o;
  o.estimators = {"batch-ml-trajectory"};
  o.truth_from_prior = true;
  for (int run : {0, 1}) {
    const std::vector<RunRow> rows = MonteCarloRun(p, run, o);
    const auto est = RowsOf(rows, "batch-ml-trajectory"), crb = RowsOf(rows, "crb");
    ASSERT_EQ(est.size(), 13u);
    for (const auto& [name, e] : est) {
      ASSERT_GT(e.second, 0.0) << name;
      EXPECT_LT(std::abs(e.first), 4.5 * e.second) << name << " run " << run;
      EXPECT_NEAR(e.second / crb.at(name).second, 1.0, 0.25) << name << " run " << run;
    }
  }
}

}  // namespace
}  // namespace radreg
