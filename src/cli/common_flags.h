// Flags shared by several subcommands (defined in cli/common_flags.cc).
#ifndef RADREG_CLI_COMMON_FLAGS_H_
#define RADREG_CLI_COMMON_FLAGS_H_

#include <gflags/gflags.h>

DECLARE_string(plots);
DECLARE_string(sensors);
DECLARE_string(report);
DECLARE_string(problem);
DECLARE_string(model);
DECLARE_string(abcm_linearization);
DECLARE_string(out);
DECLARE_int32(threads);
DECLARE_string(history);
DECLARE_string(radar);
DECLARE_double(earth_radius_factor);
DECLARE_string(html);

#endif  // RADREG_CLI_COMMON_FLAGS_H_
