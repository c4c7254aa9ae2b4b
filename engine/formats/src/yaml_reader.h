// A strict reader for the project's hand-written YAML files (scene, experiment and study files),
// private to the formats libraries. It holds the rules of docs/formats.md §1: yaml-cpp builds
// the node tree, and everything else is done here by hand, because yaml-cpp 0.7 accepts
// duplicate keys, converts numbers loosely and reports problems without a key path. Each file's
// reader (scene_file.cc, experiment_file.cc) knows only its schema and its domains. Every problem
// leaves as one InputError line "<file>:<line>:<column>: <key.path>: <what>".
//
// Numbers accept exactly the YAML 1.2 core-schema decimal forms (no quotes, hex or locale);
// keys must be known (an unknown key gets a "did you mean" suggestion) and given once.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "regrasp/base/number_text.h"
#include "regrasp/base/text.h"

namespace regrasp::formats::internal {

using base::Printable;  // control characters escaped, cut: a message stays one line
/// [A-Za-z0-9._-]{1,100}, not "." or "..".
bool IsPlainName(std::string_view s);
/// What a node is, for "expected X, got Y" messages ("an empty value", "'abc'", "a mapping").
std::string Describe(const YAML::Node& node);

/// A value in the document: its node, where to point at it, and its key path.
struct YamlValue {
  YAML::Node node;
  YAML::Mark mark;
  std::string path;
};

class YamlReader;

/// A mapping whose keys were checked: every key a plain scalar, known and given once.
class YamlMap {
 public:
  YamlMap(const YamlReader& reader, const YamlValue& value,
          std::span<const std::string_view> known);

  bool Has(std::string_view key) const { return Find(key) != nullptr; }
  std::optional<YamlValue> Get(std::string_view key) const;
  YamlValue Require(std::string_view key) const;
  /// Mark of the key itself (for errors about the key rather than its value).
  YAML::Mark KeyMark(std::string_view key) const;
  std::string Path(std::string_view key) const;
  const YamlValue& value() const { return value_; }

 private:
  struct Entry {
    std::string key;
    YAML::Node key_node;
    YAML::Node value_node;
  };
  const Entry* Find(std::string_view key) const;

  const YamlReader& reader_;
  YamlValue value_;
  std::vector<Entry> entries_;
};

/// Reads values of one file; `source` names it in messages.
class YamlReader {
 public:
  explicit YamlReader(std::string source) : source_(std::move(source)) {}
  const std::string& source() const { return source_; }

  [[noreturn]] void Fail(const YAML::Mark& mark, std::string_view path,
                         std::string_view what) const;
  [[noreturn]] void Fail(const YamlValue& v, std::string_view what) const {
    Fail(v.mark, v.path, what);
  }

  /// The scalar's text as written, made printable.
  std::string Text(const YamlValue& v) const;
  /// A finite number with |value| <= max_abs.
  double Number(const YamlValue& v, double max_abs) const;
  /// A number in [lo, hi].
  double NumberIn(const YamlValue& v, double lo, double hi) const;
  /// A number in (0, hi]; one beyond +-max_abs is "absurdly large" first (as in Number).
  double Positive(const YamlValue& v, double hi,
                  double max_abs = std::numeric_limits<double>::max()) const;
  /// An integral number in [lo, hi].
  std::int64_t Integer(const YamlValue& v, std::int64_t lo, std::int64_t hi) const;
  /// A non-negative integer of up to 64 bits, written as plain decimal digits (a seed).
  std::uint64_t Unsigned64(const YamlValue& v) const;
  std::string String(const YamlValue& v, std::size_t max_length = 4096) const;
  /// A String that IsPlainName.
  std::string PlainName(const YamlValue& v, std::size_t max_length = 4096) const;
  /// One of `choices`; otherwise an error listing them (with a "did you mean").
  std::string Choice(const YamlValue& v, std::span<const std::string_view> choices) const;
  /// The items of a list, each with its path `path[i]`.
  std::vector<YamlValue> Items(const YamlValue& v, std::string_view expected,
                               std::size_t max_items) const;
  /// Two numbers [a, b] with |value| <= max_abs; `expected` ("[x, y]") names the form in the
  /// message for anything else.
  std::pair<double, double> Pair(const YamlValue& v, std::string_view expected,
                                 double max_abs) const;
  /// [lo, hi]: two numbers with |value| <= max_abs and lo <= hi (lo < hi when `strict`).
  std::pair<double, double> Range(const YamlValue& v, double max_abs, bool strict = false) const;

 private:
  std::string source_;
};

/// Suggestion for an unknown word: the closest of `known` within edit distance 2, if any.
std::optional<std::string_view> Closest(std::string_view word,
                                        std::span<const std::string_view> known);

/// Parses `text` as exactly one YAML document (UTF-8 text checked first) whose top level is a
/// mapping starting with `format: <format>`; `kind` ("scene", "experiment", "study") names the
/// file in messages ("not a regrasp experiment", "empty experiment file"), and the hint of an
/// empty file or a missing format reads "(<opener> starts with 'format: <format>')". yaml-cpp's
/// LoadAll is not used: it never returns on some malformed input. Throws InputError.
YAML::Node LoadDocument(const YamlReader& reader, std::string_view text, std::string_view format,
                        std::string_view kind, std::string_view opener = "it");

/// Runs `parse`: a yaml-cpp exception escaping from it (input yaml-cpp refused) becomes one
/// InputError line of `reader`'s file; InputError and InternalError pass unchanged; any other
/// exception is a bug and becomes an InternalError naming the file (the error tiers: a bug is
/// never reported as bad input).
template <class F>
auto Guarded(const YamlReader& reader, std::string_view kind, F&& parse) -> decltype(parse());

// Implementation detail of Guarded.
[[noreturn]] void RethrowAsInput(const YamlReader& reader, std::string_view kind);

template <class F>
auto Guarded(const YamlReader& reader, std::string_view kind, F&& parse) -> decltype(parse()) {
  try {
    return parse();
  } catch (...) {
    RethrowAsInput(reader, kind);
  }
}

}  // namespace regrasp::formats::internal
