// Tests of io/atomic_file: the temp-and-rename write, EnsureDirectory and
// FormatDouble's shortest round-trip text.
#include "io/atomic_file.h"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "util/input_error.h"
#include "support/test_support.h"

namespace radreg {
namespace {

namespace fs = std::filesystem;
using ::radreg::testing::ReadAll;
using ::radreg::testing::TempDir;
using ::radreg::testing::ThrowsInputError;
using ::radreg::testing::WriteText;

// Names of the files in `dir`.
std::vector<std::string> Listing(const std::string& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

bool HasTemporary(const std::string& dir) {
  for (const std::string& n : Listing(dir)) {
    if (n.find(".tmp.") != std::string::npos) return true;
  }
  return false;
}

TEST(AtomicFile, WritesContentAndLeavesNoTemporary) {
  TempDir dir;
  const std::string path = dir.File("out.txt");
  WriteFileAtomically(path, [](std::ostream& out) { out << "hello\nworld\n"; });
  EXPECT_EQ(ReadAll(path), "hello\nworld\n");
  EXPECT_EQ(Listing(dir.path()), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, ReplacesAnExistingFile) {
  TempDir dir;
  const std::string path = dir.File("out.txt");
  WriteFileAtomically(path, [](std::ostream& out) { out << "a much longer first version\n"; });
  WriteFileAtomically(path, [](std::ostream& out) { out << "second\n"; });
  EXPECT_EQ(ReadAll(path), "second\n");
  EXPECT_FALSE(HasTemporary(dir.path()));
}

TEST(AtomicFile, MissingDirectoryThrowsInputErrorNamingThePathAndLeavesNothing) {
  TempDir dir;
  const std::string missing = dir.File("no_such_dir");
  const std::string path = missing + "/out.txt";
  try {
    WriteFileAtomically(path, [](std::ostream& out) { out << "x"; });
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path + ": cannot write"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(missing));
  EXPECT_TRUE(Listing(dir.path()).empty());
}

TEST(AtomicFile, ExceptionInTheWriterRemovesTheTemporaryAndKeepsTheOldFile) {
  TempDir dir;
  const std::string path = dir.File("out.txt");
  WriteFileAtomically(path, [](std::ostream& out) { out << "old\n"; });
  EXPECT_THROW(WriteFileAtomically(path,
                                   [](std::ostream& out) {
                                     out << "half written";
                                     throw InputError("out.txt: value: bad");
                                   }),
               InputError);
  EXPECT_EQ(ReadAll(path), "old\n");
  EXPECT_EQ(Listing(dir.path()), std::vector<std::string>{"out.txt"});
}

TEST(AtomicFile, RenameOntoADirectoryFailsAndLeavesNoTemporary) {
  TempDir dir;
  const std::string path = dir.File("occupied");
  fs::create_directory(path);
  try {
    WriteFileAtomically(path, [](std::ostream& out) { out << "x"; });
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": ", 0), 0u) << e.what();
  }
  EXPECT_FALSE(HasTemporary(dir.path()));
  EXPECT_TRUE(fs::is_directory(path));
}

TEST(AtomicFile, EnsureDirectoryCreatesParentsAndAcceptsExisting) {
  TempDir dir;
  const std::string deep = dir.File("a/b/c");
  EnsureDirectory(deep);
  EXPECT_TRUE(fs::is_directory(deep));
  EnsureDirectory(deep);  // already there: no error
  EXPECT_TRUE(fs::is_directory(deep));
}

TEST(AtomicFile, EnsureDirectoryOnAFileThrowsNamingIt) {
  TempDir dir;
  const std::string file = dir.File("plain");
  WriteFileAtomically(file, [](std::ostream& out) { out << "x"; });
  try {
    EnsureDirectory(file);
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file + ": cannot create directory"), std::string::npos) << e.what();
  }
  try {
    EnsureDirectory(file + "/sub");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(file + "/sub: cannot create directory"), std::string::npos)
        << e.what();
  }
}

TEST(AtomicFile, FormatDoubleGivesTheShortestText) {
  EXPECT_EQ(FormatDouble(0.1), "0.1");
  EXPECT_EQ(FormatDouble(300.0), "300");
  EXPECT_EQ(FormatDouble(-2.5), "-2.5");
  EXPECT_EQ(FormatDouble(0.01), "0.01");
  EXPECT_EQ(FormatDouble(1e21), "1e+21");
  EXPECT_EQ(FormatDouble(0.0), "0");
  EXPECT_EQ(FormatDouble(-0.0), "0");  // documented: the sign of zero is not written
  EXPECT_EQ(FormatDouble(0.1 + 0.2), "0.30000000000000004");
}

TEST(AtomicFile, FormatDoubleRoundTripsBitForBit) {
  std::vector<double> values = {1.0 / 3.0,
                                M_PI,
                                -M_PI / 180.0,
                                std::numeric_limits<double>::min(),
                                std::numeric_limits<double>::denorm_min(),
                                std::numeric_limits<double>::max(),
                                -std::numeric_limits<double>::max(),
                                std::nextafter(1.0, 2.0),
                                6378137.0 + 1e-9};
  std::mt19937_64 rng(20120401);  // fixed seed: random bit patterns
  while (values.size() < 20000) {
    const std::uint64_t bits = rng();
    double x;
    std::memcpy(&x, &bits, sizeof x);
    if (std::isfinite(x)) values.push_back(x);
  }
  for (const double x : values) {
    const std::string text = FormatDouble(x);
    double back = 0.0;
    const auto r = std::from_chars(text.data(), text.data() + text.size(), back);
    ASSERT_EQ(r.ec, std::errc()) << text;
    ASSERT_EQ(r.ptr, text.data() + text.size()) << text;
    std::uint64_t a, b;
    std::memcpy(&a, &x, sizeof a);
    std::memcpy(&b, &back, sizeof b);
    ASSERT_EQ(a, b) << text;
    ASSERT_LE(text.size(), 24u) << text;
  }
}

// A path that is a symbolic link is written through to its target: the
// link stays a link (it used to be replaced by a plain file).
TEST(AtomicFile, WritesThroughASymbolicLink) {
  TempDir dir;
  fs::create_directories(dir.File("real"));
  const std::string target = dir.File("real/report.json");
  WriteText(target, "old\n");
  const std::string link = dir.File("link.json");
  fs::create_symlink("real/report.json", link);  // relative to the link's folder
  const std::string chain = dir.File("chain.json");
  fs::create_symlink(link, chain);
  WriteFileAtomically(chain, [](std::ostream& out) { out << "new\n"; });
  EXPECT_TRUE(fs::is_symlink(chain));
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(ReadAll(target), "new\n");
  EXPECT_FALSE(HasTemporary(dir.path()));
  EXPECT_FALSE(HasTemporary(dir.File("real")));
  // A dangling link: the file is created where it points.
  const std::string dangling = dir.File("dangling.json");
  fs::create_symlink("real/later.json", dangling);
  WriteFileAtomically(dangling, [](std::ostream& out) { out << "x\n"; });
  EXPECT_TRUE(fs::is_symlink(dangling));
  EXPECT_EQ(ReadAll(dir.File("real/later.json")), "x\n");
}

TEST(AtomicFile, ResolvedPathsCompareSpellingsLinksAndHardLinks) {
  TempDir dir;
  const std::string a = dir.File("a.csv");
  WriteText(a, "x\n");
  fs::create_directories(dir.File("sub"));
  EXPECT_EQ(ResolvedPath(dir.File("sub/../a.csv")), ResolvedPath(a));
  EXPECT_EQ(ResolvedPath(dir.File("./a.csv")), ResolvedPath(a));
  fs::create_symlink(a, dir.File("l.csv"));
  EXPECT_TRUE(SameFile(dir.File("l.csv"), a));
  fs::create_hard_link(a, dir.File("h.csv"));
  EXPECT_TRUE(SameFile(dir.File("h.csv"), a));
  EXPECT_FALSE(SameFile(dir.File("b.csv"), a));
  // Not yet existing, through a linked folder.
  fs::create_directory_symlink(dir.File("sub"), dir.File("alias"));
  EXPECT_TRUE(SameFile(dir.File("alias/new.json"), dir.File("sub/new.json")));
}

}  // namespace
}  // namespace radreg
