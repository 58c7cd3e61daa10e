// Which batch formulation a plot log calls for (`radreg calibrate` and
// `observe` with --formulation auto, the default), and why, in words (the
// report's `formulation` and `formulation_reason`, SPEC §5.4).
//
// The trajectory formulation (batch/trajectory_problem.h), when
//  1. a reference file is given (only it ties targets to reference
//     reports), or
//  2. some radar's clock offset time_offset_s is free (the sensors file
//     gives it a prior or frees it, SPEC §6: only it models the stamps'
//     offsets), or
//  3. fewer than half of the plots are in simultaneous groups, a target
//     seen by two or more radars with time_s within 1 ms (the per-instant
//     formulations use only those plots; the rest carry no registration
//     information there, while the trajectory formulation uses every plot
//     of a target that two radars see, at any times);
// the ML formulation (batch/batch_problem.h) otherwise: exact and cheapest
// on simultaneous scans. The rules are tried in this order; the reason
// names the first that applies and the simultaneous share in every case.
#ifndef RADREG_BATCH_FORMULATION_CHOICE_H_
#define RADREG_BATCH_FORMULATION_CHOICE_H_

#include <string>

#include "batch/batch_problem.h"
#include "io/validation.h"
#include "data/sensors.h"

namespace radreg {

struct FormulationChoice {
  Formulation formulation = Formulation::kMl;
  std::string reason;  // one sentence, e.g. "chosen from the data: ..."
};

// checks: ValidatePlotLog's counts of the log (require_simultaneous = false
// is enough); sensors: the radars' clock offsets (those of radars with
// plots count); reference_given: --reference was passed.
FormulationChoice ChooseFormulation(const ValidationReport& checks, const Sensors& sensors, bool reference_given);

// An explicit --formulation: its reason says so.
FormulationChoice ExplicitFormulation(Formulation f);

}  // namespace radreg

#endif  // RADREG_BATCH_FORMULATION_CHOICE_H_
