// io/data_files.h: the program's scripts and problems are found from the
// executable's directory, an installation first, then the build tree.
#include "io/data_files.h"

#include <filesystem>
#include <fstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "util/input_error.h"
#include "support/test_support.h"

namespace radreg {
namespace {

using ::radreg::testing::TempDir;
using ::testing::ElementsAre;
using ::testing::HasSubstr;

void Touch(const std::string& path) {
  std::filesystem::create_directories(std::filesystem::path(path).parent_path());
  std::ofstream(path) << "# a script\n";
}

// With the default GNUInstallDirs (bin/, share/): PREFIX/bin/radreg finds
// PREFIX/share/radreg/; a build tree's radreg finds share/radreg/ beside it.
TEST(DataFiles, CandidatesAreTheInstalledThenTheBuildTreeDataDirectory) {
  EXPECT_THAT(DataFileCandidates("x.py", "/opt/p/bin"),
              ElementsAre("/opt/p/share/radreg/x.py", "/opt/p/bin/share/radreg/x.py"));
  EXPECT_TRUE(DataFileCandidates("x.py", "").empty());
}

TEST(DataFiles, FindsTheInstalledFileBeforeTheBuildTreeOne) {
  TempDir tmp;
  const std::string bin = tmp.Sub("prefix/bin");
  std::filesystem::create_directories(bin);
  Touch(bin + "/share/radreg/plot_montecarlo.py");
  EXPECT_EQ(FindDataFile("plot_montecarlo.py", "the script", bin), bin + "/share/radreg/plot_montecarlo.py");
  Touch(tmp.Sub("prefix/share/radreg/plot_montecarlo.py"));
  EXPECT_EQ(FindDataFile("plot_montecarlo.py", "the script", bin), tmp.Sub("prefix/share/radreg/plot_montecarlo.py"));
  // A directory of that name is not the file.
  std::filesystem::create_directories(tmp.Sub("prefix/share/radreg/problems"));
  EXPECT_THROW(FindDataFile("problems", "the problems", bin), InputError);
}

TEST(DataFiles, MissingNamesEveryPlaceLookedIn) {
  TempDir tmp;
  const std::string bin = tmp.Sub("bin");
  std::filesystem::create_directories(bin);
  try {
    FindDataFile("render_report.py", "the HTML report's script", bin);
    FAIL() << "no InputError";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("the HTML report's script render_report.py is not installed (looked in " +
                                    tmp.Sub("share/radreg/render_report.py") + ", " + bin +
                                    "/share/radreg/render_report.py): reinstall radreg"));
  }
  EXPECT_THROW(FindDataFile("render_report.py", "the script", ""), InputError);
}

// The test program itself (build tree): the build copies both scripts into
// share/radreg/ beside the executables.
TEST(DataFiles, TheBuildTreeHasBothScripts) {
  for (const char* name : {"render_report.py", "plot_montecarlo.py"})
    EXPECT_EQ(FindDataFile(name, "the script"), ExecutableDir() + "/share/radreg/" + name);
}

}  // namespace
}  // namespace radreg
