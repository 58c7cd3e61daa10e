// The include order of src/ (docs/architecture.md): every `#include "..."`
// of every file under src/ is read, each file is mapped to its folder (the
// first component of its path under src/: src/batch/reduced/x.h is batch/),
// and the test fails, naming the file, the line and the include, when a
// folder includes one of a higher layer or a peer of its own layer, and
// when the includes between folders or between files form a cycle. The
// layers are read from the table between the "layers" markers of
// docs/architecture.md, the one place they are stated.
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace radreg {
namespace {

namespace fs = std::filesystem;

constexpr const char* kLayersBegin = "<!-- layers -->";
constexpr const char* kLayersEnd = "<!-- /layers -->";

struct Layers {
  std::map<std::string, int> layer_of;  // "batch" -> 8
  std::vector<std::string> problems;
};

std::string Trim(const std::string& s) {
  const size_t b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return "";
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

// The table between the markers: rows "| <layer> | `a/`, `b/` | <what> |".
Layers ReadLayers(const fs::path& doc) {
  Layers out;
  std::ifstream in(doc);
  if (!in) {
    out.problems.push_back(doc.string() + ": cannot be read");
    return out;
  }
  std::string line;
  long number = 0;
  bool inside = false, seen = false;
  while (std::getline(in, line)) {
    ++number;
    const std::string where = doc.filename().string() + ":" + std::to_string(number) + ": ";
    if (Trim(line) == kLayersBegin) {
      inside = seen = true;
      continue;
    }
    if (Trim(line) == kLayersEnd) {
      inside = false;
      continue;
    }
    if (!inside || Trim(line).rfind('|', 0) != 0) continue;
    std::vector<std::string> cells;
    std::stringstream row(Trim(line).substr(1));
    for (std::string cell; std::getline(row, cell, '|');) cells.push_back(Trim(cell));
    if (cells.size() < 2 || cells[0].empty() || cells[0] == "Layer" || cells[0].find_first_not_of("-: ") == std::string::npos)
      continue;  // header or separator row
    if (cells[0].find_first_not_of("0123456789") != std::string::npos) {
      out.problems.push_back(where + "layer \"" + cells[0] + "\" is not a number");
      continue;
    }
    const int layer = std::stoi(cells[0]);
    static const std::regex kFolder("`([a-z_]+)/`");
    int folders = 0;
    for (std::sregex_iterator it(cells[1].begin(), cells[1].end(), kFolder), end; it != end; ++it, ++folders) {
      const std::string folder = (*it)[1];
      if (!out.layer_of.emplace(folder, layer).second)
        out.problems.push_back(where + folder + "/ is listed twice");
    }
    if (folders == 0) out.problems.push_back(where + "no folder (`name/`) in \"" + cells[1] + "\"");
  }
  if (!seen) out.problems.push_back(doc.string() + ": no \"" + kLayersBegin + "\" table");
  return out;
}

std::string FolderOf(const std::string& path_under_src) {
  const size_t slash = path_under_src.find('/');
  return slash == std::string::npos ? "" : path_under_src.substr(0, slash);
}

struct Include {
  std::string from, to;  // paths under src/
  long line = 0;
};

// Every problem of the tree at `root` (its src/ and docs/architecture.md),
// one line each; empty when the includes follow the layers.
std::vector<std::string> CheckLayering(const fs::path& root) {
  const fs::path src = root / "src";
  Layers layers = ReadLayers(root / "docs" / "architecture.md");
  std::vector<std::string> problems = layers.problems;

  std::vector<std::string> files;
  for (const auto& entry : fs::recursive_directory_iterator(src)) {
    const std::string ext = entry.path().extension().string();
    if (entry.is_regular_file() && (ext == ".h" || ext == ".cc"))
      files.push_back(fs::relative(entry.path(), src).generic_string());
  }
  std::sort(files.begin(), files.end());

  std::set<std::string> folders;
  for (const std::string& f : files) {
    const std::string folder = FolderOf(f);
    if (folder.empty()) {
      problems.push_back("src/" + f + ": a source file outside every folder of the layers");
    } else if (folders.insert(folder).second && !layers.layer_of.count(folder)) {
      problems.push_back("src/" + f + ": its folder " + folder + "/ is in no layer of docs/architecture.md");
    }
  }
  for (const auto& [folder, layer] : layers.layer_of)
    if (!folders.count(folder))
      problems.push_back("docs/architecture.md: layer " + std::to_string(layer) + " lists " + folder +
                         "/, which src/ does not have");

  static const std::regex kInclude(R"(^\s*#\s*include\s*"([^"]+)\")");
  std::vector<Include> includes;
  for (const std::string& f : files) {
    std::ifstream in(src / f);
    std::string line;
    long number = 0;
    while (std::getline(in, line)) {
      ++number;
      std::smatch m;
      if (!std::regex_search(line, m, kInclude)) continue;
      const std::string to = m[1];
      if (!fs::is_regular_file(src / to)) {
        problems.push_back("src/" + f + ":" + std::to_string(number) + ": #include \"" + to +
                           "\" names no file under src/");
        continue;
      }
      includes.push_back({f, fs::path(to).lexically_normal().generic_string(), number});
    }
  }

  // The order: a folder includes only its own files and those of lower layers.
  for (const Include& inc : includes) {
    const std::string a = FolderOf(inc.from), b = FolderOf(inc.to);
    if (a == b || !layers.layer_of.count(a) || !layers.layer_of.count(b)) continue;
    const int la = layers.layer_of.at(a), lb = layers.layer_of.at(b);
    if (lb < la) continue;
    problems.push_back("src/" + inc.from + ":" + std::to_string(inc.line) + ": #include \"" + inc.to + "\": " + a +
                       "/ (layer " + std::to_string(la) + ") may not include " + b + "/ (layer " +
                       std::to_string(lb) + (lb == la ? "), a peer of its layer" : "), a layer above it"));
  }

  // Cycles, between folders and between files: a depth-first search that
  // reports each cycle it closes, as the path around it.
  const auto cycles = [&problems](const std::map<std::string, std::set<std::string>>& graph, const std::string& what,
                                  const std::function<std::string(const std::string&)>& name) {
    std::map<std::string, int> state;  // 0 unseen, 1 on the stack, 2 done
    std::vector<std::string> stack;
    std::function<void(const std::string&)> visit = [&](const std::string& node) {
      state[node] = 1;
      stack.push_back(node);
      if (const auto it = graph.find(node); it != graph.end()) {
        for (const std::string& next : it->second) {
          if (state[next] == 1) {
            std::string loop;
            for (auto s = std::find(stack.begin(), stack.end(), next); s != stack.end(); ++s) loop += name(*s) + " -> ";
            problems.push_back("a cycle of " + what + ": " + loop + name(next));
          } else if (state[next] == 0) {
            visit(next);
          }
        }
      }
      stack.pop_back();
      state[node] = 2;
    };
    for (const auto& [node, edges] : graph)
      if (state[node] == 0) visit(node);
  };
  std::map<std::string, std::set<std::string>> folder_graph, file_graph;
  for (const Include& inc : includes) {
    if (FolderOf(inc.from) != FolderOf(inc.to)) folder_graph[FolderOf(inc.from)].insert(FolderOf(inc.to));
    file_graph[inc.from].insert(inc.to);
  }
  cycles(folder_graph, "folders", [](const std::string& f) { return f + "/"; });
  cycles(file_graph, "includes", [](const std::string& f) { return "src/" + f; });
  return problems;
}

std::string Joined(const std::vector<std::string>& lines) {
  std::string out;
  for (const std::string& l : lines) out += l + "\n";
  return out;
}

TEST(Layering, SourceTreeFollowsTheStatedOrder) {
  const std::vector<std::string> problems = CheckLayering(RADREG_SOURCE_DIR);
  EXPECT_TRUE(problems.empty()) << Joined(problems);
}

// A small tree under a temporary folder, to show that the checker fails.
class SyntheticTree : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() /
            ("radreg_layering_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(root_);
    Write("docs/architecture.md",
          "Text before the table.\n\n"
          "<!-- layers -->\n"
          "| Layer | Folders | Holds |\n"
          "|---|---|---|\n"
          "| 3 | `top/` | the front |\n"
          "| 2 | `left/`, `right/` | two peers |\n"
          "| 1 | `base/` | the ground |\n"
          "<!-- /layers -->\n");
    Write("src/base/base.h", "#pragma once\n");
    Write("src/left/left.h", "#include <vector>\n#include \"base/base.h\"\n");
    Write("src/right/right.h", "#include \"base/base.h\"\n");
    Write("src/top/top.cc", "#include \"left/left.h\"\n#include \"right/right.h\"\n");
  }
  void TearDown() override { fs::remove_all(root_); }
  void Write(const std::string& path, const std::string& text) {
    fs::create_directories((root_ / path).parent_path());
    std::ofstream(root_ / path) << text;
  }
  fs::path root_;
};

TEST_F(SyntheticTree, FollowingTheOrderPasses) {
  EXPECT_EQ(Joined(CheckLayering(root_)), "");
}

TEST_F(SyntheticTree, AnIncludeOfAHigherLayerFails) {
  Write("src/base/base.cc", "#include \"base/base.h\"\n\n#include \"top/top.h\"\n");
  Write("src/top/top.h", "#pragma once\n");
  EXPECT_EQ(Joined(CheckLayering(root_)),
            "src/base/base.cc:3: #include \"top/top.h\": base/ (layer 1) may not include top/ (layer 3), "
            "a layer above it\n"
            "a cycle of folders: base/ -> top/ -> left/ -> base/\n"
            "a cycle of folders: base/ -> top/ -> right/ -> base/\n");
}

TEST_F(SyntheticTree, PeersIncludingEachOtherFailAsACycle) {
  Write("src/left/left.h", "#include \"right/right.h\"\n");
  Write("src/right/right.h", "#include \"base/base.h\"\n#include \"left/left.h\"\n");
  EXPECT_EQ(Joined(CheckLayering(root_)),
            "src/left/left.h:1: #include \"right/right.h\": left/ (layer 2) may not include right/ (layer 2), "
            "a peer of its layer\n"
            "src/right/right.h:2: #include \"left/left.h\": right/ (layer 2) may not include left/ (layer 2), "
            "a peer of its layer\n"
            "a cycle of folders: left/ -> right/ -> left/\n"
            "a cycle of includes: src/left/left.h -> src/right/right.h -> src/left/left.h\n");
}

TEST_F(SyntheticTree, AnIncludeCycleInsideOneFolderFails) {
  Write("src/base/a.h", "#include \"base/b.h\"\n");
  Write("src/base/b.h", "#include \"base/base.h\"\n#include \"base/a.h\"\n");
  EXPECT_EQ(Joined(CheckLayering(root_)), "a cycle of includes: src/base/a.h -> src/base/b.h -> src/base/a.h\n");
}

TEST_F(SyntheticTree, AFolderOutsideTheTableAndAMissingFileFail) {
  Write("src/extra/extra.h", "#include \"base/nothing.h\"\n");
  EXPECT_EQ(Joined(CheckLayering(root_)),
            "src/extra/extra.h: its folder extra/ is in no layer of docs/architecture.md\n"
            "src/extra/extra.h:1: #include \"base/nothing.h\" names no file under src/\n");
}

TEST_F(SyntheticTree, ATreeWithoutTheTableFails) {
  Write("docs/architecture.md", "No table here.\n");
  const std::vector<std::string> problems = CheckLayering(root_);
  ASSERT_FALSE(problems.empty());
  EXPECT_NE(problems.front().find("no \"<!-- layers -->\" table"), std::string::npos) << Joined(problems);
}

}  // namespace
}  // namespace radreg
