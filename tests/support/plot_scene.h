// A small scene for the residual tests (tests/residuals/): one target seen
// by three radars (two of them the paper's ships), each with its own
// biases, stabilised or swaying, its plots measured exactly by the model
// or moved off it.
#ifndef RADREG_TESTS_SUPPORT_PLOT_SCENE_H_
#define RADREG_TESTS_SUPPORT_PLOT_SCENE_H_

#include <Eigen/Core>

#include "data/plot_geometry.h"
#include "geodesy/geodesy.h"
#include "model/angles.h"
#include "model/measurement.h"

namespace radreg::testing {

// A plot of a target at `target_ecef` by a radar at `radar`, with `bias`:
// measured exactly (no noise), or, with off_model, moved by (40 m, 0.3°,
// -0.2°) so that residuals are not zero. σ = (50 m, 0.5°, 0.5°), or
// (50 m, 0.5°, 0.4°) off the model.
inline PlotGeometry MakePlot(const Geodetic& radar, const Eigen::Vector3d& target_ecef, const BiasVector& bias,
                             const ReportedAttitude& att, int radar_index, bool off_model = false) {
  PlotGeometry g;
  g.radar = radar_index;
  g.radar_ecef = EcefFromGeodetic(radar);
  g.ecef_from_enu = EcefFromEnuRotation(radar);
  g.attitude = att;
  const Eigen::Vector3d x_enu = g.ecef_from_enu.transpose() * (target_ecef - g.radar_ecef);
  g.measured = MeasureFromEnu(x_enu, bias.data(), att);
  if (off_model) {
    g.measured.range += 40.0;
    g.measured.azimuth += DegToRad(0.3);
    g.measured.elevation -= DegToRad(0.2);
  }
  g.sigma[0] = 50.0;
  g.sigma[1] = DegToRad(0.5);
  g.sigma[2] = DegToRad(off_model ? 0.4 : 0.5);
  g.abcm = MakeAbcmFrame(g.measured, att);
  return g;
}

struct Scene {
  PlotGeometry a, b, c;
  BiasVector bias_a, bias_b, bias_c;
  Eigen::Vector3d target;
};

inline Scene MakeScene(bool stabilized, bool off_model = false) {
  Scene s;
  s.bias_a = {300, 0.01, DegToRad(2), DegToRad(2), DegToRad(1), DegToRad(1), DegToRad(1)};
  s.bias_b = {-120, -0.004, DegToRad(-1), DegToRad(0.5), DegToRad(-0.7), DegToRad(0.4), DegToRad(1.2)};
  s.bias_c = {50, 0.002, DegToRad(0.3), DegToRad(-0.5), DegToRad(0.2), DegToRad(-0.3), DegToRad(0.1)};
  const LocalEnuFrame fc({40.0, 116.0, 10.0});
  s.target = fc.EcefFromEnu({60000, 50000, 5000});
  const ReportedAttitude sway = stabilized ? ReportedAttitude{} : ReportedAttitude{false, 0.8, 0.05, -0.07};
  s.a = MakePlot({40.0, 116.0, 10.0}, s.target, s.bias_a, sway, 0, off_model);
  s.b = MakePlot({40.4, 115.8, 10.0}, s.target, s.bias_b, sway, 1, off_model);
  s.c = MakePlot({40.2, 116.3, 30.0}, s.target, s.bias_c, sway, 2, off_model);
  return s;
}

}  // namespace radreg::testing

#endif  // RADREG_TESTS_SUPPORT_PLOT_SCENE_H_
