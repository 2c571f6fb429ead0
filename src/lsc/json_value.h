// A small JSON reader for lsc's own input files (the light mixer's choice
// files): a DOM of JsonValue with the line and column of every value, so that
// errors can name "file:line:column" as the parser's do.
#pragma once
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace lsc {

class JsonError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct JsonValue {
  enum class Kind { Null, Bool, Number, String, Array, Object };
  Kind kind = Kind::Null;
  bool boolean = false;
  double number = 0;
  std::string string;
  std::vector<JsonValue> items;                    // Array
  std::vector<std::pair<std::string, JsonValue>> members;  // Object, in file order
  int line = 0, column = 0;                        // where the value starts (1-based)

  bool IsNull() const { return kind == Kind::Null; }
  bool IsNumber() const { return kind == Kind::Number; }
  bool IsString() const { return kind == Kind::String; }
  bool IsArray() const { return kind == Kind::Array; }
  bool IsObject() const { return kind == Kind::Object; }
  bool IsBool() const { return kind == Kind::Bool; }
  // Member by key (the last one when repeated), nullptr when absent or not an object.
  const JsonValue *Find(const std::string &key) const;
};

// Parses a whole document (RFC 8259; no comments, no trailing commas).
// Throws JsonError("<name>:<line>:<column>: error: ...").
JsonValue ParseJson(const std::string &text, const std::string &name);

}  // namespace lsc
