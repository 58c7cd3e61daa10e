// The fast path (BatchOptions::reference_autodiff = false: analytic
// Jacobians, bias-only work once per evaluation, the aggregated pairwise and
// ML cost functions, the parallel information matrix) against the reference
// (one auto-differentiated functor per plot or pair, serial information,
// radreg before the fast path) on the paper's scenario and its swaying
// variant: rotation and ABCM, ML and pairwise (the fused geometry, and the
// paper's measured-point variant with the prior), with the paper's prior
// and without any, and with a Cauchy loss on data with gross errors.
//
// Two checks, because "the same result" means two different things:
//
// 1. Evaluation (EvaluationMatches): at the same biases, everything that
//    is a function of them — the data and prior information matrices, the
//    posterior and data-only covariances, the observability singular values
//    and rank, determined_by — agrees to kTolerance = 1e-9 relative (it does
//    to ~1e-12: only the order of the sums differs).
//
// 2. Solution (SolveMatches): both solvers reach the same minimum. The
//    estimates agree to kSolveTolerance = 1e-7 of their std, the final cost
//    to 1e-9 of itself, the covariances and singular values at the two
//    solutions to 1e-7 relative. Levenberg-Marquardt alone locates a
//    minimum only to where the cost can no longer tell points apart (near
//    it the cost changes by (Δ/σ)², below the rounding of the cost itself
//    for Δ ~ 1e-6 σ): the two paths stopped up to 1e-5 σ apart. The
//    Gauss-Newton polish that follows (PolishMinimum, batch/problem_blocks.h)
//    works from gradients and stops at a remaining step of ~1.4e-8 σ;
//    measured on these 24 cases: at most 3e-8 σ apart (pairwise ~1e-13 σ,
//    their iterations being the same in exact arithmetic; ML, whose fast
//    path eliminates the targets inside each evaluation, ~1e-8 σ). In
//    relative terms that is below 1e-9 of the estimates except where an
//    estimate is itself near zero. Without a prior the azimuth-yaw
//    direction is undetermined and each solver leaves it where its damping
//    did: those estimates are not compared (Δθ − Δϕ is), nor the
//    covariances and singular values, which move with them in the rotation
//    model (at equal biases EvaluationMatches compares them).
#include <cmath>
#include <string>
#include <tuple>

#include <gtest/gtest.h>

#include "batch/calibrate.h"
#include "batch/information.h"
#include "io/sensors_io.h"
#include "model/angles.h"
#include "sim/simulator.h"

namespace radreg {
namespace {

constexpr double kTolerance = 1e-9;
constexpr double kSolveTolerance = 1e-7;  // of the std; relative for covariances and singular values
constexpr double kUndeterminedTolerance = 1e-4;  // Δθ − Δϕ without a prior (see SolveMatches)

struct Case {
  std::string problem;
  ModelKind model;
  Formulation formulation;
  bool prior;
  LossKind loss;
  PairwiseGeometry geometry = PairwiseGeometry::kFused;
};

std::string Name(const Case& c) {
  std::string n = c.problem + "_" + ModelName(c.model) + "_" + FormulationName(c.formulation) +
                  (c.prior ? "_prior" : "_noprior");
  if (c.loss != LossKind::kNone) n += std::string("_") + LossName(c.loss);
  if (c.formulation == Formulation::kPairwise) n += std::string("_") + PairwiseGeometryName(c.geometry);
  return n;
}

struct Input {
  Sensors sensors;
  CalibrationData data;
  BatchOptions fast, reference;
};

Input MakeInput(const Case& c) {
  const Problem p = ReadProblem(std::string(RADREG_SOURCE_DIR) + "/problems/" + c.problem + ".json");
  SimulatedRun run = Simulate(p, 4, SimulationOptions{});
  Input in;
  in.sensors = run.sensors;
  if (!c.prior)
    for (RadarSensor& r : in.sensors.radars) r.prior_std.fill(std::nullopt);
  if (c.loss != LossKind::kNone) {
    // Gross errors for the loss to act on: every 40th plot of R1, 20σ off
    // in azimuth.
    for (size_t i = 0; i < run.plots.plots.size(); ++i)
      if (run.plots.plots[i].radar == 0 && i % 40 == 7) run.plots.plots[i].measured.azimuth += DegToRad(10.0);
  }
  in.data = PrepareCalibrationData(run.plots, in.sensors);
  in.fast.model = c.model;
  in.fast.formulation = c.formulation;
  in.fast.loss = c.loss;
  in.fast.pairwise_geometry = c.geometry;
  in.reference = in.fast;
  in.reference.reference_autodiff = true;
  return in;
}

// Covariances (on the parameters a determines), singular values above the
// null threshold, rank and the named directions' counts of b against a.
void ExpectSameUncertainty(const CalibrationResult& a, const CalibrationResult& b, double tolerance) {
  const int n = a.space.size();
  ASSERT_EQ(b.space.size(), n);
  for (const auto& [pa, pb, what] : {std::tuple{&a.posterior, &b.posterior, "posterior"},
                                     std::tuple{&a.data_only, &b.data_only, "data only"}}) {
    EXPECT_EQ(pb->null_dimension(), pa->null_dimension()) << what;
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        if (!pa->Determined(i) || !pa->Determined(j)) continue;
        const double scale = std::sqrt(pa->matrix()(i, i) * pa->matrix()(j, j));
        EXPECT_NEAR(pb->matrix()(i, j), pa->matrix()(i, j), tolerance * scale)
            << what << " " << a.space.names[i] << ", " << a.space.names[j];
      }
  }
  EXPECT_EQ(b.observability.rank, a.observability.rank);
  ASSERT_EQ(b.observability.singular_values.size(), a.observability.singular_values.size());
  ASSERT_FALSE(a.observability.singular_values.empty());
  const double smax = a.observability.singular_values[0];
  for (size_t k = 0; k < a.observability.singular_values.size(); ++k) {
    const double sa = a.observability.singular_values[k], sb = b.observability.singular_values[k];
    if (sa <= std::sqrt(kNullTolerance) * smax) continue;  // rounding: null
    EXPECT_NEAR(sb, sa, tolerance * sa) << "singular value " << k;
  }
  EXPECT_EQ(b.observability.null_space.size(), a.observability.null_space.size());
  EXPECT_EQ(b.observability.weak.size(), a.observability.weak.size());
  for (int i = 0; i < n; ++i) EXPECT_EQ(b.determined_by[i], a.determined_by[i]) << a.space.names[i];
}

class FastPath : public ::testing::TestWithParam<Case> {};

TEST_P(FastPath, EvaluationMatches) {
  const Input in = MakeInput(GetParam());
  // At a point near the solution, off it (the reference's, perturbed).
  std::vector<BiasVector> at = RunBatch(in.data, in.sensors, in.reference, true, PriorMeans(in.data, in.sensors)).biases;
  for (BiasVector& b : at) {
    b[kRange] += 3.0;
    b[kPitch] += DegToRad(0.01);
  }
  {
    BatchProblem pa(in.data, in.sensors, in.reference, at);
    BatchProblem pb(in.data, in.sensors, in.fast, at);
    const BiasInformation ia = ComputeBiasInformation(pa), ib = ComputeBiasInformation(pb);
    const int n = static_cast<int>(ia.data.rows());
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double scale = std::sqrt(ia.data(i, i) * ia.data(j, j));
        EXPECT_NEAR(ib.data(i, j), ia.data(i, j), kTolerance * scale) << "data information " << i << "," << j;
        EXPECT_EQ(ib.prior(i, j), ia.prior(i, j)) << "prior information " << i << "," << j;
      }
  }
  const CalibrationResult a = RunBatch(in.data, in.sensors, in.reference, false, at);
  const CalibrationResult b = RunBatch(in.data, in.sensors, in.fast, false, at);
  EXPECT_EQ(b.plots_used, a.plots_used);
  EXPECT_EQ(b.plots_excluded_abcm, a.plots_excluded_abcm);
  EXPECT_EQ(b.multi_radar_groups, a.multi_radar_groups);
  ExpectSameUncertainty(a, b, kTolerance);
}

TEST_P(FastPath, SolveMatches) {
  const Input in = MakeInput(GetParam());
  const auto start = PriorMeans(in.data, in.sensors);
  const CalibrationResult a = RunBatch(in.data, in.sensors, in.reference, true, start);
  const CalibrationResult b = RunBatch(in.data, in.sensors, in.fast, true, start);
  ASSERT_TRUE(a.converged) << a.termination;
  ASSERT_TRUE(b.converged) << b.termination;
  EXPECT_NEAR(b.cost, a.cost, kTolerance * a.cost);
  const int n = a.space.size();
  ASSERT_EQ(b.space.size(), n);
  for (int i = 0; i < n; ++i) {
    if (!a.posterior.Determined(i)) continue;
    const double va = a.biases[a.space.radar[i]][a.space.bias[i]];
    const double vb = b.biases[b.space.radar[i]][b.space.bias[i]];
    EXPECT_NEAR(vb, va, kSolveTolerance * *a.Std(i)) << a.space.names[i];
  }
  for (size_t r = 0; r < in.data.radar_ids.size(); ++r) {
    Eigen::VectorXd d = Eigen::VectorXd::Zero(n);
    d[a.space.Find(r, kAzimuth)] = 1.0;
    d[a.space.Find(r, kYaw)] = -1.0;
    const auto s = a.posterior.Std(d);
    if (!s) continue;
    // Without a prior Δθ − Δϕ is constant only to first order along the
    // undetermined direction (azimuth turns about the platform's axis,
    // tilted ~1° by the pitch and roll biases, yaw about Up), so it moves
    // with where each solver left the yaw: there 1e-4 of its std (measured
    // 4e-5 with the fast path's LM started near Gauss-Newton).
    EXPECT_NEAR(b.biases[r][kAzimuth] - b.biases[r][kYaw], a.biases[r][kAzimuth] - a.biases[r][kYaw],
                (GetParam().prior ? kSolveTolerance : kUndeterminedTolerance) * *s)
        << in.data.radar_ids[r] << " azimuth - yaw";
  }
  if (GetParam().prior) {
    ExpectSameUncertainty(a, b, kSolveTolerance);
  } else {
    // The information depends on where the undetermined direction was
    // left (the rotation model is not linear in it): only its structure is
    // the same (EvaluationMatches compares the rest at equal biases).
    EXPECT_EQ(b.observability.rank, a.observability.rank);
    EXPECT_EQ(b.observability.null_space.size(), a.observability.null_space.size());
    EXPECT_EQ(b.posterior.null_dimension(), a.posterior.null_dimension());
  }
  // Robust loss: the same groups down-weighted, by the same weights.
  ASSERT_EQ(b.down_weighted.size(), a.down_weighted.size());
  for (size_t k = 0; k < a.down_weighted.size(); ++k) {
    EXPECT_EQ(b.down_weighted[k].radars, a.down_weighted[k].radars) << k;
    EXPECT_EQ(b.down_weighted[k].time_s, a.down_weighted[k].time_s) << k;
    EXPECT_NEAR(b.down_weighted[k].weight, a.down_weighted[k].weight, kSolveTolerance) << k;
  }
}

std::vector<Case> Cases() {
  std::vector<Case> cases;
  for (const char* problem : {"chen2012", "chen2012_sway"})
    for (ModelKind m : {ModelKind::kRotation, ModelKind::kAbcm})
      for (Formulation f : {Formulation::kMl, Formulation::kPairwise}) {
        for (bool prior : {true, false}) cases.push_back({problem, m, f, prior, LossKind::kNone});
        cases.push_back({problem, m, f, true, LossKind::kCauchy});
      }
  // The paper's measured-point pairwise variant.
  for (const char* problem : {"chen2012", "chen2012_sway"})
    for (ModelKind m : {ModelKind::kRotation, ModelKind::kAbcm})
      for (LossKind l : {LossKind::kNone, LossKind::kCauchy})
        cases.push_back({problem, m, Formulation::kPairwise, true, l, PairwiseGeometry::kMeasured});
  return cases;
}

INSTANTIATE_TEST_SUITE_P(Chen2012, FastPath, ::testing::ValuesIn(Cases()),
                         [](const auto& info) { return Name(info.param); });

}  // namespace
}  // namespace radreg
