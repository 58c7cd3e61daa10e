#include "batch/formulation_choice.h"

#include <cstdio>

namespace radreg {

FormulationChoice ChooseFormulation(const ValidationReport& checks, const Sensors& sensors, bool reference_given) {
  const long simultaneous = checks.plots - checks.plots_unpaired;
  char share[200];
  std::snprintf(share, sizeof share,
                "%ld of %ld plots (%.0f%%) are in simultaneous groups (a target seen by two or more radars "
                "within 1 ms)",
                simultaneous, checks.plots, checks.plots > 0 ? 100.0 * simultaneous / checks.plots : 0.0);
  std::string free_offsets;
  for (const RadarSensor& r : sensors.radars) {
    if (!r.time_offset_estimated || checks.plots_per_radar.count(r.id) == 0) continue;
    free_offsets += (free_offsets.empty() ? "" : ", ") + r.id;
  }
  FormulationChoice c;
  c.formulation = Formulation::kTrajectory;
  const std::string head = "chosen from the data (--formulation auto): ";
  if (reference_given) {
    c.reason = head + "a reference file is given, and only the trajectory formulation ties targets to "
                      "reference reports; " + share;
  } else if (!free_offsets.empty()) {
    c.reason = head + "the clock offset time_offset_s of " + free_offsets +
               " is free (sensors file), and only the trajectory formulation models clock offsets; " + share;
  } else if (2 * simultaneous < checks.plots) {
    c.reason = head + "only " + share +
               ", fewer than half: the per-instant formulations would use only those, the trajectory "
               "formulation uses every plot of a target two radars see, at any times";
  } else {
    c.formulation = Formulation::kMl;
    c.reason = head + std::string(share) +
               ", at least half, with no reference file and no clock offset free: the ML formulation "
               "(a target position per instant)";
  }
  return c;
}

FormulationChoice ExplicitFormulation(Formulation f) {
  return {f, std::string("chosen by --formulation ") + FormulationName(f)};
}

}  // namespace radreg
