// What radreg's libFuzzer targets share (tools/fuzz/*_fuzzer.cc, built by
// -DRADREG_BUILD_FUZZERS=ON with clang, run by tools/fuzz.sh).
//
// The readers take a path (io/csv_util's CsvReader reads it in blocks,
// the JSON readers through ReadTextFile), so each input is written to one temporary file per
// process and read from there.
//
// The contract being fuzzed (STYLE "Errors"): a reader either returns or
// throws InputError. Any other exception is a finding: it is printed and
// the process aborts, which libFuzzer reports as a crash and saves the
// input. Crashes, undefined behaviour (-fno-sanitize-recover) and leaks
// are found by the sanitizers. When a reader accepts an input, the
// matching writer must accept the result and reading that back must give
// the same values (a reader that "succeeds" on garbage it cannot write
// back would make radreg lie); the fuzzers check that too.
#ifndef RADREG_TOOLS_FUZZ_FUZZ_SUPPORT_H_
#define RADREG_TOOLS_FUZZ_FUZZ_SUPPORT_H_

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>

#include <glog/logging.h>

#include "util/input_error.h"

namespace radreg::fuzz {

// A per-process scratch directory (in /dev/shm when there is one, to keep
// the disk out of the loop), removed at exit.
class Scratch {
 public:
  Scratch() {
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path base = fs::is_directory("/dev/shm", ec) ? fs::path("/dev/shm") : fs::temp_directory_path();
    dir_ = (base / ("radreg_fuzz_" + std::to_string(::getpid()))).string();
    fs::create_directories(dir_);
  }
  ~Scratch() {
    std::error_code ec;
    std::filesystem::remove_all(dir_, ec);
  }
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
};

inline const std::string& ScratchDir() {
  static const Scratch scratch;
  return scratch.dir();
}

// Writes the fuzzer's bytes to <scratch>/<name> and returns that path.
inline std::string WriteInput(const std::string& name, const uint8_t* data, size_t size) {
  const std::string path = ScratchDir() + "/" + name;
  FILE* f = std::fopen(path.c_str(), "wb");
  if (f == nullptr || (size > 0 && std::fwrite(data, 1, size, f) != size) || std::fclose(f) != 0) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

// Aborts with a message: libFuzzer saves the input as a crash.
[[noreturn]] inline void Finding(const std::string& what) {
  std::fprintf(stderr, "FINDING: %s\n", what.c_str());
  std::abort();
}

// Runs `read`; InputError is the accepted outcome for bad input (returns
// false), success returns true, anything else is a finding.
template <typename F>
bool AcceptsOrRejects(const char* reader, F read) {
  try {
    read();
    return true;
  } catch (const InputError&) {
    return false;
  } catch (const std::exception& e) {
    Finding(std::string(reader) + " threw a non-InputError exception: " + e.what());
  } catch (...) {
    Finding(std::string(reader) + " threw a non-std::exception");
  }
}

// Runs `f`, which must not throw at all.
template <typename F>
void MustNotThrow(const char* what, F f) {
  try {
    f();
  } catch (const std::exception& e) {
    Finding(std::string(what) + " threw: " + e.what());
  } catch (...) {
    Finding(std::string(what) + " threw a non-std::exception");
  }
}

// Equal, or within a few ulps (angles go through degrees and back, which
// io/csv_util's DegreesForFile makes exact where a double allows it and
// within one ulp otherwise).
inline bool Close(double a, double b) {
  if (a == b) return true;
  return std::abs(a - b) <= 4.0 * std::abs(std::nextafter(std::max(std::abs(a), std::abs(b)), INFINITY) -
                                            std::max(std::abs(a), std::abs(b)));
}

inline void ExpectClose(double a, double b, const std::string& what) {
  if (!Close(a, b)) {
    char buffer[128];
    std::snprintf(buffer, sizeof buffer, ": %.17g read back as %.17g", a, b);
    Finding("round trip changed " + what + buffer);
  }
}

// Quiet glog (the problem reader warns about ignored sway) and set up.
inline void QuietLogging() {
  FLAGS_minloglevel = 2;
  FLAGS_logtostderr = true;
}

}  // namespace radreg::fuzz

// libFuzzer's set-up hook, the same for every target (each fuzzer is one
// translation unit including this header once).
extern "C" int LLVMFuzzerInitialize(int*, char***) {
  radreg::fuzz::QuietLogging();
  return 0;
}

#endif  // RADREG_TOOLS_FUZZ_FUZZ_SUPPORT_H_
