// FormatScene (--cat): the directive list printed back as normalized pbrt-v3
// syntax. Include statements are replaced by the directives they pulled in
// (those follow them in SceneDescription::directives) and left as a comment.
// Numbers are printed in the shortest form that reads back to the same
// double (std::to_chars), so parsing the output gives an equivalent scene.
#include <algorithm>
#include <charconv>

#include "parser/parser.h"

namespace lsc {

namespace {

void AppendNumber(std::string &out, double v) {
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), v);
  out.append(buf, r.ptr);
}

void AppendQuoted(std::string &out, const std::string &s) {
  out.push_back('"');
  for (char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\t': out += "\\t"; break;
      case '\r': out += "\\r"; break;
      case '\b': out += "\\b"; break;
      case '\f': out += "\\f"; break;
      default: out.push_back(c);
    }
  }
  out.push_back('"');
}

// Nesting deeper than this is not indented further: 100,000 nested
// AttributeBegin would otherwise print 2 * 10^10 spaces.
constexpr int kMaxIndentLevels = 16;
void Indent(std::string &out, int n) { out.append(size_t(std::clamp(n, 0, kMaxIndentLevels)) * 4, ' '); }

void AppendParam(std::string &out, const Param &p, int indent) {
  out.push_back('\n');
  Indent(out, indent + 2);
  AppendQuoted(out, p.typeName + " " + p.name);
  out += " [";
  constexpr size_t kPerLine = 12;
  size_t count = 0;
  auto sep = [&]() {
    if (count > 0 && count % kPerLine == 0) {
      out.push_back('\n');
      Indent(out, indent + 3);
    } else {
      out.push_back(' ');
    }
    ++count;
  };
  if (p.type == ParamType::Bool) {
    for (bool b : p.bools) {
      sep();
      out += b ? "\"true\"" : "\"false\"";
    }
  } else if (p.type == ParamType::String || p.type == ParamType::Texture ||
             (p.type == ParamType::Spectrum && !p.strings.empty())) {
    for (const std::string &s : p.strings) {
      sep();
      AppendQuoted(out, s);
    }
  } else if (p.type == ParamType::Integer) {
    for (double v : p.numbers) {  // integer literals only (the parser checked the range)
      sep();
      char buf[32];
      auto r = std::to_chars(buf, buf + sizeof(buf), (long long)v);
      out.append(buf, r.ptr);
    }
  } else {
    for (double v : p.numbers) {
      sep();
      AppendNumber(out, v);
    }
  }
  out += " ]";
}

bool OpensBlock(DirectiveKind k) {
  return k == DirectiveKind::AttributeBegin || k == DirectiveKind::TransformBegin ||
         k == DirectiveKind::ObjectBegin || k == DirectiveKind::WorldBegin;
}
bool ClosesBlock(DirectiveKind k) {
  return k == DirectiveKind::AttributeEnd || k == DirectiveKind::TransformEnd ||
         k == DirectiveKind::ObjectEnd || k == DirectiveKind::WorldEnd;
}

}  // namespace

std::string FormatScene(const SceneDescription &scene) { return FormatScene(scene, DirectiveRewrite()); }

std::string FormatScene(const SceneDescription &scene, const DirectiveRewrite &rewrite) {
  std::string out;
  out.reserve(1 << 16);
  out += "# Scene printed by lsc (--cat): Include statements expanded\n";
  int indent = 0;
  Directive replaced;
  for (const Directive &original : scene.directives) {
    const Directive &d = rewrite && rewrite(original, &replaced) ? replaced : original;
    if (ClosesBlock(d.kind)) indent = std::max(0, indent - 1);
    if (d.kind == DirectiveKind::WorldBegin) out.push_back('\n');
    Indent(out, indent);
    if (d.kind == DirectiveKind::Include) {
      out += "# Include ";
      AppendQuoted(out, d.strings.empty() ? std::string() : d.strings[0]);
      out += " (expanded below)\n";
      continue;
    }
    out += DirectiveName(d.kind);
    const bool bracket = d.kind == DirectiveKind::Transform || d.kind == DirectiveKind::ConcatTransform;
    if (bracket) out += " [";
    for (double v : d.numbers) {
      out.push_back(' ');
      AppendNumber(out, v);
    }
    if (bracket) out += " ]";
    for (const std::string &s : d.strings) {
      out.push_back(' ');
      if (d.kind == DirectiveKind::ActiveTransform) out += s;  // bare word
      else AppendQuoted(out, s);
    }
    for (const Param &p : d.params.Items()) AppendParam(out, p, indent);
    out.push_back('\n');
    if (OpensBlock(d.kind)) ++indent;
  }
  return out;
}

}  // namespace lsc
