#include "io/data_files.h"

#include <sys/stat.h>

#include <filesystem>
#include <system_error>

#include "util/input_error.h"

#ifndef RADREG_BIN_TO_DATA
#error "RADREG_BIN_TO_DATA (the data directory relative to the executable's, CMakeLists.txt) is not defined"
#endif

namespace radreg {

std::string ExecutableDir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string() : exe.parent_path().string();
}

std::vector<std::string> DataFileCandidates(const std::string& name, const std::string& exe_dir) {
  if (exe_dir.empty()) return {};  // not relative to the working directory
  const std::filesystem::path dir(exe_dir);
  return {(dir / RADREG_BIN_TO_DATA / name).lexically_normal().string(),
          (dir / "share" / "radreg" / name).lexically_normal().string()};
}

std::string FindDataFile(const std::string& name, const std::string& what, const std::string& exe_dir) {
  const std::vector<std::string> tried = DataFileCandidates(name, exe_dir);
  std::string places;
  for (const std::string& p : tried) {
    struct stat st;
    if (stat(p.c_str(), &st) == 0 && S_ISREG(st.st_mode)) return p;
    places += (places.empty() ? "" : ", ") + p;
  }
  if (places.empty()) places = "nowhere: the executable's directory is unknown, /proc/self/exe is unreadable";
  throw InputError(what + " " + name + " is not installed (looked in " + places +
                   "): reinstall radreg (cmake --install)");
}

std::string FindDataFile(const std::string& name, const std::string& what) {
  return FindDataFile(name, what, ExecutableDir());
}

}  // namespace radreg
