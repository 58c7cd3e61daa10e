// ComputeBiasInformation (batch/information.h) is a function of the data,
// the options and the problem's biases alone: not of what was evaluated or
// solved before, nor of other problems, nor of the number of threads. The
// fast path keeps state between evaluations (T_p2ENU per radar in
// batch/reduced/attitude_cache.h, an EvaluationCallback that Ceres refreshes only
// inside its own evaluations; the ML cost function's last targets in
// batch/reduced/ml_normal_equations.h), so information computed outside Solve()
// — `radreg observe`, the Monte Carlo's Cramér-Rao bound at the truth —
// must not read a cache left at another point.
//
// Checks, to 1e-12 relative (the same operations in the same order give the
// same bits; 1e-12 leaves room for nothing but that):
//  - at the solution of a solved problem, the information equals that of
//    a problem set up from the same start and moved there without solving
//    (BatchProblem::SetBiases; pairwise: no target blocks, so solved and
//    unsolved are the same function of the biases; ML: "solved" with zero
//    iterations, so that its targets are at their optimum as the solved
//    one's are, not at their anchors); a solved problem moved elsewhere
//    equals a fresh one there and comes back to what it was;
//  - an unsolved problem's information is unchanged by evaluating its
//    cost functions at other biases first (what a solve's trial steps do);
//  - two problems built, solved and evaluated in either order give the
//    same information as each alone; 1 and 2 threads give the same;
//  - the Monte Carlo's bound: noise-free plots at the true biases, the fast
//    path against the reference (1e-9, different arithmetic) and against
//    itself after another problem was solved (1e-12).
#include <cmath>
#include <string>

#include <gtest/gtest.h>

#include "batch/calibrate.h"
#include "batch/information.h"
#include "batch/reduced/ml_normal_equations.h"
#include "batch/reduced/pairwise_normal_equations.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "sim/simulator.h"

namespace radreg {
namespace {

constexpr double kSame = 1e-12;       // the same computation
constexpr double kReference = 1e-9;   // fast path against the autodiff reference

struct Case {
  ModelKind model;
  Formulation formulation;
  LossKind loss;
};

std::string Name(const Case& c) {
  std::string n = std::string(ModelName(c.model)) + "_" + FormulationName(c.formulation);
  if (c.loss != LossKind::kNone) n += std::string("_") + LossName(c.loss);
  return n;
}

struct Input {
  Problem problem;
  SimulatedRun run;
  CalibrationData data;
  BatchOptions options;
};

Input MakeInput(const Case& c, int run_index, bool noise = true) {
  Input in;
  in.problem = ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/chen2012.json");
  in.problem.scans = 60;
  SimulationOptions so;
  so.measurement_noise = noise;
  in.run = Simulate(in.problem, run_index, so);
  in.data = PrepareCalibrationData(in.run.plots, in.run.sensors);
  in.options.model = c.model;
  in.options.formulation = c.formulation;
  in.options.loss = c.loss;
  return in;
}

// b against a, each entry relative to sqrt(a_ii a_jj); the prior exactly.
void ExpectSameInformation(const BiasInformation& a, const BiasInformation& b, double tolerance,
                           const std::string& what) {
  const int n = static_cast<int>(a.data.rows());
  ASSERT_EQ(b.data.rows(), n) << what;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double scale = std::sqrt(a.data(i, i) * a.data(j, j));
      EXPECT_NEAR(b.data(i, j), a.data(i, j), tolerance * scale) << what << " data " << i << "," << j;
      EXPECT_EQ(b.prior(i, j), a.prior(i, j)) << what << " prior " << i << "," << j;
    }
}

// Evaluates every data cost function of `bp` (residuals and Jacobians) at
// biases offset from the problem's own, as a solver's trial step does,
// leaving the problem's biases as they were.
void EvaluateElsewhere(const BatchProblem& bp) {
  std::vector<BiasVector> other = bp.biases();
  for (BiasVector& b : other) {
    b[kRange] += 17.0;
    b[kYaw] += DegToRad(0.3);
    b[kPitch] -= DegToRad(0.2);
    b[kRoll] += DegToRad(0.1);
  }
  const ceres::Problem& problem = bp.problem();
  std::vector<ceres::ResidualBlockId> ids;
  problem.GetResidualBlocks(&ids);
  for (ceres::ResidualBlockId id : ids) {
    std::vector<double*> blocks;
    problem.GetParameterBlocksForResidualBlock(id, &blocks);
    for (double*& p : blocks) {
      const int r = bp.RadarOfBlock(p);
      if (r >= 0) p = other[r].data();
    }
    const ceres::CostFunction* cost = problem.GetCostFunctionForResidualBlock(id);
    std::vector<double> residuals(cost->num_residuals());
    std::vector<std::vector<double>> jac;
    std::vector<double*> jac_ptrs;
    for (int32_t size : cost->parameter_block_sizes()) {
      jac.emplace_back(static_cast<size_t>(size) * cost->num_residuals());
      jac_ptrs.push_back(jac.back().data());
    }
    ASSERT_TRUE(cost->Evaluate(blocks.data(), residuals.data(), jac_ptrs.data()));
  }
}

class Information : public ::testing::TestWithParam<Case> {};

TEST_P(Information, AtAPointTheSameWithOrWithoutAPriorSolve) {
  const Input in = MakeInput(GetParam(), 2);
  const std::vector<BiasVector> start = PriorMeans(in.data, in.run.sensors);
  BatchProblem solved(in.data, in.run.sensors, in.options, start);
  ASSERT_EQ(solved.Solve().termination_type, ceres::CONVERGENCE);
  const std::vector<BiasVector> solution = solved.biases();
  const BiasInformation after_solve = ComputeBiasInformation(solved);
  ExpectSameInformation(after_solve, ComputeBiasInformation(solved), kSame, "asked again");

  // The same set-up (from the same start), moved to the solution without
  // solving. Pairwise: the same function of the biases. ML without a loss
  // (targets solved inside each evaluation): "solved" with zero iterations,
  // so that its targets are at their optimum as the solved one's are, not
  // at their anchors. ML with a loss has target blocks that only a solve
  // moves: compared at other points below.
  const bool reduced_ml = in.options.formulation == Formulation::kMl && in.options.loss == LossKind::kNone;
  if (in.options.formulation == Formulation::kPairwise || reduced_ml) {
    BatchOptions o = in.options;
    o.max_iterations = 0;
    BatchProblem fresh(in.data, in.run.sensors, o, start);
    fresh.SetBiases(solution);
    if (reduced_ml) fresh.Solve();
    for (size_t r = 0; r < fresh.biases().size(); ++r)
      for (int b = 0; b < kNumBiases; ++b) ASSERT_EQ(fresh.biases()[r][b], solution[r][b]);
    ExpectSameInformation(after_solve, ComputeBiasInformation(fresh), kSame, "moved to the solution");
  }

  // At another point: the solved problem moved there against a problem
  // built there (pairwise: from the same start, for the same whitening; ML:
  // unsolved, targets at the anchors; ML with a loss: its target blocks
  // stay where the solve left them, so it is compared with the solved
  // problem's own information, which must not depend on a cache left at
  // the solution or at a trial step).
  std::vector<BiasVector> other = solution;
  for (BiasVector& b : other) {
    b[kRange] += 40.0;
    b[kYaw] += DegToRad(0.4);
    b[kPitch] -= DegToRad(0.3);
    b[kRoll] += DegToRad(0.2);
  }
  solved.SetBiases(other);
  const BiasInformation moved = ComputeBiasInformation(solved);
  if (in.options.formulation == Formulation::kPairwise) {
    BatchProblem fresh(in.data, in.run.sensors, in.options, start);
    fresh.SetBiases(other);
    ExpectSameInformation(ComputeBiasInformation(fresh), moved, kSame, "pairwise at another point");
    BatchOptions ro = in.options;
    ro.reference_autodiff = true;
    BatchProblem reference(in.data, in.run.sensors, ro, start);
    reference.SetBiases(other);
    ExpectSameInformation(ComputeBiasInformation(reference), moved, kReference, "reference at another point");
  }
  // Back at the solution: what it was.
  solved.SetBiases(solution);
  ExpectSameInformation(after_solve, ComputeBiasInformation(solved), kSame, "back at the solution");
}

TEST_P(Information, UnsolvedIsNotChangedByEvaluationsElsewhere) {
  const Input in = MakeInput(GetParam(), 3);
  std::vector<BiasVector> at = PriorMeans(in.data, in.run.sensors);
  for (BiasVector& b : at) {
    b[kRange] += 250.0;
    b[kAzimuth] += DegToRad(1.5);
    b[kYaw] += DegToRad(0.8);
    b[kPitch] += DegToRad(0.6);
    b[kRoll] -= DegToRad(0.9);
  }
  const BatchProblem clean(in.data, in.run.sensors, in.options, at);
  const BiasInformation first = ComputeBiasInformation(clean);
  const BatchProblem used(in.data, in.run.sensors, in.options, at);
  EvaluateElsewhere(used);
  ExpectSameInformation(first, ComputeBiasInformation(used), kSame, "after evaluations elsewhere");
  // The reference (automatic differentiation, no caches) at the same point.
  BatchOptions ro = in.options;
  ro.reference_autodiff = true;
  const BatchProblem reference(in.data, in.run.sensors, ro, at);
  ExpectSameInformation(ComputeBiasInformation(reference), first, kReference, "reference");
  // Set up at the prior mean and moved to the point (the anchors and the
  // whitening from the prior mean), against the reference set up and moved
  // the same way.
  const std::vector<BiasVector> start = PriorMeans(in.data, in.run.sensors);
  BatchProblem moved(in.data, in.run.sensors, in.options, start);
  moved.SetBiases(at);
  BatchProblem moved_reference(in.data, in.run.sensors, ro, start);
  moved_reference.SetBiases(at);
  ExpectSameInformation(ComputeBiasInformation(moved_reference), ComputeBiasInformation(moved), kReference,
                        "moved, against the reference");
}

TEST_P(Information, IndependentOfOtherProblemsOrderAndThreads) {
  const Input a = MakeInput(GetParam(), 5), b = MakeInput(GetParam(), 6);
  auto info_of = [](const Input& in, int threads, bool solve) {
    BatchOptions o = in.options;
    o.threads = threads;
    BatchProblem bp(in.data, in.run.sensors, o, PriorMeans(in.data, in.run.sensors));
    if (solve) bp.Solve();
    return ComputeBiasInformation(bp);
  };
  // Solved: with one thread each way (Ceres' multi-threaded Schur
  // elimination, the robust ML solver, sums in a thread-dependent order, so
  // its solution is not bit-reproducible across thread counts); unsolved
  // also with 2 threads against 1 (radreg's own parallel sums are chunked
  // independently of the thread count).
  for (bool solve : {false, true}) {
    const BiasInformation a_alone = info_of(a, 1, solve);
    const BiasInformation b_alone = info_of(b, 1, solve);
    // Interleaved, the other way round.
    BatchOptions o = b.options;
    o.threads = solve ? 1 : 2;
    BatchProblem pb(b.data, b.run.sensors, o, PriorMeans(b.data, b.run.sensors));
    BatchProblem pa(a.data, a.run.sensors, o, PriorMeans(a.data, a.run.sensors));
    if (solve) {
      pb.Solve();
      pa.Solve();
    }
    EvaluateElsewhere(pb);
    const std::string what = solve ? "solved" : "unsolved";
    ExpectSameInformation(a_alone, ComputeBiasInformation(pa), kSame, what + " a after b");
    EvaluateElsewhere(pa);
    ExpectSameInformation(b_alone, ComputeBiasInformation(pb), kSame, what + " b after a");
  }
}

std::vector<Case> Cases() {
  std::vector<Case> cases;
  for (ModelKind m : {ModelKind::kRotation, ModelKind::kAbcm})
    for (Formulation f : {Formulation::kMl, Formulation::kPairwise})
      for (LossKind l : {LossKind::kNone, LossKind::kCauchy}) cases.push_back({m, f, l});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Chen2012, Information, ::testing::ValuesIn(Cases()),
                         [](const auto& info) { return Name(info.param); });

// The Monte Carlo's Cramér-Rao bound (montecarlo.cc BoundRows): an unsolved
// ML rotation problem on noise-free plots, at the true biases.
TEST(InformationAtTheTruth, AsTheMonteCarloBoundComputesIt) {
  const Case c{ModelKind::kRotation, Formulation::kMl, LossKind::kNone};
  const Input exact = MakeInput(c, 1, /*noise=*/false);
  const std::vector<BiasVector> truth = [&] {
    std::vector<BiasVector> t;
    for (const std::string& id : exact.data.radar_ids) {
      for (size_t k = 0; k < exact.run.truth.radar_ids.size(); ++k)
        if (exact.run.truth.radar_ids[k] == id) t.push_back(exact.run.truth.biases[k]);
    }
    return t;
  }();
  ASSERT_EQ(truth.size(), exact.data.radar_ids.size());
  BatchOptions o = exact.options;
  o.threads = 1;
  const BiasInformation alone = ComputeBiasInformation(BatchProblem(exact.data, exact.run.sensors, o, truth));
  // After another run's batch solve in the same process and thread.
  const Input other = MakeInput(c, 7);
  BatchProblem solved(other.data, other.run.sensors, o, PriorMeans(other.data, other.run.sensors));
  solved.Solve();
  ComputeBiasInformation(solved);
  const BatchProblem again(exact.data, exact.run.sensors, o, truth);
  ExpectSameInformation(alone, ComputeBiasInformation(again), kSame, "after another solve");
  BatchOptions ro = o;
  ro.reference_autodiff = true;
  ExpectSameInformation(ComputeBiasInformation(BatchProblem(exact.data, exact.run.sensors, ro, truth)), alone,
                        kReference, "reference");
}

}  // namespace
}  // namespace radreg
