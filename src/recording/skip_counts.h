// What a recording reader left out, and why: a count per reason, with the
// first message of each reason (file, byte offset or line, field), so that
// nothing is skipped silently (SPEC §7: `import.json` "skipped").
#ifndef RADREG_RECORDING_SKIP_COUNTS_H_
#define RADREG_RECORDING_SKIP_COUNTS_H_

#include <map>
#include <string>

namespace radreg {

struct SkipCounts {
  std::map<std::string, long> counts;               // reason -> how many
  std::map<std::string, std::string> first_message;  // reason -> the first one's message

  void Add(const std::string& reason, const std::string& message, long n = 1) {
    if (n <= 0) return;
    auto it = counts.find(reason);
    if (it == counts.end()) {
      counts.emplace(reason, n);
      first_message.emplace(reason, message);
    } else {
      it->second += n;
    }
  }
  long Count(const std::string& reason) const {
    const auto it = counts.find(reason);
    return it == counts.end() ? 0 : it->second;
  }
  long Total() const {
    long n = 0;
    for (const auto& [reason, count] : counts) n += count;
    return n;
  }
  void Merge(const SkipCounts& other) {
    for (const auto& [reason, count] : other.counts) Add(reason, other.first_message.at(reason), count);
  }
};

}  // namespace radreg

#endif  // RADREG_RECORDING_SKIP_COUNTS_H_
