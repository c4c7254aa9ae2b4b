#include "yaml_reader.h"

#include <yaml-cpp/eventhandler.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <exception>
#include <limits>
#include <sstream>
#include <system_error>

#include "regrasp/base/check.h"
#include "regrasp/base/text.h"
#include "regrasp/base/utf8.h"

namespace regrasp::formats::internal {
namespace {

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// "an experiment", "a study".
std::string Article(std::string_view kind) {
  const bool vowel =
      !kind.empty() && std::string_view("aeiou").find(kind[0]) != std::string_view::npos;
  return (vowel ? "an " : "a ") + std::string(kind);
}

std::size_t EditDistance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + cost});
      diagonal = above;
    }
  }
  return row[b.size()];
}

enum class NumberKind { kFinite, kNonFinite, kOverflow, kNotANumber };

struct ParsedNumber {
  NumberKind kind = NumberKind::kNotANumber;
  double value = 0.0;
};

// The YAML 1.2 core-schema decimal forms, as the scene reader accepts them.
ParsedNumber ParseNumber(std::string_view text) {
  std::string_view body = text;
  bool negative = false;
  if (!body.empty() && (body[0] == '+' || body[0] == '-')) {
    negative = body[0] == '-';
    body.remove_prefix(1);
  }
  const std::string lower = Lower(body);
  if (lower == ".inf" || lower == "inf" || lower == "infinity") {
    return {NumberKind::kNonFinite, negative ? -INFINITY : INFINITY};
  }
  if ((lower == ".nan" || lower == "nan") && text.size() == body.size()) {
    return {NumberKind::kNonFinite, NAN};
  }
  std::size_t i = 0;
  std::size_t mantissa_digits = 0;
  while (i < body.size() && IsDigit(body[i])) ++i, ++mantissa_digits;
  if (i < body.size() && body[i] == '.') {
    ++i;
    while (i < body.size() && IsDigit(body[i])) ++i, ++mantissa_digits;
  }
  if (mantissa_digits == 0) return {};
  if (i < body.size() && (body[i] == 'e' || body[i] == 'E')) {
    ++i;
    if (i < body.size() && (body[i] == '+' || body[i] == '-')) ++i;
    std::size_t exponent_digits = 0;
    while (i < body.size() && IsDigit(body[i])) ++i, ++exponent_digits;
    if (exponent_digits == 0) return {};
  }
  if (i != body.size()) return {};
  double value = 0.0;
  const auto [end, ec] = std::from_chars(body.data(), body.data() + body.size(), value);
  if (ec == std::errc::result_out_of_range) {
    const auto e = lower.find('e');
    const bool underflow = e != std::string::npos && e + 1 < body.size() && body[e + 1] == '-';
    if (underflow) return {NumberKind::kFinite, 0.0};
    return {NumberKind::kOverflow, negative ? -INFINITY : INFINITY};
  }
  if (ec != std::errc() || end != body.data() + body.size()) return {};
  return {NumberKind::kFinite, negative ? -value : value};
}

// Files are UTF-8 text. yaml-cpp silently drops some control bytes and reads binary data as a
// plain scalar, so check first and say "not a text file" at the first bad byte.
void CheckText(const YamlReader& reader, std::string_view text, std::string_view kind) {
  int line = 0;
  int column = 0;
  std::size_t i = 0;
  auto fail = [&](std::string_view what) {
    YAML::Mark mark;
    mark.pos = static_cast<int>(i);
    mark.line = line;
    mark.column = column;
    reader.Fail(
        mark, "",
        "not a text file: " + std::string(what) + " (" + Article(kind) + " file is UTF-8 YAML)");
  };
  auto hex = [](unsigned char c) {
    static constexpr char kHex[] = "0123456789abcdef";
    return std::string("0x") + kHex[c >> 4] + kHex[c & 15];
  };
  while (i < text.size()) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      ++line;
      column = 0;
      ++i;
      continue;
    }
    if (c < 0x80) {
      if ((c < 0x20 && c != '\t' && c != '\r') || c == 0x7f) fail("control byte " + hex(c));
      ++column;
      ++i;
      continue;
    }
    using Problem = base::Utf8Char::Problem;
    const base::Utf8Char ch = base::DecodeUtf8(text, i);
    if (ch.problem == Problem::kBadLeadByte) fail("invalid UTF-8 byte " + hex(c));
    if (ch.problem == Problem::kTruncated) fail("truncated UTF-8 sequence");
    if (ch.problem == Problem::kBadContinuation) {
      fail("invalid UTF-8 byte " + hex(static_cast<unsigned char>(text[ch.bad_at])));
    }
    if (ch.problem == Problem::kBadSequence) fail("invalid UTF-8 sequence");
    if (ch.code >= 0x80 && ch.code <= 0x9f && ch.code != 0x85) fail("control character");
    ++column;
    i += ch.length;
  }
}

// Counts the documents through yaml-cpp's event interface. YAML::LoadAll in yaml-cpp 0.7 never
// returns on some malformed input (a stray ',' makes the parser report an empty document forever
// without consuming a character: yaml-cpp issue #1040, fixed upstream after 0.7), so stop as soon
// as a document starts where the previous one did.
class DocumentCounter : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { start_ = mark; }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}

  std::size_t Count(const YamlReader& reader, std::string_view text) {
    std::istringstream in{std::string(text)};
    YAML::Parser yaml(in);
    std::size_t count = 0;
    int previous_start = -1;
    while (yaml.HandleNextDocument(*this)) {
      if (start_.pos == previous_start || count > text.size()) {
        const auto at = static_cast<std::size_t>(std::max(start_.pos, 0));
        reader.Fail(start_, "",
                    "not valid YAML: unexpected " + (at < text.size()
                                                         ? "'" + Printable(text.substr(at, 1)) + "'"
                                                         : std::string("end of input")));
      }
      previous_start = start_.pos;
      if (count == 1) second_start_ = start_;
      ++count;
    }
    return count;
  }
  const YAML::Mark& second_start() const { return second_start_; }

 private:
  YAML::Mark start_;
  YAML::Mark second_start_;
};

}  // namespace

std::string Describe(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Null:
      return "an empty value";
    case YAML::NodeType::Scalar:
      if (node.Tag() == "!") return "the quoted string \"" + Printable(node.Scalar()) + "\"";
      return "'" + Printable(node.Scalar()) + "'";
    case YAML::NodeType::Sequence:
      return "a list of " + std::to_string(node.size()) + (node.size() == 1 ? " item" : " items");
    case YAML::NodeType::Map:
      return "a mapping";
    case YAML::NodeType::Undefined:
      break;
  }
  return "nothing";
}

bool IsPlainName(std::string_view s) {
  if (s.empty() || s.size() > 100 || s == "." || s == "..") return false;
  return std::all_of(s.begin(), s.end(), [](char ch) {
    return (ch >= 'a' && ch <= 'z') || (ch >= 'A' && ch <= 'Z') || (ch >= '0' && ch <= '9') ||
           ch == '.' || ch == '_' || ch == '-';
  });
}

std::optional<std::string_view> Closest(std::string_view word,
                                        std::span<const std::string_view> known) {
  std::optional<std::string_view> best;
  std::size_t best_distance = 3;
  for (std::string_view k : known) {
    const std::size_t d = EditDistance(Lower(word), k);
    if (d < best_distance && d < std::max(word.size(), k.size())) {
      best_distance = d;
      best = k;
    }
  }
  return best;
}

namespace {

// "unknown <what> '<word>'" with the closest of `known` as a suggestion, or all of them.
std::string Unknown(std::string_view what, std::string_view word,
                    std::span<const std::string_view> known) {
  std::string message = "unknown " + std::string(what) + " '" + Printable(word) + "'";
  if (auto best = Closest(word, known)) {
    message += " (did you mean '" + std::string(*best) + "'?)";
  } else {
    message += " (expected one of:";
    for (std::size_t i = 0; i < known.size(); ++i) {
      message += (i == 0 ? " " : ", ") + std::string(known[i]);
    }
    message += ")";
  }
  return message;
}

}  // namespace

// ----------------------------------------------------------------------------------------
// YamlMap

YamlMap::YamlMap(const YamlReader& reader, const YamlValue& value,
                 std::span<const std::string_view> known)
    : reader_(reader), value_(value) {
  if (!value.node.IsMap()) {
    reader.Fail(value, "expected a mapping (key: value pairs), got " + Describe(value.node));
  }
  for (auto it = value.node.begin(); it != value.node.end(); ++it) {
    const YAML::Node key_node = it->first;
    if (!key_node.IsScalar()) {
      reader.Fail(key_node.Mark(), value.path,
                  "keys must be plain words, got " + Describe(key_node) + " as a key");
    }
    const std::string key = key_node.Scalar();
    const std::string path = Path(Printable(key));
    if (const Entry* first = Find(key)) {
      const YAML::Mark m = first->key_node.Mark();
      reader.Fail(key_node.Mark(), path,
                  "duplicate key '" + Printable(key) + "' (first given at line " +
                      std::to_string(m.line + 1) + ", column " + std::to_string(m.column + 1) +
                      ")");
    }
    if (std::find(known.begin(), known.end(), key) == known.end()) {
      reader.Fail(key_node.Mark(), path, Unknown("key", key, known));
    }
    entries_.push_back({key, key_node, it->second});
  }
}

std::string YamlMap::Path(std::string_view key) const {
  if (value_.path.empty()) return std::string(key);
  return value_.path + "." + std::string(key);
}

const YamlMap::Entry* YamlMap::Find(std::string_view key) const {
  for (const Entry& e : entries_) {
    if (e.key == key) return &e;
  }
  return nullptr;
}

std::optional<YamlValue> YamlMap::Get(std::string_view key) const {
  const Entry* e = Find(key);
  if (e == nullptr) return std::nullopt;
  // A null value ("key:" with nothing after it) is marked at the next token; point at the key.
  const YAML::Mark mark = e->value_node.IsNull() ? e->key_node.Mark() : e->value_node.Mark();
  return YamlValue{e->value_node, mark, Path(key)};
}

YamlValue YamlMap::Require(std::string_view key) const {
  std::optional<YamlValue> v = Get(key);
  if (!v) reader_.Fail(value_.mark, Path(key), "missing required key '" + std::string(key) + "'");
  return *v;
}

YAML::Mark YamlMap::KeyMark(std::string_view key) const {
  const Entry* e = Find(key);
  return e != nullptr ? e->key_node.Mark() : value_.mark;
}

// ----------------------------------------------------------------------------------------
// YamlReader

void YamlReader::Fail(const YAML::Mark& mark, std::string_view path, std::string_view what) const {
  std::string message = Printable(source_, 4096);
  if (mark.line >= 0 && mark.column >= 0) {
    message += ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
  }
  message += ": ";
  if (!path.empty()) message += std::string(path) + ": ";
  message += what;
  throw base::InputError(base::OneLine(message));
}

std::string YamlReader::Text(const YamlValue& v) const { return Printable(v.node.Scalar()); }

double YamlReader::Number(const YamlValue& v, double max_abs) const {
  const YAML::Node& n = v.node;
  if (!n.IsScalar()) Fail(v, "expected a number, got " + Describe(n));
  const std::string& tag = n.Tag();
  if (tag == "!") {
    Fail(v, "expected a number, got " + Describe(n) + " (write numbers without quotes)");
  }
  if (tag != "?" && tag != "tag:yaml.org,2002:float" && tag != "tag:yaml.org,2002:int") {
    Fail(v, "expected a number, got a value tagged '" + Printable(tag) + "'");
  }
  const ParsedNumber p = ParseNumber(n.Scalar());
  switch (p.kind) {
    case NumberKind::kNotANumber:
      Fail(v, "expected a number, got " + Describe(n));
    case NumberKind::kNonFinite:
      Fail(v, "must be a finite number, got " + Text(v));
    case NumberKind::kOverflow:
      Fail(v, "absurdly large number (it does not even fit a double), got " + Text(v));
    case NumberKind::kFinite:
      break;
  }
  if (std::fabs(p.value) > max_abs) {
    Fail(v, "absurdly large number (|value| must be <= " + base::FormatNumber(max_abs) + "), got " +
                Text(v));
  }
  return p.value;
}

double YamlReader::NumberIn(const YamlValue& v, double lo, double hi) const {
  const double d = Number(v, std::numeric_limits<double>::max());
  if (d < lo || d > hi) {
    Fail(v, "must be in [" + base::FormatNumber(lo) + ", " + base::FormatNumber(hi) + "], got " +
                Text(v));
  }
  return d;
}

double YamlReader::Positive(const YamlValue& v, double hi, double max_abs) const {
  const double d = Number(v, max_abs);
  if (!(d > 0.0)) Fail(v, "must be > 0, got " + Text(v));
  if (d > hi) Fail(v, "must be <= " + base::FormatNumber(hi) + ", got " + Text(v));
  return d;
}

std::int64_t YamlReader::Integer(const YamlValue& v, std::int64_t lo, std::int64_t hi) const {
  const double d = Number(v, std::numeric_limits<double>::max());
  if (d != std::floor(d)) Fail(v, "must be an integer, got " + Text(v));
  if (d < static_cast<double>(lo) || d > static_cast<double>(hi)) {
    Fail(v, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " +
                Text(v));
  }
  return static_cast<std::int64_t>(d);
}

std::uint64_t YamlReader::Unsigned64(const YamlValue& v) const {
  if (!v.node.IsScalar() || v.node.Tag() == "!") {
    Fail(v, "expected a non-negative integer, got " + Describe(v.node));
  }
  const std::string& s = v.node.Scalar();
  const bool digits = !s.empty() && std::all_of(s.begin(), s.end(), IsDigit);
  std::uint64_t out = 0;
  if (digits) {
    const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
    if (ec == std::errc::result_out_of_range) {
      Fail(v, "must be an integer in [0, 18446744073709551615], got " + Text(v));
    }
    if (ec == std::errc() && end == s.data() + s.size()) return out;
  }
  Fail(v, "expected a non-negative integer (decimal digits only), got " + Describe(v.node));
}

std::string YamlReader::String(const YamlValue& v, std::size_t max_length) const {
  if (!v.node.IsScalar()) Fail(v, "expected a string, got " + Describe(v.node));
  if (v.node.Scalar().size() > max_length) {
    Fail(v, "too long: at most " + std::to_string(max_length) + " characters, got " +
                std::to_string(v.node.Scalar().size()));
  }
  return v.node.Scalar();
}

std::string YamlReader::PlainName(const YamlValue& v, std::size_t max_length) const {
  std::string s = String(v, max_length);
  if (!IsPlainName(s)) {
    Fail(v, "not a plain name: '" + Printable(s) +
                "' (use 1 to 100 of the characters A-Z a-z 0-9 . _ -, and not '.' or '..')");
  }
  return s;
}

std::string YamlReader::Choice(const YamlValue& v,
                               std::span<const std::string_view> choices) const {
  if (!v.node.IsScalar()) Fail(v, "expected a word, got " + Describe(v.node));
  const std::string& s = v.node.Scalar();
  if (std::find(choices.begin(), choices.end(), s) != choices.end()) return s;
  Fail(v, Unknown("value", s, choices));
}

std::vector<YamlValue> YamlReader::Items(const YamlValue& v, std::string_view expected,
                                         std::size_t max_items) const {
  if (!v.node.IsSequence()) {
    Fail(v, "expected " + std::string(expected) + ", got " + Describe(v.node));
  }
  if (v.node.size() > max_items) {
    Fail(v, "too many items: at most " + std::to_string(max_items) + ", got " +
                std::to_string(v.node.size()));
  }
  std::vector<YamlValue> items;
  std::size_t i = 0;
  for (auto it = v.node.begin(); it != v.node.end(); ++it, ++i) {
    const YAML::Node item = *it;
    items.push_back(
        {item, item.IsNull() ? v.mark : item.Mark(), v.path + "[" + std::to_string(i) + "]"});
  }
  return items;
}

std::pair<double, double> YamlReader::Pair(const YamlValue& v, std::string_view expected,
                                           double max_abs) const {
  if (!v.node.IsSequence() || v.node.size() != 2) {
    Fail(v,
         "expected " + std::string(expected) + " (a list of 2 numbers), got " + Describe(v.node));
  }
  const std::vector<YamlValue> items = Items(v, expected, 2);
  return {Number(items[0], max_abs), Number(items[1], max_abs)};
}

std::pair<double, double> YamlReader::Range(const YamlValue& v, double max_abs, bool strict) const {
  const auto [lo, hi] = Pair(v, "[lo, hi]", max_abs);
  const std::vector<YamlValue> items = Items(v, "[lo, hi]", 2);
  if (strict ? !(lo < hi) : !(lo <= hi)) {
    Fail(v, "reversed range: lo " + Text(items[0]) +
                (strict ? " must be < hi " : " must be <= hi ") + Text(items[1]));
  }
  return {lo, hi};
}

// ----------------------------------------------------------------------------------------
// Documents and files

YAML::Node LoadDocument(const YamlReader& reader, std::string_view text, std::string_view format,
                        std::string_view kind, std::string_view opener) {
  const std::string fmt(format);
  const std::string family = fmt.substr(0, fmt.find('/') + 1);
  const std::string what_kind(kind);
  CheckText(reader, text, kind);
  DocumentCounter counter;
  const std::size_t count = counter.Count(reader, text);
  const YAML::Node document = count == 0 ? YAML::Node() : YAML::Load(std::string(text));
  if (count == 0 || (count == 1 && document.IsNull())) {
    reader.Fail(YAML::Mark::null_mark(), "",
                "empty " + what_kind + " file: no YAML content (" + std::string(opener) +
                    " starts with 'format: " + fmt + "')");
  }
  if (count > 1) {
    reader.Fail(counter.second_start(), "",
                Article(kind) + " file holds one YAML document, found " + std::to_string(count) +
                    " (remove the extra '---' separators)");
  }
  const YamlValue root{document, document.Mark(), ""};
  if (!document.IsMap()) {
    reader.Fail(root, "not a regrasp " + what_kind + ": the YAML document is " +
                          Describe(document) +
                          ", expected a mapping that starts with 'format: " + fmt + "'");
  }
  // The format first, so that some other YAML file is called what it is rather than a file full
  // of unknown keys.
  std::optional<YamlValue> found;
  for (auto it = document.begin(); it != document.end(); ++it) {
    if (it->first.IsScalar() && it->first.Scalar() == "format") {
      found = YamlValue{it->second, it->second.IsNull() ? it->first.Mark() : it->second.Mark(),
                        "format"};
      break;
    }
  }
  if (!found) {
    reader.Fail(root.mark, "format",
                "not a regrasp " + what_kind + ": missing required key 'format' (" +
                    std::string(opener) + " starts with 'format: " + fmt + "')");
  }
  if (!found->node.IsScalar() || found->node.Scalar() != fmt) {
    const bool other_version = found->node.IsScalar() && found->node.Scalar().rfind(family, 0) == 0;
    reader.Fail(*found, std::string(other_version ? "unsupported " + what_kind + " format version"
                                                  : "not a regrasp " + what_kind) +
                            ": expected '" + fmt + "', got " + Describe(found->node));
  }
  return document;
}

void RethrowAsInput(const YamlReader& reader, std::string_view kind) {
  const std::string k(kind);
  try {
    throw;
  } catch (const base::InputError&) {
    throw;
  } catch (const YAML::ParserException& e) {
    reader.Fail(e.mark, "", "not valid YAML: " + e.msg);
  } catch (const YAML::Exception& e) {
    reader.Fail(e.mark, "", "could not read the YAML: " + e.msg);
  } catch (const base::InternalError&) {
    throw;  // a bug stays a bug (exit 2), never bad input
  } catch (const std::exception& e) {
    throw base::InternalError("a bug in regrasp while reading the " + k + " file " +
                              reader.source() + ": " + e.what());
  } catch (...) {
    throw base::InternalError("a bug in regrasp while reading the " + k + " file " +
                              reader.source() + ": unknown exception");
  }
}

}  // namespace regrasp::formats::internal
