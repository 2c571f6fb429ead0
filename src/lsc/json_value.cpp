#include "lsc/json_value.h"

#include <cerrno>
#include <cstdlib>

namespace lsc {

const JsonValue *JsonValue::Find(const std::string &key) const {
  if (kind != Kind::Object) return nullptr;
  const JsonValue *found = nullptr;
  for (const auto &[k, v] : members)
    if (k == key) found = &v;
  return found;
}

namespace {

class Reader {
 public:
  Reader(const std::string &text, const std::string &name) : s_(text), name_(name) {}

  JsonValue Document() {
    JsonValue v = Value(0);
    Space();
    if (i_ < s_.size()) Fail("unexpected text after the JSON value");
    return v;
  }

 private:
  const std::string &s_;
  const std::string &name_;
  size_t i_ = 0;
  int line_ = 1;
  size_t lineStart_ = 0;

  [[noreturn]] void Fail(const std::string &what) const {
    throw JsonError(name_ + ":" + std::to_string(line_) + ":" + std::to_string(i_ - lineStart_ + 1) +
                    ": error: " + what);
  }
  void Space() {
    while (i_ < s_.size()) {
      char c = s_[i_];
      if (c == '\n') {
        ++i_;
        ++line_;
        lineStart_ = i_;
      } else if (c == ' ' || c == '\t' || c == '\r') {
        ++i_;
      } else {
        break;
      }
    }
  }
  bool Literal(const char *word) {
    size_t n = 0;
    while (word[n]) ++n;
    if (s_.compare(i_, n, word) != 0) return false;
    i_ += n;
    return true;
  }
  static void AppendUtf8(std::string *o, uint32_t cp) {
    if (cp < 0x80) {
      *o += char(cp);
    } else if (cp < 0x800) {
      *o += char(0xC0 | (cp >> 6));
      *o += char(0x80 | (cp & 0x3F));
    } else if (cp < 0x10000) {
      *o += char(0xE0 | (cp >> 12));
      *o += char(0x80 | ((cp >> 6) & 0x3F));
      *o += char(0x80 | (cp & 0x3F));
    } else {
      *o += char(0xF0 | (cp >> 18));
      *o += char(0x80 | ((cp >> 12) & 0x3F));
      *o += char(0x80 | ((cp >> 6) & 0x3F));
      *o += char(0x80 | (cp & 0x3F));
    }
  }
  uint32_t Hex4() {
    if (i_ + 4 > s_.size()) Fail("truncated \\u escape");
    uint32_t v = 0;
    for (int k = 0; k < 4; ++k) {
      char c = s_[i_++];
      v <<= 4;
      if (c >= '0' && c <= '9') v |= uint32_t(c - '0');
      else if (c >= 'a' && c <= 'f') v |= uint32_t(c - 'a' + 10);
      else if (c >= 'A' && c <= 'F') v |= uint32_t(c - 'A' + 10);
      else Fail("bad hex digit in \\u escape");
    }
    return v;
  }
  std::string String() {
    ++i_;  // opening quote
    std::string o;
    for (;;) {
      if (i_ >= s_.size()) Fail("unterminated string");
      char c = s_[i_];
      if (c == '"') {
        ++i_;
        return o;
      }
      if ((unsigned char)c < 0x20) Fail("control character in a string");
      if (c != '\\') {
        o += c;
        ++i_;
        continue;
      }
      ++i_;
      if (i_ >= s_.size()) Fail("unterminated string");
      char e = s_[i_++];
      switch (e) {
        case '"': o += '"'; break;
        case '\\': o += '\\'; break;
        case '/': o += '/'; break;
        case 'b': o += '\b'; break;
        case 'f': o += '\f'; break;
        case 'n': o += '\n'; break;
        case 'r': o += '\r'; break;
        case 't': o += '\t'; break;
        case 'u': {
          uint32_t cp = Hex4();
          if (cp >= 0xD800 && cp < 0xDC00 && s_.compare(i_, 2, "\\u") == 0) {
            i_ += 2;
            uint32_t lo = Hex4();
            if (lo >= 0xDC00 && lo < 0xE000) cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
          }
          AppendUtf8(&o, cp);
          break;
        }
        default: --i_; Fail(std::string("unknown escape \\") + e);
      }
    }
  }
  JsonValue Value(int depth) {
    if (depth > 200) Fail("nesting too deep");
    Space();
    JsonValue v;
    v.line = line_;
    v.column = int(i_ - lineStart_ + 1);
    if (i_ >= s_.size()) Fail("unexpected end of file, expected a value");
    char c = s_[i_];
    if (c == '{') {
      v.kind = JsonValue::Kind::Object;
      ++i_;
      Space();
      if (i_ < s_.size() && s_[i_] == '}') {
        ++i_;
        return v;
      }
      for (;;) {
        Space();
        if (i_ >= s_.size() || s_[i_] != '"') Fail("expected a member name in double quotes");
        std::string key = String();
        Space();
        if (i_ >= s_.size() || s_[i_] != ':') Fail("expected ':' after the member name");
        ++i_;
        v.members.emplace_back(std::move(key), Value(depth + 1));
        Space();
        if (i_ < s_.size() && s_[i_] == ',') { ++i_; continue; }
        if (i_ < s_.size() && s_[i_] == '}') { ++i_; return v; }
        Fail("expected ',' or '}' in an object");
      }
    }
    if (c == '[') {
      v.kind = JsonValue::Kind::Array;
      ++i_;
      Space();
      if (i_ < s_.size() && s_[i_] == ']') {
        ++i_;
        return v;
      }
      for (;;) {
        v.items.push_back(Value(depth + 1));
        Space();
        if (i_ < s_.size() && s_[i_] == ',') { ++i_; continue; }
        if (i_ < s_.size() && s_[i_] == ']') { ++i_; return v; }
        Fail("expected ',' or ']' in an array");
      }
    }
    if (c == '"') {
      v.kind = JsonValue::Kind::String;
      v.string = String();
      return v;
    }
    if (Literal("true")) { v.kind = JsonValue::Kind::Bool; v.boolean = true; return v; }
    if (Literal("false")) { v.kind = JsonValue::Kind::Bool; return v; }
    if (Literal("null")) return v;
    if (c == '-' || (c >= '0' && c <= '9')) {
      size_t j = i_;
      if (s_[j] == '-') ++j;
      auto digits = [&] {
        size_t k = j;
        while (j < s_.size() && s_[j] >= '0' && s_[j] <= '9') ++j;
        return j > k;
      };
      if (s_[j] == '0' && j + 1 < s_.size() && s_[j + 1] >= '0' && s_[j + 1] <= '9') Fail("malformed number (leading zero)");
      if (!digits()) Fail("malformed number");
      if (j < s_.size() && s_[j] == '.') {
        ++j;
        if (!digits()) Fail("malformed number");
      }
      if (j < s_.size() && (s_[j] == 'e' || s_[j] == 'E')) {
        ++j;
        if (j < s_.size() && (s_[j] == '+' || s_[j] == '-')) ++j;
        if (!digits()) Fail("malformed number");
      }
      std::string num = s_.substr(i_, j - i_);
      errno = 0;
      v.number = std::strtod(num.c_str(), nullptr);
      if (errno == ERANGE) Fail("number out of range");
      v.kind = JsonValue::Kind::Number;
      i_ = j;
      return v;
    }
    Fail(std::string("unexpected character '") + c + "'");
  }
};

}  // namespace

JsonValue ParseJson(const std::string &text, const std::string &name) { return Reader(text, name).Document(); }

}  // namespace lsc
