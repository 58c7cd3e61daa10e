// The branch of a plot near the zenith for the estimators that invert a
// plot on its own (the pairwise formulation, the recursive filters):
// docs/zenith.md.
//
// A reported elevation ε within |Δε| + kZenithNoiseSigmas σε of ±90° can be
// either raw measurement (model/direction.h, AdmissibleReadings): the plain
// (θ, ε), or the unfolded (θ + π, ±π − ε) that the radar folded. The two
// inversions are 2 Δε r apart (a target and its mirror image across the
// zenith). ResolveZenithBranches chooses between them with the other plots
// of the target's group: the reading whose implied position is nearer
// (Mahalanobis, the plot's covariance plus the fused one of the others) the
// minimum-variance fusion of the members whose reading is not in doubt.
// The choice is made only when it is safe: when the two positions are at
// least kZenithDecisiveSeparation of that spread apart. The difference of
// the two squared distances is then Gaussian with mean s² and std 2s for
// separation s, so the nearer is the wrong one with probability
// Φ(−s/2) ≤ Φ(−5) ≈ 3e-7. Otherwise (or when every member is in doubt)
// the group is undecidable: the caller excludes it and counts it. That
// includes Δε ≈ 0, where the two positions coincide but not their
// derivatives with respect to Δε (opposite signs): a linearised estimator
// would take the wrong one for a plot on the other branch.
// The choice is remade at every linearisation (at the current biases).
#ifndef RADREG_RESIDUALS_ZENITH_BRANCH_H_
#define RADREG_RESIDUALS_ZENITH_BRANCH_H_

#include <cmath>
#include <vector>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "data/plot_geometry.h"
#include "model/bias.h"
#include "model/direction.h"

namespace radreg {

inline constexpr double kZenithNoiseSigmas = 5.0;
inline constexpr double kZenithDecisiveSeparation = 10.0;

// The readings a plot admits at its radar's biases.
inline DirectionReadings PlotReadings(double measured_elevation, double sigma_elevation, const double* bias) {
  return AdmissibleReadings(measured_elevation, bias[kElevation], kZenithNoiseSigmas * sigma_elevation);
}

inline DirectionReadings PlotReadings(const PlotGeometry& g, const double* bias) {
  return PlotReadings(g.measured.elevation, g.sigma[2], bias);
}

// Whether a plot is not simply its plain reading (cheap; the common case is
// false and then nothing else is done).
inline bool NeedsZenithBranch(const PlotGeometry& g, const double* bias) {
  return PlotReadings(g, bias) != DirectionReadings::kPlain;
}

// The plot read as the raw measurement the radar folded. The ABCM frame
// (the measured point of eq. 6a) is the same line of sight and is kept.
inline PlotGeometry UnfoldedPlot(const PlotGeometry& g) {
  PlotGeometry out = g;
  UnfoldedReading(g.measured.azimuth, g.measured.elevation, &out.measured.azimuth, &out.measured.elevation);
  return out;
}

// The branch of every member of a group (members[k] at bias[k]); *resolved
// gets, per member, the plot to invert (members[k] itself or an unfolded
// copy held in *storage). implied(g, k, &cov) is the position member k's
// plot g implies at the biases (any frame common to the group) and its
// covariance. Returns false when the group is undecidable (see above).
template <class Implied>
bool ResolveZenithBranches(const std::vector<const PlotGeometry*>& members, const std::vector<const double*>& bias,
                           Implied&& implied, std::vector<PlotGeometry>* storage,
                           std::vector<const PlotGeometry*>* resolved) {
  const int n = static_cast<int>(members.size());
  storage->clear();
  storage->reserve(n);  // pointers into it stay valid
  *resolved = members;
  std::vector<DirectionReadings> readings(n);
  for (int k = 0; k < n; ++k) {
    readings[k] = PlotReadings(*members[k], bias[k]);
    if (readings[k] == DirectionReadings::kUnfolded) {
      storage->push_back(UnfoldedPlot(*members[k]));
      (*resolved)[k] = &storage->back();
    }
  }
  // The members in doubt: both readings' positions and covariances.
  struct Doubt {
    int k;
    Eigen::Vector3d plain, unfolded;
    Eigen::Matrix3d plain_cov, unfolded_cov;
  };
  std::vector<Doubt> doubts;
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  int certain = 0;
  for (int k = 0; k < n; ++k) {
    if (readings[k] == DirectionReadings::kBoth) {
      Doubt d;
      d.k = k;
      d.plain = implied(*members[k], k, &d.plain_cov);
      storage->push_back(UnfoldedPlot(*members[k]));
      d.unfolded = implied(storage->back(), k, &d.unfolded_cov);
      doubts.push_back(d);
      continue;
    }
    Eigen::Matrix3d cov;
    const Eigen::Vector3d x = implied(*(*resolved)[k], k, &cov);
    const Eigen::LLT<Eigen::Matrix3d> llt(cov);
    info += llt.solve(Eigen::Matrix3d::Identity());
    weighted += llt.solve(x);
    ++certain;
  }
  if (doubts.empty()) return true;
  Eigen::Vector3d fused = Eigen::Vector3d::Zero();
  Eigen::Matrix3d fused_cov = Eigen::Matrix3d::Zero();
  if (certain > 0) {
    const Eigen::LLT<Eigen::Matrix3d> llt(info);
    fused = llt.solve(weighted);
    fused_cov = llt.solve(Eigen::Matrix3d::Identity());
  }
  size_t unfolded_slot = 0;  // the unfolded copies of the doubts, in order, after the kUnfolded ones
  for (int k = 0; k < n; ++k)
    if (readings[k] == DirectionReadings::kUnfolded) ++unfolded_slot;
  for (const Doubt& d : doubts) {
    const PlotGeometry* unfolded = &(*storage)[unfolded_slot++];
    const Eigen::Vector3d s = d.unfolded - d.plain;
    // The spread of a member's position about the others' fusion (or, with
    // none, its own): the scale of "near" and "the same point".
    const Eigen::LLT<Eigen::Matrix3d> spread(d.plain_cov + fused_cov);
    const double separation = std::sqrt(s.dot(spread.solve(s)));
    if (certain == 0 || separation < kZenithDecisiveSeparation) return false;
    const Eigen::Vector3d da = d.plain - fused;
    const Eigen::Vector3d db = d.unfolded - fused;
    const Eigen::LLT<Eigen::Matrix3d> spread_b(d.unfolded_cov + fused_cov);
    if (db.dot(spread_b.solve(db)) < da.dot(spread.solve(da))) (*resolved)[d.k] = unfolded;
  }
  return true;
}

// Whether any member of a group needs the choice (cheap).
inline bool AnyNeedsZenithBranch(const std::vector<const PlotGeometry*>& members,
                                 const std::vector<const double*>& bias) {
  for (size_t k = 0; k < members.size(); ++k)
    if (NeedsZenithBranch(*members[k], bias[k])) return true;
  return false;
}

}  // namespace radreg

#endif  // RADREG_RESIDUALS_ZENITH_BRANCH_H_
