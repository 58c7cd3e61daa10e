// The two measurement models of the batch calibrator as policies over one
// plot's precomputed geometry (data/plot_geometry.h). Each forwards to the
// shared templates of model/measurement.h; no formula is written here.
//
//   Model::EnuFromPlot(g, bias)       measured plot -> target in radar ENU (m)
//   Model::Predict(g, x_enu, bias)    target in radar ENU -> predicted (r, θ, ε)
//                                     (g: PlotGeometry, or any type with its
//                                     members attitude and abcm)
//
// RotationModel is exact (SPEC §3 rotation model, the paper's AAM);
// AbcmModel is the paper's ABCM (eqs. 3-6) with its conversion of the
// attitude biases linearised about the current estimate (exact at the fixed
// point); AbcmAboutZeroModel the paper's own, first order in the attitude
// biases, with the inverse's equivalent errors at the measured point.
#ifndef RADREG_RESIDUALS_PLOT_MODELS_H_
#define RADREG_RESIDUALS_PLOT_MODELS_H_

#include "data/plot_geometry.h"
#include "model/measurement.h"

namespace radreg {

template <typename T>
Polar<T> MeasuredAs(const PlotGeometry& g) {
  return {T(g.measured.range), T(g.measured.azimuth), T(g.measured.elevation)};
}

struct RotationModel {
  static constexpr const char* kName = "rotation";
  template <typename T>
  static Vec3<T> EnuFromPlot(const PlotGeometry& g, const T* bias) {
    return EnuFromMeasurementRotation(MeasuredAs<T>(g), bias, g.attitude);
  }
  template <typename T, class Plot = PlotGeometry>
  static Polar<T> Predict(const Plot& g, const Vec3<T>& x_enu, const T* bias) {
    return MeasureFromEnu(x_enu, bias, g.attitude);
  }
};

// The ABCM with its conversion linearised about the current estimate
// (AbcmModel, the batch calibrator's) or about zero (AbcmAboutZeroModel,
// the paper's: its filters and the batch's --abcm_linearization zero).
template <AbcmLinearization kKind>
struct AbcmModelOf {
  static constexpr const char* kName = "abcm";
  static constexpr AbcmLinearization kLinearization = kKind;
  template <typename T>
  static Vec3<T> EnuFromPlot(const PlotGeometry& g, const T* bias) {
    return EnuFromMeasurementAbcmWith(MeasuredAs<T>(g), bias, g.abcm,
                                      MakeAbcmConversion(kKind, bias, g.attitude, g.abcm), kKind);
  }
  template <typename T, class Plot = PlotGeometry>
  static Polar<T> Predict(const Plot& g, const Vec3<T>& x_enu, const T* bias) {
    return MeasureFromEnuAbcmAtTargetWith(x_enu, bias, MakeAbcmConversion(kKind, bias, g.attitude, g.abcm));
  }
};

using AbcmModel = AbcmModelOf<AbcmLinearization::kAboutEstimate>;
using AbcmAboutZeroModel = AbcmModelOf<AbcmLinearization::kAboutZero>;

// The ECEF target position a plot implies under Model, relative to
// `origin_ecef` (subtracting in double keeps metre-level ECEF differences
// exact to ~1e-9 m): X_s - origin + T(L, λ) x_enu (eq. 7).
template <class Model, typename T>
Vec3<T> PlotEcefRelative(const PlotGeometry& g, const T* bias, const Eigen::Vector3d& origin_ecef) {
  const Vec3<T> x_enu = Model::template EnuFromPlot<T>(g, bias);
  return (g.radar_ecef - origin_ecef).template cast<T>() + g.ecef_from_enu.template cast<T>() * x_enu;
}

}  // namespace radreg

#endif  // RADREG_RESIDUALS_PLOT_MODELS_H_
