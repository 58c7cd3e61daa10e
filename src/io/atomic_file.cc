#include "io/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "util/input_error.h"

namespace radreg {
namespace {

std::string ErrnoText(int error) { return std::strerror(error); }

}  // namespace

namespace fs = std::filesystem;

namespace {

// The last component of `path` followed while it is a symbolic link (at
// most 40 hops, as the kernel's ELOOP); `path` itself if it is none.
fs::path FollowLinks(fs::path path) {
  std::error_code ec;
  for (int hop = 0; hop < 40 && fs::is_symlink(fs::symlink_status(path, ec)); ++hop) {
    const fs::path target = fs::read_symlink(path, ec);
    if (ec) break;
    path = target.is_absolute() ? target : path.parent_path() / target;
  }
  return path;
}

}  // namespace

std::string ResolvedPath(const std::string& path) {
  std::error_code ec;
  fs::path p = fs::absolute(fs::path(path), ec);
  if (ec) p = fs::path(path);
  p = FollowLinks(p);
  const fs::path resolved = fs::weakly_canonical(p, ec);
  return (ec ? p.lexically_normal() : resolved).string();
}

bool SameFile(const std::string& a, const std::string& b) {
  if (ResolvedPath(a) == ResolvedPath(b)) return true;
  std::error_code ec;
  return fs::exists(a, ec) && fs::exists(b, ec) && fs::equivalent(a, b, ec) && !ec;
}

void WriteFileAtomically(const std::string& requested, const std::function<void(std::ostream&)>& write) {
  // Through a symbolic link to its target: renaming onto the link would
  // replace it by a plain file.
  std::error_code link_ec;
  const std::string path = fs::is_symlink(fs::symlink_status(requested, link_ec))
                               ? FollowLinks(fs::path(requested)).string()
                               : requested;
  const std::string temp = path + ".tmp." + std::to_string(static_cast<long>(::getpid()));
  std::ofstream out(temp, std::ios::binary | std::ios::trunc);
  if (!out) {
    const int error = errno;
    // Nothing was created (the directory may not exist), but be sure.
    std::remove(temp.c_str());
    throw InputError(InputErrorMessage(requested, 0, "", "cannot write: " + ErrnoText(error)));
  }
  try {
    write(out);
  } catch (...) {
    out.close();
    std::remove(temp.c_str());
    throw;
  }
  out.flush();
  const bool written = static_cast<bool>(out);
  out.close();
  if (!written || out.fail()) {
    const int error = errno;
    std::remove(temp.c_str());
    throw InputError(InputErrorMessage(
        requested, 0, "", "cannot write: " + (error != 0 ? ErrnoText(error) : std::string("stream error"))));
  }
  if (std::rename(temp.c_str(), path.c_str()) != 0) {
    const int error = errno;
    std::remove(temp.c_str());
    throw InputError(
        InputErrorMessage(requested, 0, "", "cannot rename " + temp + " to " + path + ": " + ErrnoText(error)));
  }
}

void EnsureDirectory(const std::string& dir) {
  if (dir.empty()) return;  // the current directory
  std::error_code ec;
  if (fs::is_directory(dir, ec)) return;
  if (fs::exists(dir, ec)) {
    throw InputError(InputErrorMessage(dir, 0, "", "cannot create directory: exists and is not a directory"));
  }
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir)) {
    throw InputError(InputErrorMessage(dir, 0, "", "cannot create directory: " +
                                                       (ec ? ec.message() : std::string("unknown error"))));
  }
}

std::string FormatDouble(double value) {
  // -0.0 is written "0": the sign of a zero carries no information in
  // radreg's files, and "-0" only puzzles a reader (it compares equal).
  if (value == 0.0) return "0";
  char buffer[64];
  const std::to_chars_result r = std::to_chars(buffer, buffer + sizeof(buffer), value);
  // 64 characters always suffice for a double ("-1.2345678901234567e-308").
  return std::string(buffer, r.ptr);
}

}  // namespace radreg
