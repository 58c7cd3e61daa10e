// The five recursive registration models of the paper's Table 1 (Chen et
// al. 2012, doi 10.1017/S0373463312000239, Section 2.4-2.5), as a state
// layout and a measurement over the shared measurement model
// (model/measurement.h through residuals/plot_models.h). Nothing here
// writes a measurement formula: h is PlotEcefRelative<Model> and its
// linearisation is Ceres automatic differentiation of it.
//
//   method       filter  model (SPEC §3)   state
//   abcm-srukf   SRUKF   ABCM (eq. 6)      eq. 1: 7 biases per radar
//   aam-srukf    SRUKF   rotation (12-15)  eq. 1
//   aam-kf       KF      rotation          eq. 2: Δθ − Δϕ as one variable
//   abcm-kf      KF      ABCM              eq. 1
//   obem-kf      KF      rotation          eq. 2 without pitch and roll
//                                          (Wang et al. 2012's OBEM)
//
// State order (the paper's): first the offset biases of every radar, then
// the attitude biases of every radar, radars in CalibrationData order:
//   eq. 1: [Δr, kr, Δθ, Δε]_1 … [Δr, kr, Δθ, Δε]_N, [Δϕ, Δη, Δψ]_1 … [Δϕ, Δη, Δψ]_N
//   eq. 2: [Δr, kr, Δθ−Δϕ, Δε]_1 … [Δr, kr, Δθ−Δϕ, Δε]_N, [Δη, Δψ]_1 … [Δη, Δψ]_N
//   OBEM:  [Δr, kr, Δθ−Δϕ, Δε]_1 … [Δr, kr, Δθ−Δϕ, Δε]_N
// (14, 12 and 8 states for two radars). Internal units: m, 1, rad.
// A bias the sensors file fixes is not a state; it and the biases a
// method omits (OBEM's pitch and roll) are held at their prior mean (0 in
// the paper's OBEM). Δθ − Δϕ is one state when either of the two is free;
// its prior is N(μθ − μϕ, σθ² + σϕ²) over the free ones, and the bias block
// the model sees has Δϕ at its prior mean μϕ and Δθ = (Δθ − Δϕ) + μϕ (the
// combination placed on the azimuth, in the platform frame; placing it on
// the yaw instead differs by O((Δθ − Δϕ)·(Δη, Δψ)), second order, which
// the linearised eq. 16 ignores). Every map from the state to the bias
// blocks is affine: block_r = held_r + M_r x.
//
// Measurement per scan (eq. 10). For every target seen by at least two
// radars at that instant (a PlotGroup), with its plots ordered by radar and
// the first as the reference 0, and for every other radar k:
//   Z_k = X_ks − X_0s                                       (ECEF, m)
//   h_k(β, w) = T_0 x_0(β_0, w_0) − T_k x_k(β_k, w_k)       (ECEF, m)
// with x(β, w) the model's inverse (measured -> radar ENU) at the measured
// (r, θ, ε) minus the noise sample w = (δr, δθ, δε) of that plot (eq. 6 and
// eq. 12 carry −δ exactly there; the ABCM's equivalent errors stay at the
// measured point of eq. 6a). For two radars this is the paper's equation;
// with more, the N − 1 differences against the reference share its noise,
// which the augmented sigma points and the stacked C R Cᵀ both carry. All
// the targets of one scan are stacked into one update.
//
// Noise. The SRUKF methods augment their sigma points with the noise w of
// every plot of the scan (3 per plot: σr, σθ, σε; L = n + 6 for one target
// and two radars) and h receives it, as eq. 10 writes h(β', w). The KF
// methods linearise in w too: R = C R_w Cᵀ (Linearize).
//
// Scans: the distinct instants of the plot log (groups whose times lie
// within kSimultaneousWindowS of the scan's first), in time order, numbered
// from 0; an instant with no target seen by two radars is a scan without an
// update. For two synchronised radars scan k is the simulator's scan k
// (t = k · scan_interval_s).
#ifndef RADREG_FILTERS_REGISTRATION_MODELS_H_
#define RADREG_FILTERS_REGISTRATION_MODELS_H_

#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include <ceres/jet.h>
#include <Eigen/Core>
#include <Eigen/LU>

#include "model/model_kind.h"
#include "data/plot_geometry.h"
#include "residuals/zenith_branch.h"
#include "data/sensors.h"
#include "model/bias.h"
#include "residuals/pairwise_residual.h"
#include "residuals/plot_models.h"

namespace radreg {

enum class FilterMethod { kAbcmSrukf, kAamSrukf, kAamKf, kAbcmKf, kObemKf };

inline constexpr FilterMethod kFilterMethods[] = {FilterMethod::kAbcmSrukf, FilterMethod::kAamSrukf,
                                                  FilterMethod::kAamKf, FilterMethod::kAbcmKf,
                                                  FilterMethod::kObemKf};

// "abcm-srukf", "aam-srukf", "aam-kf", "abcm-kf", "obem-kf" (SPEC §5.7).
const char* FilterMethodName(FilterMethod method);
std::optional<FilterMethod> FilterMethodFromName(const std::string& name);
// "abcm-srukf|aam-srukf|aam-kf|abcm-kf|obem-kf", for messages.
std::string FilterMethodNames();

struct FilterMethodTraits {
  bool unscented = false;          // SRUKF; otherwise the linearised KF
  ModelKind model = ModelKind::kAbcm;
  bool azimuth_minus_yaw = false;  // Δθ − Δϕ as one state (eq. 2)
  bool attitude = true;            // pitch and roll in the state
  const char* state_equation = "";  // "eq. 1", "eq. 2", "eq. 2 without pitch and roll"
};
FilterMethodTraits TraitsOf(FilterMethod method);

// One state variable.
struct StateElement {
  int radar = -1;                  // index into CalibrationData::radar_ids
  int bias = -1;                   // model/bias.h; kAzimuth for Δθ − Δϕ
  bool azimuth_minus_yaw = false;  // the variable is Δθ − Δϕ
  std::string name;                // full name in files: "R1.range_m", "R1.azimuth_minus_yaw_deg"
  double file_scale = 1.0;         // internal -> file units (kRadToDeg for angles)
};

class StateLayout {
 public:
  // The state of `method` for the radars of `data`. InputError (naming the
  // sensors file and key) for an estimated bias without a prior std (a
  // recursive estimator starts from P(0)) and for an estimated or non-zero
  // clock offset (SPEC §6; the filters do not model clock offsets).
  static StateLayout ForMethod(FilterMethod method, const CalibrationData& data, const Sensors& sensors);

  int size() const { return static_cast<int>(elements_.size()); }
  int radars() const { return static_cast<int>(held_.size()); }
  const std::vector<StateElement>& elements() const { return elements_; }
  // Index of a state variable, or -1.
  int Find(int radar, int bias, bool azimuth_minus_yaw = false) const;

  const Eigen::VectorXd& prior_mean() const { return prior_mean_; }  // internal units
  const Eigen::VectorXd& prior_std() const { return prior_std_; }

  // The bias block of every radar (model/bias.h) at state x.
  std::vector<BiasVector> Blocks(const Eigen::VectorXd& x) const;
  // M_r = ∂ block_r / ∂x (7 × n, constant).
  const Eigen::MatrixXd& BlockJacobian(int radar) const { return block_jacobian_[radar]; }

 private:
  std::vector<StateElement> elements_;
  std::vector<BiasVector> held_;
  std::vector<Eigen::MatrixXd> block_jacobian_;
  Eigen::VectorXd prior_mean_, prior_std_;
};

struct Scan {
  double time_s = 0.0;  // the earliest stamp of its groups (s)
  // The targets seen by >= 2 radars: per target the indices of its plots
  // into CalibrationData::plots, ordered by radar (the first is the
  // reference of eq. 10's differences).
  std::vector<std::vector<int>> groups;
  int single_radar_groups = 0;  // targets seen by one radar only: no information
  int abcm_excluded_plots = 0;  // plots the ABCM cannot use (below)
};

// Every scan of the log, in time order (see the file comment). For the
// ABCM the plots the batch calibrator excludes are left out in the same
// way: those above kDefaultAbcmMaxElevationDeg in the ABCM's frame, where
// its first-order equivalent errors (which grow as tan ε) fail, and those
// where it is singular (AbcmIsSingular); a target left with one plot then
// counts as seen by one radar.
std::vector<Scan> ScansOf(const CalibrationData& data, ModelKind model = ModelKind::kRotation);

// The stacked registration measurement of one scan (eq. 10). It holds
// copies of its plots' geometry, so that the geometry at which the model's
// sensitivities are evaluated can be replaced (FusedGeometry).
class ScanMeasurement {
 public:
  ScanMeasurement(const CalibrationData& data, const Scan& scan);

  int size() const { return static_cast<int>(z_.size()); }            // m = 3 Σ (N_g − 1)
  int noise_size() const { return static_cast<int>(noise_std_.size()); }  // q = 3 Σ N_g
  // Z: X_ks − X_0s for every group and radar k ≥ 1 (ECEF, m).
  const Eigen::VectorXd& z() const { return z_; }
  // Std of each noise component, σr (m), σθ, σε (rad) of each plot, in the
  // order of the groups and of their plots.
  const Eigen::VectorXd& noise_std() const { return noise_std_; }
  // The plots, per group, reference first.
  const std::vector<std::vector<PlotGeometry>>& groups() const { return groups_; }

  // h(β, w) (ECEF, m) at the bias blocks; w (q) or empty for zero noise.
  template <class Model>
  void Predict(const std::vector<BiasVector>& blocks, const Eigen::VectorXd& w, Eigen::VectorXd* h) const;

  // For the KFs: h at the bias blocks with zero noise, ∂h/∂block_r (m × 7
  // per radar) by automatic differentiation, and R = C R_w Cᵀ, the
  // covariance of h's noise: block (k, l) of a group is C_0 + δ_kl C_k with
  // C_j = PlotEcefCovariance (noise propagated through the rotation model
  // at the blocks, as the batch's pairwise residual does; the ABCM's noise
  // Jacobian agrees with it to first order in the biases).
  struct Linearization {
    Eigen::VectorXd h;
    std::vector<Eigen::MatrixXd> block_jacobian;
    Eigen::MatrixXd noise_covariance;
  };
  template <class Model>
  Linearization Linearize(const std::vector<BiasVector>& blocks) const;

  // The same measurement with every plot replaced by the plot its radar
  // would have measured, at these biases and without noise, of the fused
  // target: X̂ = (Σ C_j⁻¹)⁻¹ Σ C_j⁻¹ X_j, the weighted mean of the ECEF
  // positions the group's plots imply under Model at the blocks (C_j as in
  // Linearize), measured by MeasureFromEnu (SPEC §3, exact). Z is kept.
  // See GeometryKind in filters/filter_runner.h for why.
  template <class Model>
  ScanMeasurement FusedGeometry(const std::vector<BiasVector>& blocks) const;

  // The plots near the zenith on their branch at the blocks
  // (residuals/zenith_branch.h): a plot whose report can be the target or its
  // mirror image across the zenith is read as the raw measurement whose
  // inversion is nearer the target the group's other plots imply (the
  // predicted target), an undecidable group is left out and counted in
  // *undecidable. std::nullopt when no plot needs a branch (the measurement
  // as it is). The result may hold no group.
  template <class Model>
  std::optional<ScanMeasurement> OnZenithBranches(const std::vector<BiasVector>& blocks, int* undecidable) const;

 private:
  ScanMeasurement() = default;
  // z and the noise std from groups_.
  void SetDifferencesAndNoise();
  // T_p2ENU (EnuFromPlatformBiased) of the plot_index-th plot at `bias`,
  // from a one-entry cache per plot that keeps the first attitude biases
  // asked for (in an SRUKF update: the mean's, shared by the central sigma
  // point and all those of the noise) and computes any other.
  Eigen::Matrix3d RotationOf(int plot_index, const double* bias, const ReportedAttitude& att) const {
    if (rotation_cache_.empty()) rotation_cache_.resize(noise_std_.size() / 3);
    CachedRotation& c = rotation_cache_[plot_index];
    if (c.valid && c.at[0] == bias[kYaw] && c.at[1] == bias[kPitch] && c.at[2] == bias[kRoll]) return c.t;
    const Eigen::Matrix3d t = EnuFromPlatformBiased(bias, att);
    if (!c.valid) c = {true, {bias[kYaw], bias[kPitch], bias[kRoll]}, t};
    return t;
  }
  struct CachedRotation {
    bool valid = false;
    double at[3] = {0, 0, 0};
    Eigen::Matrix3d t;
  };
  // Not thread-safe: a ScanMeasurement is used by one filter at a time.
  mutable std::vector<CachedRotation> rotation_cache_;
  std::vector<std::vector<PlotGeometry>> groups_;
  Eigen::VectorXd z_;
  Eigen::VectorXd noise_std_;
};

// ---- implementation ---------------------------------------------------------

template <class Model>
void ScanMeasurement::Predict(const std::vector<BiasVector>& blocks, const Eigen::VectorXd& w,
                              Eigen::VectorXd* h) const {
  h->resize(size());
  int row = 0, noise = 0, plot_index = 0;
  for (const std::vector<PlotGeometry>& group : groups_) {
    Eigen::Vector3d reference = Eigen::Vector3d::Zero();
    for (size_t j = 0; j < group.size(); ++j, noise += 3) {
      const PlotGeometry& g = group[j];
      const double* bias = blocks[g.radar].data();
      Eigen::Vector3d p;
      if constexpr (std::is_same_v<Model, RotationModel>) {
        // EnuFromMeasurementRotation, T_p2ENU taken from the cache when the
        // attitude biases are the mean's (the sigma points of the noise):
        // the same operations on the same numbers, so the same bits.
        Polar<double> m = g.measured;
        if (w.size() != 0) {
          m.range -= w[noise];
          m.azimuth -= w[noise + 1];
          m.elevation -= w[noise + 2];
        }
        const Eigen::Vector3d x_enu = RotationOf(plot_index, bias, g.attitude) * PlatformFromMeasurement(m, bias);
        p = (g.radar_ecef - g.radar_ecef) + g.ecef_from_enu * x_enu;  // as PlotEcefRelative
      } else if (w.size() == 0) {
        p = PlotEcefRelative<Model>(g, bias, g.radar_ecef);  // T x(β): X_s − X_s is exactly 0
      } else {
        // The plot as measured minus the noise sample; its ABCM frame (the
        // measured point of eq. 6a) is kept.
        PlotGeometry noisy = g;
        noisy.measured.range -= w[noise];
        noisy.measured.azimuth -= w[noise + 1];
        noisy.measured.elevation -= w[noise + 2];
        p = PlotEcefRelative<Model>(noisy, bias, g.radar_ecef);
      }
      ++plot_index;
      if (j == 0) {
        reference = p;
      } else {
        h->segment<3>(row) = reference - p;
        row += 3;
      }
    }
  }
}

template <class Model>
typename ScanMeasurement::Linearization ScanMeasurement::Linearize(
    const std::vector<BiasVector>& blocks) const {
  using J = ceres::Jet<double, kNumBiases>;
  Linearization lin;
  const int m = size();
  lin.h.resize(m);
  lin.block_jacobian.assign(blocks.size(), Eigen::MatrixXd::Zero(m, kNumBiases));
  lin.noise_covariance = Eigen::MatrixXd::Zero(m, m);
  int row = 0;
  for (const std::vector<PlotGeometry>& group : groups_) {
    const int first_row = row;
    const int differences = static_cast<int>(group.size()) - 1;
    Eigen::Vector3d reference_value = Eigen::Vector3d::Zero();
    Eigen::Matrix<double, 3, kNumBiases> reference_jacobian;
    Eigen::Matrix3d reference_covariance;
    for (size_t j = 0; j < group.size(); ++j) {
      const PlotGeometry& g = group[j];
      J bias[kNumBiases];
      for (int b = 0; b < kNumBiases; ++b) bias[b] = J(blocks[g.radar][b], b);
      const Vec3<J> p = PlotEcefRelative<Model>(g, bias, g.radar_ecef);
      Eigen::Vector3d value;
      Eigen::Matrix<double, 3, kNumBiases> jac;
      for (int r = 0; r < 3; ++r) {
        value[r] = p[r].a;
        jac.row(r) = p[r].v.transpose();
      }
      const Eigen::Matrix3d cov = PlotEcefCovariance(g, blocks[g.radar].data());
      if (j == 0) {
        reference_value = value;
        reference_jacobian = jac;
        reference_covariance = cov;
        continue;
      }
      lin.h.segment<3>(row) = reference_value - value;
      lin.block_jacobian[group[0].radar].middleRows<3>(row) += reference_jacobian;
      lin.block_jacobian[g.radar].middleRows<3>(row) -= jac;
      lin.noise_covariance.block<3, 3>(row, row) += cov;
      row += 3;
    }
    for (int k = 0; k < differences; ++k)
      for (int l = 0; l < differences; ++l)
        lin.noise_covariance.block<3, 3>(first_row + 3 * k, first_row + 3 * l) += reference_covariance;
  }
  return lin;
}

template <class Model>
std::optional<ScanMeasurement> ScanMeasurement::OnZenithBranches(const std::vector<BiasVector>& blocks,
                                                                 int* undecidable) const {
  bool any = false;
  for (const std::vector<PlotGeometry>& group : groups_)
    for (const PlotGeometry& g : group) any = any || NeedsZenithBranch(g, blocks[g.radar].data());
  if (!any) return std::nullopt;
  ScanMeasurement out;
  for (const std::vector<PlotGeometry>& group : groups_) {
    std::vector<const PlotGeometry*> members;
    std::vector<const double*> bias;
    for (const PlotGeometry& g : group) {
      members.push_back(&g);
      bias.push_back(blocks[g.radar].data());
    }
    if (!AnyNeedsZenithBranch(members, bias)) {
      out.groups_.push_back(group);
      continue;
    }
    const Eigen::Vector3d origin = group[0].radar_ecef;
    std::vector<PlotGeometry> storage;
    std::vector<const PlotGeometry*> resolved;
    const bool decided = ResolveZenithBranches(
        members, bias,
        [&](const PlotGeometry& g, int k, Eigen::Matrix3d* cov) {
          *cov = PlotEcefCovariance(g, bias[k]);
          return Eigen::Vector3d(PlotEcefRelative<Model>(g, bias[k], origin));
        },
        &storage, &resolved);
    if (!decided) {
      ++*undecidable;
      continue;
    }
    std::vector<PlotGeometry> chosen;
    for (const PlotGeometry* g : resolved) chosen.push_back(*g);
    out.groups_.push_back(std::move(chosen));
  }
  out.SetDifferencesAndNoise();
  return out;
}

template <class Model>
ScanMeasurement ScanMeasurement::FusedGeometry(const std::vector<BiasVector>& blocks) const {
  ScanMeasurement fused = *this;
  fused.rotation_cache_.clear();
  for (std::vector<PlotGeometry>& group : fused.groups_) {
    const Eigen::Vector3d origin = group[0].radar_ecef;
    Eigen::Matrix3d information = Eigen::Matrix3d::Zero();
    Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
    for (const PlotGeometry& g : group) {
      const double* bias = blocks[g.radar].data();
      const Eigen::Matrix3d w = PlotEcefCovariance(g, bias).inverse();
      information += w;
      weighted += w * PlotEcefRelative<Model>(g, bias, origin);
    }
    const Eigen::Vector3d target_ecef = origin + information.ldlt().solve(weighted);
    for (PlotGeometry& g : group) {
      const Vec3<double> x_enu = EnuFromEcef(g.radar_ecef, g.ecef_from_enu, Vec3<double>(target_ecef));
      g.measured = MeasureFromEnu(x_enu, blocks[g.radar].data(), g.attitude);
      g.abcm = MakeAbcmFrame(g.measured, g.attitude);
    }
  }
  return fused;
}

}  // namespace radreg

#endif  // RADREG_FILTERS_REGISTRATION_MODELS_H_
