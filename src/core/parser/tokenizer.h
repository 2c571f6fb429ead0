// pbrt-v3 scene-file tokenizer.
//
// The grammar has four kinds of token: quoted strings, '[' and ']', and bare
// words (directive keywords, numbers, unquoted true/false). Comments run from
// '#' to the end of the line and are skipped. Every token carries the exact
// SourceSpan of its bytes (quotes included for strings), so the scene
// rewriter can cut statements out byte for byte.
//
// The tokenizer works on a string_view of a SourceFile's text, never copies
// it, and allocates only for strings that contain escapes.
#pragma once
#include <string>
#include <string_view>

#include "parser/source.h"

namespace lsc {

struct Token {
  enum class Kind : uint8_t { EndOfFile, String, Word, LBracket, RBracket };
  Kind kind = Kind::EndOfFile;
  std::string_view text;  // raw bytes, quotes included for strings
  SourceSpan span;

  bool IsString() const { return kind == Kind::String; }
  bool IsWord() const { return kind == Kind::Word; }
  bool IsEOF() const { return kind == Kind::EndOfFile; }
  // For strings: the text between the quotes with escapes still in it.
  std::string_view RawContents() const {
    return kind == Kind::String && text.size() >= 2 ? text.substr(1, text.size() - 2)
                                                    : std::string_view();
  }
  bool hasEscapes = false;  // strings only: contents need DecodeString
};

// Thrown by the tokenizer (and parser) for malformed input; formatted by the
// parser into "file:line:col: error: ..." (see parser.h ParseError).
struct TokenError {
  std::string what;  // "unterminated string", ...
  Token token;       // the offending token (text may be truncated by the printer)
};

class Tokenizer {
 public:
  // `text` must outlive the tokenizer; fileIndex goes into every span.
  Tokenizer(std::string_view text, int fileIndex);

  // Returns the next token (Kind::EndOfFile at the end, repeatedly).
  // Throws TokenError for an unterminated string or an invalid escape.
  Token Next();
  // Pushes one token back; the next Next() returns it again.
  void Unget(const Token &t);
  // Points the tokenizer at a new copy of the same text (the owner moved
  // it); the scan position is kept.
  void Rebind(std::string_view text);
  int File() const { return file_; }
  // Number of bare words between the current position and the next ']'
  // (stops early at a quote or comment): a cheap look-ahead so that long
  // numeric value lists are allocated once.
  size_t CountWordsAhead() const;
  // Span of the end of the input (for "got 'end of file'").
  SourceSpan EndSpan() const;

 private:
  void SkipWhitespaceAndComments();
  SourceSpan SpanAt(size_t begin, size_t end, int line, size_t lineStart) const;

  std::string_view text_;
  int file_;
  size_t pos_ = 0;
  int line_ = 1;
  size_t lineStart_ = 0;  // byte offset of the current line's first byte
  Token pushedBack_;
  bool havePushedBack_ = false;
};

// Decodes the contents of a quoted string token (escapes b f n r t, backslash,
// single and double quote, each after a backslash). Returns false (and leaves *out partial) on an unknown escape;
// *badOffset is then its offset within the token contents.
bool DecodeString(std::string_view rawContents, std::string *out, size_t *badOffset);
// The string value of a String token (decoded).
std::string StringValue(const Token &t);

// Parses a bare word as a C number (1, -2.5, .5, 5., 1e-3, +3, 0x1p3).
// The whole word must be consumed and the result must be finite.
bool ParseNumber(std::string_view word, double *value);
// True when the word is an integer literal (optional sign, decimal digits).
bool IsIntegerLiteral(std::string_view word);

// Printable form of a token for messages: non-printable bytes as \xNN,
// long tokens truncated with "...". EOF prints as "end of file".
std::string TokenDisplay(const Token &t);

}  // namespace lsc
