#include "trace/wgsl_tokens.h"

#include <algorithm>

namespace rtwave {

SourcePosition positionOf(std::string_view source, size_t pos) {
  pos = std::min(pos, source.size());
  SourcePosition p;
  p.line = size_t(std::count(source.begin(), source.begin() + std::ptrdiff_t(pos), '\n')) + 1;
  const size_t lineStart = pos == 0 ? std::string_view::npos : source.rfind('\n', pos - 1);
  p.column = pos - (lineStart == std::string_view::npos ? 0 : lineStart + 1) + 1;
  return p;
}

std::string stripComments(std::string_view src) {
  std::string out(src);
  size_t nested = 0;  // block comments open
  for (size_t i = 0; i < src.size(); ++i) {
    if (nested == 0 && src.compare(i, 2, "//") == 0) {
      for (; i < src.size() && src[i] != '\n'; ++i) out[i] = ' ';
    } else if (src.compare(i, 2, "/*") == 0) {
      ++nested;
      out[i] = out[i + 1] = ' ';
      ++i;
    } else if (nested > 0 && src.compare(i, 2, "*/") == 0) {
      --nested;
      out[i] = out[i + 1] = ' ';
      ++i;
    } else if (nested > 0 && src[i] != '\n') {
      out[i] = ' ';
    }
  }
  return out;
}

std::optional<size_t> firstInvalidUtf8(std::string_view src) {
  for (size_t i = 0; i < src.size();) {
    const auto b = uint8_t(src[i]);
    size_t length = 0;
    uint32_t lowest = 0;
    if (b < 0x80) length = 1;
    else if ((b & 0xe0) == 0xc0) length = 2, lowest = 0x80;
    else if ((b & 0xf0) == 0xe0) length = 3, lowest = 0x800;
    else if ((b & 0xf8) == 0xf0) length = 4, lowest = 0x10000;
    else return i;
    if (length > src.size() - i) return i;
    uint32_t code = length == 1 ? b : b & (0x7f >> length);
    for (size_t k = 1; k < length; ++k) {
      const auto c = uint8_t(src[i + k]);
      if ((c & 0xc0) != 0x80) return i;
      code = code << 6 | (c & 0x3f);
    }
    if (code < lowest || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) return i;  // overlong, surrogate
    i += length;
  }
  return std::nullopt;
}

namespace {

bool identifierStart(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_' || uint8_t(c) >= 0x80; }
bool identifierPart(char c) { return identifierStart(c) || (c >= '0' && c <= '9'); }
bool digit(char c) { return c >= '0' && c <= '9'; }

}  // namespace

std::vector<WgslToken> tokenizeWgsl(std::string_view code) {
  std::vector<WgslToken> out;
  size_t depth = 0;
  for (size_t i = 0; i < code.size();) {
    const char c = code[i];
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f') {
      ++i;
      continue;
    }
    const size_t start = i;
    WgslToken::Kind kind = WgslToken::Kind::Symbol;
    if (identifierStart(c)) {
      kind = WgslToken::Kind::Identifier;
      while (i < code.size() && identifierPart(code[i])) ++i;
    } else if (digit(c) || (c == '.' && i + 1 < code.size() && digit(code[i + 1]))) {
      kind = WgslToken::Kind::Number;
      while (i < code.size()) {
        const char d = code[i];
        const bool exponentSign = (d == '+' || d == '-') && i > start && (code[i - 1] == 'e' || code[i - 1] == 'E' ||
                                                                         code[i - 1] == 'p' || code[i - 1] == 'P');
        if (!(identifierPart(d) || d == '.' || exponentSign)) break;
        ++i;
      }
    } else {
      i += code.compare(i, 2, "->") == 0 ? 2 : 1;
    }
    if (c == '}' && depth > 0) --depth;
    out.push_back({kind, code.substr(start, i - start), start, depth});
    if (c == '{') ++depth;
  }
  return out;
}

std::optional<BracketProblem> unbalancedBracket(const std::vector<WgslToken>& tokens) {
  std::vector<size_t> open;  // token indices
  for (size_t i = 0; i < tokens.size(); ++i) {
    const std::string_view t = tokens[i].text;
    if (t == "(" || t == "[" || t == "{") {
      open.push_back(i);
    } else if (t == ")" || t == "]" || t == "}") {
      const char opener = t == ")" ? '(' : t == "]" ? '[' : '{';
      if (open.empty()) return BracketProblem{tokens[i].pos, "'" + std::string(t) + "' closes nothing: there is no '" + opener + "' open"};
      const WgslToken& o = tokens[open.back()];
      if (o.text[0] != opener)
        return BracketProblem{tokens[i].pos, "'" + std::string(t) + "' does not match the '" + std::string(o.text) + "'", o.pos};
      open.pop_back();
    }
  }
  if (!open.empty()) {
    const WgslToken& o = tokens[open.back()];
    return BracketProblem{o.pos, "this '" + std::string(o.text) + "' is never closed"};
  }
  return std::nullopt;
}

size_t skipBracketed(const std::vector<WgslToken>& tokens, size_t open) {
  if (open >= tokens.size()) return tokens.size();
  const std::string_view first = tokens[open].text;
  const std::string_view close = first == "(" ? ")" : first == "[" ? "]" : first == "{" ? "}" : ">";
  size_t depth = 0;
  for (size_t i = open; i < tokens.size(); ++i) {
    const std::string_view t = tokens[i].text;
    if (t == first) ++depth;
    else if (t == close && --depth == 0) return i + 1;
    else if (first == "<" && (t == ";" || t == "{" || t == "=")) return tokens.size();  // not a template list
  }
  return tokens.size();
}

}  // namespace rtwave
