// Which measurement model (SPEC §3, model/measurement.h) a calibration or
// a filter fits: the exact rotation model or the ABCM, and the ABCM's
// elevation limit. The batch calibrators (batch/batch_problem.h, with the
// names and parsers of these values) and the filters
// (filters/registration_models.h) share them.
#ifndef RADREG_MODEL_MODEL_KIND_H_
#define RADREG_MODEL_MODEL_KIND_H_

namespace radreg {

// kAbcm: the ABCM with its conversion linearised about the current
// estimate (exact at the fixed point, docs/abcm.md); kAbcmAboutZero: the
// paper's conversion about zero attitude bias (its first-order error
// stays in the estimate; --abcm_linearization zero). The filters' ABCM is
// always the paper's (filters/registration_models.h).
enum class ModelKind { kRotation, kAbcm, kAbcmAboutZero };
inline bool IsAbcm(ModelKind m) { return m != ModelKind::kRotation; }

// Elevation above which the ABCM is not used: its equivalent errors grow as
// tan ε (eqs. 4-5, 1/(x² + y²)) and its neglected second-order terms as
// tan² ε, so near the zenith the first-order model fails. Such plots are
// excluded from an ABCM calibration and counted (the rotation model, exact,
// keeps them).
inline constexpr double kDefaultAbcmMaxElevationDeg = 80.0;

}  // namespace radreg

#endif  // RADREG_MODEL_MODEL_KIND_H_
