#include "regrasp/base/text.h"

namespace regrasp::base {

std::string OneLine(std::string_view text) {
  std::string out;
  bool pending_space = false;
  for (char ch : text) {
    if (ch == '\n' || ch == '\r') {
      pending_space = !out.empty();
      continue;
    }
    if (pending_space) {
      if (out.back() != ' ') out += ' ';
      pending_space = false;
    }
    out += ch;
  }
  while (!out.empty() && out.back() == ' ') out.pop_back();
  return out;
}

bool AppendControlEscape(unsigned char c, std::string& out) {
  if (c == '\n') {
    out += "\\n";
  } else if (c == '\t') {
    out += "\\t";
  } else if (c == '\r') {
    out += "\\r";
  } else if (c < 0x20 || c == 0x7f) {
    static constexpr char kHex[] = "0123456789abcdef";
    out += "\\x";
    out += kHex[c >> 4];
    out += kHex[c & 15];
  } else {
    return false;
  }
  return true;
}

std::size_t AppendUnicodeBreakEscape(std::string_view text, std::size_t at, std::string& out) {
  const std::string_view rest = text.substr(at);
  if (rest.substr(0, 2) == "\xc2\x85") {
    out += "\\u0085";
    return 2;
  }
  if (rest.substr(0, 3) == "\xe2\x80\xa8") {
    out += "\\u2028";
    return 3;
  }
  if (rest.substr(0, 3) == "\xe2\x80\xa9") {
    out += "\\u2029";
    return 3;
  }
  return 0;
}

std::string Printable(std::string_view text, std::size_t max_chars) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    if (i >= max_chars) {
      out += "...";
      break;
    }
    if (const std::size_t n = AppendUnicodeBreakEscape(text, i, out)) {
      i += n;
      continue;
    }
    if (!AppendControlEscape(static_cast<unsigned char>(text[i]), out)) out += text[i];
    ++i;
  }
  return out;
}

}  // namespace regrasp::base
