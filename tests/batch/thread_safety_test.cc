// The fast path's aggregated cost functions keep state between evaluations
// (MlNormalEquations its last targets, TrajectoryNormalEquations its last
// trajectories, PairwiseNormalEquations its last normal equations), mutated
// inside the const Evaluate. Each guards it with a mutex, so that
//  - evaluations from several threads at once (what Ceres may do with
//    Solver::Options::num_threads > 1, or two callers sharing a problem)
//    give each exactly what the same evaluation gives alone: bit-identical
//    residuals and Jacobians;
//  - a whole solve with BatchOptions::threads > 1 (Ceres' threads and
//    radreg's own parallel sums) gives the estimate, cost and covariance of
//    the solve with 1 thread, to 1e-12 relative (radreg's sums are chunked
//    independently of the thread count; 1e-12 leaves room for nothing but
//    the order of Ceres' own reductions).
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "batch/calibrate.h"
#include "batch/reduced/ml_normal_equations.h"
#include "batch/reduced/pairwise_normal_equations.h"
#include "batch/reduced/trajectory_normal_equations.h"
#include "batch/trajectory_problem.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "sim/simulator.h"

namespace radreg {
namespace {

Problem Load(const std::string& name, int scans) {
  Problem p = ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/" + name);
  p.scans = scans;
  return p;
}

// The one aggregated data cost function of a problem (the fast path's).
const ceres::CostFunction* AggregatedCost(const ceres::Problem& problem, int* blocks_out,
                                          std::vector<double*>* parameters) {
  std::vector<ceres::ResidualBlockId> ids;
  problem.GetResidualBlocks(&ids);
  for (ceres::ResidualBlockId id : ids) {
    const ceres::CostFunction* f = problem.GetCostFunctionForResidualBlock(id);
    if (dynamic_cast<const MlNormalEquations*>(f) || dynamic_cast<const TrajectoryNormalEquations*>(f) ||
        dynamic_cast<const PairwiseNormalEquations*>(f)) {
      problem.GetParameterBlocksForResidualBlock(id, parameters);
      *blocks_out = static_cast<int>(parameters->size());
      return f;
    }
  }
  return nullptr;
}

struct Evaluation {
  std::vector<double> residuals;
  std::vector<std::vector<double>> jacobians;
  bool ok = false;
};

Evaluation EvaluateAt(const ceres::CostFunction& f, const std::vector<std::vector<double>>& point) {
  Evaluation e;
  std::vector<const double*> params;
  for (const auto& p : point) params.push_back(p.data());
  e.residuals.assign(f.num_residuals(), 0.0);
  std::vector<double*> jac;
  for (int32_t size : f.parameter_block_sizes()) e.jacobians.emplace_back(static_cast<size_t>(size) * f.num_residuals());
  for (auto& j : e.jacobians) jac.push_back(j.data());
  e.ok = f.Evaluate(params.data(), e.residuals.data(), jac.data());
  return e;
}

// Points around the problem's own parameters: block values shifted by a
// different small amount per point (metres, radians and seconds alike
// moved by (k + 1)·1e-4 of a unit, and the range offset by 3k m).
std::vector<std::vector<std::vector<double>>> Points(const ceres::CostFunction& f,
                                                     const std::vector<double*>& parameters, int n) {
  std::vector<std::vector<std::vector<double>>> points(n);
  for (int k = 0; k < n; ++k) {
    for (size_t b = 0; b < parameters.size(); ++b) {
      const int size = f.parameter_block_sizes()[b];
      std::vector<double> v(parameters[b], parameters[b] + size);
      for (int i = 0; i < size; ++i) v[i] += (k + 1) * 1e-4 * ((i % 3) - 1) + (size == kNumBiases && i == kRange ? 3.0 * k : 0.0);
      points[k].push_back(v);
    }
  }
  return points;
}

// Every point evaluated alone (each after an evaluation elsewhere, so that
// none reuses another's kept state), then all at once from as many threads,
// several times over in varying interleavings: bit-identical.
void ExpectConcurrentEvaluationsAsAlone(const ceres::CostFunction& f, const std::vector<double*>& parameters) {
  const int n = 6, repeats = 8;
  const auto points = Points(f, parameters, n);
  const auto elsewhere = Points(f, parameters, n + 1).back();
  std::vector<Evaluation> alone;
  for (int k = 0; k < n; ++k) {
    EvaluateAt(f, elsewhere);
    alone.push_back(EvaluateAt(f, points[k]));
    ASSERT_TRUE(alone.back().ok) << k;
  }
  std::vector<std::vector<Evaluation>> together(n);
  std::vector<std::thread> threads;
  for (int k = 0; k < n; ++k) {
    threads.emplace_back([&, k]() {
      for (int r = 0; r < repeats; ++r) together[k].push_back(EvaluateAt(f, points[(k + r) % n]));
    });
  }
  for (std::thread& t : threads) t.join();
  for (int k = 0; k < n; ++k) {
    for (int r = 0; r < repeats; ++r) {
      const Evaluation& a = alone[(k + r) % n];
      const Evaluation& b = together[k][r];
      ASSERT_TRUE(b.ok);
      EXPECT_EQ(a.residuals, b.residuals) << "thread " << k << " evaluation " << r;
      EXPECT_EQ(a.jacobians, b.jacobians) << "thread " << k << " evaluation " << r;
    }
  }
}

TEST(ThreadSafety, MlNormalEquationsConcurrentEvaluations) {
  for (ModelKind m : {ModelKind::kRotation, ModelKind::kAbcm}) {
    const Problem p = Load("chen2012.json", 40);
    const SimulatedRun run = Simulate(p, 2, SimulationOptions{});
    const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
    BatchOptions o;
    o.model = m;
    o.threads = 2;
    BatchProblem bp(data, run.sensors, o, PriorMeans(data, run.sensors));
    int blocks = 0;
    std::vector<double*> parameters;
    const ceres::CostFunction* f = AggregatedCost(bp.problem(), &blocks, &parameters);
    ASSERT_NE(f, nullptr);
    ASSERT_NE(dynamic_cast<const MlNormalEquations*>(f), nullptr);
    ExpectConcurrentEvaluationsAsAlone(*f, parameters);
  }
}

// MlNormalEquations keeps its last result too: an evaluation at the very
// same biases (the Jacobian after an accepted step's cost, the polish's
// first, the information step's) returns it. Whatever came before at those
// biases (with or without Jacobians), each evaluation is bit for bit the
// one made after an evaluation elsewhere.
TEST(ThreadSafety, MlNormalEquationsRepeatedPointAsFresh) {
  const Problem p = Load("chen2012.json", 40);
  const SimulatedRun run = Simulate(p, 2, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  BatchProblem bp(data, run.sensors, BatchOptions{}, PriorMeans(data, run.sensors));
  int blocks = 0;
  std::vector<double*> parameters;
  const ceres::CostFunction* f = AggregatedCost(bp.problem(), &blocks, &parameters);
  ASSERT_NE(dynamic_cast<const MlNormalEquations*>(f), nullptr);
  const auto points = Points(*f, parameters, 3);
  const auto& at = points[0];
  const auto& elsewhere = points[1];
  auto cost_only = [&](const std::vector<std::vector<double>>& point) {
    std::vector<const double*> params;
    for (const auto& v : point) params.push_back(v.data());
    std::vector<double> r(f->num_residuals());
    EXPECT_TRUE(f->Evaluate(params.data(), r.data(), nullptr));
    return r;
  };
  EvaluateAt(*f, elsewhere);
  const Evaluation fresh = EvaluateAt(*f, at);
  ASSERT_TRUE(fresh.ok);
  EvaluateAt(*f, elsewhere);
  const std::vector<double> fresh_cost = cost_only(at);
  // J then J; cost then J; J then cost; cost then cost.
  const Evaluation again = EvaluateAt(*f, at);
  EXPECT_EQ(again.residuals, fresh.residuals);
  EXPECT_EQ(again.jacobians, fresh.jacobians);
  EvaluateAt(*f, elsewhere);
  cost_only(at);
  const Evaluation after_cost = EvaluateAt(*f, at);
  EXPECT_EQ(after_cost.residuals, fresh.residuals);
  EXPECT_EQ(after_cost.jacobians, fresh.jacobians);
  EXPECT_EQ(cost_only(at), fresh_cost);
  EXPECT_EQ(cost_only(at), fresh_cost);
  // A zero of the other sign is other biases (the result is these bits' own).
  auto signed_zero = at;
  signed_zero[0][kAzimuth] = 0.0;
  EvaluateAt(*f, elsewhere);
  const Evaluation plus = EvaluateAt(*f, signed_zero);
  signed_zero[0][kAzimuth] = -0.0;
  EvaluateAt(*f, elsewhere);
  const Evaluation minus_fresh = EvaluateAt(*f, signed_zero);
  signed_zero[0][kAzimuth] = 0.0;
  EvaluateAt(*f, signed_zero);
  signed_zero[0][kAzimuth] = -0.0;
  const Evaluation minus_after_plus = EvaluateAt(*f, signed_zero);
  EXPECT_EQ(minus_after_plus.residuals, minus_fresh.residuals);
  EXPECT_EQ(minus_after_plus.jacobians, minus_fresh.jacobians);
  ASSERT_TRUE(plus.ok);
}

TEST(ThreadSafety, TrajectoryNormalEquationsConcurrentEvaluations) {
  const Problem p = Load("chen2012_async.json", 30);
  const SimulatedRun run = Simulate(p, 1, SimulationOptions{});
  const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
  BatchOptions o;
  o.formulation = Formulation::kTrajectory;
  o.trajectory.interval_s = p.scan_interval_s;
  o.threads = 2;
  TrajectoryProblem tp(data, run.sensors, o, PriorMeans(data, run.sensors), {});
  ASSERT_TRUE(tp.fast_path());
  int blocks = 0;
  std::vector<double*> parameters;
  const ceres::CostFunction* f = AggregatedCost(tp.problem(), &blocks, &parameters);
  ASSERT_NE(f, nullptr);
  ASSERT_NE(dynamic_cast<const TrajectoryNormalEquations*>(f), nullptr);
  ExpectConcurrentEvaluationsAsAlone(*f, parameters);
}

// A calibration with `threads` threads: estimates, cost and (with_covariance)
// the covariance.
void ExpectSameResult(const CalibrationResult& a, const CalibrationResult& b, const std::string& what,
                      bool with_covariance = true, double tolerance = 1e-12) {
  ASSERT_EQ(a.space.size(), b.space.size()) << what;
  EXPECT_NEAR(b.cost, a.cost, tolerance * a.cost) << what;
  for (int i = 0; i < a.space.size(); ++i) {
    const auto s = a.Std(i);
    ASSERT_TRUE(s.has_value()) << what << " " << a.space.names[i];
    const int r = a.space.radar[i], bias = a.space.bias[i];
    const double va = bias == kTimeOffset ? a.time_offsets_s[r] : a.biases[r][bias];
    const double vb = bias == kTimeOffset ? b.time_offsets_s[r] : b.biases[r][bias];
    EXPECT_NEAR(vb, va, tolerance * std::max(*s, std::abs(va))) << what << " " << a.space.names[i];
    for (int j = 0; j < a.space.size() && with_covariance; ++j) {
      const double scale = std::sqrt(a.posterior.matrix()(i, i) * a.posterior.matrix()(j, j));
      EXPECT_NEAR(b.posterior.matrix()(i, j), a.posterior.matrix()(i, j), 1e-12 * scale) << what << " " << i << "," << j;
    }
  }
}

TEST(ThreadSafety, SolvesWithSeveralThreadsAsWithOne) {
  {
    const Problem p = Load("chen2012.json", 60);
    const SimulatedRun run = Simulate(p, 4, SimulationOptions{});
    const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
    for (Formulation f : {Formulation::kMl, Formulation::kPairwise}) {
      for (ModelKind m : {ModelKind::kRotation, ModelKind::kAbcm}) {
        BatchOptions o;
        o.formulation = f;
        o.model = m;
        o.threads = 1;
        const CalibrationResult one = RunBatch(data, run.sensors, o, true, PriorMeans(data, run.sensors));
        o.threads = 4;
        const CalibrationResult four = RunBatch(data, run.sensors, o, true, PriorMeans(data, run.sensors));
        ASSERT_TRUE(one.converged);
        ExpectSameResult(one, four, std::string(FormulationName(f)) + "-" + ModelName(m));
      }
    }
  }
  {
    const Problem p = Load("chen2012_async.json", 30);
    const SimulatedRun run = Simulate(p, 1, SimulationOptions{});
    const CalibrationData data = PrepareCalibrationData(run.plots, run.sensors);
    BatchOptions o;
    o.formulation = Formulation::kTrajectory;
    o.trajectory.interval_s = p.scan_interval_s;
    o.threads = 1;
    const CalibrationResult one = RunBatch(data, run.sensors, o, true, PriorMeans(data, run.sensors));
    o.threads = 4;
    const CalibrationResult four = RunBatch(data, run.sensors, o, true, PriorMeans(data, run.sensors));
    ASSERT_TRUE(one.converged);
    // Solved: Ceres' own multi-threaded evaluation sums cost and gradient
    // over residual blocks in a thread- (and schedule-) dependent order,
    // an ulp; the LM path follows it, and the kept trajectories, whose
    // inner solves stop at kTargetDecrement, carry it into the solution as
    // ~3e-11 σ and into the covariance evaluated there as ~3e-11: the
    // estimate and cost are compared to 1e-10 (of the std), far below the
    // ~1e-8 σ to which any solve locates the minimum (batch_problem.h).
    // At one point (evaluated, not solved) the covariance is bit-identical.
    ExpectSameResult(one, four, "trajectory solved", false, 1e-10);
    o.threads = 1;
    const CalibrationResult at_one = RunBatch(data, run.sensors, o, false, PriorMeans(data, run.sensors));
    o.threads = 4;
    const CalibrationResult at_four = RunBatch(data, run.sensors, o, false, PriorMeans(data, run.sensors));
    for (int i = 0; i < at_one.space.size(); ++i)
      for (int j = 0; j < at_one.space.size(); ++j)
        EXPECT_EQ(at_one.posterior.matrix()(i, j), at_four.posterior.matrix()(i, j)) << "trajectory at a point " << i << "," << j;
  }
}

}  // namespace
}  // namespace radreg
