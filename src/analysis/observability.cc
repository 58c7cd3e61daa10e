#include "analysis/observability.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "analysis/covariance.h"
#include "model/angles.h"

namespace radreg {
namespace {

std::string Fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

// Reduced row-echelon form of the rows of b (k x n), partial pivoting on the
// largest remaining entry: a basis of the same row space in which each
// vector has a unit pivot and zeros at the other vectors' pivots.
Eigen::MatrixXd RowEchelon(Eigen::MatrixXd b) {
  const int k = static_cast<int>(b.rows()), n = static_cast<int>(b.cols());
  std::vector<bool> used(n, false);
  for (int r = 0; r < k; ++r) {
    int pr = r, pc = -1;
    double best = 0.0;
    for (int i = r; i < k; ++i)
      for (int j = 0; j < n; ++j)
        if (!used[j] && std::abs(b(i, j)) > best) best = std::abs(b(i, j)), pr = i, pc = j;
    if (pc < 0 || best < 1e-12) break;
    b.row(r).swap(b.row(pr));
    used[pc] = true;
    b.row(r) /= b(r, pc);
    for (int i = 0; i < k; ++i)
      if (i != r) b.row(i) -= b(i, pc) * b.row(r);
  }
  return b;
}

// Small-angle rotation of radar r's measurement frame (ENU of the radar)
// implied by a direction: ω = (Δη, -Δψ, Δθ - Δϕ) (from eq. A16 with the
// azimuth offset acting about the platform's Up axis).
Eigen::Vector3d FrameRotationEnu(const ParameterSpace& s, const Eigen::VectorXd& x, int r) {
  auto get = [&](int b) {
    const int i = s.Find(r, b);
    return i < 0 ? 0.0 : x[i];
  };
  return Eigen::Vector3d(get(kPitch), -get(kRoll), get(kAzimuth) - get(kYaw));
}

std::string Explain(bool null, const ParameterSpace& s, const Eigen::VectorXd& y,
                    const Eigen::VectorXd& x_internal,
                    const std::vector<std::pair<std::string, double>>& combo,
                    const std::vector<RadarContext>& radars) {
  // 0. Clock offsets (SPEC §6) moving together: the direction lies (almost)
  // wholly on the radars' time_offset_s, all of one sign and alike in size.
  {
    double share = 0, total2 = 0, lo = 1e300, hi = 0;
    int count = 0, positive = 0;
    for (int i = 0; i < s.size(); ++i) {
      total2 += y[i] * y[i];
      if (s.bias[i] != kTimeOffset) continue;
      share += y[i] * y[i];
      ++count;
      positive += x_internal[i] > 0;
      lo = std::min(lo, std::abs(x_internal[i]));
      hi = std::max(hi, std::abs(x_internal[i]));
    }
    if (count >= 2 && share > 0.97 * total2 && (positive == 0 || positive == count) && lo > 0.8 * hi) {
      std::string ids;
      for (int i = 0, k = 0; i < s.size(); ++i)
        if (s.bias[i] == kTimeOffset) ids += (k++ ? ", " : "") + s.names[i];
      if (null) {
        return "a clock offset common to all radars (" + ids +
               " moving together): it only shifts every target trajectory in time, which the "
               "plots cannot tell from the targets being elsewhere along their tracks; without "
               "a reference target only the differences of the offsets are determined.";
      }
      return "a clock offset common to all radars (" + ids +
             " moving together) is determined only weakly: it shifts every target trajectory in "
             "time, and only the trajectory model's assumption that accelerations change at the "
             "grid times kT tells such a shift apart, not the data; without a reference target "
             "treat only the differences of the offsets as determined.";
    }
  }
  // 1. One parameter alone.
  if (!combo.empty() && std::abs(combo[0].second) > 0.999) {
    return combo[0].first + (null ? " has no effect on the measurements: the data do not "
                                    "determine it."
                                  : " has almost no effect on the measurements.");
  }
  // Shares of the (scaled, unit-free) direction by kind of parameter.
  double angles = 0, range_scale = 0, total = 0;
  for (int i = 0; i < s.size(); ++i) {
    const double v2 = y[i] * y[i];
    total += v2;
    if (s.bias[i] == kAzimuth || (s.bias[i] >= kYaw && s.bias[i] <= kRoll)) angles += v2;
    if (s.bias[i] == kRange || s.bias[i] == kRangeGain || s.bias[i] == kElevation) range_scale += v2;
  }
  // 2. Azimuth against yaw: for each radar involved Δθ and Δϕ move
  // together, and the pairs carry (almost) the whole direction.
  {
    double share = 0;
    std::vector<std::string> radars_involved;
    bool together = true;
    for (size_t r = 0; r < s.radar_ids.size(); ++r) {
      const int ia = s.Find(r, kAzimuth), iy = s.Find(r, kYaw);
      if (ia < 0 || iy < 0) continue;
      const double pair = y[ia] * y[ia] + y[iy] * y[iy];
      if (pair < 0.01 * total) continue;
      share += pair;
      radars_involved.push_back(s.radar_ids[r]);
      const double a = x_internal[ia], w = x_internal[iy];
      if (std::abs(a - w) > 0.05 * std::max(std::abs(a), std::abs(w))) together = false;
    }
    if (together && share > 0.97 * total && !radars_involved.empty()) {
      std::string ids, diffs;
      for (size_t k = 0; k < radars_involved.size(); ++k) {
        ids += (k ? " and " : "") + radars_involved[k];
        diffs += (k ? ", " : "") + radars_involved[k] + ".azimuth_minus_yaw_deg";
      }
      if (null) {
        return "azimuth offset and yaw of " + ids +
               " move together: a yaw of the platform turns every azimuth the radar measures "
               "exactly like an azimuth offset (eq. 4: Δθ_c = -Δϕ + ...), so only " + diffs +
               " is determined.";
      }
      return "azimuth offset and yaw of " + ids +
             " move together and are told apart only weakly: a yaw turns azimuths like an "
             "azimuth offset except for the platform's tilt (sway, pitch, roll), which makes "
             "the yaw axis differ from the radar's; " + diffs + (radars_involved.size() > 1 ? " are" : " is") + std::string(" well determined.");
    }
  }
  // 3. A rigid rotation common to all radars.
  if (angles / total > 0.9 && s.radar_ids.size() >= 2) {
    std::vector<Eigen::Vector3d> w;
    for (size_t r = 0; r < s.radar_ids.size(); ++r)
      w.push_back(radars[r].ecef_from_enu * FrameRotationEnu(s, x_internal, r));
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    for (const auto& v : w) mean += v / w.size();
    double spread = 0;
    for (const auto& v : w) spread = std::max(spread, (v - mean).norm());
    if (mean.norm() > 0 && spread < 0.2 * mean.norm()) {
      const Eigen::Vector3d axis = mean.normalized();
      std::string out =
          "a common rotation of every radar's frame by the same small angle about one axis "
          "(pitch and roll of all radars moving together, the target positions turning with "
          "them): relative registration only sees how the radars disagree, not a turn of the "
          "whole picture";
      // The axis against every baseline: a rotation about the line through
      // two radars leaves their lines of sight meeting where they did; it is
      // that symmetry only when every baseline lies along the axis (the
      // radars on one line), and a radar off the line breaks it.
      std::string angles_text;
      int baselines = 0, along = 0;
      const size_t n_radars = std::min(radars.size(), s.radar_ids.size());
      for (size_t a = 0; a < n_radars; ++a) {
        for (size_t b = a + 1; b < n_radars; ++b) {
          const Eigen::Vector3d baseline = radars[b].mean_ecef - radars[a].mean_ecef;
          if (!(baseline.norm() > 0)) continue;
          const double c = std::min(1.0, std::abs(axis.dot(baseline.normalized())));
          const double deg = std::acos(c) * kRadToDeg;
          angles_text += std::string(baselines++ ? ", " : "") + Fmt("%.1f", deg) + "° from the baseline " +
                         s.radar_ids[a] + "-" + s.radar_ids[b];
          along += deg < 10.0;
        }
      }
      if (baselines > 0) {
        out += "; the axis is " + angles_text;
        if (along == baselines)
          out += " (a rotation about the line through the radars leaves every line of sight "
                 "meeting where it did; only the radars' motion and the Earth's curvature "
                 "break the symmetry)";
        else if (along > 0)
          out += " (a rotation about the line through two radars leaves their lines of sight "
                 "meeting where they did; the radars off that line break the symmetry)";
      }
      return out + ".";
    }
  }
  // 4. Tilt against elevation offset: pitch and roll change the elevation
  // by -(x Δψ + y Δη)/ρ (eq. 5), a sinusoid in azimuth that a narrow
  // azimuth span cannot tell from a constant elevation offset.
  double tilt = 0;
  for (int i = 0; i < s.size(); ++i)
    if (s.bias[i] == kElevation || s.bias[i] == kPitch || s.bias[i] == kRoll) tilt += y[i] * y[i];
  if (tilt / total > 0.8) {
    std::ostringstream o;
    o << "elevation offset against platform tilt: pitch and roll change each elevation by "
         "-(x Δψ + y Δη)/sqrt(x² + y²) (eq. 5), a sinusoid in azimuth, which over the azimuths "
         "seen looks much like a constant elevation offset";
    for (size_t r = 0; r < radars.size() && r < s.radar_ids.size(); ++r)
      o << (r == 0 ? " (azimuth spans: " : ", ") << s.radar_ids[r] << " "
        << Fmt("%.0f", radars[r].azimuth_span_deg) << "°";
    return o.str() + ").";
  }
  // 5. Range scale: range offset, gain and elevation.
  if (range_scale / total > 0.9) {
    std::ostringstream o;
    o << "a range-scale trade: range offset, range gain and elevation offset change together";
    for (size_t r = 0; r < radars.size() && r < s.radar_ids.size(); ++r) {
      o << (r == 0 ? " (ranges seen: " : ", ") << s.radar_ids[r] << " "
        << Fmt("%.0f", radars[r].min_range_m / 1000) << "-" << Fmt("%.0f", radars[r].max_range_m / 1000)
        << " km";
    }
    o << "); over a narrow span of ranges Δr and kr·r̄ look alike, and a range error moves the "
         "target along the line of sight, which the elevation offset can partly mimic.";
    return o.str();
  }
  std::ostringstream o;
  o << "a combination the data barely constrain, mostly";
  for (size_t k = 0; k < combo.size() && k < 4; ++k)
    o << (k ? ", " : " ") << Fmt("%+.2f", combo[k].second) << " " << combo[k].first;
  return o.str() + ".";
}

NamedDirection Name(bool null, const ParameterSpace& s, const Eigen::VectorXd& scale, Eigen::VectorXd y,
                    double sigma, double sigma_max, const std::vector<RadarContext>& radars) {
  int imax = 0;
  y.cwiseAbs().maxCoeff(&imax);
  y *= (y[imax] < 0 ? -1.0 : 1.0) / y.norm();
  const Eigen::VectorXd x = scale.asDiagonal() * y;  // internal units
  Eigen::VectorXd f(s.size());
  for (int i = 0; i < s.size(); ++i) f[i] = x[i] * s.FileScale(i);
  f /= f.norm();
  NamedDirection d;
  d.singular_value = sigma;
  d.relative = sigma_max > 0 ? sigma / sigma_max : 0.0;
  for (int i = 0; i < s.size(); ++i) {
    if (std::abs(y[i]) >= 1e-3) d.combination.emplace_back(s.names[i], y[i]);
    if (std::abs(f[i]) >= 1e-6) d.combination_file_units.emplace_back(s.names[i], f[i]);
  }
  auto by_size = [](const auto& a, const auto& b) { return std::abs(a.second) > std::abs(b.second); };
  std::sort(d.combination.begin(), d.combination.end(), by_size);
  std::sort(d.combination_file_units.begin(), d.combination_file_units.end(), by_size);
  d.explanation = Explain(null, s, y, x, d.combination, radars);
  return d;
}

}  // namespace

Observability AnalyzeObservability(const Eigen::MatrixXd& h, const ParameterSpace& s,
                                   const std::vector<RadarContext>& radars) {
  Observability o;
  o.parameters = s.size();
  o.parameter_names = s.names;
  o.scaling =
      "Jacobi: each parameter scaled by 1/sqrt of its diagonal of the data information "
      "matrix (target positions eliminated), so the scaled matrix has a unit diagonal and "
      "does not depend on units; singular values are sqrt of its eigenvalues. Null: "
      "sigma/sigma_max <= 1e-6; weak: sigma/sigma_max < 1e-2.";
  if (s.size() == 0) return o;
  const ScaledEigen e = ScaledEigenDecomposition(h);
  const double smax = std::sqrt(std::max(0.0, e.eigenvalues[0]));
  const double null_sigma = std::sqrt(kNullTolerance) * smax;
  std::vector<int> null, weak;
  for (int k = 0; k < s.size(); ++k) {
    const double sigma = std::sqrt(std::max(0.0, e.eigenvalues[k]));
    o.singular_values.push_back(sigma);
    if (sigma <= null_sigma || smax == 0.0) {
      null.push_back(k);
    } else {
      ++o.rank;
      if (sigma < kWeakTolerance * smax) weak.push_back(k);
    }
  }
  if (!null.empty()) {
    Eigen::MatrixXd basis(null.size(), s.size());
    for (size_t k = 0; k < null.size(); ++k) basis.row(k) = e.eigenvectors.col(null[k]).transpose();
    // Echelon form in file-unit coordinates, so pivots are physical.
    Eigen::MatrixXd file_basis = basis;
    for (int i = 0; i < s.size(); ++i) file_basis.col(i) *= e.scale[i] * s.FileScale(i);
    file_basis = RowEchelon(file_basis);
    for (size_t k = 0; k < null.size(); ++k) {
      Eigen::VectorXd y(s.size());
      for (int i = 0; i < s.size(); ++i) y[i] = file_basis(k, i) / (e.scale[i] * s.FileScale(i));
      const double sigma = std::sqrt(std::max(0.0, y.dot(e.scale.asDiagonal() *
                                                          h * e.scale.asDiagonal() * y) / y.squaredNorm()));
      o.null_space.push_back(Name(true, s, e.scale, y, sigma, smax, radars));
    }
  }
  for (int k : weak) {
    o.weak.push_back(Name(false, s, e.scale, e.eigenvectors.col(k), o.singular_values[k], smax, radars));
  }
  return o;
}

}  // namespace radreg
