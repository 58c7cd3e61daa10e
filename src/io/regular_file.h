// Readers that take a file whole or line by line without a bound (captures,
// NMEA logs) refuse what is not a regular file by name: a directory would
// read as empty, a device such as /dev/zero would never end.
#ifndef RADREG_IO_REGULAR_FILE_H_
#define RADREG_IO_REGULAR_FILE_H_

#include <filesystem>
#include <string>

#include "util/input_error.h"

namespace radreg {

// InputError naming `path` when it exists and is not a regular file; `what`
// names what the file should be ("a capture file", "an NMEA log").
inline void RequireRegularFile(const std::string& path, const std::string& what) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec) || std::filesystem::is_regular_file(path, ec)) return;
  throw InputError(InputErrorMessage(
      path, 0, "",
      std::filesystem::is_directory(path, ec)
          ? "is a directory, not " + what
          : "is not a regular file (a device or a pipe): " + what + " is read from a file"));
}

}  // namespace radreg

#endif  // RADREG_IO_REGULAR_FILE_H_
