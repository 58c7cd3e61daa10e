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
//       Only pairs that pass a coarse gate are aligned and costed at all
//       (CandidatePairs: time buckets, then the bias envelope on the
//       zero-bias positions), which keeps the work near-linear in the plots
//       of a long recording; a pair left out would cost 0 under any bias
//       within the envelope. The assignment minimising the total cost is
//       the Hungarian method's (Kuhn-Munkres, O(n^3)), on each connected
//       component of the candidate graph alone.
//  (ii) the relative bias is fitted by robust least squares (Ceres, Cauchy
//       loss) over the aligned samples of the assigned pairs: B's range
//       offset, range gain, azimuth and elevation biases, A's range offset,
//       both radars' pitch and roll biases (once >= 3 targets are paired),
//       and a translation (which is what A's own rotation about A looks like
//       from B: (I - R)(A - B) is constant), with weak priors for the gauge.
//       s is then the robust angle-like scale of the differences,
//       sqrt(median(|d|^2 / (rho_a^2 + rho_b^2)) / 2.366) (2.366: the
//       median of chi-square, 3 dof), at most kMaxScale. The fit uses at
//       most kFitSamplesPerPair samples per pair and kFitSamples in all
//       (thinned evenly); the costs and the scale use every sample.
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
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <thread>
#include <unordered_map>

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

// The envelope of the unknown biases the association tolerates: a plot of
// a radar at range rho may be off its aircraft by up to kEnvelopeRad * rho
// (8.6 deg of combined azimuth, elevation and attitude bias) plus
// kEnvelopeM (range offsets). Two tracks whose time-aligned differences
// are mostly beyond the sum of both radars' envelopes and the chi-square
// gate at the widest scale (kMaxScale) could not be a candidate pair under
// any bias within it: they are not aligned at all (see CandidatePairs).
constexpr double kEnvelopeRad = 0.15;
constexpr double kEnvelopeM = 5000.0;
constexpr double kMaxScale = 0.01;       // rad: the angle-like scale before any fit, and its cap
constexpr double kTimeBinS = 30.0;       // the time buckets of the coarse gate

// The fit of the relative bias (17 parameters) needs no more than a few
// thousand samples: a pair's samples beyond kFitSamplesPerPair, or beyond
// its share of kFitSamples (at least kFitSamplesMin), are thinned, evenly
// over the pair's overlap. The robust scale and the costs use them all.
constexpr size_t kFitSamplesPerPair = 100;
constexpr size_t kFitSamples = 3000;
constexpr size_t kFitSamplesMin = 3;

template <typename T>
Vec3<T> PlotEcef(const AssociationPlot& p, const T* bias) {
  const Polar<T> m{T(p.measured.range), T(p.measured.azimuth), T(p.measured.elevation)};
  return EcefFromEnu(p.radar_ecef, p.ecef_from_enu, EnuFromMeasurementRotation(m, bias, p.attitude));
}

// Seconds since *clock, which is reset (for the --v=1 timings).
double Seconds(std::chrono::steady_clock::time_point* clock) {
  const auto now = std::chrono::steady_clock::now();
  const double s = std::chrono::duration<double>(now - *clock).count();
  *clock = now;
  return s;
}

struct Track {
  std::string id;
  int radar = 0;
  std::vector<int> plots;  // indices, in time order
  double max_gap_s = 0.0;
  // Per plot, contiguous (the alignment reads them for every partner):
  std::vector<double> times, ranges;
  std::vector<Eigen::Vector3d> x0;  // ECEF under zero bias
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

// The widest distance (m) at which b's plot may lie from a's aligned
// position and still be inside the gate under some bias within the envelope.
double EnvelopeDistance(double range_a, double range_b) {
  return kEnvelopeRad * (range_a + range_b) + kEnvelopeM +
         std::sqrt(kGate * (kMaxScale * kMaxScale * (range_a * range_a + range_b * range_b) + kFloorM * kFloorM));
}

// Time alignment of b's plots on a's. With `inside`, also counts the
// samples whose zero-bias difference is within the envelope distance.
std::vector<Sample> Align(const Track& a, const Track& b, int* inside = nullptr) {
  std::vector<Sample> out;
  if (inside) *inside = 0;
  // Tracks that do not overlap in time have nothing to align (the common
  // case in a long recording: O(1) instead of a pass over both).
  if (a.plots.size() < 2 || b.plots.empty() || b.times.back() < a.times.front() || b.times.front() > a.times.back()) {
    return out;
  }
  // Start at a's plot just before b's first (binary search: a long track
  // is not walked from its beginning for every partner).
  size_t k = static_cast<size_t>(std::lower_bound(a.times.begin(), a.times.end(), b.times.front()) - a.times.begin());
  k = k > 0 ? k - 1 : 0;
  const double a_end = a.times.back();
  for (size_t m = 0; m < b.plots.size(); ++m) {
    const double t = b.times[m];
    if (t > a_end) break;
    while (k + 1 < a.plots.size() && a.times[k + 1] < t) ++k;
    if (k + 1 >= a.plots.size()) break;
    const double t0 = a.times[k], t1 = a.times[k + 1];
    if (t < t0 || t > t1 || t1 - t0 > a.max_gap_s || t1 <= t0) continue;
    const double ra = a.ranges[k], rb = b.ranges[m], w = (t - t0) / (t1 - t0);
    out.push_back({b.plots[m], a.plots[k], a.plots[k + 1], w, ra * ra + rb * rb});
    if (inside) {
      const double d = (b.x0[m] - ((1.0 - w) * a.x0[k] + w * a.x0[k + 1])).norm();
      *inside += d <= EnvelopeDistance(std::max(ra, a.ranges[k + 1]), rb);
    }
  }
  return out;
}

struct Positions {  // every plot's ECEF under the current estimate
  std::vector<Eigen::Vector3d> x;
};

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

struct PairResult {
  std::vector<std::pair<int, int>> pairs;  // (index in ta, index in tb)
  std::vector<double> margins;
  long ambiguous = 0;
  int iterations = 0;
};

// A track pair that may be one target (the coarse gate passed), with its
// time-aligned samples.
struct Candidate {
  int i = 0, j = 0;  // index in ta, tb
  std::vector<Sample> samples;
};

// The candidate pairs of tracks of A and B, near-linear in the plots: each
// track is represented by its first plot in every kTimeBinS bucket of
// time; two tracks present in one bucket whose representatives are within
// the envelope distance (plus what an aircraft flies in a bucket) are
// aligned (Align), and kept when >= kMinSamples samples of which >=
// kMinInGate within the envelope distance of their zero-bias difference.
// A pair left out has cost 0 under every bias within the envelope: it is
// what the full cost matrix had there.
std::vector<Candidate> CandidatePairs(const std::vector<AssociationPlot>& plots,
                                      const std::vector<const Track*>& ta, const std::vector<const Track*>& tb) {
  struct Entry {  // a track's first plot in a bucket: its zero-bias position and range
    int track;
    Eigen::Vector3d x;
    double range;
  };
  (void)plots;
  const auto bin_of = [](double t) { return static_cast<long>(std::floor(t / kTimeBinS)); };
  std::map<long, std::vector<Entry>> bins_b;
  for (size_t j = 0; j < tb.size(); ++j) {
    long last = std::numeric_limits<long>::min();
    const Track& t = *tb[j];
    for (size_t m = 0; m < t.plots.size(); ++m) {
      const long bin = bin_of(t.times[m]);
      if (bin != last) bins_b[bin].push_back({static_cast<int>(j), t.x0[m], t.ranges[m]});
      last = bin;
    }
  }
  const double drift = kMaxSpeedMps * kTimeBinS;  // m an aircraft may fly between two plots of one bucket
  std::vector<Candidate> out;
  std::vector<int> seen(tb.size(), -1);  // the last track of A that tb[j] was a pair of
  std::vector<int> partners;
  for (size_t i = 0; i < ta.size(); ++i) {
    partners.clear();
    long last = std::numeric_limits<long>::min();
    const Track& t = *ta[i];
    for (size_t m = 0; m < t.plots.size(); ++m) {
      const long bin = bin_of(t.times[m]);
      if (bin == last) continue;
      last = bin;
      const auto it = bins_b.find(bin);
      if (it == bins_b.end()) continue;
      const double range_a = t.ranges[m];
      const Eigen::Vector3d& xa = t.x0[m];
      for (const Entry& e : it->second) {
        if (seen[static_cast<size_t>(e.track)] == static_cast<int>(i)) continue;
        const double reach = EnvelopeDistance(range_a + drift, e.range + drift) + drift;
        if ((xa - e.x).squaredNorm() > reach * reach) continue;
        seen[static_cast<size_t>(e.track)] = static_cast<int>(i);
        partners.push_back(e.track);
      }
    }
    std::sort(partners.begin(), partners.end());
    for (const int j : partners) {
      int inside = 0;
      std::vector<Sample> samples = Align(*ta[i], *tb[static_cast<size_t>(j)], &inside);
      if (static_cast<int>(samples.size()) < kMinSamples) continue;
      if (inside < kMinInGate * static_cast<double>(samples.size())) continue;
      out.push_back({static_cast<int>(i), j, std::move(samples)});
    }
  }
  return out;
}

// The samples of a pair for the bias fit: all, or `cap` evenly spread.
std::vector<Sample> Thinned(const std::vector<Sample>& samples, size_t cap) {
  if (samples.size() <= cap) return samples;
  std::vector<Sample> out;
  out.reserve(cap);
  for (size_t k = 0; k < cap; ++k) out.push_back(samples[k * samples.size() / cap]);
  return out;
}

void FitThinned(const std::vector<AssociationPlot>& plots, const std::vector<const std::vector<Sample>*>& assigned,
                double scale, RelativeBias* bias) {
  const size_t cap =
      std::max(kFitSamplesMin, std::min(kFitSamplesPerPair, kFitSamples / std::max<size_t>(1, assigned.size())));
  std::vector<std::vector<Sample>> thinned;
  thinned.reserve(assigned.size());
  for (const std::vector<Sample>* s : assigned) thinned.push_back(Thinned(*s, cap));
  FitRelativeBias(plots, thinned, scale, bias);
}

// Associates the tracks of radars ra and rb; `anchors` are pairs of tracks
// known to be one target (S:/A: ids both radars saw). `x0`: every plot's
// ECEF under zero bias.
PairResult AssociatePair(const std::vector<AssociationPlot>& plots, int ra, int rb,
                         const std::vector<const Track*>& ta, const std::vector<const Track*>& tb,
                         const std::vector<std::pair<const Track*, const Track*>>& anchors) {
  PairResult result;
  if (ta.empty() || tb.empty()) return result;
  std::chrono::steady_clock::time_point clock = std::chrono::steady_clock::now();
  const std::vector<Candidate> candidates = CandidatePairs(plots, ta, tb);
  if (VLOG_IS_ON(1)) {
    size_t n = 0;
    for (const Candidate& c : candidates) n += c.samples.size();
    VLOG(1) << "association: " << candidates.size() << " candidate pairs, " << n << " samples, " << Seconds(&clock)
            << " s";
  }
  std::vector<std::vector<Sample>> anchor_samples;
  for (const auto& [a, b] : anchors) anchor_samples.push_back(Align(*a, *b));

  // The plots whose positions the costs and the fit need.
  std::vector<int> needed;
  {
    std::vector<char> mark(plots.size(), 0);
    const auto add = [&](const std::vector<Sample>& samples) {
      for (const Sample& smp : samples)
        for (const int k : {smp.pb, smp.pa0, smp.pa1}) mark[static_cast<size_t>(k)] = 1;
    };
    for (const Candidate& c : candidates) add(c.samples);
    for (const auto& smp : anchor_samples) add(smp);
    for (size_t k = 0; k < plots.size(); ++k)
      if (mark[k]) needed.push_back(static_cast<int>(k));
  }
  Positions pos;
  pos.x.resize(plots.size());
  RelativeBias at;  // the bias pos.x is for (none yet)
  bool fresh = false;
  const auto update = [&](const RelativeBias& bias) {
    if (fresh && std::equal(std::begin(bias.a), std::end(bias.a), std::begin(at.a)) &&
        std::equal(std::begin(bias.b), std::end(bias.b), std::begin(at.b)) &&
        std::equal(std::begin(bias.shift), std::end(bias.shift), std::begin(at.shift))) {
      return;
    }
    at = bias;
    fresh = true;
    const Eigen::Vector3d shift(bias.shift[0], bias.shift[1], bias.shift[2]);
    for (const int k : needed) {
      const AssociationPlot& p = plots[static_cast<size_t>(k)];
      pos.x[static_cast<size_t>(k)] = p.radar == ra ? PlotEcef(p, bias.a) : Eigen::Vector3d(PlotEcef(p, bias.b) + shift);
    }
  };

  // Connected components of the candidate graph (tracks of A: i, of B:
  // ta.size() + j): the assignment is solved on each alone.
  std::vector<std::vector<int>> components;  // candidate indices
  {
    std::vector<int> parent(ta.size() + tb.size());
    std::iota(parent.begin(), parent.end(), 0);
    const auto root = [&](int x) {
      while (parent[static_cast<size_t>(x)] != x) x = parent[static_cast<size_t>(x)] = parent[static_cast<size_t>(parent[static_cast<size_t>(x)])];
      return x;
    };
    for (const Candidate& c : candidates) {
      const int x = root(c.i), y = root(static_cast<int>(ta.size()) + c.j);
      if (x != y) parent[static_cast<size_t>(y)] = x;
    }
    std::map<int, int> index;
    for (size_t k = 0; k < candidates.size(); ++k) {
      const int r = root(candidates[k].i);
      const auto it = index.emplace(r, static_cast<int>(components.size())).first;
      if (it->second == static_cast<int>(components.size())) components.emplace_back();
      components[static_cast<size_t>(it->second)].push_back(static_cast<int>(k));
    }
  }
  std::vector<std::vector<int>> of_row(ta.size()), of_col(tb.size());  // candidate indices per track
  for (size_t k = 0; k < candidates.size(); ++k) {
    of_row[static_cast<size_t>(candidates[k].i)].push_back(static_cast<int>(k));
    of_col[static_cast<size_t>(candidates[k].j)].push_back(static_cast<int>(k));
  }

  // The assignment: row[i] = j or -1; cost[k] per candidate (0 for a non-candidate pair).
  const auto assign = [&](const RelativeBias& bias, double sigma, std::vector<double>* cost) {
    update(bias);
    cost->assign(candidates.size(), 0.0);
    for (size_t k = 0; k < candidates.size(); ++k) (*cost)[k] = PairCost(candidates[k].samples, pos, sigma);
    std::vector<int> row(ta.size(), -1);
    for (const std::vector<int>& comp : components) {
      std::vector<int> rows, cols;
      for (const int k : comp) {
        rows.push_back(candidates[static_cast<size_t>(k)].i);
        cols.push_back(candidates[static_cast<size_t>(k)].j);
      }
      std::sort(rows.begin(), rows.end());
      rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
      std::sort(cols.begin(), cols.end());
      cols.erase(std::unique(cols.begin(), cols.end()), cols.end());
      std::vector<std::vector<double>> m(rows.size(), std::vector<double>(cols.size(), 0.0));
      for (const int k : comp) {
        const Candidate& c = candidates[static_cast<size_t>(k)];
        const size_t r = static_cast<size_t>(std::lower_bound(rows.begin(), rows.end(), c.i) - rows.begin());
        const size_t q = static_cast<size_t>(std::lower_bound(cols.begin(), cols.end(), c.j) - cols.begin());
        m[r][q] = (*cost)[static_cast<size_t>(k)];
      }
      const std::vector<int> local = Hungarian(m);
      for (size_t r = 0; r < rows.size(); ++r)
        if (local[r] >= 0) row[static_cast<size_t>(rows[r])] = cols[static_cast<size_t>(local[r])];
    }
    return row;
  };
  // The candidate index of an assigned pair (i, row[i]), -1 when none.
  const auto candidate_of = [&](size_t i, int j) {
    for (const int k : of_row[i])
      if (candidates[static_cast<size_t>(k)].j == j) return k;
    return -1;
  };
  const auto count_and_cost = [&](const std::vector<int>& row, const std::vector<double>& cost) {
    int n = 0;
    double c = 0;
    for (size_t i = 0; i < row.size(); ++i) {
      if (row[i] < 0) continue;
      const int k = candidate_of(i, row[i]);
      if (k >= 0 && cost[static_cast<size_t>(k)] < 0) {
        ++n;
        c += cost[static_cast<size_t>(k)];
      }
    }
    return std::make_pair(n, c);
  };
  const auto assigned_samples = [&](const std::vector<int>& row, const std::vector<double>& cost) {
    std::vector<const std::vector<Sample>*> out;
    for (const auto& smp : anchor_samples) out.push_back(&smp);
    for (size_t i = 0; i < row.size(); ++i) {
      if (row[i] < 0) continue;
      const int k = candidate_of(i, row[i]);
      if (k >= 0 && cost[static_cast<size_t>(k)] < 0) out.push_back(&candidates[static_cast<size_t>(k)].samples);
    }
    return out;
  };
  const auto robust_sigma = [&](const std::vector<const std::vector<Sample>*>& assigned, double fallback) {
    std::vector<double> d2;
    for (const std::vector<Sample>* smp : assigned)
      for (const Sample& x : *smp) d2.push_back(Difference(x, pos).squaredNorm() / x.range2);
    if (d2.size() < 8) return fallback;
    std::nth_element(d2.begin(), d2.begin() + static_cast<long>(d2.size() / 2), d2.end());
    // The median of a chi-square of 3 dof is 2.366.
    return std::min(kMaxScale, std::max(1e-5, std::sqrt(d2[d2.size() / 2] / 2.366)));
  };

  RelativeBias bias;
  double sigma = kMaxScale;  // the angle-like scale (rad) before any fit: 1 km at 100 km
  size_t anchor_count = 0;
  for (const auto& smp : anchor_samples) anchor_count += smp.size();
  std::vector<const std::vector<Sample>*> anchor_ptrs;
  for (const auto& smp : anchor_samples) anchor_ptrs.push_back(&smp);
  if (anchor_count >= 8) {
    FitThinned(plots, anchor_ptrs, sigma, &bias);
    update(bias);
    sigma = robust_sigma(anchor_ptrs, sigma);
  } else {
    // Coarse grid over B's azimuth offset.
    int best_n = -1;
    double best_c = 0;
    double best_az = 0;
    for (double az = -6.0; az <= 6.0 + 1e-9; az += 0.5) {
      RelativeBias h;
      h.b[kAzimuth] = DegToRad(az);
      std::vector<double> cost;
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
  std::vector<double> cost;
  for (int iteration = 1; iteration <= 30; ++iteration) {
    result.iterations = iteration;
    row = assign(bias, sigma, &cost);
    const std::vector<const std::vector<Sample>*> assigned = assigned_samples(row, cost);
    const double old_sigma = sigma;
    FitThinned(plots, assigned, sigma, &bias);
    update(bias);
    sigma = robust_sigma(assigned, sigma);
    if (row == previous && std::abs(sigma - old_sigma) < 0.01 * old_sigma) break;
    previous = row;
  }
  VLOG(1) << "association: " << result.iterations << " rounds of assignment and fit " << Seconds(&clock) << " s";
  row = assign(bias, sigma, &cost);
  for (size_t i = 0; i < row.size(); ++i) {
    if (row[i] < 0) continue;
    const int chosen = candidate_of(i, row[i]);
    if (chosen < 0) continue;
    const double c = cost[static_cast<size_t>(chosen)];
    if (!(c < 0)) continue;
    double next = 0.0;  // no association
    for (const int k : of_row[i])
      if (k != chosen) next = std::min(next, cost[static_cast<size_t>(k)]);
    for (const int k : of_col[static_cast<size_t>(row[i])])
      if (k != chosen) next = std::min(next, cost[static_cast<size_t>(k)]);
    const double margin = next - c;
    if (margin < kMinMargin) {
      ++result.ambiguous;
      continue;
    }
    result.pairs.emplace_back(static_cast<int>(i), row[i]);
    result.margins.push_back(margin);
  }
  return result;
}

// Mode 3/A split (see association.h). Returns the number of extra targets;
// the ids of the aircraft whose radars could not be told apart go to
// *loose (they are then associated as radar tracks).
long SplitMode3a(const std::vector<AssociationPlot>& plots, const std::vector<Eigen::Vector3d>& x0,
                 std::vector<std::string>* ids, std::set<std::string>* loose) {
  std::map<std::string, std::vector<size_t>> by_code;
  for (size_t k = 0; k < plots.size(); ++k)
    if ((*ids)[k].rfind("A:", 0) == 0) by_code[(*ids)[k]].push_back(k);
  long splits = 0;
  for (const auto& [code, members] : by_code) {
    // 1. Per radar: a plot continues the group of its radar with its track
    //    number (I048/161; or none) whose last plot is nearest, within
    //    kMode3aGateM + kMaxSpeedMps * dt and kMode3aMaxGapS; else it starts
    //    a new group. Two track numbers of one radar are two aircraft.
    struct Group {
      int radar, track;
      Eigen::Vector3d last;
      double first_t, last_t;
      std::vector<size_t> plots;  // in time order
      int aircraft = -1;
    };
    std::vector<Group> groups;
    for (const size_t k : members) {
      const AssociationPlot& p = plots[k];
      int best = -1;
      double best_d = std::numeric_limits<double>::infinity();
      for (size_t g = 0; g < groups.size(); ++g) {
        const Group& q = groups[g];
        if (q.radar != p.radar || q.track != p.track || p.time_s - q.last_t > kMode3aMaxGapS) continue;
        const double d = (x0[k] - q.last).norm();
        if (d <= kMode3aGateM + kMaxSpeedMps * std::abs(p.time_s - q.last_t) && d < best_d) {
          best = static_cast<int>(g);
          best_d = d;
        }
      }
      if (best < 0) {
        groups.push_back({p.radar, p.track, x0[k], p.time_s, p.time_s, {}, -1});
        best = static_cast<int>(groups.size()) - 1;
      }
      Group& q = groups[static_cast<size_t>(best)];
      q.last = x0[k];
      q.last_t = p.time_s;
      q.plots.push_back(k);
    }
    // 2. Across radars, in order of first plot: a group joins the aircraft
    //    that has no group of its radar at the same time and a group of
    //    another radar at the same time within the bias envelope (the
    //    track-to-track association's: most of the time-aligned plots
    //    within kEnvelopeRad * (rho_a + rho_b) + kEnvelopeM + the flight
    //    between them); with no such aircraft it is a new one; with several
    //    (aircraft closer than the biases can tell apart) it is a new one,
    //    and it and the single-radar candidates are left to the
    //    track-to-track association (*loose): never merged by a guess.
    const auto overlap = [](const Group& a, const Group& b) {
      return a.first_t <= b.last_t && b.first_t <= a.last_t;
    };
    const auto near = [&](const Group& a, const Group& b) {
      int checked = 0, inside = 0;
      size_t m = 0;
      for (const size_t k : a.plots) {
        const double t = plots[k].time_s;
        while (m + 1 < b.plots.size() && plots[b.plots[m + 1]].time_s <= t) ++m;
        size_t best = m;
        if (m + 1 < b.plots.size() &&
            std::abs(plots[b.plots[m + 1]].time_s - t) < std::abs(plots[b.plots[m]].time_s - t)) {
          best = m + 1;
        }
        const size_t kb = b.plots[best];
        const double dt = std::abs(plots[kb].time_s - t);
        if (dt > kTimeBinS) continue;
        ++checked;
        inside += (x0[k] - x0[kb]).norm() <=
                  kEnvelopeRad * (plots[k].measured.range + plots[kb].measured.range) + kEnvelopeM + kMaxSpeedMps * dt;
      }
      return checked > 0 && inside >= kMinInGate * checked;
    };
    std::vector<std::vector<int>> aircraft;  // group indices
    std::vector<char> aircraft_loose;
    std::vector<size_t> order(groups.size());
    std::iota(order.begin(), order.end(), size_t{0});
    std::stable_sort(order.begin(), order.end(),
                     [&](size_t a, size_t b) { return groups[a].first_t < groups[b].first_t; });
    for (const size_t g : order) {
      std::vector<int> compatible;
      for (size_t c = 0; c < aircraft.size(); ++c) {
        bool same_radar_at_once = false, seen_near = false;
        for (const int h : aircraft[c]) {
          const Group& q = groups[static_cast<size_t>(h)];
          if (!overlap(groups[g], q)) continue;
          if (q.radar == groups[g].radar) same_radar_at_once = true;
          else if (near(groups[g], q)) seen_near = true;
        }
        if (!same_radar_at_once && seen_near) compatible.push_back(static_cast<int>(c));
      }
      if (compatible.size() == 1 && !aircraft_loose[static_cast<size_t>(compatible[0])]) {
        aircraft[static_cast<size_t>(compatible[0])].push_back(static_cast<int>(g));
        groups[g].aircraft = compatible[0];
        continue;
      }
      groups[g].aircraft = static_cast<int>(aircraft.size());
      aircraft.push_back({static_cast<int>(g)});
      aircraft_loose.push_back(!compatible.empty());
      for (const int c : compatible) {
        std::set<int> radars;
        for (const int h : aircraft[static_cast<size_t>(c)]) radars.insert(groups[static_cast<size_t>(h)].radar);
        if (radars.size() == 1) aircraft_loose[static_cast<size_t>(c)] = 1;
      }
    }
    // Names in order of first plot (aircraft were made in that order).
    for (size_t c = 0; c < aircraft.size(); ++c) {
      const std::string name = c == 0 ? code : code + "." + std::to_string(c + 1);
      if (aircraft_loose[c]) loose->insert(name);
      if (c == 0) continue;
      for (const int h : aircraft[c])
        for (const size_t k : groups[static_cast<size_t>(h)].plots) (*ids)[k] = name;
    }
    splits += static_cast<long>(aircraft.size()) - 1;
  }
  return splits;
}

}  // namespace

AssociationResult AssociatePlots(const std::vector<AssociationPlot>& plots, int radar_count,
                                 const std::vector<std::string>& radar_ids) {
  AssociationResult result;
  std::vector<std::string> ids(plots.size());
  for (size_t k = 0; k < plots.size(); ++k) ids[k] = plots[k].id;
  std::chrono::steady_clock::time_point clock = std::chrono::steady_clock::now();
  // Every plot's ECEF under zero bias (the coarse gates).
  std::vector<Eigen::Vector3d> x0(plots.size());
  {
    const double zero[kNumBiases] = {0, 0, 0, 0, 0, 0, 0};
    for (size_t k = 0; k < plots.size(); ++k) x0[k] = PlotEcef(plots[k], zero);
  }
  VLOG(1) << "association: zero-bias positions " << Seconds(&clock) << " s";
  std::set<std::string> loose;  // Mode 3/A aircraft associated as radar tracks
  result.mode3a_splits = SplitMode3a(plots, x0, &ids, &loose);
  result.mode3a_unresolved = static_cast<long>(loose.size());
  VLOG(1) << "association: Mode 3/A split " << Seconds(&clock) << " s";

  // Tracks: per (radar, id).
  std::vector<std::string> track_ids;  // per track, in order of first plot
  std::vector<size_t> track_of_plot(plots.size());
  std::map<std::pair<int, std::string>, Track> tracks;
  {
    std::vector<std::unordered_map<std::string, size_t>> index_of(static_cast<size_t>(radar_count));
    std::vector<Track> list;
    for (size_t k = 0; k < plots.size(); ++k) {
      auto& index = index_of[static_cast<size_t>(plots[k].radar)];
      auto it = index.find(ids[k]);
      if (it == index.end()) {
        it = index.emplace(ids[k], list.size()).first;
        list.emplace_back();
        list.back().id = ids[k];
        list.back().radar = plots[k].radar;
        track_ids.push_back(ids[k]);
      }
      list[it->second].plots.push_back(static_cast<int>(k));
      track_of_plot[k] = it->second;
    }
    for (Track& t : list) {
      const std::pair<int, std::string> key(t.radar, t.id);
      tracks.emplace(key, std::move(t));
    }
  }
  for (auto& [key, t] : tracks) {
    const auto earlier = [&](int a, int b) {
      return plots[static_cast<size_t>(a)].time_s < plots[static_cast<size_t>(b)].time_s;
    };
    if (!std::is_sorted(t.plots.begin(), t.plots.end(), earlier)) std::stable_sort(t.plots.begin(), t.plots.end(), earlier);
    std::vector<double> dt;
    for (size_t i = 1; i < t.plots.size(); ++i)
      dt.push_back(plots[static_cast<size_t>(t.plots[i])].time_s - plots[static_cast<size_t>(t.plots[i - 1])].time_s);
    double median = 1.0;
    if (!dt.empty()) {
      std::nth_element(dt.begin(), dt.begin() + static_cast<long>(dt.size() / 2), dt.end());
      median = dt[dt.size() / 2];
    }
    t.max_gap_s = std::max(3.0 * median, 1e-3);
    t.times.reserve(t.plots.size());
    t.ranges.reserve(t.plots.size());
    t.x0.reserve(t.plots.size());
    for (const int k : t.plots) {
      t.times.push_back(plots[static_cast<size_t>(k)].time_s);
      t.ranges.push_back(plots[static_cast<size_t>(k)].measured.range);
      t.x0.push_back(x0[static_cast<size_t>(k)]);
    }
  }
  const auto is_track_id = [&](const Track& t) {
    const std::string prefix = radar_ids[static_cast<size_t>(t.radar)] + ":T";
    return t.id.rfind(prefix, 0) == 0 || loose.count(t.id) != 0;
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
  // Every pair of radars is associated on its own (in parallel, on up to
  // the machine's cores: they share nothing but the plots, read only); the
  // merges then follow in the order of the pairs, as if one after another.
  struct Job {
    int ra = 0, rb = 0;
    std::vector<const Track*> ta, tb;
    std::vector<std::pair<const Track*, const Track*>> anchors;
    PairResult result;
  };
  std::vector<Job> jobs;
  for (int ra = 0; ra < radar_count; ++ra) {
    for (int rb = ra + 1; rb < radar_count; ++rb) {
      Job job;
      job.ra = ra;
      job.rb = rb;
      std::map<std::string, const Track*> known_a;
      for (const auto& [key, t] : tracks) {
        if (t.radar == ra) (is_track_id(t) ? job.ta.push_back(&t) : void(known_a[t.id] = &t));
      }
      for (const auto& [key, t] : tracks) {
        if (t.radar != rb) continue;
        if (is_track_id(t)) {
          job.tb.push_back(&t);
        } else if (known_a.count(t.id)) {
          job.anchors.emplace_back(known_a.at(t.id), &t);
        }
      }
      jobs.push_back(std::move(job));
    }
  }
  VLOG(1) << "association: tracks " << Seconds(&clock) << " s";
  {
    std::atomic<size_t> next{0};
    const auto work = [&] {
      for (size_t k = next++; k < jobs.size(); k = next++) {
        Job& job = jobs[k];
        job.result = AssociatePair(plots, job.ra, job.rb, job.ta, job.tb, job.anchors);
        VLOG(1) << "association: " << radar_ids[static_cast<size_t>(job.ra)] << "-"
                << radar_ids[static_cast<size_t>(job.rb)] << ": " << job.ta.size() << " x " << job.tb.size()
                << " tracks, " << job.anchors.size() << " anchors, " << job.result.pairs.size() << " pairs, "
                << job.result.iterations << " iterations";
      }
    };
    const size_t threads =
        std::min<size_t>(jobs.size(), std::max(1u, std::thread::hardware_concurrency()));
    std::vector<std::thread> pool;
    for (size_t k = 1; k < threads; ++k) pool.emplace_back(work);
    work();
    for (std::thread& t : pool) t.join();
  }
  VLOG(1) << "association: radar pairs " << Seconds(&clock) << " s";
  for (const Job& job : jobs) {
    const PairResult& pr = job.result;
    const std::vector<const Track*>& ta = job.ta;
    const std::vector<const Track*>& tb = job.tb;
    {
      result.ambiguous_pairs += pr.ambiguous;
      result.iterations = std::max(result.iterations, pr.iterations);
      for (size_t k = 0; k < pr.pairs.size(); ++k) {
        const std::string x = find(ta[static_cast<size_t>(pr.pairs[k].first)]->id);
        const std::string y = find(tb[static_cast<size_t>(pr.pairs[k].second)]->id);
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
  std::vector<const std::string*> final_of_track(track_ids.size());
  for (size_t t = 0; t < track_ids.size(); ++t) {
    const auto it = final_of.find(track_ids[t]);
    final_of_track[t] = it == final_of.end() ? &track_ids[t] : &it->second;
  }
  std::set<std::string> listed;
  std::vector<char> track_seen(track_ids.size(), 0);
  std::map<std::string, std::pair<double, std::string>> order_of;  // id -> (first plot time, smallest member)
  for (size_t k = 0; k < plots.size(); ++k) {
    const std::string& id = *final_of_track[track_of_plot[k]];
    result.plot_ids[k] = id;
    // A target's first plot is the first plot of one of its tracks.
    if (track_seen[track_of_plot[k]]) continue;
    track_seen[track_of_plot[k]] = 1;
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
