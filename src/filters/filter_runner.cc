#include "filters/filter_runner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iterator>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>

#include <glog/logging.h>

#include "util/solve_log.h"
#include "filters/kalman.h"
#include "util/input_error.h"
#include "model/angles.h"

namespace radreg {
namespace {

// As a stream prints a double (6 significant digits).
std::string FormatNumber(double v) {
  std::ostringstream o;
  o << v;
  return o.str();
}

}  // namespace

const char* GeometryName(GeometryKind g) { return g == GeometryKind::kFused ? "fused" : "measured"; }

std::optional<GeometryKind> GeometryFromName(const std::string& name) {
  if (name == "measured") return GeometryKind::kMeasured;
  if (name == "fused") return GeometryKind::kFused;
  return std::nullopt;
}

std::vector<HistoryRow> ScanHistoryRows(const StateLayout& layout, const std::vector<std::string>& radar_ids,
                                        const std::vector<double>& mean_range_m, long scan, double time_s,
                                        const Eigen::VectorXd& x, const Eigen::MatrixXd& p) {
  std::vector<HistoryRow> rows;
  auto add = [&](const std::string& name, double value, double variance) {
    HistoryRow r;
    r.scan = scan;
    r.time_s = time_s;
    r.parameter = name;
    r.value = value;
    r.std = std::sqrt(std::max(variance, 0.0));
    rows.push_back(std::move(r));
  };
  for (int i = 0; i < layout.size(); ++i) {
    const StateElement& e = layout.elements()[i];
    add(e.name, x[i] * e.file_scale, p(i, i) * e.file_scale * e.file_scale);
  }
  const std::vector<BiasVector> blocks = layout.Blocks(x);
  for (int r = 0; r < layout.radars(); ++r) {
    const Eigen::MatrixXd& m = layout.BlockJacobian(r);
    if (layout.Find(r, kAzimuth, true) < 0) {
      const Eigen::VectorXd c = kRadToDeg * (m.row(kAzimuth) - m.row(kYaw)).transpose();
      add(radar_ids[r] + ".azimuth_minus_yaw_deg", RadToDeg(blocks[r][kAzimuth] - blocks[r][kYaw]),
          c.dot(p * c));
    }
    const double rbar = mean_range_m[r];
    const Eigen::VectorXd c = (m.row(kRange) + rbar * m.row(kRangeGain)).transpose();
    add(radar_ids[r] + ".gross_range_m", blocks[r][kRange] + blocks[r][kRangeGain] * rbar, c.dot(p * c));
  }
  return rows;
}

namespace {

// The filter of a method behind one interface: x, P and an update with one
// scan's measurement.
class RegistrationFilter {
 public:
  virtual ~RegistrationFilter() = default;
  // The update with the scan's plots near the zenith on their branch at the
  // current state (ScanMeasurement::OnZenithBranches).
  virtual void Update(const ScanMeasurement& measurement) = 0;
  virtual Eigen::VectorXd state() const = 0;
  virtual Eigen::MatrixXd covariance() const = 0;
  // Groups left out as undecidable at the zenith so far.
  int zenith_undecidable() const { return zenith_undecidable_; }

 protected:
  // The measurement to update with: the scan's own, or its plots on their
  // zenith branches at the blocks (*holder keeps it). Null when nothing is
  // left (every group undecidable): no update.
  template <class Model>
  const ScanMeasurement* OnBranches(const ScanMeasurement& measurement, const std::vector<BiasVector>& blocks,
                                    std::optional<ScanMeasurement>* holder) {
    *holder = measurement.OnZenithBranches<Model>(blocks, &zenith_undecidable_);
    if (!holder->has_value()) return &measurement;
    return (*holder)->size() > 0 ? &**holder : nullptr;
  }

 private:
  int zenith_undecidable_ = 0;
};

template <class Model>
class UnscentedRegistration : public RegistrationFilter {
 public:
  UnscentedRegistration(const StateLayout& layout, const SigmaPointParameters& parameters,
                        GeometryKind geometry)
      : layout_(layout),
        geometry_(geometry),
        filter_(layout.prior_mean(), Eigen::MatrixXd(layout.prior_std().asDiagonal()), parameters) {}

  void Update(const ScanMeasurement& scan_measurement) override {
    std::optional<ScanMeasurement> holder;
    const ScanMeasurement* on_branches =
        OnBranches<Model>(scan_measurement, layout_.Blocks(filter_.state()), &holder);
    if (on_branches == nullptr) return;
    const ScanMeasurement& measurement = *on_branches;
    MeasurementFunction h;
    if (geometry_ == GeometryKind::kMeasured) {
      h = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& w, Eigen::VectorXd* z) {
        measurement.Predict<Model>(layout_.Blocks(x), w, z);
      };
    } else {
      const std::vector<BiasVector> current = layout_.Blocks(filter_.state());
      const ScanMeasurement fused = measurement.FusedGeometry<Model>(current);
      Eigen::VectorXd h_measured, h_fused;
      measurement.Predict<Model>(current, Eigen::VectorXd(), &h_measured);
      fused.Predict<Model>(current, Eigen::VectorXd(), &h_fused);
      const Eigen::VectorXd offset = h_measured - h_fused;
      h = [this, fused, offset](const Eigen::VectorXd& x, const Eigen::VectorXd& w, Eigen::VectorXd* z) {
        fused.Predict<Model>(layout_.Blocks(x), w, z);
        *z += offset;
      };
    }
    MeasurementNoise noise;
    noise.noise_sqrt = measurement.noise_std().asDiagonal();
    filter_.Predict(Eigen::MatrixXd());  // eq. 11: zero process noise
    filter_.Update(measurement.z(), h, noise);
  }
  Eigen::VectorXd state() const override { return filter_.state(); }
  Eigen::MatrixXd covariance() const override { return filter_.covariance(); }

 private:
  const StateLayout& layout_;
  const GeometryKind geometry_;
  SquareRootUkf filter_;
};

template <class Model>
class LinearizedRegistration : public RegistrationFilter {
 public:
  LinearizedRegistration(const StateLayout& layout, GeometryKind geometry)
      : layout_(layout),
        geometry_(geometry),
        filter_(layout.prior_mean(), Eigen::MatrixXd(layout.prior_std().cwiseAbs2().asDiagonal())) {}

  void Update(const ScanMeasurement& scan_measurement) override {
    const std::vector<BiasVector> current = layout_.Blocks(filter_.state());
    std::optional<ScanMeasurement> holder;
    const ScanMeasurement* on_branches = OnBranches<Model>(scan_measurement, current, &holder);
    if (on_branches == nullptr) return;
    const ScanMeasurement& measurement = *on_branches;
    // H and C R Cᵀ at the measured plots (the paper's eq. 16) or at the
    // fused ones; the innovation is always the measured plots'.
    ScanMeasurement::Linearization lin;
    if (geometry_ == GeometryKind::kMeasured) {
      lin = measurement.template Linearize<Model>(current);
    } else {
      lin = measurement.template FusedGeometry<Model>(current).template Linearize<Model>(current);
      measurement.template Predict<Model>(current, Eigen::VectorXd(), &lin.h);
    }
    Eigen::MatrixXd h = Eigen::MatrixXd::Zero(measurement.size(), layout_.size());
    for (int r = 0; r < layout_.radars(); ++r) h += lin.block_jacobian[r] * layout_.BlockJacobian(r);
    filter_.Predict(Eigen::MatrixXd());  // eq. 17: zero process noise
    filter_.Update(measurement.z() - lin.h, h, lin.noise_covariance);
  }
  Eigen::VectorXd state() const override { return filter_.state(); }
  Eigen::MatrixXd covariance() const override { return filter_.covariance(); }

 private:
  const StateLayout& layout_;
  const GeometryKind geometry_;
  KalmanFilter filter_;
};

std::unique_ptr<RegistrationFilter> MakeFilter(const FilterOptions& options, const StateLayout& layout) {
  const FilterMethodTraits t = TraitsOf(options.method);
  const GeometryKind g = options.geometry;
  if (t.unscented) {
    if (t.model == ModelKind::kAbcm)
      return std::make_unique<UnscentedRegistration<AbcmAboutZeroModel>>(layout, options.sigma_points, g);
    return std::make_unique<UnscentedRegistration<RotationModel>>(layout, options.sigma_points, g);
  }
  if (t.model == ModelKind::kAbcm) return std::make_unique<LinearizedRegistration<AbcmAboutZeroModel>>(layout, g);
  return std::make_unique<LinearizedRegistration<RotationModel>>(layout, g);
}

}  // namespace

FilterResult RunFilter(const CalibrationData& data, const Sensors& sensors, const FilterOptions& options) {
  FilterResult res;
  res.method = options.method;
  res.layout = StateLayout::ForMethod(options.method, data, sensors);
  res.radar_ids = data.radar_ids;
  res.mean_range_m = data.mean_range_m;
  const std::vector<Scan> scans = ScansOf(data, TraitsOf(options.method).model);
  res.scans = static_cast<int>(scans.size());
  for (const Scan& s : scans) {
    res.groups_used += static_cast<int>(s.groups.size());
    res.single_radar_groups += s.single_radar_groups;
    res.abcm_excluded_plots += s.abcm_excluded_plots;
    if (!s.groups.empty()) ++res.updates;
  }
  if (res.abcm_excluded_plots > 0) {
    SolveLog(options.log_per_solve, SolveLogLevel::kWarning,
             std::to_string(res.abcm_excluded_plots) + " plots above " + FormatNumber(kDefaultAbcmMaxElevationDeg) +
                 "° elevation (or straight overhead) are not used by the ABCM");
  }
  if (res.updates == 0) {
    throw InputError(InputErrorMessage(data.plots_source, 0, "",
                                       "no target was seen by two radars at the same instant: "
                                       "registration is impossible from these plots"));
  }
  const StateLayout& layout = res.layout;
  // Fail now, not at the first update, on bad (α, β, κ): the smallest
  // augmented dimension is the state and two plots' noise, and L + κ > 0
  // binds there (std::invalid_argument).
  if (TraitsOf(options.method).unscented) options.sigma_points.Check(layout.size() + 6);
  SolveLog(options.log_per_solve, SolveLogLevel::kInfo,
           std::string(FilterMethodName(options.method)) + ": " + std::to_string(layout.size()) + " states (" +
               TraitsOf(options.method).state_equation + "), " + std::to_string(res.scans) + " scans, " +
               std::to_string(res.updates) + " with a measurement");

  const auto t0 = std::chrono::steady_clock::now();
  std::unique_ptr<RegistrationFilter> filter = MakeFilter(options, layout);
  // Every scan adds the same number of rows: reserved once, moved in (the
  // history, not the filter, was most of a pass's time).
  size_t rows_per_scan = 0;
  for (size_t k = 0; k < scans.size(); ++k) {
    if (!scans[k].groups.empty()) {
      const ScanMeasurement measurement(data, scans[k]);
      try {
        filter->Update(measurement);
      } catch (const FilterDivergence& e) {
        throw FilterDivergence(std::string(FilterMethodName(options.method)) + ": scan " + std::to_string(k) +
                               " (t = " + std::to_string(scans[k].time_s) + " s): " + e.what());
      }
    }
    std::vector<HistoryRow> rows = ScanHistoryRows(layout, res.radar_ids, res.mean_range_m,
                                                   static_cast<long>(k), scans[k].time_s, filter->state(),
                                                   filter->covariance());
    if (k == 0) {
      rows_per_scan = rows.size();
      res.history.reserve(rows_per_scan * scans.size());
    }
    res.history.insert(res.history.end(), std::make_move_iterator(rows.begin()),
                       std::make_move_iterator(rows.end()));
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.state = filter->state();
  res.covariance = filter->covariance();
  res.biases = layout.Blocks(res.state);
  res.zenith_undecidable_groups = filter->zenith_undecidable();
  if (res.zenith_undecidable_groups > 0) {
    SolveLog(options.log_per_solve, SolveLogLevel::kWarning,
             std::to_string(res.zenith_undecidable_groups) +
                 " groups left out: a plot within its elevation bias of the zenith can be the target or its "
                 "mirror image across the zenith, and the other radars' plots could not tell which "
                 "(docs/zenith.md)");
  }
  SolveLog(options.log_per_solve, SolveLogLevel::kInfo,
           std::string(FilterMethodName(options.method)) + ": " + std::to_string(res.scans) + " scans in " +
               FormatNumber(res.seconds) + " s");
  return res;
}

}  // namespace radreg
