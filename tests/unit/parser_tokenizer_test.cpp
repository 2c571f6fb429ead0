// Tokenizer: token kinds, numbers in every C form, strings with escapes,
// comments, and exact spans (byte offsets, 1-based line/column).
#include <doctest/doctest.h>

#include <cmath>
#include <vector>

#include "parser/tokenizer.h"

using namespace lsc;

namespace {
std::vector<Token> All(std::string_view text) {
  Tokenizer t(text, 0);
  std::vector<Token> r;
  for (;;) {
    Token k = t.Next();
    if (k.IsEOF()) break;
    r.push_back(k);
  }
  return r;
}
}  // namespace

TEST_CASE("tokenizer: kinds, comments and brackets") {
  auto toks = All("Shape \"sphere\" # a comment \"not a string\"\n  \"float radius\" [1 2]# c\n]");
  REQUIRE(toks.size() == 8);
  CHECK(toks[0].IsWord());
  CHECK(toks[0].text == "Shape");
  CHECK(toks[1].IsString());
  CHECK(StringValue(toks[1]) == "sphere");
  CHECK(toks[2].IsString());
  CHECK(toks[3].kind == Token::Kind::LBracket);
  CHECK(toks[4].text == "1");
  CHECK(toks[5].text == "2");
  CHECK(toks[6].kind == Token::Kind::RBracket);
  CHECK(toks[7].kind == Token::Kind::RBracket);
  CHECK(toks[7].span.line == 3);
  // A bracket ends a bare word; so does a comment start.
  auto t2 = All("[1]2#x\n3");
  REQUIRE(t2.size() == 5);
  CHECK(t2[1].text == "1");
  CHECK(t2[3].text == "2");
  CHECK(t2[4].text == "3");
}

TEST_CASE("tokenizer: spans, lines and columns") {
  std::string text = "A\n  Bb \"x\"\n\t[ 12 ]\r\n# c\n  \"multi\nline\" Z";
  auto toks = All(text);
  REQUIRE(toks.size() == 8);
  auto check = [&](const Token &t, uint32_t b, uint32_t e, int line, int col) {
    CHECK(t.span.begin == b);
    CHECK(t.span.end == e);
    CHECK(t.span.line == line);
    CHECK(t.span.column == col);
    CHECK(text.substr(b, e - b) == std::string(t.text));
  };
  check(toks[0], 0, 1, 1, 1);     // A
  check(toks[1], 4, 6, 2, 3);     // Bb
  check(toks[2], 7, 10, 2, 6);    // "x"
  check(toks[3], 12, 13, 3, 2);   // [   (after a tab: byte column)
  check(toks[4], 14, 16, 3, 4);   // 12
  check(toks[5], 17, 18, 3, 7);   // ]
  check(toks[6], 26, 38, 5, 3);   // "multi\nline"
  CHECK(StringValue(toks[6]) == "multi\nline");
  // The token after a multi-line string has the right line and column.
  check(toks[7], 39, 40, 6, 7);   // Z
}

TEST_CASE("tokenizer: string escapes") {
  auto toks = All(R"("a\"b" "tab\there" "back\\slash" "nl\n" "q\'" "plain")");
  REQUIRE(toks.size() == 6);
  CHECK(StringValue(toks[0]) == "a\"b");
  CHECK(toks[0].hasEscapes);
  CHECK(StringValue(toks[1]) == "tab\there");
  CHECK(StringValue(toks[2]) == "back\\slash");
  CHECK(StringValue(toks[3]) == "nl\n");
  CHECK(StringValue(toks[4]) == "q'");
  CHECK_FALSE(toks[5].hasEscapes);
  CHECK(StringValue(toks[5]) == "plain");

  // Unknown escape and unterminated strings are errors with a located token.
  Tokenizer bad("  \"ab\\qc\"", 0);
  try {
    bad.Next();
    FAIL("expected TokenError");
  } catch (const TokenError &e) {
    CHECK(e.what == "unknown escape sequence in string");
    CHECK(e.token.span.column == 6);
    CHECK(e.token.text == "\\q");
  }
  Tokenizer open("x \"never closed\nmore", 0);
  CHECK(open.Next().text == "x");
  try {
    open.Next();
    FAIL("expected TokenError");
  } catch (const TokenError &e) {
    CHECK(e.what == "unterminated string");
    CHECK(e.token.span.line == 1);
    CHECK(e.token.span.column == 3);
  }
}

TEST_CASE("tokenizer: numbers in every C form") {
  struct Case {
    const char *text;
    double value;
  } good[] = {{"1", 1},      {"-2.5", -2.5}, {".5", 0.5},     {"5.", 5},        {"1e-3", 1e-3},
              {"+3", 3},     {"0x1p3", 8},   {"-0x1.8p1", -3}, {"1E2", 100},    {"2.5e+2", 250},
              {"-.25", -.25}, {"007", 7},    {"1.7976931348623157e308", 1.7976931348623157e308}};
  for (const Case &c : good) {
    double v = 0;
    INFO(c.text);
    CHECK(ParseNumber(c.text, &v));
    CHECK(v == c.value);
  }
  double neg0 = 1;
  CHECK(ParseNumber("-0", &neg0));
  CHECK(std::signbit(neg0));
  const char *bad[] = {"1e", "e1", "", "+", "-", ".", "1.2.3", "0x", "1x", "inf", "nan", "-inf",
                       "1e999", "12a", "--1", "+-1", "true", "0x1p99999"};
  for (const char *b : bad) {
    double v = 0;
    INFO(b);
    CHECK_FALSE(ParseNumber(b, &v));
  }
  CHECK(IsIntegerLiteral("12"));
  CHECK(IsIntegerLiteral("-3"));
  CHECK(IsIntegerLiteral("+3"));
  CHECK_FALSE(IsIntegerLiteral("1.5"));
  CHECK_FALSE(IsIntegerLiteral("1e3"));
  CHECK_FALSE(IsIntegerLiteral("-"));
}

TEST_CASE("tokenizer: unget, end of file and display of odd bytes") {
  Tokenizer t("a b", 0);
  Token a = t.Next();
  t.Unget(a);
  CHECK(t.Next().text == "a");
  CHECK(t.Next().text == "b");
  Token e = t.Next();
  CHECK(e.IsEOF());
  CHECK(t.Next().IsEOF());
  CHECK(TokenDisplay(e) == "end of file");
  CHECK(e.span.column == 4);

  std::string bin("\x01\xff\x00z", 4);
  auto toks = All(bin);
  REQUIRE(toks.size() == 1);  // control bytes and NUL are word bytes
  CHECK(TokenDisplay(toks[0]) == "\\x01\\xff\\x00z");
  std::string longWord(100000, 'Q');
  auto lt = All(longWord);
  REQUIRE(lt.size() == 1);
  CHECK(lt[0].text.size() == 100000);
  CHECK(TokenDisplay(lt[0]).size() < 60);
}
