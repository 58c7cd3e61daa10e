// reference.csv (SPEC §6): the position reports of reference targets.
//
//   time_s,target,lat_deg,lon_deg,height_m,sigma_horizontal_m,sigma_vertical_m
//
// time_s is TRUE time (s), not a radar's stamp; lat/lon in degrees
// (WGS-84), height in metres above the ellipsoid; the sigmas (m) are the
// standard deviations of independent Gaussian errors in the local ENU frame
// at the target: sigma_horizontal_m on East and on North each,
// sigma_vertical_m on Up. Same CSV dialect as the plot log (io/csv_util.h):
// columns in any order, '#' comment lines, extra columns ignored.
//
// The reader is strict: a missing column, a non-number, NaN or inf, a
// latitude outside [-90, 90], a sigma that is not > 0, a bad target id, a
// row with too few or too many fields, a file without rows: each an
// InputError "<file>:<line>: <column>: <what>". Rows keep the file's order.
#ifndef RADREG_IO_REFERENCE_IO_H_
#define RADREG_IO_REFERENCE_IO_H_

#include <string>

#include "data/reference.h"

namespace radreg {

ReferenceLog ReadReferenceLog(const std::string& path);

// Writes the reports in their order, numbers in shortest round-trip form
// (read back bit for bit). Refuses (InputError naming the column and row,
// nothing written) what the reader would reject. Atomic (io/atomic_file.h).
void WriteReferenceLog(const std::string& path, const ReferenceLog& log);

}  // namespace radreg

#endif  // RADREG_IO_REFERENCE_IO_H_
