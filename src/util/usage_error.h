// UsageError: a flag or option that is missing, out of range or not for
// this command (cli/command.h). Its message names the flag. main() catches
// it, prints it with the usage and exits 2 (InputError, util/input_error.h,
// exits 1).
#ifndef RADREG_UTIL_USAGE_ERROR_H_
#define RADREG_UTIL_USAGE_ERROR_H_

#include <stdexcept>
#include <string>

namespace radreg {

class UsageError : public std::runtime_error {
 public:
  explicit UsageError(const std::string& m) : std::runtime_error(m) {}
};

// Throws UsageError("--<flag> is required") when value is empty.
inline void RequireFlag(const std::string& flag, const std::string& value) {
  if (value.empty()) throw UsageError("--" + flag + " is required");
}

}  // namespace radreg

#endif  // RADREG_UTIL_USAGE_ERROR_H_
