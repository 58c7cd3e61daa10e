#include "io/json_util.h"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <vector>

namespace radreg {

std::string ReadTextFile(const std::string& path, size_t max_bytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(InputErrorMessage(path, 0, "", "cannot open: is a directory"));
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int error = errno;
    throw InputError(InputErrorMessage(path, 0, "", std::string("cannot open: ") + std::strerror(error)));
  }
  // Read in chunks, so that an endless file (/dev/zero, a pipe that never
  // closes) stops at the bound instead of at the end of memory.
  std::string text;
  std::vector<char> chunk(1 << 16);
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    const auto got = static_cast<size_t>(in.gcount());
    if (text.size() + got > max_bytes) {
      throw InputError(InputErrorMessage(
          path, 0, "",
          "larger than the " +
              (max_bytes % (size_t{1} << 20) == 0 ? std::to_string(max_bytes >> 20) + " MiB"
                                                 : std::to_string(max_bytes) + " bytes") +
              " a radreg JSON file may have (or endless" +
              (std::filesystem::is_regular_file(path, ec) ? std::string(")") : std::string(": not a regular file)"))));
    }
    text.append(chunk.data(), got);
  }
  if (in.bad()) throw InputError(InputErrorMessage(path, 0, "", "cannot read"));
  return text;
}

void DuplicateKeyDetector::ElementDone() {
  if (!stack_.empty() && stack_.back().array) ++stack_.back().index;
}

std::string DuplicateKeyDetector::PathTo(size_t frames) const {
  std::string path;
  for (size_t i = 0; i < frames && i < stack_.size(); ++i) {
    const Frame& f = stack_[i];
    if (f.array) {
      path += "[" + std::to_string(f.index) + "]";
    } else {
      path += (path.empty() ? "" : ".") + f.key;
    }
  }
  return path;
}

void DuplicateKeyDetector::OnEvent(int event, const std::string* key) {
  switch (event) {
    case kObjectStart:
    case kArrayStart: {
      Frame f;
      f.array = event == kArrayStart;
      stack_.push_back(std::move(f));
      break;
    }
    case kObjectEnd:
    case kArrayEnd:
      if (!stack_.empty()) stack_.pop_back();
      ElementDone();
      break;
    case kKey: {
      if (stack_.empty() || stack_.back().array || key == nullptr) break;
      Frame& top = stack_.back();
      if (!top.keys.insert(*key).second) {
        std::string path = PathTo(stack_.size() - 1);
        path += (path.empty() ? "" : ".") + *key;
        throw InputError(InputErrorMessage(source_, 0, path,
                                           "duplicate key (this object names it twice; JSON readers disagree on "
                                           "which one counts)"));
      }
      top.key = *key;
      break;
    }
    case kValue:
      ElementDone();
      break;
    default:
      break;
  }
}

long LineOfByte(const std::string& text, size_t byte) {
  const size_t end = std::min(byte, text.size());
  return 1 + static_cast<long>(std::count(text.begin(), text.begin() + static_cast<long>(end), '\n'));
}

}  // namespace radreg
