#include "batch/model_error.h"

#include <algorithm>
#include <cmath>

#include <Eigen/QR>

#include "batch/batch_problem.h"
#include "analysis/covariance.h"
#include "batch/reduced/ml_normal_equations.h"
#include "batch/reduced/pairwise_normal_equations.h"
#include "analysis/parameter_space.h"
#include "model/angles.h"
#include "model/measurement.h"
#include "residuals/plot_models.h"

namespace radreg {
namespace {

// The plots of `data` the ABCM can use (AbcmUsable, as BatchProblem applies
// it), with the groups re-indexed: the rotation model's problem on exactly
// the ABCM's plots.
CalibrationData UsablePlots(const CalibrationData& data, double max_elevation_rad) {
  CalibrationData out = data;
  out.plots.clear();
  std::vector<int> index(data.plots.size(), -1);
  for (size_t i = 0; i < data.plots.size(); ++i) {
    if (!AbcmUsable(data.plots[i].abcm, max_elevation_rad)) continue;
    index[i] = static_cast<int>(out.plots.size());
    out.plots.push_back(data.plots[i]);
  }
  out.groups.clear();
  for (const PlotGroup& g : data.groups) {
    PlotGroup h = g;
    h.members.clear();
    for (int m : g.members)
      if (index[m] >= 0) h.members.push_back(index[m]);
    if (!h.members.empty()) out.groups.push_back(std::move(h));
  }
  return out;
}

template <class Model>
void PerPlot(const BatchProblem& abcm, double max_elevation_rad, ModelError* e) {
  const CalibrationData& data = abcm.data();
  double sum = 0.0;
  for (const PlotGroup& group : data.groups) {
    int usable = 0;
    for (int m : group.members) usable += AbcmUsable(data.plots[m].abcm, max_elevation_rad);
    if (usable < 2) continue;  // not in the calibration
    for (int m : group.members) {
      const PlotGeometry& g = data.plots[m];
      if (!AbcmUsable(g.abcm, max_elevation_rad)) continue;
      const double* b = abcm.biases()[g.radar].data();
      const Vec3<double> x = Model::template EnuFromPlot<double>(g, b);
      const Polar<double> exact = MeasureFromEnu(x, b, g.attitude);
      const double d[3] = {(exact.range - g.measured.range) / g.sigma[0],
                           WrapPi(exact.azimuth - g.measured.azimuth) / g.sigma[1],
                           (exact.elevation - g.measured.elevation) / g.sigma[2]};
      const double n2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      sum += n2;
      e->max_sigma = std::max(e->max_sigma, std::sqrt(n2));
      ++e->plots;
    }
  }
  if (e->plots > 0) e->rms_sigma = std::sqrt(sum / e->plots);
}

}  // namespace

ModelError ComputeAbcmModelError(const BatchProblem& abcm, const std::vector<BiasVector>& start,
                                 const Sensors& sensors, const ParameterSpace& space,
                                 const PosteriorCovariance& posterior) {
  ModelError e;
  const BatchOptions& options = abcm.options();
  const double limit = DegToRad(options.abcm_max_elevation_deg);
  if (options.model == ModelKind::kAbcmAboutZero) {
    PerPlot<AbcmAboutZeroModel>(abcm, limit, &e);
  } else {
    PerPlot<AbcmModel>(abcm, limit, &e);
  }
  if (options.loss != LossKind::kNone) {
    e.shift_note = "not computed with a robust loss";
    return e;
  }

  // The rotation model's normal equations at the ABCM solution, on the
  // ABCM's plots (the fast path's aggregated cost functions).
  const CalibrationData rot_data = UsablePlots(abcm.data(), limit);
  BatchOptions ro = options;
  ro.model = ModelKind::kRotation;
  ro.reference_autodiff = false;
  BatchProblem rot(rot_data, sensors, ro, start);
  rot.SetBiases(abcm.biases());
  const int num_radars = static_cast<int>(abcm.biases().size());
  const int n = kNumBiases * num_radars;
  Eigen::MatrixXd h = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  auto scatter = [&](const std::vector<int>& slots, const NormalEquations& ne) {
    for (size_t i = 0; i < slots.size(); ++i) {
      g.segment<kNumBiases>(kNumBiases * slots[i]) = ne.jtr.segment<kNumBiases>(kNumBiases * i);
      for (size_t j = 0; j < slots.size(); ++j)
        h.block<kNumBiases, kNumBiases>(kNumBiases * slots[i], kNumBiases * slots[j]) =
            ne.jtj.block<kNumBiases, kNumBiases>(kNumBiases * i, kNumBiases * j);
    }
  };
  auto slot_biases = [&](const std::vector<int>& slots) {
    std::vector<const double*> b;
    for (int r : slots) b.push_back(rot.biases()[r].data());
    return b;
  };
  if (const MlNormalEquations* ml = rot.ml_normal_equations()) {
    scatter(ml->slot_radars(), ml->Accumulate(slot_biases(ml->slot_radars()).data(), true, false));
  } else if (const PairwiseNormalEquations* pw = rot.pairwise_normal_equations()) {
    scatter(pw->slot_radars(), pw->Accumulate(slot_biases(pw->slot_radars()).data(), true));
  } else {
    e.shift_note = "not computed for this formulation";
    return e;
  }
  // The prior's terms, as BatchProblem's NormalPrior residuals (internal units).
  const CalibrationData& data = abcm.data();
  for (int r = 0; r < num_radars; ++r) {
    const RadarSensor& s = sensors.radars[data.sensor_index[r]];
    for (int b = 0; b < kNumBiases; ++b) {
      if (!s.prior_std[b]) continue;
      const double w = 1.0 / (*s.prior_std[b] * *s.prior_std[b]);
      h(kNumBiases * r + b, kNumBiases * r + b) += w;
      g(kNumBiases * r + b) += w * (abcm.biases()[r][b] - s.prior_mean[b]);
    }
  }
  const int m = space.size();
  Eigen::MatrixXd hf(m, m);
  Eigen::VectorXd gf(m);
  for (int i = 0; i < m; ++i) {
    gf(i) = g(space.global[i]);
    for (int j = 0; j < m; ++j) hf(i, j) = h(space.global[i], space.global[j]);
  }
  const Eigen::VectorXd delta = -hf.completeOrthogonalDecomposition().solve(gf);
  e.shift_computed = true;
  e.shift_sigma.assign(m, 0.0);
  e.shift_determined.assign(m, false);
  for (int i = 0; i < m; ++i) {
    const auto sd = posterior.Std(i);
    if (!sd || !(*sd > 0)) continue;
    e.shift_determined[i] = true;
    e.shift_sigma[i] = delta(i) / *sd;
    if (std::abs(e.shift_sigma[i]) > e.max_shift_sigma) {
      e.max_shift_sigma = std::abs(e.shift_sigma[i]);
      e.max_shift_parameter = i;
    }
  }
  return e;
}

}  // namespace radreg
