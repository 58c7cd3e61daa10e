// Residual + Jacobian evaluation per plot (ML) and per pair (pairwise),
// rotation and ABCM, the reference auto-differentiated functors against the
// fast path's analytic ones, on the plots of the synthetic problem of
// bench_support.h (10^4 plots, stabilised; /sway:1 the swaying platforms,
// where T_p2ENU is per plot). Single-threaded. Time per item = per plot
// (ML) or per pair (pairwise).
//
//   BM_MlReference/abcm:M/sway:S          MlResidual (AutoDiffCostFunction)
//   BM_MlAnalytic/abcm:M/sway:S           MlAnalyticResidual, rotation cached per radar
//   BM_PairwiseReference/abcm:M/sway:S    PairwiseResidual (AutoDiffCostFunction)
//   BM_PairwiseAnalytic/abcm:M/sway:S     PairwiseAnalyticResidual
//   BM_PairwiseAccumulate/abcm:M/sway:S   PairwiseNormalEquations::Accumulate:
//                                         residual, Jacobian and JᵀJ, Jᵀr per pair
//   BM_MlAccumulate/abcm:M/sway:S         MlNormalEquations::Accumulate: the
//                                         target solves and Schur terms, per plot
//   BM_*Cost variants: the same without Jacobians (a trial step's cost).
#include <memory>
#include <vector>

#include <benchmark/benchmark.h>
#include <glog/logging.h>

#include "batch/reduced/attitude_cache.h"
#include "batch/reduced/ml_normal_equations.h"
#include "batch/reduced/pairwise_normal_equations.h"
#include "bench_support.h"
#include "residuals/ml_residual.h"
#include "residuals/ml_residual_analytic.h"
#include "residuals/pairwise_residual.h"
#include "residuals/pairwise_residual_analytic.h"

namespace radreg::bench {
namespace {

constexpr int kScans = 50;  // 10^4 plots

struct Fixture {
  const BenchInput* in;
  std::vector<BiasVector> biases;
  std::unique_ptr<AttitudeCache> cache;
  std::vector<std::pair<int, int>> pairs;  // plot indices of the two-radar groups
  std::vector<Eigen::Matrix3d> whitening;
  std::vector<InstantPosition> positions;  // per plot: anchor at its implied position + 30 m
};

const Fixture& GetFixture(bool sway) {
  static std::unique_ptr<Fixture> f[2];
  auto& slot = f[sway];
  if (slot) return *slot;
  slot = std::make_unique<Fixture>();
  Fixture& x = *slot;
  x.in = &CachedBenchInput(kScans, !sway);
  // Near the truth, not at it.
  x.biases.assign(x.in->data.radar_ids.size(),
                  BiasVector{280.0, 0.009, DegToRad(1.9), DegToRad(2.1), DegToRad(0.9), DegToRad(1.1), DegToRad(1.05)});
  x.cache = std::make_unique<AttitudeCache>(&x.biases);
  for (const PlotGroup& g : x.in->data.groups) {
    if (g.members.size() != 2) continue;
    x.pairs.emplace_back(g.members[0], g.members[1]);
    const PlotGeometry& a = x.in->data.plots[g.members[0]];
    const PlotGeometry& b = x.in->data.plots[g.members[1]];
    x.whitening.push_back(WhiteningFromCovariance(PlotEcefCovariance(a, x.biases[a.radar].data()) +
                                                  PlotEcefCovariance(b, x.biases[b.radar].data())));
  }
  for (const PlotGeometry& g : x.in->data.plots) {
    InstantPosition p;
    p.anchor_ecef = PlotEcefRelative<RotationModel>(g, x.biases[g.radar].data(), Eigen::Vector3d::Zero()) +
                    Eigen::Vector3d(30.0, -20.0, 10.0);
    x.positions.push_back(p);
  }
  return x;
}

template <class Reference, class Analytic>
ceres::CostFunction* MakeMl(bool reference, const Fixture& x, int i) {
  const PlotGeometry& g = x.in->data.plots[i];
  if (reference) return MlResidual<Reference>::Create(g, x.positions[i]);
  return new MlAnalyticResidual<Analytic>(g, x.positions[i], x.cache->rotation(g.radar));
}

template <class Reference, class Analytic>
ceres::CostFunction* MakePair(bool reference, const Fixture& x, int i) {
  const PlotGeometry& a = x.in->data.plots[x.pairs[i].first];
  const PlotGeometry& b = x.in->data.plots[x.pairs[i].second];
  if (reference) return PairwiseResidual<Reference>::Create(a, b, x.whitening[i]);
  return new PairwiseAnalyticResidual<Analytic>(a, b, x.whitening[i], x.cache->rotation(a.radar),
                                                x.cache->rotation(b.radar));
}

// Evaluates every functor once per pass; items = functors evaluated.
void RunFunctors(benchmark::State& state, const std::vector<std::unique_ptr<ceres::CostFunction>>& costs,
                 const std::vector<std::vector<const double*>>& params, bool jacobians) {
  double residuals[3], j0[3 * 7], j1[3 * 7];
  double* jac[2] = {j0, j1};
  for (auto _ : state) {
    for (size_t i = 0; i < costs.size(); ++i) {
      costs[i]->Evaluate(params[i].data(), residuals, jacobians ? jac : nullptr);
      benchmark::DoNotOptimize(residuals[0]);
      benchmark::DoNotOptimize(j0[0]);
    }
  }
  state.SetItemsProcessed(state.iterations() * static_cast<int64_t>(costs.size()));
  state.counters["ns_per_item"] = benchmark::Counter(static_cast<double>(state.iterations() * costs.size()),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void Ml(benchmark::State& state, bool reference, bool jacobians) {
  const bool abcm = state.range(0) != 0, sway = state.range(1) != 0;
  const Fixture& x = GetFixture(sway);
  static const double offset[3] = {-25.0, 15.0, -8.0};
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::vector<const double*>> params;
  for (size_t i = 0; i < x.in->data.plots.size(); ++i) {
    costs.emplace_back(abcm ? MakeMl<AbcmModel, AbcmAnalytic>(reference, x, static_cast<int>(i))
                            : MakeMl<RotationModel, RotationAnalytic>(reference, x, static_cast<int>(i)));
    params.push_back({x.biases[x.in->data.plots[i].radar].data(), offset});
  }
  RunFunctors(state, costs, params, jacobians);
}

void Pairwise(benchmark::State& state, bool reference, bool jacobians) {
  const bool abcm = state.range(0) != 0, sway = state.range(1) != 0;
  const Fixture& x = GetFixture(sway);
  std::vector<std::unique_ptr<ceres::CostFunction>> costs;
  std::vector<std::vector<const double*>> params;
  for (size_t i = 0; i < x.pairs.size(); ++i) {
    costs.emplace_back(abcm ? MakePair<AbcmModel, AbcmAnalytic>(reference, x, static_cast<int>(i))
                            : MakePair<RotationModel, RotationAnalytic>(reference, x, static_cast<int>(i)));
    const int ra = x.in->data.plots[x.pairs[i].first].radar, rb = x.in->data.plots[x.pairs[i].second].radar;
    params.push_back({x.biases[ra].data(), x.biases[rb].data()});
  }
  RunFunctors(state, costs, params, jacobians);
}

void BM_MlReference(benchmark::State& s) { Ml(s, true, true); }
void BM_MlAnalytic(benchmark::State& s) { Ml(s, false, true); }
void BM_MlReferenceCost(benchmark::State& s) { Ml(s, true, false); }
void BM_MlAnalyticCost(benchmark::State& s) { Ml(s, false, false); }
void BM_PairwiseReference(benchmark::State& s) { Pairwise(s, true, true); }
void BM_PairwiseAnalytic(benchmark::State& s) { Pairwise(s, false, true); }
void BM_PairwiseReferenceCost(benchmark::State& s) { Pairwise(s, true, false); }
void BM_PairwiseAnalyticCost(benchmark::State& s) { Pairwise(s, false, false); }

void PairwiseAccumulate(benchmark::State& state, bool jacobians) {
  const bool abcm = state.range(0) != 0, sway = state.range(1) != 0;
  const Fixture& x = GetFixture(sway);
  PairwiseNormalEquations all(x.in->data, abcm ? ModelKind::kAbcm : ModelKind::kRotation, 1,
                              /*fused=*/false);  // the measured geometry: fixed whitening
  for (size_t i = 0; i < x.pairs.size(); ++i) all.AddPair(x.pairs[i].first, x.pairs[i].second, x.whitening[i]);
  all.Finish();
  std::vector<const double*> b;
  for (int r : all.slot_radars()) b.push_back(x.biases[r].data());
  for (auto _ : state) {
    const NormalEquations ne = all.Accumulate(b.data(), jacobians);
    benchmark::DoNotOptimize(ne.squared_norm);
  }
  state.counters["ns_per_item"] = benchmark::Counter(static_cast<double>(state.iterations() * x.pairs.size()),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void MlAccumulate(benchmark::State& state, bool jacobians) {
  const bool abcm = state.range(0) != 0, sway = state.range(1) != 0;
  const Fixture& x = GetFixture(sway);
  MlNormalEquations all(x.in->data, abcm ? ModelKind::kAbcm : ModelKind::kRotation, 1);
  for (size_t i = 0; i < x.pairs.size(); ++i) {
    const int a = x.pairs[i].first, b = x.pairs[i].second;
    all.AddGroup({a, b}, 0.5 * (x.positions[a].anchor_ecef + x.positions[b].anchor_ecef));
  }
  all.Finish();
  std::vector<BiasVector> at = x.biases;
  std::vector<const double*> b;
  for (int r : all.slot_radars()) b.push_back(at[r].data());
  int k = 0;
  for (auto _ : state) {
    // A new point each time (the same point would reuse its targets).
    at[0][kRange] = 280.0 + 1e-3 * (++k % 2);
    const NormalEquations ne = all.Accumulate(b.data(), jacobians);
    benchmark::DoNotOptimize(ne.squared_norm);
  }
  state.counters["ns_per_item"] = benchmark::Counter(static_cast<double>(state.iterations() * 2 * x.pairs.size()),
                                                     benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
}

void BM_PairwiseAccumulate(benchmark::State& s) { PairwiseAccumulate(s, true); }
void BM_PairwiseAccumulateCost(benchmark::State& s) { PairwiseAccumulate(s, false); }
void BM_MlAccumulate(benchmark::State& s) { MlAccumulate(s, true); }
void BM_MlAccumulateCost(benchmark::State& s) { MlAccumulate(s, false); }

void Variants(benchmark::internal::Benchmark* b) {
  b->ArgNames({"abcm", "sway"});
  for (int sway : {0, 1})
    for (int abcm : {0, 1}) b->Args({abcm, sway});
}

BENCHMARK(BM_MlReference)->Apply(Variants);
BENCHMARK(BM_MlAnalytic)->Apply(Variants);
BENCHMARK(BM_MlReferenceCost)->Apply(Variants);
BENCHMARK(BM_MlAnalyticCost)->Apply(Variants);
BENCHMARK(BM_MlAccumulate)->Apply(Variants);
BENCHMARK(BM_MlAccumulateCost)->Apply(Variants);
BENCHMARK(BM_PairwiseReference)->Apply(Variants);
BENCHMARK(BM_PairwiseAnalytic)->Apply(Variants);
BENCHMARK(BM_PairwiseReferenceCost)->Apply(Variants);
BENCHMARK(BM_PairwiseAnalyticCost)->Apply(Variants);
BENCHMARK(BM_PairwiseAccumulate)->Apply(Variants);
BENCHMARK(BM_PairwiseAccumulateCost)->Apply(Variants);

}  // namespace
}  // namespace radreg::bench

int main(int argc, char** argv) { return radreg::bench::BenchmarkMain(argc, argv); }
