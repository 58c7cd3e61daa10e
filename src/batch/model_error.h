// The ABCM's model error at an ABCM calibration's solution: how far the
// exact model (the rotation model, SPEC §3) is from the ABCM there, in the
// units that matter: the plots' noise σ and the estimates' reported σ.
//
//  - Per plot: x = the ABCM's inverse of the plot at the solution β
//    (Model::EnuFromPlot), and the exact model's prediction of it,
//    MeasureFromEnu(x, β), against the measurement (what the ABCM's inverse
//    takes x to), whitened by the plot's σ; its norm, max and RMS over the
//    plots the calibration used.
//  - Per estimate: one Gauss-Newton step of the exact model from the ABCM
//    solution, δ = -(H_rot + P⁻¹)⁻¹ (g_rot + P⁻¹ (β - μ)), over the free
//    parameters (targets eliminated: the rotation model's aggregated normal
//    equations at β, each ML target at its optimum for it), on the same
//    plots, divided by the ABCM's reported std: the shift the exact model
//    would make, in σ. At a fixed point of the conversion linearised about
//    the estimate it is zero (to the solver's tolerance); about zero it is
//    the paper's first-order error, which the std does not cover.
// A shift above kModelErrorWarningSigma is warned about (glog WARNING and
// the report's warnings). docs/abcm.md.
#ifndef RADREG_BATCH_MODEL_ERROR_H_
#define RADREG_BATCH_MODEL_ERROR_H_

#include <string>
#include <vector>

#include "model/bias.h"

namespace radreg {

inline constexpr double kModelErrorWarningSigma = 0.5;

struct ModelError {
  int plots = 0;            // plots compared
  double max_sigma = 0.0;   // max over plots of |exact - ABCM| (whitened norm)
  double rms_sigma = 0.0;   // RMS over plots of the same
  bool shift_computed = false;
  std::string shift_note;   // why the shift was not computed, if not
  // Per free parameter (ParameterSpace order): δ / std, 0 where the std is
  // undetermined (then shift_determined is false).
  std::vector<double> shift_sigma;
  std::vector<bool> shift_determined;
  double max_shift_sigma = 0.0;  // max |shift_sigma|
  int max_shift_parameter = -1;  // its index, -1 if none
};

class BatchProblem;
class PosteriorCovariance;
struct ParameterSpace;
struct Sensors;

// For a solved ML or pairwise ABCM problem built from `start`; space and
// posterior are the result's (batch/calibrate.h). The rotation model's
// problem is built from the same start (what BatchProblem derives from it,
// e.g. pairwise weights fixed at set-up, is then the same) and moved to the
// ABCM solution.
ModelError ComputeAbcmModelError(const BatchProblem& abcm, const std::vector<BiasVector>& start,
                                 const Sensors& sensors, const ParameterSpace& space,
                                 const PosteriorCovariance& posterior);

}  // namespace radreg

#endif  // RADREG_BATCH_MODEL_ERROR_H_
