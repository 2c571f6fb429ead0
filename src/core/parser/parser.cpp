// Directive parser and pbrt-v3 graphics state.
//
// The state machine follows pbrt-v3's api.cpp (mmp/pbrt-v3 13d871f): two
// CTMs (start/end) selected by ActiveTransform, a graphics-state stack for
// AttributeBegin/End (and ObjectBegin/End), a transform stack for
// TransformBegin/End, copy-on-write texture and named-material maps. Where
// pbrt-v3 only prints "Error: ... Ignoring." for a structural mistake
// (unmatched ends, options inside the world block, nested ObjectBegin) we
// stop with a ParseError; where it prints a warning and goes on (unknown
// named material, coordinate system, medium, object) we add a Warning
// diagnostic and do what pbrt-v3 does.
#include "parser/parser.h"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <set>

#include "parser/tokenizer.h"
#include "util/input_files.h"

namespace lsc {

namespace {

constexpr int kStartBit = 1, kEndBit = 2, kAllBits = 3;

struct TransformPair {
  Transform t[2];
  bool IsAnimated() const { return t[0] != t[1]; }
};

TransformPair InversePair(const TransformPair &p) {
  TransformPair r;
  r.t[0] = Inverse(p.t[0]);
  r.t[1] = Inverse(p.t[1]);
  return r;
}

// The times are TransformTimes', known only at the end (Finish sets them).
AnimatedTransform ToAnimated(const TransformPair &p) { return AnimatedTransform(p.t[0], 0, p.t[1], 1); }

using NameMap = std::map<std::string, int>;

// Copy-on-write name -> index map: AttributeBegin shares the maps, the first
// insertion inside the block copies them (as pbrt-v3 does), so deep nesting
// costs O(1) per push however many textures exist.
class CowMap {
 public:
  CowMap() : m_(std::make_shared<NameMap>()) {}
  int Find(const std::string &k) const {
    auto it = m_->find(k);
    return it == m_->end() ? -1 : it->second;
  }
  void Set(const std::string &k, int v) {
    if (m_.use_count() > 1) m_ = std::make_shared<NameMap>(*m_);
    (*m_)[k] = v;
  }

 private:
  std::shared_ptr<NameMap> m_;
};

constexpr int kDefaultMaterial = -2;  // pbrt-v3's initial "matte"

struct GraphicsState {
  std::string inside, outside;  // MediumInterface names
  CowMap floatTextures, spectrumTextures, namedMaterials;
  int material = kDefaultMaterial;  // index into materials
  int areaLight = -1;               // index into lights
  bool reverseOrientation = false;
};

enum class Block { Options, World, AfterWorld };

struct OpenBlock {
  DirectiveKind kind;  // AttributeBegin, TransformBegin or ObjectBegin
  SourceSpan span;
};

bool IsOptionsDirective(DirectiveKind k) {
  switch (k) {
    case DirectiveKind::Camera: case DirectiveKind::Sampler: case DirectiveKind::Film:
    case DirectiveKind::PixelFilter: case DirectiveKind::Integrator: case DirectiveKind::Accelerator:
    case DirectiveKind::TransformTimes: case DirectiveKind::WorldBegin:
      return true;
    default:
      return false;
  }
}

bool IsWorldDirective(DirectiveKind k) {
  switch (k) {
    case DirectiveKind::AttributeBegin: case DirectiveKind::AttributeEnd:
    case DirectiveKind::TransformBegin: case DirectiveKind::TransformEnd:
    case DirectiveKind::Texture: case DirectiveKind::Material: case DirectiveKind::MakeNamedMaterial:
    case DirectiveKind::NamedMaterial: case DirectiveKind::LightSource:
    case DirectiveKind::AreaLightSource: case DirectiveKind::Shape:
    case DirectiveKind::ReverseOrientation: case DirectiveKind::ObjectBegin:
    case DirectiveKind::ObjectEnd: case DirectiveKind::ObjectInstance: case DirectiveKind::WorldEnd:
      return true;
    default:
      return false;
  }
}

// Directives of the form  Keyword "type-or-name" params...
bool TakesNameAndParams(DirectiveKind k) {
  switch (k) {
    case DirectiveKind::Camera: case DirectiveKind::Sampler: case DirectiveKind::Film:
    case DirectiveKind::PixelFilter: case DirectiveKind::Integrator: case DirectiveKind::Accelerator:
    case DirectiveKind::MakeNamedMedium: case DirectiveKind::Shape: case DirectiveKind::LightSource:
    case DirectiveKind::AreaLightSource: case DirectiveKind::Material:
    case DirectiveKind::MakeNamedMaterial: case DirectiveKind::Attribute:
      return true;
    default:
      return false;
  }
}

int NumericArgCount(DirectiveKind k) {
  switch (k) {
    case DirectiveKind::Translate: case DirectiveKind::Scale: return 3;
    case DirectiveKind::Rotate: return 4;
    case DirectiveKind::LookAt: return 9;
    case DirectiveKind::TransformTimes: return 2;
    case DirectiveKind::Transform: case DirectiveKind::ConcatTransform: return 16;
    default: return 0;
  }
}

bool ReadWholeFile(const std::string &path, size_t limit, std::string *out, std::string *err) {
  if (!CheckInputFile(path, err)) return false;
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    *err = "cannot open file";
    return false;
  }
  // Read to the end rather than trusting the size: /proc files report 0.
  std::string text;
  std::string chunk(1 << 16, '\0');
  while (in.read(chunk.data(), std::streamsize(chunk.size())) || in.gcount() > 0) {
    text.append(chunk.data(), size_t(in.gcount()));
    if (text.size() > limit) {
      *err = "file is larger than the limit of " + std::to_string(limit) + " bytes";
      return false;
    }
  }
  if (in.bad()) {
    *err = "cannot read file";
    return false;
  }
  *out = std::move(text);
  return true;
}

// ReadWholeFile, or the text of opts.fileOverrides for that path.
bool ReadSceneFile(const ParseOptions &opts, const std::string &path, size_t limit, std::string *out,
                   std::string *err) {
  if (!opts.fileOverrides.empty()) {
    std::error_code ec;
    const std::string key = std::filesystem::absolute(path, ec).lexically_normal().string();
    for (const auto &[p, text] : opts.fileOverrides)
      if (std::filesystem::absolute(p, ec).lexically_normal().string() == key) {
        if (text.size() > limit) {
          *err = "file is larger than the limit of " + std::to_string(limit) + " bytes";
          return false;
        }
        *out = text;
        return true;
      }
  }
  return ReadWholeFile(path, limit, out, err);
}

std::string ParentDirectory(const std::string &path) {
  std::filesystem::path p(path);
  return p.parent_path().string();
}

// The token stream of a parse: a stack of tokenizers, one per open file.
// An Include pushes the included file; at its end the stream continues in
// the includer (as pbrt-v3's parser does).
class TokenStream {
 public:
  explicit TokenStream(const SourceFiles &files) : files_(files) {}

  void Push(int file, const std::string &canonicalPath) {
    frames_.push_back(Frame{Tokenizer(files_.Get(file).text, file), canonicalPath});
    // Adding a SourceFile may have moved the texts of the open files.
    for (Frame &f : frames_) f.tok.Rebind(files_.Get(f.file()).text);
    if (havePushed_ && !pushed_.IsEOF())
      pushed_.text = files_.Text(pushed_.span);
  }
  size_t Depth() const { return frames_.size(); }
  bool IsOpen(const std::string &canonicalPath) const {
    if (canonicalPath.empty()) return false;
    for (const Frame &f : frames_)
      if (f.canonical == canonicalPath) return true;
    return false;
  }

  size_t CountWordsAhead() const { return havePushed_ ? 0 : frames_.back().tok.CountWordsAhead(); }

  Token Next() {
    if (havePushed_) {
      havePushed_ = false;
      return pushed_;
    }
    for (;;) {
      Token t = frames_.back().tok.Next();
      if (t.IsEOF() && frames_.size() > 1) {
        frames_.pop_back();
        continue;
      }
      return t;
    }
  }
  void Unget(const Token &t) {
    pushed_ = t;
    havePushed_ = true;
  }

 private:
  struct Frame {
    Tokenizer tok;
    std::string canonical;
    int file() const { return tok.File(); }
  };
  const SourceFiles &files_;
  std::vector<Frame> frames_;
  Token pushed_;
  bool havePushed_ = false;
};

class Parser {
 public:
  Parser(SceneDescription *scene, const ParseOptions &opts) : scene_(*scene), opts_(opts) {
    fileLimit_ = std::min<size_t>(opts.maxFileBytes, size_t(UINT32_MAX) - 1);
  }

  void ParseTopLevelFile(const std::string &path) {
    std::string text;
    SourceFile f;
    f.path = path;
    if (path == "-") {
      f.displayName = "<stdin>";
      std::string chunk(1 << 16, '\0');
      while (std::cin.read(chunk.data(), std::streamsize(chunk.size())) || std::cin.gcount() > 0) {
        // A NUL byte is never part of a scene: stop at once (lsc-pbrt <
        // /dev/zero would otherwise read up to the size limit).
        if (const void *nul = std::memchr(chunk.data(), 0, size_t(std::cin.gcount())))
          throw ParseError("<stdin>: error: input is not a text scene file (a NUL byte at offset " +
                               std::to_string(text.size() + size_t(static_cast<const char *>(nul) - chunk.data())) +
                               ")",
                           SourceSpan{});
        text.append(chunk.data(), size_t(std::cin.gcount()));
        if (text.size() > fileLimit_)
          throw ParseError("<stdin>: error: input is larger than the limit of " +
                               std::to_string(fileLimit_) + " bytes",
                           SourceSpan{});
      }
    } else {
      f.displayName = path;
      std::string err;
      if (!ReadSceneFile(opts_, path, fileLimit_, &text, &err))
        throw ParseError(path + ": error: cannot read scene file: " + err, SourceSpan{});
    }
    if (scene_.files.Count() == 0 && scene_.searchDirectory.empty())
      scene_.searchDirectory = path == "-" ? "" : ParentDirectory(path);
    f.text = std::move(text);
    CountBytes(f.text.size(), nullptr);
    int idx = scene_.files.Add(std::move(f));
    std::string canon = path == "-" ? "" : Canonical(path);
    ParseFile(idx, canon);
  }

  void ParseText(const std::string &text, const std::string &displayName) {
    SourceFile f;
    f.path = displayName;
    f.displayName = displayName;
    if (text.size() > fileLimit_)
      throw ParseError(displayName + ": error: input is larger than the limit of " +
                           std::to_string(fileLimit_) + " bytes",
                       SourceSpan{});
    f.text = text;
    CountBytes(f.text.size(), nullptr);
    int idx = scene_.files.Add(std::move(f));
    ParseFile(idx, "");
  }

  void Finish() {
    if (block_ == Block::World) {
      scene_.camera.medium = gs_.outside;
      Warn(lastSpan_, "scene ends without WorldEnd");
    }
    float t0 = scene_.transformStartTime, t1 = scene_.transformEndTime;
    auto setTimes = [&](AnimatedTransform &a) { a.startTime = t0; a.endTime = t1; };
    setTimes(scene_.camera.cameraToWorld);
    setTimes(scene_.worldToCamera);
    for (ShapeEntity &s : scene_.shapes) setTimes(s.objectToWorld);
    for (LightEntity &l : scene_.lights) setTimes(l.lightToWorld);
    for (InstanceEntity &i : scene_.instances) setTimes(i.instanceToWorld);
  }

 private:
  // ---- errors and diagnostics -------------------------------------------
  [[noreturn]] void FailAt(const std::string &what, const SourceSpan &span, const std::string &got) {
    throw ParseError(scene_.files.Location(span) + ": error: " + what + " (got '" + got + "')", span);
  }
  [[noreturn]] void Fail(const std::string &what, const Token &t) { FailAt(what, t.span, TokenDisplay(t)); }
  [[noreturn]] void FailSpan(const std::string &what, const SourceSpan &span) {
    Token t;
    t.kind = Token::Kind::Word;
    t.text = scene_.files.Text(span);
    FailAt(what, span, TokenDisplay(t));
  }
  void Diag(Diagnostic::Severity sev, const SourceSpan &span, std::string msg) {
    scene_.diagnostics.push_back(Diagnostic{sev, span, std::move(msg)});
  }
  void Warn(const SourceSpan &span, std::string msg) { Diag(Diagnostic::Severity::Warning, span, std::move(msg)); }

  void CountBytes(size_t n, const Token *at) {
    totalBytes_ += n;
    if (totalBytes_ > opts_.maxTotalBytes) {
      std::string what = "scene files together exceed the limit of " + std::to_string(opts_.maxTotalBytes) + " bytes";
      if (at) Fail(what, *at);
      throw ParseError("error: " + what, SourceSpan{});
    }
  }

  static std::string Canonical(const std::string &path) {
    std::error_code ec;
    auto c = std::filesystem::weakly_canonical(path, ec);
    return ec ? path : c.string();
  }

  // ---- token-level helpers -----------------------------------------------
  std::string_view FileText(int file) const { return scene_.files.Get(file).text; }

  double ReadNumber(TokenStream &tok, Directive &d, SourceSpan *last) {
    Token t = tok.Next();
    double v = 0;
    if (t.IsWord() && ParseNumber(t.text, &v)) {
      d.argSpans.push_back(t.span);
      Touch(last, t.span);
      return v;
    }
    NumberError(t, std::string("'") + DirectiveName(d.kind) + "' expects a number");
  }

  [[noreturn]] void NumberError(const Token &t, const std::string &context) {
    if (t.IsString()) Fail(context + ", found a string", t);
    if (t.IsWord()) {
      char c = t.text[0];
      if ((c >= '0' && c <= '9') || c == '.' || c == '+' || c == '-') Fail("malformed number", t);
      DirectiveKind k;
      if (ParseDirectiveName(t.text, &k)) Fail(context + ", found a directive (missing values?)", t);
    }
    Fail(context, t);
  }

  std::string ReadString(TokenStream &tok, Directive &d, SourceSpan *last, const char *what) {
    Token t = tok.Next();
    if (!t.IsString()) {
      std::string msg = std::string("'") + DirectiveName(d.kind) + "' expects a quoted " + what;
      if (t.IsWord()) {
        double v;
        if (ParseNumber(t.text, &v)) msg += ", found a number";
      }
      Fail(msg, t);
    }
    d.argSpans.push_back(t.span);
    Touch(last, t.span);
    return StringValue(t);
  }

  void ReadParams(TokenStream &tok, Directive &d, SourceSpan *last) {
    std::vector<Param> params;
    for (;;) {
      Token t = tok.Next();
      if (!t.IsString()) {
        tok.Unget(t);
        d.params.AddAll(std::move(params));
        return;
      }
      Param p;
      ReadParam(tok, t, &p);
      Touch(last, p.valueSpan);
      params.push_back(std::move(p));
    }
  }

  void ReadParam(TokenStream &tok, const Token &decl, Param *p) {
    std::string declText = StringValue(decl);
    // "type name": exactly two words.
    size_t i = 0, n = declText.size();
    auto isWs = [](char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; };
    while (i < n && isWs(declText[i])) ++i;
    size_t tb = i;
    while (i < n && !isWs(declText[i])) ++i;
    size_t te = i;
    while (i < n && isWs(declText[i])) ++i;
    size_t nb = i;
    while (i < n && !isWs(declText[i])) ++i;
    size_t ne = i;
    while (i < n && isWs(declText[i])) ++i;
    if (te == tb || ne == nb || i != n)
      Fail("malformed parameter declaration, expected \"type name\"", decl);
    p->typeName = declText.substr(tb, te - tb);
    p->name = declText.substr(nb, ne - nb);
    if (!ParseParamType(p->typeName, &p->type)) Fail("unknown parameter type '" + p->typeName + "'", decl);
    p->declSpan = decl.span;

    Token v = tok.Next();
    const bool bracketed = v.kind == Token::Kind::LBracket;
    SourceSpan first = v.span, lastSpan = v.span;
    const std::string ctx = "parameter '" + p->typeName + " " + p->name + "'";
    size_t count = 0;
    bool sawString = false, sawNumber = false;
    auto addValue = [&](const Token &t) {
      ++count;
      switch (p->type) {
        case ParamType::Integer: {
          if (t.IsWord() && IsIntegerLiteral(t.text)) {
            long long x = 0;
            std::string_view w = t.text;
            if (w[0] == '+') w.remove_prefix(1);
            auto r = std::from_chars(w.data(), w.data() + w.size(), x);
            if (r.ec != std::errc() || x < INT_MIN || x > INT_MAX)
              Fail(ctx + ": integer out of range", t);
            p->numbers.push_back(double(x));
            return;
          }
          double d;
          if (t.IsWord() && ParseNumber(t.text, &d)) Fail(ctx + " needs integer values", t);
          NumberError(t, ctx + " expects integer values");
        }
        case ParamType::Float: case ParamType::Point2: case ParamType::Vector2:
        case ParamType::Point3: case ParamType::Vector3: case ParamType::Normal3:
        case ParamType::RGB: case ParamType::XYZ: case ParamType::Blackbody: {
          double d;
          if (t.IsWord() && ParseNumber(t.text, &d)) {
            p->numbers.push_back(d);
            return;
          }
          NumberError(t, ctx + " expects numbers");
        }
        case ParamType::Bool: {
          std::string_view s;
          std::string tmp;
          if (t.IsString()) {
            tmp = StringValue(t);
            s = tmp;
          } else if (t.IsWord()) {
            s = t.text;
          }
          if (s == "true") p->bools.push_back(true);
          else if (s == "false") p->bools.push_back(false);
          else Fail(ctx + " expects \"true\" or \"false\"", t);
          return;
        }
        case ParamType::String: case ParamType::Texture: {
          if (!t.IsString()) {
            double d;
            if (t.IsWord() && ParseNumber(t.text, &d)) Fail(ctx + " expects quoted strings, found a number", t);
            Fail(ctx + " expects quoted strings", t);
          }
          p->strings.push_back(StringValue(t));
          return;
        }
        case ParamType::Spectrum: {
          if (t.IsString()) {
            if (sawNumber || sawString) Fail(ctx + ": a spectrum is either one file/named-spectrum string or wavelength/value pairs", t);
            sawString = true;
            p->strings.push_back(StringValue(t));
            return;
          }
          double d;
          if (t.IsWord() && ParseNumber(t.text, &d)) {
            if (sawString) Fail(ctx + ": a spectrum is either one file/named-spectrum string or wavelength/value pairs", t);
            sawNumber = true;
            p->numbers.push_back(d);
            return;
          }
          NumberError(t, ctx + " expects wavelength/value pairs or a string");
        }
      }
    };

    if (bracketed) {
      if (p->type != ParamType::String && p->type != ParamType::Texture && p->type != ParamType::Bool) {
        size_t ahead = tok.CountWordsAhead();
        if (ahead > 16) p->numbers.reserve(ahead);
      }
      for (;;) {
        Token t = tok.Next();
        if (t.kind == Token::Kind::RBracket) {
          lastSpan = t.span;
          if (count == 0) Fail("empty value list for " + ctx, t);
          break;
        }
        if (t.IsEOF() || t.kind == Token::Kind::LBracket) Fail("missing ']' after the values of " + ctx, t);
        if (t.IsWord()) {
          DirectiveKind k;
          if (ParseDirectiveName(t.text, &k)) Fail("missing ']' after the values of " + ctx, t);
        }
        addValue(t);
      }
    } else {
      if (v.IsEOF() || v.kind == Token::Kind::RBracket) Fail("missing value for " + ctx, v);
      if (v.IsWord()) {
        DirectiveKind k;
        if (ParseDirectiveName(v.text, &k)) Fail("missing value for " + ctx, v);
      }
      addValue(v);
    }
    p->valueSpan = first.Join(lastSpan);
    p->span = decl.span.Join(p->valueSpan);

    // Arity checks.
    size_t per = 1;
    switch (p->type) {
      case ParamType::Point2: case ParamType::Vector2: case ParamType::Blackbody: per = 2; break;
      case ParamType::Point3: case ParamType::Vector3: case ParamType::Normal3:
      case ParamType::RGB: case ParamType::XYZ: per = 3; break;
      case ParamType::Spectrum: per = sawNumber ? 2 : 1; break;
      default: break;
    }
    if (p->type == ParamType::Texture && count != 1) FailSpan(ctx + " takes exactly one texture name", p->valueSpan);
    if (count % per != 0) {
      std::string what;
      if (p->type == ParamType::Blackbody)
        what = ctx + ": blackbody values are temperature/scale pairs, got an odd count (" + std::to_string(count) + ")";
      else if (p->type == ParamType::Spectrum)
        what = ctx + ": spectrum values are wavelength/value pairs, got an odd count (" + std::to_string(count) + ")";
      else
        what = ctx + " needs a multiple of " + std::to_string(per) + " values, got " + std::to_string(count);
      FailSpan(what, p->valueSpan);
    }
  }

  // ---- the directive loop -----------------------------------------------
  // A statement may continue across the end of an Included file (pbrt-v3
  // reads one token stream: the corpus's cloud scene Includes a file that
  // ends inside MakeNamedMedium and adds parameters after the Include).
  // Its span then covers the keyword's file only and crossesFiles is set.
  void Touch(SourceSpan *last, const SourceSpan &s) {
    if (s.file == last->file) *last = s;
    else crossesFiles_ = true;
  }

  void Run(TokenStream &tok) {
    try {
      for (;;) {
        Token kw = tok.Next();
        if (kw.IsEOF()) break;
        if (!kw.IsWord()) Fail("expected a directive", kw);
        DirectiveKind kind;
        if (!ParseDirectiveName(kw.text, &kind)) Fail("unknown directive", kw);
        Directive d;
        d.kind = kind;
        d.keywordSpan = kw.span;
        d.fileIndex = kw.span.file;
        SourceSpan last = kw.span;
        crossesFiles_ = false;
        ReadArguments(tok, kw, d, &last);
        d.span = kw.span.Join(last);
        d.crossesFiles = crossesFiles_;
        lastSpan_ = d.span;
        if (kind == DirectiveKind::Include) Include(tok, d);
        else Apply(d, kw);
      }
    } catch (const TokenError &e) {
      Fail(e.what, e.token);
    }
  }

  void ParseFile(int fileIndex, const std::string &canonicalPath) {
    TokenStream tok(scene_.files);
    tok.Push(fileIndex, canonicalPath);
    Run(tok);
  }

  void ReadArguments(TokenStream &tok, const Token &kw, Directive &d, SourceSpan *last) {
    const DirectiveKind k = d.kind;
    if (int n = NumericArgCount(k)) {
      bool bracketed = false;
      if (n == 16) {
        Token t = tok.Next();
        if (t.kind == Token::Kind::LBracket) {
          bracketed = true;
          Touch(last, t.span);
        } else {
          tok.Unget(t);
        }
      }
      d.numbers.reserve(size_t(n));
      for (int i = 0; i < n; ++i) {
        if (bracketed) {
          Token t = tok.Next();
          if (t.kind == Token::Kind::RBracket)
            Fail(std::string("'") + DirectiveName(k) + "' needs 16 numbers, got " + std::to_string(i), t);
          tok.Unget(t);
        }
        d.numbers.push_back(ReadNumber(tok, d, last));
      }
      if (bracketed) {
        Token t = tok.Next();
        if (t.kind != Token::Kind::RBracket) {
          double v;
          if (t.IsWord() && ParseNumber(t.text, &v))
            Fail(std::string("'") + DirectiveName(k) + "' needs 16 numbers, got more", t);
          Fail(std::string("missing ']' after the 16 numbers of '") + DirectiveName(k) + "'", t);
        }
        Touch(last, t.span);
      }
      return;
    }
    switch (k) {
      case DirectiveKind::CoordinateSystem: case DirectiveKind::CoordSysTransform:
      case DirectiveKind::NamedMaterial: case DirectiveKind::ObjectBegin:
      case DirectiveKind::ObjectInstance: case DirectiveKind::Include:
        d.strings.push_back(ReadString(tok, d, last, "name"));
        return;
      case DirectiveKind::Texture:
        d.strings.push_back(ReadString(tok, d, last, "texture name"));
        d.strings.push_back(ReadString(tok, d, last, "texture type (\"float\" or \"spectrum\")"));
        d.strings.push_back(ReadString(tok, d, last, "texture class"));
        ReadParams(tok, d, last);
        return;
      case DirectiveKind::MediumInterface: {
        d.strings.push_back(ReadString(tok, d, last, "medium name"));
        Token t = tok.Next();
        if (t.IsString()) {
          d.strings.push_back(StringValue(t));
          d.argSpans.push_back(t.span);
          Touch(last, t.span);
        } else {
          tok.Unget(t);
        }
        return;
      }
      case DirectiveKind::ActiveTransform: {
        Token t = tok.Next();
        if (!t.IsWord() || (t.text != "StartTime" && t.text != "EndTime" && t.text != "All"))
          Fail("'ActiveTransform' expects StartTime, EndTime or All", t);
        d.strings.emplace_back(t.text);
        d.argSpans.push_back(t.span);
        Touch(last, t.span);
        return;
      }
      default:
        break;
    }
    if (TakesNameAndParams(k)) {
      d.strings.push_back(ReadString(tok, d, last, "type name"));
      ReadParams(tok, d, last);
    }
    (void)kw;
  }

  // ---- includes ------------------------------------------------------------
  void Include(TokenStream &tok, Directive &d) {
    const std::string &name = d.strings[0];
    Token nameTok;
    nameTok.kind = Token::Kind::String;
    nameTok.span = d.argSpans[0];
    nameTok.text = scene_.files.Text(d.argSpans[0]);
    if (block_ == Block::AfterWorld) Fail("'Include' after WorldEnd", nameTok);
    if (tok.Depth() > opts_.maxIncludeDepth)
      Fail("Include nested too deeply (limit " + std::to_string(opts_.maxIncludeDepth) + " levels)", nameTok);
    std::string path = scene_.ResolvePath(name);
    std::string canon = Canonical(path);
    if (tok.IsOpen(canon)) Fail("Include cycle: '" + name + "' is already being read", nameTok);
    std::string text, err;
    if (!ReadSceneFile(opts_, path, fileLimit_, &text, &err))
      Fail("cannot Include '" + name + "' (" + path + "): " + err, nameTok);
    CountBytes(text.size(), &nameTok);
    SourceFile f;
    f.path = path;
    f.displayName = name;
    f.text = std::move(text);
    f.includedFrom = d.fileIndex;
    f.includeSpan = d.span;
    int idx = scene_.files.Add(std::move(f));
    d.includedFile = idx;
    scene_.directives.push_back(std::move(d));
    tok.Push(idx, canon);  // also re-points the open tokenizers (the file table may have moved)
  }

  // ---- graphics state --------------------------------------------------------
  template <typename F> void ForActive(F f) {
    for (int i = 0; i < 2; ++i)
      if (active_ & (1 << i)) f(ctm_.t[i]);
  }

  void CheckMedium(const std::string &name, const SourceSpan &span) {
    if (name.empty() || mediumByName_.count(name)) return;
    if (warnedMedia_.insert(name).second) Warn(span, "named medium \"" + name + "\" undefined");
  }

  void WarnIfAnimated(const Directive &d) {
    if (ctm_.IsAnimated())
      Warn(d.span, std::string("animated transformation set; '") + DirectiveName(d.kind) +
                       "' uses the start transform only");
  }

  void ResolveTextures(ParamSet &ps) {
    for (Param &p : ps.MutableItems()) {
      if (p.type != ParamType::Texture || p.strings.empty()) continue;
      p.floatTexture = gs_.floatTextures.Find(p.strings[0]);
      p.spectrumTexture = gs_.spectrumTextures.Find(p.strings[0]);
      p.texture = p.spectrumTexture >= 0 ? p.spectrumTexture : p.floatTexture;
    }
  }

  // A parameter the parser consumes itself: mark it used; warn when it was
  // given with another type (it would otherwise be silently ignored).
  const Param *ConsumeString(const Directive &d, const std::string &name) {
    const Param *p = d.params.Find(name, ParamType::String);
    if (!p) {
      if (const Param *q = d.params.FindAnyType(name)) {
        q->lookedUp = true;
        Warn(q->span, "parameter \"" + name + "\" must be a \"string\"; \"" + q->typeName + " " + name + "\" is ignored");
      }
    }
    return p && !p->strings.empty() ? p : nullptr;
  }

  int CurrentMaterialForShape() {
    int m = gs_.material;
    if (m == kDefaultMaterial) {
      if (defaultMaterial_ < 0) {
        MaterialEntity e;
        e.type = "matte";
        scene_.materials.push_back(std::move(e));
        defaultMaterial_ = int(scene_.materials.size()) - 1;
      }
      return defaultMaterial_;
    }
    const std::string &t = scene_.materials[size_t(m)].type;
    if (t.empty() || t == "none") return -1;
    return m;
  }

  CowMap &NamedMaterials() { return opts_.scopedNamedMaterials ? gs_.namedMaterials : globalNamedMaterials_; }

  // Resolves a mix material's inputs. Call before FillEntity so that the
  // entity's copy of the parameters carries the "used" marks.
  void ResolveMix(const std::string &type, const Directive &d, int *m1, int *m2) {
    if (type != "mix") return;
    auto one = [&](const char *pname, int *out) {
      const Param *p = ConsumeString(d, pname);
      std::string n = p ? p->strings[0] : "";
      *out = NamedMaterials().Find(n);
      if (*out < 0) Warn(p ? p->span : d.span, "named material \"" + n + "\" undefined for mix material");
    };
    one("namedmaterial1", m1);
    one("namedmaterial2", m2);
  }

  template <typename E> void FillEntity(E &e, const Directive &d, int index) {
    e.type = d.strings.empty() ? std::string() : d.strings[0];
    e.params = d.params;
    e.directive = index;
    e.span = d.span;
  }

  void OpenBlockPush(DirectiveKind k, const SourceSpan &span, bool graphics) {
    blocks_.push_back(OpenBlock{k, span});
    if (graphics) gsStack_.push_back(gs_);
    tStack_.push_back(ctm_);
    activeStack_.push_back(active_);
  }

  void CloseBlock(DirectiveKind begin, const Token &kw) {
    const char *endName = begin == DirectiveKind::AttributeBegin ? "AttributeEnd"
                          : begin == DirectiveKind::TransformBegin ? "TransformEnd" : "ObjectEnd";
    if (blocks_.empty())
      Fail(std::string(endName) + " without matching " + DirectiveName(begin), kw);
    const OpenBlock &top = blocks_.back();
    if (top.kind != begin)
      Fail(std::string(endName) + " does not match the open " + DirectiveName(top.kind) + " at " +
               scene_.files.Location(top.span),
           kw);
    if (begin != DirectiveKind::TransformBegin) {
      gs_ = std::move(gsStack_.back());
      gsStack_.pop_back();
    }
    ctm_ = tStack_.back();
    tStack_.pop_back();
    active_ = activeStack_.back();
    activeStack_.pop_back();
    blocks_.pop_back();
  }

  void Apply(Directive &d, const Token &kw) {
    const DirectiveKind k = d.kind;
    if (IsOptionsDirective(k)) {
      if (block_ == Block::World)
        Fail(std::string("'") + DirectiveName(k) + "' is not allowed inside the world block (after WorldBegin)", kw);
      if (block_ == Block::AfterWorld)
        Fail(std::string("'") + DirectiveName(k) + "' after WorldEnd: only one WorldBegin/WorldEnd block is supported", kw);
    } else if (IsWorldDirective(k) && block_ != Block::World) {
      if (k == DirectiveKind::WorldEnd && block_ == Block::Options) Fail("WorldEnd without WorldBegin", kw);
      if (block_ == Block::AfterWorld)
        Fail(std::string("'") + DirectiveName(k) + "' after WorldEnd", kw);
      Fail(std::string("'") + DirectiveName(k) + "' is only allowed inside the world block (after WorldBegin)", kw);
    }

    const int index = int(scene_.directives.size());
    ResolveTextures(d.params);
    const std::vector<double> &n = d.numbers;
    auto vec = [&](size_t i) { return Vec3f(float(n[i]), float(n[i + 1]), float(n[i + 2])); };
    auto matrix = [&]() {
      float v[16];
      for (int i = 0; i < 16; ++i) v[i] = float(n[size_t(i)]);
      return Transform(Transpose(Matrix4(v)));
    };

    switch (k) {
      case DirectiveKind::Identity: ForActive([](Transform &t) { t = Transform(); }); break;
      case DirectiveKind::Translate: {
        Transform tr = Translate(vec(0));
        ForActive([&](Transform &t) { t = t * tr; });
        break;
      }
      case DirectiveKind::Scale: {
        Transform tr = Scale(float(n[0]), float(n[1]), float(n[2]));
        ForActive([&](Transform &t) { t = t * tr; });
        break;
      }
      case DirectiveKind::Rotate: {
        Transform tr = Rotate(float(n[0]), vec(1));
        ForActive([&](Transform &t) { t = t * tr; });
        break;
      }
      case DirectiveKind::LookAt: {
        Transform tr;
        if (!LookAt(vec(0), vec(3), vec(6), &tr))
          Warn(d.span, "LookAt: the up vector and the viewing direction are parallel (or zero); using the identity");
        ForActive([&](Transform &t) { t = t * tr; });
        break;
      }
      case DirectiveKind::Transform: {
        Transform tr = matrix();
        ForActive([&](Transform &t) { t = tr; });
        break;
      }
      case DirectiveKind::ConcatTransform: {
        Transform tr = matrix();
        ForActive([&](Transform &t) { t = t * tr; });
        break;
      }
      case DirectiveKind::CoordinateSystem:
        namedCS_[d.strings[0]] = ctm_;
        scene_.namedCoordinateSystems[d.strings[0]] = ctm_.t[0];
        break;
      case DirectiveKind::CoordSysTransform: {
        auto it = namedCS_.find(d.strings[0]);
        if (it != namedCS_.end()) ctm_ = it->second;
        else Warn(d.span, "couldn't find named coordinate system \"" + d.strings[0] + "\"");
        break;
      }
      case DirectiveKind::ActiveTransform:
        active_ = d.strings[0] == "StartTime" ? kStartBit : d.strings[0] == "EndTime" ? kEndBit : kAllBits;
        break;
      case DirectiveKind::TransformTimes:
        scene_.transformStartTime = float(n[0]);
        scene_.transformEndTime = float(n[1]);
        break;
      case DirectiveKind::ReverseOrientation:
        gs_.reverseOrientation = !gs_.reverseOrientation;
        break;
      case DirectiveKind::Camera: {
        FillEntity(scene_.camera, d, index);
        TransformPair c2w = InversePair(ctm_);
        scene_.camera.cameraToWorld = ToAnimated(c2w);
        scene_.worldToCamera = ToAnimated(ctm_);
        namedCS_["camera"] = c2w;
        scene_.namedCoordinateSystems["camera"] = c2w.t[0];
        break;
      }
      case DirectiveKind::Sampler: FillEntity(scene_.sampler, d, index); break;
      case DirectiveKind::Film: FillEntity(scene_.film, d, index); break;
      case DirectiveKind::PixelFilter: FillEntity(scene_.filter, d, index); break;
      case DirectiveKind::Integrator: FillEntity(scene_.integrator, d, index); break;
      case DirectiveKind::Accelerator:
        FillEntity(scene_.accelerator, d, index);
        scene_.accelerator.params.MarkAllUsed();
        Diag(Diagnostic::Severity::Note, d.span, "Accelerator \"" + d.strings[0] + "\" ignored: Embree builds the BVH");
        break;
      case DirectiveKind::MakeNamedMedium: {
        WarnIfAnimated(d);
        const Param *tp = ConsumeString(d, "type");
        if (!tp || tp->strings[0].empty()) {
          Warn(d.span, "MakeNamedMedium \"" + d.strings[0] + "\": no \"string type\" given; medium ignored");
          break;
        }
        MediumEntity m;
        FillEntity(m, d, index);
        m.type = tp->strings[0];
        m.name = d.strings[0];
        m.mediumToWorld = ctm_.t[0];
        scene_.media.push_back(std::move(m));
        mediumByName_[d.strings[0]] = int(scene_.media.size()) - 1;
        break;
      }
      case DirectiveKind::MediumInterface:
        gs_.inside = d.strings[0];
        gs_.outside = d.strings.size() > 1 ? d.strings[1] : d.strings[0];
        break;
      case DirectiveKind::WorldBegin:
        block_ = Block::World;
        ctm_ = TransformPair();
        active_ = kAllBits;
        namedCS_["world"] = ctm_;
        scene_.namedCoordinateSystems["world"] = Transform();
        break;
      case DirectiveKind::WorldEnd:
        for (auto it = blocks_.rbegin(); it != blocks_.rend(); ++it)
          Warn(it->span, std::string("missing end to ") + DirectiveName(it->kind));
        blocks_.clear();
        gsStack_.clear();
        tStack_.clear();
        activeStack_.clear();
        currentObject_ = -1;
        CheckMedium(gs_.outside, d.span);
        scene_.camera.medium = gs_.outside;
        scene_.sawWorldEnd = true;
        block_ = Block::AfterWorld;
        break;
      case DirectiveKind::AttributeBegin: OpenBlockPush(k, d.span, true); break;
      case DirectiveKind::AttributeEnd: CloseBlock(DirectiveKind::AttributeBegin, kw); break;
      case DirectiveKind::TransformBegin: OpenBlockPush(k, d.span, false); break;
      case DirectiveKind::TransformEnd: CloseBlock(DirectiveKind::TransformBegin, kw); break;
      case DirectiveKind::Attribute:
        d.params.MarkAllUsed();
        Warn(d.span, "'Attribute' (a pbrt-v4 directive) is ignored");
        break;
      case DirectiveKind::Texture: {
        TextureEntity t;
        FillEntity(t, d, index);
        const std::string &ttype = d.strings[1];
        if (ttype == "float") t.isFloat = true;
        else if (ttype != "spectrum" && ttype != "color")
          FailSpan("unknown texture type \"" + ttype + "\" (expected \"float\", \"spectrum\" or \"color\")", d.argSpans[1]);
        WarnIfAnimated(d);
        t.type = d.strings[2];
        t.name = d.strings[0];
        t.textureToWorld = ctm_.t[0];
        const bool isFloat = t.isFloat;
        scene_.textures.push_back(std::move(t));
        int ti = int(scene_.textures.size()) - 1;
        if (isFloat) gs_.floatTextures.Set(d.strings[0], ti);
        else gs_.spectrumTextures.Set(d.strings[0], ti);
        break;
      }
      case DirectiveKind::Material: {
        MaterialEntity m;
        ResolveMix(d.strings[0], d, &m.namedMaterial1, &m.namedMaterial2);
        FillEntity(m, d, index);
        scene_.materials.push_back(std::move(m));
        gs_.material = int(scene_.materials.size()) - 1;
        break;
      }
      case DirectiveKind::MakeNamedMaterial: {
        WarnIfAnimated(d);
        const Param *tp = ConsumeString(d, "type");
        if (!tp) {
          Warn(d.span, "MakeNamedMaterial \"" + d.strings[0] + "\": no \"string type\" given; material ignored");
          break;
        }
        MaterialEntity m;
        ResolveMix(tp->strings[0], d, &m.namedMaterial1, &m.namedMaterial2);
        FillEntity(m, d, index);
        m.type = tp->strings[0];
        m.name = d.strings[0];
        scene_.materials.push_back(std::move(m));
        int mi = int(scene_.materials.size()) - 1;
        if (NamedMaterials().Find(d.strings[0]) >= 0)
          Warn(d.span, "named material \"" + d.strings[0] + "\" redefined");
        NamedMaterials().Set(d.strings[0], mi);
        break;
      }
      case DirectiveKind::NamedMaterial: {
        int mi = NamedMaterials().Find(d.strings[0]);
        // pbrt-v3 reports this as an error (and renders on): an error here too.
        if (mi < 0)
          Diag(Diagnostic::Severity::Error, d.span,
               "NamedMaterial \"" + d.strings[0] + "\" unknown; keeping the current material");
        else gs_.material = mi;
        break;
      }
      case DirectiveKind::LightSource:
      case DirectiveKind::AreaLightSource: {
        LightEntity l;
        if (const Param *g = ConsumeString(d, "lightgroup")) l.lightGroup = g->strings[0];
        FillEntity(l, d, index);
        l.isArea = k == DirectiveKind::AreaLightSource;
        if (!l.isArea) WarnIfAnimated(d);
        l.lightToWorld = ToAnimated(ctm_);
        l.outsideMedium = gs_.outside;
        if (!l.isArea) CheckMedium(gs_.outside, d.span);
        l.reverseOrientation = gs_.reverseOrientation;
        l.object = currentObject_;
        scene_.lights.push_back(std::move(l));
        if (k == DirectiveKind::AreaLightSource) gs_.areaLight = int(scene_.lights.size()) - 1;
        break;
      }
      case DirectiveKind::Shape: {
        ShapeEntity s;
        FillEntity(s, d, index);
        s.objectToWorld = ToAnimated(ctm_);
        s.reverseOrientation = gs_.reverseOrientation;
        s.material = CurrentMaterialForShape();
        s.media.inside = gs_.inside;
        s.media.outside = gs_.outside;
        CheckMedium(gs_.inside, d.span);
        CheckMedium(gs_.outside, d.span);
        s.object = currentObject_;
        const int si = int(scene_.shapes.size());
        if (gs_.areaLight >= 0) {
          if (ctm_.IsAnimated()) {
            Warn(d.span, "ignoring the current area light for an animated shape (as pbrt-v3 does)");
          } else if (currentObject_ >= 0) {
            Warn(d.span, "area lights are not supported with object instancing (ignored, as in pbrt-v3)");
          } else {
            s.areaLight = gs_.areaLight;
            scene_.lights[size_t(gs_.areaLight)].shapes.push_back(si);
          }
        }
        if (currentObject_ >= 0) scene_.objects[size_t(currentObject_)].shapes.push_back(si);
        scene_.shapes.push_back(std::move(s));
        break;
      }
      case DirectiveKind::ObjectBegin: {
        if (currentObject_ >= 0)
          Fail("ObjectBegin inside the definition of object \"" + scene_.objects[size_t(currentObject_)].name +
                   "\" (opened at " + scene_.files.Location(scene_.objects[size_t(currentObject_)].span) + ")",
               kw);
        OpenBlockPush(k, d.span, true);
        ObjectEntity o;
        o.name = d.strings[0];
        o.directive = index;
        o.span = d.span;
        scene_.objects.push_back(std::move(o));
        currentObject_ = int(scene_.objects.size()) - 1;
        objectByName_[d.strings[0]] = currentObject_;
        break;
      }
      case DirectiveKind::ObjectEnd:
        if (currentObject_ < 0) Fail("ObjectEnd without matching ObjectBegin", kw);
        CloseBlock(DirectiveKind::ObjectBegin, kw);
        currentObject_ = -1;
        break;
      case DirectiveKind::ObjectInstance: {
        if (currentObject_ >= 0) Fail("ObjectInstance inside an object definition (ObjectBegin)", kw);
        InstanceEntity inst;
        inst.name = d.strings[0];
        auto it = objectByName_.find(d.strings[0]);
        if (it != objectByName_.end()) inst.object = it->second;
        else Diag(Diagnostic::Severity::Error, d.span, "ObjectInstance: no object named \"" + d.strings[0] + "\" (pbrt-v3: an error; the instance is skipped)");
        inst.instanceToWorld = ToAnimated(ctm_);
        inst.directive = index;
        inst.span = d.span;
        scene_.instances.push_back(std::move(inst));
        break;
      }
      case DirectiveKind::Include:
        break;  // handled by the caller
    }
    scene_.directives.push_back(std::move(d));
  }

  SceneDescription &scene_;
  ParseOptions opts_;
  size_t fileLimit_ = 0;
  size_t totalBytes_ = 0;
  bool crossesFiles_ = false;

  Block block_ = Block::Options;
  TransformPair ctm_;
  int active_ = kAllBits;
  std::map<std::string, TransformPair> namedCS_;
  GraphicsState gs_;
  CowMap globalNamedMaterials_;
  std::vector<GraphicsState> gsStack_;
  std::vector<TransformPair> tStack_;
  std::vector<int> activeStack_;
  std::vector<OpenBlock> blocks_;
  int currentObject_ = -1;
  int defaultMaterial_ = -1;
  std::map<std::string, int> objectByName_;
  std::map<std::string, int> mediumByName_;
  std::set<std::string> warnedMedia_;
  SourceSpan lastSpan_;
};

}  // namespace

std::unique_ptr<SceneDescription> ParseFiles(const std::vector<std::string> &paths, const ParseOptions &opts) {
  auto scene = std::make_unique<SceneDescription>();
  Parser p(scene.get(), opts);
  for (const std::string &path : paths) p.ParseTopLevelFile(path);
  p.Finish();
  // An empty file (or one with only comments) is almost always the wrong
  // file or a failed generator; pbrt-v3 silently renders nothing.
  if (scene->directives.empty()) {
    SourceSpan where;
    if (scene->files.Count() > 0) where = SourceSpan{0, 0, 0, 1, 1};
    scene->diagnostics.push_back({Diagnostic::Severity::Error, where,
                                  "the scene is empty: no statements in " +
                                      std::string(paths.size() == 1 ? "the file" : "the files")});
  }
  return scene;
}

std::unique_ptr<SceneDescription> ParseString(const std::string &text, const std::string &displayName,
                                              const std::string &searchDirectory, const ParseOptions &opts) {
  auto scene = std::make_unique<SceneDescription>();
  scene->searchDirectory = searchDirectory;
  Parser p(scene.get(), opts);
  p.ParseText(text, displayName);
  p.Finish();
  return scene;
}

}  // namespace lsc
