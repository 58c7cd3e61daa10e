// InputError: bad input from a user's file or flag. Its message names the
// file, the line (when there is one) and the field, e.g.
//   data/x.csv:17: azimuth_deg: not a number "abc"
//   problems/p.json: radars[1].noise.range_m: must be >= 0, got -3
// main() catches it, logs it and exits 1. CHECK is for bugs, not for this.
#ifndef RADREG_UTIL_INPUT_ERROR_H_
#define RADREG_UTIL_INPUT_ERROR_H_

#include <stdexcept>
#include <string>

namespace radreg {

class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& message) : std::runtime_error(message) {}
};

// "<file>:<line>: <field>: <what>" (line <= 0 omits it; empty field omits it).
inline std::string InputErrorMessage(const std::string& file, long line, const std::string& field,
                                     const std::string& what) {
  std::string m = file;
  if (line > 0) m += ":" + std::to_string(line);
  m += ": ";
  if (!field.empty()) m += field + ": ";
  m += what;
  return m;
}

}  // namespace radreg

#endif  // RADREG_UTIL_INPUT_ERROR_H_
