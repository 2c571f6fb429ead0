#include "parser/tokenizer.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cctype>
#include <cstring>

namespace lsc {

namespace {

inline bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\v' || c == '\f'; }
// A bare word ends at whitespace, a quote, a bracket or a comment start.
// (pbrt-v3 lets '#' continue a bare word; treating it as a comment start is
// what every scene writer expects and never changes a valid scene's meaning.)
inline bool EndsWord(char c) { return IsSpace(c) || c == '"' || c == '[' || c == ']' || c == '#'; }

}  // namespace

Tokenizer::Tokenizer(std::string_view text, int fileIndex) : text_(text), file_(fileIndex) {}

SourceSpan Tokenizer::SpanAt(size_t begin, size_t end, int line, size_t lineStart) const {
  SourceSpan s;
  s.file = file_;
  s.begin = uint32_t(begin);
  s.end = uint32_t(end);
  s.line = line;
  s.column = int(begin - lineStart) + 1;
  return s;
}

SourceSpan Tokenizer::EndSpan() const {
  // Compute line/column of the end without disturbing the scan state.
  size_t p = pos_;
  int line = line_;
  size_t ls = lineStart_;
  for (; p < text_.size(); ++p)
    if (text_[p] == '\n') { ++line; ls = p + 1; }
  return SpanAt(text_.size(), text_.size(), line, ls);
}

void Tokenizer::SkipWhitespaceAndComments() {
  const size_t n = text_.size();
  while (pos_ < n) {
    char c = text_[pos_];
    if (c == '\n') {
      ++pos_;
      ++line_;
      lineStart_ = pos_;
    } else if (IsSpace(c)) {
      ++pos_;
    } else if (c == '#') {
      const void *nl = std::memchr(text_.data() + pos_, '\n', n - pos_);
      pos_ = nl ? size_t(static_cast<const char *>(nl) - text_.data()) : n;
    } else {
      break;
    }
  }
}

void Tokenizer::Rebind(std::string_view text) {
  text_ = text;
  if (havePushedBack_ && pushedBack_.kind != Token::Kind::EndOfFile)
    pushedBack_.text = text_.substr(pushedBack_.span.begin, pushedBack_.span.end - pushedBack_.span.begin);
}

size_t Tokenizer::CountWordsAhead() const {
  size_t count = 0;
  bool inWord = false;
  for (size_t p = pos_; p < text_.size(); ++p) {
    char c = text_[p];
    if (c == ']' || c == '"' || c == '#' || c == '[') break;
    bool ws = IsSpace(c);
    if (!ws && !inWord) ++count;
    inWord = !ws;
  }
  return count;
}

void Tokenizer::Unget(const Token &t) {
  pushedBack_ = t;
  havePushedBack_ = true;
}

Token Tokenizer::Next() {
  if (havePushedBack_) {
    havePushedBack_ = false;
    return pushedBack_;
  }
  SkipWhitespaceAndComments();
  Token t;
  const size_t n = text_.size();
  if (pos_ >= n) {
    t.kind = Token::Kind::EndOfFile;
    t.span = SpanAt(n, n, line_, lineStart_);
    return t;
  }
  const size_t begin = pos_;
  const int line = line_;
  const size_t lineStart = lineStart_;
  char c = text_[pos_];
  if (c == '[' || c == ']') {
    ++pos_;
    t.kind = c == '[' ? Token::Kind::LBracket : Token::Kind::RBracket;
  } else if (c == '"') {
    t.kind = Token::Kind::String;
    ++pos_;
    bool closed = false;
    while (pos_ < n) {
      char d = text_[pos_];
      if (d == '"') {
        ++pos_;
        closed = true;
        break;
      } else if (d == '\\') {
        t.hasEscapes = true;
        pos_ += 1;
        if (pos_ < n) {
          if (text_[pos_] == '\n') { ++line_; lineStart_ = pos_ + 1; }
          ++pos_;
        }
      } else {
        if (d == '\n') { ++line_; lineStart_ = pos_ + 1; }
        ++pos_;
      }
    }
    t.text = text_.substr(begin, pos_ - begin);
    t.span = SpanAt(begin, pos_, line, lineStart);
    if (!closed) throw TokenError{"unterminated string", t};
    if (t.hasEscapes) {
      std::string tmp;
      size_t bad = 0;
      if (!DecodeString(t.RawContents(), &tmp, &bad)) {
        Token e;
        e.kind = Token::Kind::Word;
        size_t off = begin + 1 + bad;
        e.text = text_.substr(off, std::min<size_t>(2, n - off));
        e.span = SpanAt(off, off + e.text.size(), line, lineStart);
        // The escape may be on a later line of a multi-line string.
        int l = line;
        size_t ls = lineStart;
        for (size_t p = begin; p < off; ++p)
          if (text_[p] == '\n') { ++l; ls = p + 1; }
        e.span = SpanAt(off, off + e.text.size(), l, ls);
        throw TokenError{"unknown escape sequence in string", e};
      }
    }
    return t;
  } else {
    t.kind = Token::Kind::Word;
    ++pos_;
    while (pos_ < n && !EndsWord(text_[pos_])) ++pos_;
  }
  t.text = text_.substr(begin, pos_ - begin);
  t.span = SpanAt(begin, pos_, line, lineStart);
  return t;
}

bool DecodeString(std::string_view raw, std::string *out, size_t *badOffset) {
  out->clear();
  out->reserve(raw.size());
  for (size_t i = 0; i < raw.size(); ++i) {
    char c = raw[i];
    if (c != '\\') {
      out->push_back(c);
      continue;
    }
    if (i + 1 >= raw.size()) {
      if (badOffset) *badOffset = i;
      return false;
    }
    char e = raw[++i];
    switch (e) {
      case 'b': out->push_back('\b'); break;
      case 'f': out->push_back('\f'); break;
      case 'n': out->push_back('\n'); break;
      case 'r': out->push_back('\r'); break;
      case 't': out->push_back('\t'); break;
      case '\\': out->push_back('\\'); break;
      case '\'': out->push_back('\''); break;
      case '"': out->push_back('"'); break;
      default:
        if (badOffset) *badOffset = i - 1;
        return false;
    }
  }
  return true;
}

std::string StringValue(const Token &t) {
  std::string_view raw = t.RawContents();
  if (!t.hasEscapes) return std::string(raw);
  std::string s;
  DecodeString(raw, &s, nullptr);
  return s;
}

bool IsIntegerLiteral(std::string_view w) {
  size_t i = 0;
  if (i < w.size() && (w[i] == '+' || w[i] == '-')) ++i;
  if (i >= w.size()) return false;
  for (; i < w.size(); ++i)
    if (w[i] < '0' || w[i] > '9') return false;
  return true;
}

bool ParseNumber(std::string_view w, double *value) {
  if (w.empty()) return false;
  size_t i = 0;
  bool neg = false;
  if (w[0] == '+' || w[0] == '-') {
    neg = w[0] == '-';
    i = 1;
  }
  if (i >= w.size()) return false;
  char c = w[i];
  if (!((c >= '0' && c <= '9') || c == '.')) return false;  // no inf/nan words
  std::string_view body = w.substr(i);
  double v = 0;
  if (body.size() > 1 && body[0] == '0' && (body[1] == 'x' || body[1] == 'X')) {
    // Hex float: strtod needs a NUL-terminated copy; rare, so copying is fine.
    std::string tmp(body);
    char *end = nullptr;
    v = std::strtod(tmp.c_str(), &end);
    if (end != tmp.c_str() + tmp.size() || tmp.size() < 3) return false;
    // strtod accepts "0x" followed by nothing as 0 consumed "0": guarded above.
    if (!(std::isxdigit(static_cast<unsigned char>(tmp[2])) || tmp[2] == '.')) return false;
  } else {
    auto r = std::from_chars(body.data(), body.data() + body.size(), v, std::chars_format::general);
    if (r.ec != std::errc() || r.ptr != body.data() + body.size()) return false;
  }
  if (!std::isfinite(v)) return false;
  *value = neg ? -v : v;
  return true;
}

std::string TokenDisplay(const Token &t) {
  if (t.kind == Token::Kind::EndOfFile) return "end of file";
  constexpr size_t kMax = 48;
  std::string s;
  std::string_view v = t.text;
  bool truncated = v.size() > kMax;
  if (truncated) v = v.substr(0, kMax);
  for (unsigned char c : v) {
    if (c >= 0x20 && c < 0x7f) {
      s.push_back(char(c));
    } else if (c == '\n') {
      s += "\\n";
    } else if (c == '\t') {
      s += "\\t";
    } else {
      static const char *hex = "0123456789abcdef";
      s += "\\x";
      s.push_back(hex[c >> 4]);
      s.push_back(hex[c & 15]);
    }
  }
  if (truncated) s += "...";
  return s;
}

}  // namespace lsc
