// Target identities of imported plots; see association.h.
//
// Track-to-track association under unknown biases. The method follows the
// classic alternation of assignment and relative-bias estimation
// (Levedahl, "An explicit pattern matching assignment algorithm", SPIE 4728,
// 2002; Kragel, Danford, Poore, "Concurrent MAP data association and
// absolute bias estimation with an arbitrary number of sensors", SPIE 6969,
// 2008; Ferry, "Exact bias removal for the track-to-track association
// problem", FUSION 2009): per pair of radars (A, B),
//  (i)  every track pair (a, b) gets a cost from the time-aligned position
//       differences of its plots, after removing the current relative bias
//       estimate: each plot of b, at its time, against a's plots
//       interpolated linearly (ECEF) when they bracket it within 3 of a's
//       median plot intervals, chi2_i = |d_i|^2 / (s^2 (rho_a^2 + rho_b^2)
//       + (10 m)^2) (angle noise grows with the ranges) and
//       cost = sum_i (min(chi2_i, G) - G), G = 16.27 (chi-square, 3 dof,
//       99.9 %): a pair that agrees over many samples is strongly negative,
//       one that does not is 0 (= left unassociated). A pair is a candidate
//       only with >= 3 aligned samples of which >= 50 % inside the gate.
//       The assignment minimising the total cost is the Hungarian method's
//       (Kuhn-Munkres, O(n^3)).
//  (ii) the relative bias is fitted by robust least squares (Ceres, Cauchy
//       loss) over the aligned samples of the assigned pairs: B's range
//       offset, range gain, azimuth and elevation biases, A's range offset,
//       both radars' pitch and roll biases (once >= 3 targets are paired),
//       and a translation (which is what A's own rotation about A looks like
//       from B: (I - R)(A - B) is constant), with weak priors for the gauge.
//       s is then the robust angle-like scale of the differences,
//       sqrt(median(|d|^2 / (rho_a^2 + rho_b^2)) / 2.366) (2.366: the
//       median of chi-square, 3 dof).
// It starts from the targets both radars saw with a common identity (Mode S,
// Mode 3/A: they give the relative bias for free) when there are some, else
// from the best of a coarse grid of azimuth offsets (-6..6 deg, 0.5 deg:
// the hypothesis assigning most candidate pairs, then the lowest cost),
// and iterates (i)-(ii) to a fixed point (the same assignment twice).
// Each assigned pair's margin = the next-best alternative's cost (another
// partner for either track, or no association: 0) minus its own; a pair
// whose margin is below kMinMargin (chi-square units) is ambiguous: left
// unassociated and counted, never merged silently.
#include "recording/association.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include <ceres/ceres.h>
#include <glog/logging.h>

#include "model/angles.h"
#include "model/bias.h"

namespace radreg {
namespace {

constexpr double kGate = 16.27;      // chi-square 3 dof, 99.9 %
constexpr double kMinMargin = 25.0;  // chi-square units
constexpr double kMinInGate = 0.5;
constexpr int kMinSamples = 3;

template <typename T>
Vec3<T> PlotEcef(const AssociationPlot& p, const T* bias) {
  const Polar<T> m{T(p.measured.range), T(p.measured.azimuth), T(p.measured.elevation)};
  return EcefFromEnu(p.radar_ecef, p.ecef_from_enu, EnuFromMeasurementRotation(m, bias, p.attitude));
}

struct Track {
  std::string id;
  int radar = 0;
  std::vector<int> plots;  // indices, in time order
  double max_gap_s = 0.0;
};

// The relative bias of radar B against A.
struct RelativeBias {
  double a[kNumBiases] = {0, 0, 0, 0, 0, 0, 0};
  double b[kNumBiases] = {0, 0, 0, 0, 0, 0, 0};
  double shift[3] = {0, 0, 0};  // ECEF, added to B's positions
};

struct Sample {  // plot pb of track b against plots pa0, pa1 of track a, weight w of pa1
  int pb = 0, pa0 = 0, pa1 = 0;
  double w = 0.0;
  double range2 = 0.0;  // rho_a^2 + rho_b^2 (m^2): angle noise grows with range
};

constexpr double kFloorM = 10.0;  // range-independent part of a difference's std (m)

// Variance of one difference: angle-like scale s (rad) at both ranges plus the floor.
double Variance(const Sample& s, double scale) { return scale * scale * s.range2 + kFloorM * kFloorM; }

// Time alignment of b's plots on a's.
std::vector<Sample> Align(const Track& a, const Track& b, const std::vector<AssociationPlot>& plots) {
  std::vector<Sample> out;
  // Tracks that do not overlap in time have nothing to align (the common
  // case in a long recording: O(1) instead of a pass over both).
  const auto time_of = [&](int k) { return plots[static_cast<size_t>(k)].time_s; };
  if (a.plots.size() < 2 || b.plots.empty() || time_of(b.plots.back()) < time_of(a.plots.front()) ||
      time_of(b.plots.front()) > time_of(a.plots.back())) {
    return out;
  }
  size_t k = 0;
  for (const int pb : b.plots) {
    const double t = plots[static_cast<size_t>(pb)].time_s;
    while (k + 1 < a.plots.size() && plots[static_cast<size_t>(a.plots[k + 1])].time_s < t) ++k;
    if (k + 1 >= a.plots.size()) break;
    const double t0 = plots[static_cast<size_t>(a.plots[k])].time_s;
    const double t1 = plots[static_cast<size_t>(a.plots[k + 1])].time_s;
    if (t < t0 || t > t1 || t1 - t0 > a.max_gap_s || t1 <= t0) continue;
    const double ra = plots[static_cast<size_t>(a.plots[k])].measured.range;
    const double rb = plots[static_cast<size_t>(pb)].measured.range;
    out.push_back({pb, a.plots[k], a.plots[k + 1], (t - t0) / (t1 - t0), ra * ra + rb * rb});
  }
  return out;
}

struct Positions {  // every plot's ECEF under the current estimate
  std::vector<Eigen::Vector3d> x;
};

Positions PositionsUnder(const std::vector<AssociationPlot>& plots, int ra, int rb, const RelativeBias& bias) {
  Positions pos;
  pos.x.resize(plots.size());
  for (size_t i = 0; i < plots.size(); ++i) {
    if (plots[i].radar == ra) {
      pos.x[i] = PlotEcef(plots[i], bias.a);
    } else if (plots[i].radar == rb) {
      pos.x[i] = PlotEcef(plots[i], bias.b) + Eigen::Vector3d(bias.shift[0], bias.shift[1], bias.shift[2]);
    }
  }
  return pos;
}

Eigen::Vector3d Difference(const Sample& s, const Positions& pos) {
  const size_t pb = static_cast<size_t>(s.pb), a0 = static_cast<size_t>(s.pa0), a1 = static_cast<size_t>(s.pa1);
  return pos.x[pb] - ((1.0 - s.w) * pos.x[a0] + s.w * pos.x[a1]);
}

// cost (<= 0); +inf-free: 0 when not a candidate.
double PairCost(const std::vector<Sample>& samples, const Positions& pos, double scale) {
  if (static_cast<int>(samples.size()) < kMinSamples) return 0.0;
  double cost = 0.0;
  int inside = 0;
  for (const Sample& s : samples) {
    const double chi2 = Difference(s, pos).squaredNorm() / Variance(s, scale);
    if (chi2 < kGate) ++inside;
    cost += std::min(chi2, kGate) - kGate;
  }
  if (inside < kMinInGate * static_cast<double>(samples.size())) return 0.0;
  return std::min(cost, 0.0);
}

// Kuhn-Munkres for a rectangular cost matrix (rows <= cols after transposing
// if needed): returns the column of each row (-1 none).
std::vector<int> Hungarian(const std::vector<std::vector<double>>& cost) {
  const int n = static_cast<int>(cost.size());
  if (n == 0) return {};
  const int m = static_cast<int>(cost[0].size());
  if (m == 0) return std::vector<int>(static_cast<size_t>(n), -1);
  if (n > m) {
    std::vector<std::vector<double>> t(static_cast<size_t>(m), std::vector<double>(static_cast<size_t>(n)));
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < m; ++j) t[static_cast<size_t>(j)][static_cast<size_t>(i)] = cost[static_cast<size_t>(i)][static_cast<size_t>(j)];
    const std::vector<int> col = Hungarian(t);
    std::vector<int> row(static_cast<size_t>(n), -1);
    for (int j = 0; j < m; ++j)
      if (col[static_cast<size_t>(j)] >= 0) row[static_cast<size_t>(col[static_cast<size_t>(j)])] = j;
    return row;
  }
  // e-maxx formulation, 1-based.
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> u(static_cast<size_t>(n + 1)), v(static_cast<size_t>(m + 1));
  std::vector<int> p(static_cast<size_t>(m + 1)), way(static_cast<size_t>(m + 1));
  for (int i = 1; i <= n; ++i) {
    p[0] = i;
    int j0 = 0;
    std::vector<double> minv(static_cast<size_t>(m + 1), inf);
    std::vector<char> used(static_cast<size_t>(m + 1), 0);
    do {
      used[static_cast<size_t>(j0)] = 1;
      const int i0 = p[static_cast<size_t>(j0)];
      double delta = inf;
      int j1 = 0;
      for (int j = 1; j <= m; ++j) {
        if (used[static_cast<size_t>(j)]) continue;
        const double cur = cost[static_cast<size_t>(i0 - 1)][static_cast<size_t>(j - 1)] - u[static_cast<size_t>(i0)] -
                           v[static_cast<size_t>(j)];
        if (cur < minv[static_cast<size_t>(j)]) {
          minv[static_cast<size_t>(j)] = cur;
          way[static_cast<size_t>(j)] = j0;
        }
        if (minv[static_cast<size_t>(j)] < delta) {
          delta = minv[static_cast<size_t>(j)];
          j1 = j;
        }
      }
      for (int j = 0; j <= m; ++j) {
        if (used[static_cast<size_t>(j)]) {
          u[static_cast<size_t>(p[static_cast<size_t>(j)])] += delta;
          v[static_cast<size_t>(j)] -= delta;
        } else {
          minv[static_cast<size_t>(j)] -= delta;
        }
      }
      j0 = j1;
    } while (p[static_cast<size_t>(j0)] != 0);
    do {
      const int j1 = way[static_cast<size_t>(j0)];
      p[static_cast<size_t>(j0)] = p[static_cast<size_t>(j1)];
      j0 = j1;
    } while (j0);
  }
  std::vector<int> row(static_cast<size_t>(n), -1);
  for (int j = 1; j <= m; ++j)
    if (p[static_cast<size_t>(j)] > 0) row[static_cast<size_t>(p[static_cast<size_t>(j)] - 1)] = j - 1;
  return row;
}

// Residual of one aligned sample: (x_b + shift - interp(x_a)) / sigma.
struct SampleResidual {
  const AssociationPlot* pb;
  const AssociationPlot* a0;
  const AssociationPlot* a1;
  double w, inv_sigma;  // 1 / sqrt(Variance)
  template <typename T>
  bool operator()(const T* ba, const T* bb, const T* shift, T* r) const {
    const Vec3<T> xb = PlotEcef(*pb, bb) + Vec3<T>(shift[0], shift[1], shift[2]);
    const Vec3<T> xa = (1.0 - w) * PlotEcef(*a0, ba) + w * PlotEcef(*a1, ba);
    for (int k = 0; k < 3; ++k) r[k] = (xb[k] - xa[k]) * inv_sigma;
    return true;
  }
};

struct Prior {  // weak priors fixing the gauge: (value - 0) / std
  double std_a_range, std_b_range, std_gain, std_angle, std_shift;
  template <typename T>
  bool operator()(const T* ba, const T* bb, const T* shift, T* r) const {
    r[0] = ba[kRange] / std_a_range;
    r[1] = bb[kRange] / std_b_range;
    r[2] = bb[kRangeGain] / std_gain;
    r[3] = bb[kAzimuth] / std_angle;
    r[4] = bb[kElevation] / std_angle;
    for (int k = 0; k < 3; ++k) r[5 + k] = shift[k] / std_shift;
    r[8] = ba[kPitch] / std_angle;
    r[9] = ba[kRoll] / std_angle;
    r[10] = bb[kPitch] / std_angle;
    r[11] = bb[kRoll] / std_angle;
    return true;
  }
};

void FitRelativeBias(const std::vector<AssociationPlot>& plots,
                     const std::vector<std::vector<Sample>>& assigned, double scale, RelativeBias* bias) {
  // The pitch and roll biases are freed only with pairs of >= 3 targets:
  // fitted to one trajectory they would bend the relative bias to it.
  int pairs = 0;
  for (const auto& samples : assigned) pairs += !samples.empty();
  const bool attitude = pairs >= 3;
  ceres::Problem problem;
  int n = 0;
  for (const auto& samples : assigned) {
    for (const Sample& s : samples) {
      auto* cost = new ceres::AutoDiffCostFunction<SampleResidual, 3, kNumBiases, kNumBiases, 3>(new SampleResidual{
          &plots[static_cast<size_t>(s.pb)], &plots[static_cast<size_t>(s.pa0)], &plots[static_cast<size_t>(s.pa1)],
          s.w, 1.0 / std::sqrt(Variance(s, scale))});
      problem.AddResidualBlock(cost, new ceres::CauchyLoss(3.0), bias->a, bias->b, bias->shift);
      ++n;
    }
  }
  if (n < 8) return;
  problem.AddResidualBlock(new ceres::AutoDiffCostFunction<Prior, 12, kNumBiases, kNumBiases, 3>(
                               new Prior{2000.0, 2000.0, 0.01, DegToRad(10.0), 20000.0}),
                           nullptr, bias->a, bias->b, bias->shift);
  std::vector<int> a_fixed, b_fixed;
  for (int i = 0; i < kNumBiases; ++i) {
    const bool tilt = attitude && (i == kPitch || i == kRoll);
    if (i != kRange && !tilt) a_fixed.push_back(i);
    if (i == kYaw || ((i == kPitch || i == kRoll) && !tilt)) b_fixed.push_back(i);
  }
  problem.SetManifold(bias->a, new ceres::SubsetManifold(kNumBiases, a_fixed));
  problem.SetManifold(bias->b, new ceres::SubsetManifold(kNumBiases, b_fixed));
  ceres::Solver::Options options;
  options.max_num_iterations = 50;
  options.linear_solver_type = ceres::DENSE_QR;
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
}

double RobustSigma(const std::vector<std::vector<Sample>>& assigned, const Positions& pos, double fallback) {
  std::vector<double> d2;
  for (const auto& samples : assigned)
    for (const Sample& s : samples) d2.push_back(Difference(s, pos).squaredNorm() / s.range2);
  if (d2.size() < 8) return fallback;
  std::nth_element(d2.begin(), d2.begin() + static_cast<long>(d2.size() / 2), d2.end());
  // The median of a chi-square of 3 dof is 2.366.
  return std::max(1e-5, std::sqrt(d2[d2.size() / 2] / 2.366));
}

struct PairResult {
  std::vector<std::pair<int, int>> pairs;  // (index in ta, index in tb)
  std::vector<double> margins;
  long ambiguous = 0;
  int iterations = 0;
};

// Associates the tracks of radars ra and rb; `anchors` are pairs of tracks
// known to be one target (S:/A: ids both radars saw).
PairResult AssociatePair(const std::vector<AssociationPlot>& plots, int ra, int rb, const std::vector<Track>& ta,
                         const std::vector<Track>& tb, const std::vector<std::pair<Track, Track>>& anchors) {
  PairResult result;
  if (ta.empty() || tb.empty()) return result;
  std::vector<std::vector<std::vector<Sample>>> samples(ta.size(), std::vector<std::vector<Sample>>(tb.size()));
  for (size_t i = 0; i < ta.size(); ++i)
    for (size_t j = 0; j < tb.size(); ++j) samples[i][j] = Align(ta[i], tb[j], plots);
  std::vector<std::vector<Sample>> anchor_samples;
  for (const auto& [a, b] : anchors) anchor_samples.push_back(Align(a, b, plots));

  const auto assign = [&](const RelativeBias& bias, double sigma, std::vector<std::vector<double>>* cost) {
    const Positions pos = PositionsUnder(plots, ra, rb, bias);
    cost->assign(ta.size(), std::vector<double>(tb.size(), 0.0));
    for (size_t i = 0; i < ta.size(); ++i)
      for (size_t j = 0; j < tb.size(); ++j) (*cost)[i][j] = PairCost(samples[i][j], pos, sigma);
    return Hungarian(*cost);
  };
  const auto count_and_cost = [](const std::vector<int>& row, const std::vector<std::vector<double>>& cost) {
    int n = 0;
    double c = 0;
    for (size_t i = 0; i < row.size(); ++i)
      if (row[i] >= 0 && cost[i][static_cast<size_t>(row[i])] < 0) {
        ++n;
        c += cost[i][static_cast<size_t>(row[i])];
      }
    return std::make_pair(n, c);
  };

  RelativeBias bias;
  double sigma = 0.01;  // the angle-like scale (rad) before any fit: 1 km at 100 km
  size_t anchor_count = 0;
  for (const auto& s : anchor_samples) anchor_count += s.size();
  if (anchor_count >= 8) {
    FitRelativeBias(plots, anchor_samples, sigma, &bias);
    sigma = RobustSigma(anchor_samples, PositionsUnder(plots, ra, rb, bias), sigma);
  } else {
    // Coarse grid over B's azimuth offset.
    int best_n = -1;
    double best_c = 0;
    double best_az = 0;
    for (double az = -6.0; az <= 6.0 + 1e-9; az += 0.5) {
      RelativeBias h;
      h.b[kAzimuth] = DegToRad(az);
      std::vector<std::vector<double>> cost;
      const std::vector<int> row = assign(h, sigma, &cost);
      const auto [n, c] = count_and_cost(row, cost);
      if (n > best_n || (n == best_n && c < best_c)) {
        best_n = n;
        best_c = c;
        best_az = az;
      }
    }
    bias.b[kAzimuth] = DegToRad(best_az);
  }

  std::vector<int> row, previous;
  std::vector<std::vector<double>> cost;
  for (int iteration = 1; iteration <= 30; ++iteration) {
    result.iterations = iteration;
    row = assign(bias, sigma, &cost);
    std::vector<std::vector<Sample>> assigned = anchor_samples;
    for (size_t i = 0; i < row.size(); ++i)
      if (row[i] >= 0 && cost[i][static_cast<size_t>(row[i])] < 0) assigned.push_back(samples[i][static_cast<size_t>(row[i])]);
    const double old_sigma = sigma;
    FitRelativeBias(plots, assigned, sigma, &bias);
    sigma = RobustSigma(assigned, PositionsUnder(plots, ra, rb, bias), sigma);
    if (row == previous && std::abs(sigma - old_sigma) < 0.01 * old_sigma) break;
    previous = row;
  }
  row = assign(bias, sigma, &cost);
  for (size_t i = 0; i < row.size(); ++i) {
    if (row[i] < 0) continue;
    const size_t j = static_cast<size_t>(row[i]);
    const double c = cost[i][j];
    if (!(c < 0)) continue;
    double next = 0.0;  // no association
    for (size_t jj = 0; jj < tb.size(); ++jj)
      if (jj != j) next = std::min(next, cost[i][jj]);
    for (size_t ii = 0; ii < ta.size(); ++ii)
      if (ii != i) next = std::min(next, cost[ii][j]);
    const double margin = next - c;
    if (margin < kMinMargin) {
      ++result.ambiguous;
      continue;
    }
    result.pairs.emplace_back(static_cast<int>(i), static_cast<int>(j));
    result.margins.push_back(margin);
  }
  return result;
}

// Mode 3/A split; returns the number of extra targets.
long SplitMode3a(const std::vector<AssociationPlot>& plots, std::vector<std::string>* ids) {
  std::map<std::string, std::vector<size_t>> by_code;
  for (size_t k = 0; k < plots.size(); ++k)
    if ((*ids)[k].rfind("A:", 0) == 0) by_code[(*ids)[k]].push_back(k);
  long splits = 0;
  const double zero[kNumBiases] = {0, 0, 0, 0, 0, 0, 0};
  for (const auto& [code, members] : by_code) {
    struct Group {
      Eigen::Vector3d last;
      double last_t;
    };
    std::vector<Group> groups;
    for (const size_t k : members) {
      const Eigen::Vector3d x = PlotEcef(plots[k], zero);
      int best = -1;
      double best_d = std::numeric_limits<double>::infinity();
      for (size_t g = 0; g < groups.size(); ++g) {
        const double d = (x - groups[g].last).norm();
        const double gate = kMode3aGateM + kMaxSpeedMps * std::abs(plots[k].time_s - groups[g].last_t);
        if (d <= gate && d < best_d) {
          best = static_cast<int>(g);
          best_d = d;
        }
      }
      if (best < 0) {
        groups.push_back({x, plots[k].time_s});
        best = static_cast<int>(groups.size()) - 1;
      } else {
        groups[static_cast<size_t>(best)] = {x, plots[k].time_s};
      }
      if (best > 0) (*ids)[k] = code + "." + std::to_string(best + 1);
    }
    splits += static_cast<long>(groups.size()) - 1;
  }
  return splits;
}

}  // namespace

AssociationResult AssociatePlots(const std::vector<AssociationPlot>& plots, int radar_count,
                                 const std::vector<std::string>& radar_ids) {
  AssociationResult result;
  std::vector<std::string> ids(plots.size());
  for (size_t k = 0; k < plots.size(); ++k) ids[k] = plots[k].id;
  result.mode3a_splits = SplitMode3a(plots, &ids);

  // Tracks: per (radar, id).
  std::map<std::pair<int, std::string>, Track> tracks;
  for (size_t k = 0; k < plots.size(); ++k) {
    Track& t = tracks[{plots[k].radar, ids[k]}];
    t.id = ids[k];
    t.radar = plots[k].radar;
    t.plots.push_back(static_cast<int>(k));
  }
  for (auto& [key, t] : tracks) {
    std::stable_sort(t.plots.begin(), t.plots.end(), [&](int a, int b) {
      return plots[static_cast<size_t>(a)].time_s < plots[static_cast<size_t>(b)].time_s;
    });
    std::vector<double> dt;
    for (size_t i = 1; i < t.plots.size(); ++i)
      dt.push_back(plots[static_cast<size_t>(t.plots[i])].time_s - plots[static_cast<size_t>(t.plots[i - 1])].time_s);
    double median = 1.0;
    if (!dt.empty()) {
      std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
      median = dt[dt.size() / 2];
    }
    t.max_gap_s = std::max(3.0 * median, 1e-3);
  }
  const auto is_track_id = [&](const Track& t) {
    const std::string prefix = radar_ids[static_cast<size_t>(t.radar)] + ":T";
    return t.id.rfind(prefix, 0) == 0;
  };

  // Union-find over track ids (radar-qualified names).
  std::map<std::string, std::string> parent;
  std::map<std::string, std::set<int>> radars_of;
  const auto find = [&](std::string x) {
    while (parent[x] != x) x = parent[x];
    return x;
  };
  std::map<std::string, double> margin_of;  // root -> smallest pair margin
  for (const auto& [key, t] : tracks) {
    if (!is_track_id(t)) continue;
    parent[t.id] = t.id;
    radars_of[t.id] = {t.radar};
  }
  for (int ra = 0; ra < radar_count; ++ra) {
    for (int rb = ra + 1; rb < radar_count; ++rb) {
      std::vector<Track> ta, tb;
      std::map<std::string, const Track*> known_a;
      std::vector<std::pair<Track, Track>> anchors;
      for (const auto& [key, t] : tracks) {
        if (t.radar == ra) (is_track_id(t) ? ta.push_back(t) : void(known_a[t.id] = &t));
      }
      for (const auto& [key, t] : tracks) {
        if (t.radar != rb) continue;
        if (is_track_id(t)) {
          tb.push_back(t);
        } else if (known_a.count(t.id)) {
          anchors.emplace_back(*known_a.at(t.id), t);
        }
      }
      const PairResult pr = AssociatePair(plots, ra, rb, ta, tb, anchors);
      result.ambiguous_pairs += pr.ambiguous;
      result.iterations = std::max(result.iterations, pr.iterations);
      for (size_t k = 0; k < pr.pairs.size(); ++k) {
        const std::string x = find(ta[static_cast<size_t>(pr.pairs[k].first)].id);
        const std::string y = find(tb[static_cast<size_t>(pr.pairs[k].second)].id);
        if (x == y) continue;
        std::set<int> both = radars_of[x];
        bool conflict = false;
        for (const int r : radars_of[y]) conflict = conflict || !both.insert(r).second;
        if (conflict) {
          ++result.conflicting_merges;
          continue;
        }
        const double m = std::min({pr.margins[k], margin_of.count(x) ? margin_of[x] : pr.margins[k],
                                   margin_of.count(y) ? margin_of[y] : pr.margins[k]});
        parent[y] = x;
        radars_of[x] = both;
        margin_of[x] = m;
      }
    }
  }

  // Final ids: X<k> for components of several tracks, by first plot, ties
  // by the smallest member id as text.
  struct Component {
    double first_t = std::numeric_limits<double>::infinity();
    std::vector<std::string> members;
  };
  std::map<std::string, Component> components;
  for (const auto& [key, t] : tracks) {
    if (!is_track_id(t)) continue;
    Component& c = components[find(t.id)];
    c.members.push_back(t.id);
    c.first_t = std::min(c.first_t, plots[static_cast<size_t>(t.plots.front())].time_s);
  }
  std::vector<std::pair<std::string, Component*>> multi;
  for (auto& [root, c] : components) {
    std::sort(c.members.begin(), c.members.end());
    if (c.members.size() > 1) multi.emplace_back(root, &c);
  }
  std::sort(multi.begin(), multi.end(), [](const auto& a, const auto& b) {
    return a.second->first_t < b.second->first_t ||
           (a.second->first_t == b.second->first_t && a.second->members.front() < b.second->members.front());
  });
  std::map<std::string, std::string> final_of;  // track id -> X id
  std::map<std::string, AssociatedTarget> info;
  for (size_t k = 0; k < multi.size(); ++k) {
    const std::string x = "X" + std::to_string(k + 1);
    for (const std::string& m : multi[k].second->members) final_of[m] = x;
    AssociatedTarget t;
    t.id = x;
    t.kind = "associated";
    t.margin = margin_of.at(multi[k].first);
    t.members = multi[k].second->members;
    info[x] = t;
  }
  result.plot_ids.resize(plots.size());
  std::set<std::string> listed;
  std::map<std::string, std::pair<double, std::string>> order_of;  // id -> (first plot time, smallest member)
  for (size_t k = 0; k < plots.size(); ++k) {
    const auto it = final_of.find(ids[k]);
    result.plot_ids[k] = it == final_of.end() ? ids[k] : it->second;
    const std::string& id = result.plot_ids[k];
    if (!listed.insert(id).second) continue;
    order_of[id] = {plots[k].time_s, info.count(id) ? info.at(id).members.front() : id};
    if (info.count(id)) {
      result.targets.push_back(info.at(id));
    } else {
      AssociatedTarget t;
      t.id = id;
      t.kind = id.rfind("S:", 0) == 0 ? "mode_s" : id.rfind("A:", 0) == 0 ? "mode_3a" : "track";
      result.targets.push_back(t);
    }
  }
  // Listed in order of first plot, ties by the smallest member id as text
  // (so the X<k> come in the order of k).
  std::stable_sort(result.targets.begin(), result.targets.end(),
                   [&](const AssociatedTarget& a, const AssociatedTarget& b) {
                     return order_of.at(a.id) < order_of.at(b.id);
                   });
  return result;
}

}  // namespace radreg
