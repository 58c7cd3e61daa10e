// Simulator truth files (SPEC §5.5, §6): truth.json and truth_targets.csv.
// Errors are InputErrors naming the file, the line (CSV) and the column or
// JSON key, as every radreg reader's.
#ifndef RADREG_IO_TRUTH_IO_H_
#define RADREG_IO_TRUTH_IO_H_

#include <string>
#include <vector>

#include "data/truth.h"

namespace radreg {

// truth.json: {"problem", "run", "seed", "biases": {"R1.range_m": ..., ...}}
// with every bias of every radar in file units, and, when
// Truth::time_offsets_s is non-empty (SPEC §6), "<radar>.time_offset_s"
// (s) after each radar's seven. The reader accepts extra keys; if any
// radar has a time_offset_s, Truth::time_offsets_s is filled for every
// radar, a missing one 0 (SPEC §6: "absent from a file it is 0"), else it
// is left empty.
void WriteTruth(const std::string& path, const Truth& truth);  // atomic
Truth ReadTruth(const std::string& path);

// truth_targets.csv: time_s,target,x_ecef_m,y_ecef_m,z_ecef_m, plus
// radar,true_time_s in the SPEC §6 form (data/truth.h). The writer picks the
// form from the rows (all with a radar: §6; none: §5.5; mixed: an error).
// The reader takes any column order; with radar it requires true_time_s
// and vice versa; without them it sets true_time_s = time_s.
void WriteTruthTargets(const std::string& path, const std::vector<TruthTarget>& rows);  // atomic
std::vector<TruthTarget> ReadTruthTargets(const std::string& path);

}  // namespace radreg

#endif  // RADREG_IO_TRUTH_IO_H_
