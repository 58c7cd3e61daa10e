// radreg's data directory: the scripts the program runs
// (tools/render_report.py, tools/plot_montecarlo.py) and the problems, as
// installed in PREFIX/share/radreg/ (CMakeLists.txt, GNUInstallDirs) or
// copied into share/radreg/ of the build tree. Found from the running
// executable's directory, never from a source path compiled in, so an
// installation (or an extracted .deb) works wherever it is put.
#ifndef RADREG_IO_DATA_FILES_H_
#define RADREG_IO_DATA_FILES_H_

#include <string>
#include <vector>

namespace radreg {

// The directory of the running executable (/proc/self/exe), "" when it
// cannot be read.
std::string ExecutableDir();

// Where `name` is looked for, in this order: the data directory of an
// installation relative to the executable's directory (`exe_dir`/../share/radreg
// with the default GNUInstallDirs), then share/radreg/ beside the executable
// (the build tree). Lexically normalised; none when `exe_dir` is empty.
std::vector<std::string> DataFileCandidates(const std::string& name, const std::string& exe_dir);

// The first of DataFileCandidates that is a regular file. InputError
// "<what> <name> is not installed (looked in A, B): reinstall radreg (cmake --install)"
// when none is.
std::string FindDataFile(const std::string& name, const std::string& what, const std::string& exe_dir);
std::string FindDataFile(const std::string& name, const std::string& what);  // from ExecutableDir()

}  // namespace radreg

#endif  // RADREG_IO_DATA_FILES_H_
