// io/output_paths: an output that is an input or another output is
// refused, whatever the spelling of the path.
#include "io/output_paths.h"

#include <filesystem>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "cli/command.h"
#include "support/test_support.h"

namespace radreg {
namespace {

namespace fs = std::filesystem;
using ::radreg::testing::TempDir;
using ::radreg::testing::WriteText;

// Property: over random spellings of a few files (redundant "./" and
// "sub/..", a symbolic link to the file or to its folder, a hard link), an
// output is refused exactly when it names the same file as an input or an
// earlier output.
TEST(OutputPaths, RefusedExactlyWhenTheSameFileWhateverTheSpelling) {
  TempDir tmp;
  fs::create_directories(tmp.Sub("d/sub"));
  fs::create_directory_symlink(tmp.Sub("d"), tmp.Sub("alias"));
  const std::vector<std::string> names = {"a.csv", "b.json", "c.json", "new.json"};  // new.json does not exist
  for (const char* n : {"a.csv", "b.json", "c.json"}) WriteText(tmp.Sub(std::string("d/") + n), "x\n");
  fs::create_symlink(tmp.Sub("d/a.csv"), tmp.Sub("link_a.csv"));
  fs::create_hard_link(tmp.Sub("d/b.json"), tmp.Sub("hard_b.json"));
  auto spell = [&](int file, int how) -> std::string {
    const std::string n = names[static_cast<size_t>(file)];
    switch (how) {
      case 0: return tmp.Sub("d/" + n);
      case 1: return tmp.Sub("d/./sub/../" + n);
      case 2: return tmp.Sub("alias/" + n);
      case 3: return file == 0 ? tmp.Sub("link_a.csv") : file == 1 ? tmp.Sub("hard_b.json") : tmp.Sub("d//" + n);
      default: return tmp.Sub("d/sub/../../d/" + n);
    }
  };
  std::mt19937 rng(14);
  int refused = 0, accepted = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<NamedPath> inputs, outputs;
    std::vector<int> in_files, out_files;
    for (int k = 0; k < 2; ++k) {
      const int f = static_cast<int>(rng() % 3);  // inputs exist
      in_files.push_back(f);
      inputs.push_back({"--in" + std::to_string(k), spell(f, static_cast<int>(rng() % 5))});
    }
    for (int k = 0; k < 2; ++k) {
      const int f = static_cast<int>(rng() % 4);
      out_files.push_back(f);
      outputs.push_back({"--out" + std::to_string(k), spell(f, static_cast<int>(rng() % 5))});
    }
    bool clash = false;
    for (int o : out_files)
      for (int i : in_files) clash = clash || o == i;
    clash = clash || out_files[0] == out_files[1];
    bool threw = false;
    try {
      CheckOutputPaths(inputs, outputs);
    } catch (const UsageError& e) {
      threw = true;
      EXPECT_THAT(std::string(e.what()), ::testing::AnyOf(::testing::HasSubstr("an output may not be an input"),
                                                          ::testing::HasSubstr("two outputs may not be one file")));
    }
    EXPECT_EQ(threw, clash) << outputs[0].path << " " << outputs[1].path << " / " << inputs[0].path << " "
                            << inputs[1].path;
    (threw ? refused : accepted)++;
  }
  EXPECT_GT(refused, 50);
  EXPECT_GT(accepted, 20);
  // Stdout and absent flags are not files.
  EXPECT_NO_THROW(CheckOutputPaths({{"--plots", "-"}, {"--truth", ""}}, {{"--report", "-"}, {"--rectified", ""}}));
}

TEST(OutputPaths, AFolderOutputRefusesAnInputInsideIt) {
  TempDir tmp;
  fs::create_directories(tmp.Sub("mc/runs"));
  WriteText(tmp.Sub("mc/runs/p.json"), "{}");
  WriteText(tmp.Sub("mc/p.json"), "{}");
  EXPECT_THROW(CheckOutputPaths({{"--problem", tmp.Sub("mc/runs/p.json")}}, {{"runs", tmp.Sub("mc/runs"), true}}),
               UsageError);
  EXPECT_NO_THROW(CheckOutputPaths({{"--problem", tmp.Sub("mc/p.json")}}, {{"runs", tmp.Sub("mc/runs"), true}}));
  // A sibling whose name starts like the folder's is not inside it.
  fs::create_directories(tmp.Sub("mc/runs2"));
  WriteText(tmp.Sub("mc/runs2/p.json"), "{}");
  EXPECT_NO_THROW(CheckOutputPaths({{"--problem", tmp.Sub("mc/runs2/p.json")}}, {{"runs", tmp.Sub("mc/runs"), true}}));
}

}  // namespace
}  // namespace radreg
