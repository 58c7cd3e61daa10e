// Key-path access to parsed JSON for radreg's JSON readers (SPEC §5.2,
// §5.3, §5.5). A JsonNode is a value together with the file it came from
// and its key path, so that every error names both, e.g.
//   problems/p.json: radars[1].noise.range_m: must be a number >= 0, got -3
// Templated on the nlohmann JSON type (nlohmann::json, whose objects are
// sorted by key, or nlohmann::ordered_json, which keeps the file's order).
#ifndef RADREG_IO_JSON_UTIL_H_
#define RADREG_IO_JSON_UTIL_H_

#include <array>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/csv_util.h"
#include "util/input_error.h"

namespace radreg {

// The largest JSON file radreg reads: 256 MiB. Sensors, problem, truth and
// study files are kilobytes; a report's covariance grows as the square of
// its parameters (~20 bytes a number), 256 MiB holding ~3500 parameters
// (500 radars). A larger file, or an endless one (/dev/zero, a pipe), is
// refused once this many bytes have been read, before memory runs out.
constexpr size_t kMaxJsonFileBytes = size_t{256} << 20;

// The text of a file; InputError "<path>: cannot open: <reason>" if it
// cannot be read, "<path>: larger than the <n> MiB a radreg JSON file may
// have" once more than max_bytes have been read.
std::string ReadTextFile(const std::string& path, size_t max_bytes = kMaxJsonFileBytes);

// A key that SPEC §5.2 exempts from the unknown-key rule: "description"
// and any key beginning with "_" (comments).
inline bool IsCommentKey(const std::string& key) { return key == "description" || (!key.empty() && key[0] == '_'); }

// Tracks the key path of nlohmann's parser callback events and throws
// InputError "<source>: <key path>: duplicate key ..." for a key that an
// object already has (nlohmann keeps the last one silently).
class DuplicateKeyDetector {
 public:
  explicit DuplicateKeyDetector(std::string source) : source_(std::move(source)) {}

  // nlohmann's parse_event_t as an int (the enum is per basic_json type);
  // `key` is the parsed key for a key event.
  enum Event { kObjectStart = 0, kObjectEnd = 1, kArrayStart = 2, kArrayEnd = 3, kKey = 4, kValue = 5 };
  void OnEvent(int event, const std::string* key);

 private:
  struct Frame {
    bool array = false;
    size_t index = 0;     // array: the element being read
    std::string key;      // object: the member being read
    std::set<std::string> keys;
  };
  std::string PathTo(size_t frames) const;  // the path through the first `frames` frames
  void ElementDone();

  std::string source_;
  std::vector<Frame> stack_;
};

// 1-based line of byte offset `byte` (0-based) in `text`.
long LineOfByte(const std::string& text, size_t byte);

// Parses a JSON file. Malformed JSON: InputError
// "<path>:<line>: invalid JSON at byte <n>: <nlohmann's reason>".
template <typename Json = nlohmann::json>
Json ParseJsonFile(const std::string& path) {
  const std::string text = ReadTextFile(path);
  DuplicateKeyDetector duplicates(path);
  typename Json::parser_callback_t callback = [&duplicates](int /*depth*/, typename Json::parse_event_t event,
                                                            Json& parsed) {
    const int e = static_cast<int>(event);
    if (e == DuplicateKeyDetector::kKey) {
      const std::string key = parsed.template get<std::string>();
      duplicates.OnEvent(e, &key);
    } else {
      duplicates.OnEvent(e, nullptr);
    }
    return true;
  };
  try {
    return Json::parse(text, callback);
  } catch (const nlohmann::json::parse_error& e) {
    // e.byte is 1-based: the byte just read when the error was found.
    const size_t byte = e.byte == 0 ? 0 : static_cast<size_t>(e.byte - 1);
    std::string reason = e.what();
    const size_t pos = reason.find("] ");
    if (reason.rfind("[json.exception", 0) == 0 && pos != std::string::npos) reason = reason.substr(pos + 2);
    throw InputError(InputErrorMessage(path, LineOfByte(text, byte), "",
                                       "invalid JSON at byte " + std::to_string(e.byte) + ": " + reason));
  } catch (const nlohmann::json::out_of_range& e) {
    // A number beyond the range of a double (out_of_range.406, "number
    // overflow parsing '1e999'"). It carries no position: find the number.
    std::string reason = e.what();
    const size_t pos = reason.find("] ");
    if (reason.rfind("[json.exception", 0) == 0 && pos != std::string::npos) reason = reason.substr(pos + 2);
    long line = 0;
    const size_t open = reason.find('\''), close = reason.rfind('\'');
    if (open != std::string::npos && close > open + 1) {
      const size_t at = text.find(reason.substr(open + 1, close - open - 1));
      if (at != std::string::npos) line = LineOfByte(text, at);
    }
    throw InputError(InputErrorMessage(path, line, "", "invalid JSON: " + reason + " (beyond the range of a double)"));
  }
}

// A short description of a value for messages: scalars as JSON text
// (strings quoted, shortened), arrays and objects by kind.
template <typename Json>
std::string DescribeJson(const Json& v) {
  if (v.is_object()) return "an object";
  if (v.is_array()) return "an array";
  if (v.is_string()) return Quoted(v.template get<std::string>());
  if (v.is_number_float() && !std::isfinite(v.template get<double>())) {
    return std::isnan(v.template get<double>()) ? "nan" : (v.template get<double>() > 0 ? "inf" : "-inf");
  }
  return v.dump();  // null, true, false, numbers
}

template <typename Json>
class BasicJsonNode {
 public:
  BasicJsonNode(const Json& value, std::string source, std::string path)
      : value_(&value), source_(std::move(source)), path_(std::move(path)) {}

  const Json& value() const { return *value_; }
  const std::string& source() const { return source_; }
  const std::string& path() const { return path_; }

  // Throws InputError "<source>: <path>: <what>".
  [[noreturn]] void Fail(const std::string& what) const {
    throw InputError(InputErrorMessage(source_, 0, path_, what));
  }
  [[noreturn]] void FailGot(const std::string& must) const { Fail(must + ", got " + DescribeJson(*value_)); }

  const BasicJsonNode& RequireObject() const {
    if (!value_->is_object()) FailGot("must be an object");
    return *this;
  }
  const BasicJsonNode& RequireArray() const {
    if (!value_->is_array()) FailGot("must be an array");
    return *this;
  }

  bool Has(const std::string& key) const {
    RequireObject();
    return value_->contains(key);
  }
  // A key that must be there ("missing required key" otherwise).
  BasicJsonNode operator[](const std::string& key) const {
    RequireObject();
    const auto it = value_->find(key);
    if (it == value_->end()) BasicJsonNode(*value_, source_, Child(key)).Fail("missing required key");
    return BasicJsonNode(*it, source_, Child(key));
  }
  // A key that may be absent (std::nullopt). Present as null is returned
  // as a node holding null; the getters below reject it.
  std::optional<BasicJsonNode> Optional(const std::string& key) const {
    RequireObject();
    const auto it = value_->find(key);
    if (it == value_->end()) return std::nullopt;
    return BasicJsonNode(*it, source_, Child(key));
  }

  size_t Size() const {
    RequireArray();
    return value_->size();
  }
  BasicJsonNode operator[](size_t i) const {
    RequireArray();
    return BasicJsonNode(value_->at(i), source_, path_ + "[" + std::to_string(i) + "]");
  }
  // The node of an object's member, for iterating: node.Member(it.key()).
  BasicJsonNode Member(const std::string& key, const Json& value) const {
    return BasicJsonNode(value, source_, Child(key));
  }

  bool IsNull() const { return value_->is_null(); }

  // An object whose keys are all in `known`, or comment keys (IsCommentKey);
  // otherwise "<path>.<key>: unknown key (known: a, b, ...)" (SPEC §5.2).
  const BasicJsonNode& OnlyKeys(std::initializer_list<const char*> known) const {
    return OnlyKeys(std::vector<std::string>(known.begin(), known.end()));
  }
  const BasicJsonNode& OnlyKeys(const std::vector<std::string>& known) const {
    RequireObject();
    for (auto it = value_->begin(); it != value_->end(); ++it) {
      if (IsCommentKey(it.key())) continue;
      bool found = false;
      for (const std::string& k : known) found = found || k == it.key();
      if (found) continue;
      std::string list;
      for (const std::string& k : known) list += (list.empty() ? "" : ", ") + k;
      Member(it.key(), it.value())
          .Fail("unknown key (known here: " + list + "; \"description\" and keys beginning with \"_\" are "
                "comments)");
    }
    return *this;
  }

  // A finite number with lo <= |x| <= hi (lo may be 0: then x may be 0),
  // for values whose magnitude has a meaning in its unit: `why` says which
  // (e.g. "m: a range noise beyond this means nothing, below it its square
  // leaves the solver's arithmetic").
  // Messages: "must be > 0: a number in [lo, hi] <unit> (<why>), got x" or
  // "must be a number in [-hi, hi] <unit> (<why>), got x"; a value that is
  // no finite number gets Number()'s message.
  double Magnitude(double lo, double hi, const std::string& unit, const std::string& why) const {
    const double x = Number();
    const std::string in_unit = unit.empty() ? "" : " " + unit;
    if (lo > 0.0 && !(x >= lo && x <= hi)) {
      FailGot("must be > 0: a number in [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]" + in_unit + " (" +
              why + ")");
    }
    if (lo <= 0.0 && !(std::abs(x) <= hi)) {
      FailGot("must be a number in [-" + FormatNumber(hi) + ", " + FormatNumber(hi) + "]" + in_unit + " (" + why +
              ")");
    }
    return x;
  }

  double Number() const {
    if (!value_->is_number()) FailGot("must be a number");
    const double x = value_->template get<double>();
    if (!std::isfinite(x)) FailGot("must be a finite number");
    return x;
  }
  double NonNegative() const {
    const double x = NumberOr("must be a number >= 0");
    if (!(x >= 0.0)) FailGot("must be a number >= 0");
    return x;
  }
  double Positive() const {
    const double x = NumberOr("must be a number > 0");
    if (!(x > 0.0)) FailGot("must be a number > 0");
    return x;
  }
  // A finite number within [lo, hi].
  double InRange(double lo, double hi) const {
    const std::string must = "must be a number in [" + FormatNumber(lo) + ", " + FormatNumber(hi) + "]";
    const double x = NumberOr(must);
    if (!(x >= lo && x <= hi)) FailGot(must);
    return x;
  }
  // An integer >= minimum (a float with an integral value is accepted).
  long long Integer(long long minimum) const {
    const std::string must = "must be an integer >= " + std::to_string(minimum);
    if (!value_->is_number()) FailGot(must);
    long long n = 0;
    if (value_->is_number_unsigned()) {
      const auto u = value_->template get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(INT64_MAX)) FailGot(must + " (and at most 2^63 - 1)");
      n = static_cast<long long>(u);
    } else if (value_->is_number_integer()) {
      n = value_->template get<long long>();
    } else {
      const double x = value_->template get<double>();
      if (!std::isfinite(x) || std::floor(x) != x || std::abs(x) > 9.0e15) FailGot(must);
      n = static_cast<long long>(x);
    }
    if (n < minimum) FailGot(must);
    return n;
  }
  // An unsigned 64-bit integer (a float with an integral value below 2^53
  // is accepted).
  std::uint64_t Unsigned64() const {
    const std::string must = "must be an integer in [0, 2^64 - 1]";
    if (value_->is_number_unsigned()) return value_->template get<std::uint64_t>();
    if (value_->is_number_integer()) {
      const long long n = value_->template get<long long>();
      if (n < 0) FailGot(must);
      return static_cast<std::uint64_t>(n);
    }
    if (value_->is_number_float()) {
      const double x = value_->template get<double>();
      if (std::isfinite(x) && std::floor(x) == x && x >= 0.0 && x <= 9007199254740992.0) {
        return static_cast<std::uint64_t>(x);
      }
    }
    FailGot(must);
  }
  bool Bool() const {
    if (!value_->is_boolean()) FailGot("must be true or false");
    return value_->template get<bool>();
  }
  std::string String() const {
    if (!value_->is_string()) FailGot("must be a string");
    return value_->template get<std::string>();
  }
  std::string Identifier() const {
    const std::string s = String();
    if (!IsIdentifier(s)) FailGot("must be an identifier ([A-Za-z0-9_.-]+)");
    return s;
  }
  std::string TargetId() const {
    const std::string s = String();
    if (!IsTargetId(s)) FailGot("must be an identifier ([A-Za-z0-9_.:-]+)");
    return s;
  }
  // An array of exactly N finite numbers; each must also be >= 0 if
  // `non_negative`.
  template <size_t N>
  std::array<double, N> Numbers(bool non_negative = false) const {
    const std::string must = "must be an array of " + std::to_string(N) + " numbers";
    if (!value_->is_array() || value_->size() != N) FailGot(must);
    std::array<double, N> a{};
    for (size_t i = 0; i < N; ++i) a[i] = non_negative ? (*this)[i].NonNegative() : (*this)[i].Number();
    return a;
  }

 private:
  std::string Child(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  double NumberOr(const std::string& must) const {
    if (!value_->is_number() || !std::isfinite(value_->template get<double>())) FailGot(must);
    return value_->template get<double>();
  }
  static std::string FormatNumber(double x) { return FormatDouble(x); }

  const Json* value_;
  std::string source_;
  std::string path_;
};

using JsonNode = BasicJsonNode<nlohmann::json>;
using OrderedJsonNode = BasicJsonNode<nlohmann::ordered_json>;

}  // namespace radreg

#endif  // RADREG_IO_JSON_UTIL_H_
