// Shared helpers of radreg's tests: a per-test temporary directory, file
// reading/writing, and running the built `radreg` binary (its path is the
// compile definition RADREG_BINARY; the repository root RADREG_SOURCE_DIR).
#ifndef RADREG_TESTS_SUPPORT_TEST_SUPPORT_H_
#define RADREG_TESTS_SUPPORT_TEST_SUPPORT_H_

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "util/input_error.h"

namespace radreg::testing {

namespace fs = std::filesystem;

// A fresh directory for the running test, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string(info->test_suite_name()) + "_" + info->name();
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = fs::temp_directory_path() / ("radreg_" + name + "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  std::string path() const { return path_.string(); }
  std::string Sub(const std::string& name) const { return (path_ / name).string(); }
  std::string File(const std::string& name) const { return Sub(name); }

 private:
  fs::path path_;
};

inline std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void WriteText(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
}

inline std::string ReadAll(const std::string& path) { return ReadBytes(path); }

// Writes `text` to dir/name and returns the path.
inline std::string WriteText(const TempDir& dir, const std::string& name, const std::string& text) {
  const std::string path = dir.Sub(name);
  WriteText(path, text);
  return path;
}

// Passes if f() throws an InputError whose message contains every part.
template <typename F>
::testing::AssertionResult ThrowsInputError(F f, std::initializer_list<std::string> parts) {
  try {
    f();
  } catch (const InputError& e) {
    const std::string m = e.what();
    for (const std::string& p : parts) {
      if (m.find(p) == std::string::npos) {
        return ::testing::AssertionFailure() << "message \"" << m << "\" lacks \"" << p << "\"";
      }
    }
    return ::testing::AssertionSuccess();
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "threw something else than InputError: " << e.what();
  }
  return ::testing::AssertionFailure() << "did not throw";
}

inline std::string SourcePath(const std::string& relative) {
  return std::string(RADREG_SOURCE_DIR) + "/" + relative;
}

struct Exit {
  int code;
  std::string out;
  std::string err;
};

// Runs `radreg <args>` with no standard input, capturing both streams.
inline Exit RunRadreg(const std::string& args, const TempDir& tmp) {
  const std::string out = tmp.Sub("stdout.txt"), err = tmp.Sub("stderr.txt");
  const std::string command =
      std::string(RADREG_BINARY) + " " + args + " >" + out + " 2>" + err + " </dev/null";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, ReadBytes(out), ReadBytes(err)};
}

}  // namespace radreg::testing

#endif  // RADREG_TESTS_SUPPORT_TEST_SUPPORT_H_
