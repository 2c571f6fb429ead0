// A minimal JSON reader for the LSC's report (<out>.json): enough to read
// numbers, strings, booleans, arrays and objects, with no dependency. Throws
// std::runtime_error with the byte offset on malformed input.
#pragma once
#include <cstdlib>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace lsc::truth {

struct JsonValue {
  enum class Type { Null, Bool, Number, String, Array, Object } type = Type::Null;
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<JsonValue> array;
  std::map<std::string, JsonValue> object;

  bool IsNull() const { return type == Type::Null; }
  // Member of an object, or nullptr when absent (or this is not an object).
  const JsonValue *Find(const std::string &key) const {
    if (type != Type::Object) return nullptr;
    auto it = object.find(key);
    return it == object.end() ? nullptr : &it->second;
  }
  // A member path "a.b.c" of nested objects, or nullptr.
  const JsonValue *Path(const std::string &path) const {
    const JsonValue *v = this;
    size_t start = 0;
    while (v && start <= path.size()) {
      size_t dot = path.find('.', start);
      v = v->Find(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
      if (dot == std::string::npos) break;
      start = dot + 1;
    }
    return v;
  }
  double NumberOr(double def) const { return type == Type::Number ? number : def; }
};

class JsonParser {
 public:
  explicit JsonParser(const std::string &text) : s_(text) {}
  JsonValue Parse() {
    JsonValue v = Value();
    Space();
    if (i_ != s_.size()) Fail("trailing characters");
    return v;
  }

 private:
  [[noreturn]] void Fail(const std::string &what) const {
    throw std::runtime_error("JSON: " + what + " at byte " + std::to_string(i_));
  }
  void Space() {
    while (i_ < s_.size() && (s_[i_] == ' ' || s_[i_] == '\n' || s_[i_] == '\r' || s_[i_] == '\t')) ++i_;
  }
  bool Eat(char c) {
    Space();
    if (i_ < s_.size() && s_[i_] == c) {
      ++i_;
      return true;
    }
    return false;
  }
  void Expect(char c) {
    if (!Eat(c)) Fail(std::string("expected '") + c + "'");
  }
  bool Word(const char *w) {
    size_t n = std::char_traits<char>::length(w);
    if (s_.compare(i_, n, w) == 0) {
      i_ += n;
      return true;
    }
    return false;
  }
  std::string String() {
    Expect('"');
    std::string out;
    while (i_ < s_.size() && s_[i_] != '"') {
      char c = s_[i_++];
      if (c != '\\') {
        out += c;
        continue;
      }
      if (i_ >= s_.size()) Fail("unterminated escape");
      char e = s_[i_++];
      switch (e) {
        case 'n': out += '\n'; break;
        case 't': out += '\t'; break;
        case 'r': out += '\r'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'u': {
          if (i_ + 4 > s_.size()) Fail("short \\u escape");
          unsigned code = unsigned(std::strtoul(s_.substr(i_, 4).c_str(), nullptr, 16));
          i_ += 4;
          // Enough for the report (ASCII control characters); others as UTF-8.
          if (code < 0x80) out += char(code);
          else if (code < 0x800) out += char(0xC0 | (code >> 6)), out += char(0x80 | (code & 0x3F));
          else out += char(0xE0 | (code >> 12)), out += char(0x80 | ((code >> 6) & 0x3F)), out += char(0x80 | (code & 0x3F));
          break;
        }
        default: out += e;
      }
    }
    if (i_ >= s_.size()) Fail("unterminated string");
    ++i_;
    return out;
  }
  JsonValue Value() {
    Space();
    if (i_ >= s_.size()) Fail("unexpected end");
    JsonValue v;
    char c = s_[i_];
    if (c == '{') {
      ++i_;
      v.type = JsonValue::Type::Object;
      if (Eat('}')) return v;
      do {
        Space();
        std::string key = String();
        Expect(':');
        v.object[key] = Value();
      } while (Eat(','));
      Expect('}');
    } else if (c == '[') {
      ++i_;
      v.type = JsonValue::Type::Array;
      if (Eat(']')) return v;
      do v.array.push_back(Value());
      while (Eat(','));
      Expect(']');
    } else if (c == '"') {
      v.type = JsonValue::Type::String;
      v.string = String();
    } else if (Word("true")) {
      v.type = JsonValue::Type::Bool;
      v.boolean = true;
    } else if (Word("false")) {
      v.type = JsonValue::Type::Bool;
    } else if (Word("null")) {
    } else {
      const char *begin = s_.c_str() + i_;
      char *end = nullptr;
      v.number = std::strtod(begin, &end);
      if (end == begin) Fail("unexpected character");
      i_ += size_t(end - begin);
      v.type = JsonValue::Type::Number;
    }
    return v;
  }

  const std::string &s_;
  size_t i_ = 0;
};

inline JsonValue ParseJson(const std::string &text) { return JsonParser(text).Parse(); }

}  // namespace lsc::truth
