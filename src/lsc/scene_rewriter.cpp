#include "lsc/scene_rewriter.h"

#include <unistd.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <set>

#include "parser/span_edit.h"
#include "spectrum/spectrum_conversion.h"
#include "util/atomic_file.h"

namespace lsc {

namespace fs = std::filesystem;

std::string FormatSceneNumber(double v) {
  float f = float(v);
  if (f == 0) return "0";
  char buf[64];
  auto r = std::to_chars(buf, buf + sizeof(buf), f);
  return std::string(buf, r.ptr);
}

namespace {

// A string literal the tokenizer reads back as `s`: a file name may hold '"'
// or '\\' (Include "q\"uote.lsc.pbrt"), which unescaped would end the
// string early or start an escape sequence.
std::string Quote(const std::string &s) {
  std::string q;
  q.reserve(s.size() + 2);
  q += '"';
  for (char c : s) {
    switch (c) {
      case '"': q += "\\\""; break;
      case '\\': q += "\\\\"; break;
      case '\n': q += "\\n"; break;
      case '\t': q += "\\t"; break;
      case '\r': q += "\\r"; break;
      default: q += c;
    }
  }
  q += '"';
  return q;
}

// Parameters whose string values are file names pbrt-v3 resolves against the
// search directory.
bool IsAssetPathParam(const Directive &d, const Param &p) {
  if (p.type == ParamType::Spectrum) return !p.strings.empty();
  if (p.type != ParamType::String) return false;
  if (d.kind == DirectiveKind::Film) return false;  // output image: relative to the working directory
  return p.name == "filename" || p.name == "mapname" || p.name == "bsdffile" || p.name == "lensfile";
}

bool IsRelative(const std::string &name) { return !name.empty() && !fs::path(name).is_absolute(); }

std::string Canon(const std::string &p) {
  std::error_code ec;
  fs::path c = fs::weakly_canonical(fs::absolute(p, ec), ec);
  return ec ? fs::absolute(p).lexically_normal().string() : c.string();
}

// Path to `target` (absolute or relative to the cwd) as seen from `dir`.
std::string RelativeTo(const std::string &target, const std::string &dir) {
  std::error_code ec;
  fs::path abs = fs::absolute(target, ec).lexically_normal();
  fs::path base = fs::absolute(dir.empty() ? "." : dir, ec).lexically_normal();
  fs::path rel = abs.lexically_relative(base);
  if (rel.empty()) return abs.string();
  return rel.generic_string();
}

}  // namespace

SceneRewriter::SceneRewriter(const SceneDescription &scene) : scene_(scene) {
  edit_.resize(scene.lights.size());
  // Area light active before each AreaLightSource in its scope (pbrt-v3:
  // AttributeBegin/End and ObjectBegin/End save and restore it).
  std::map<int, int> lightOfDirective;
  for (size_t i = 0; i < scene.lights.size(); ++i)
    if (scene.lights[i].directive >= 0) lightOfDirective[scene.lights[i].directive] = int(i);
  std::vector<int> prevArea(scene.lights.size(), -1);
  std::vector<int> stack;
  int current = -1;
  for (size_t di = 0; di < scene.directives.size(); ++di) {
    switch (scene.directives[di].kind) {
      case DirectiveKind::AttributeBegin: case DirectiveKind::ObjectBegin: stack.push_back(current); break;
      case DirectiveKind::AttributeEnd: case DirectiveKind::ObjectEnd:
        if (!stack.empty()) { current = stack.back(); stack.pop_back(); }
        break;
      case DirectiveKind::WorldBegin: current = -1; stack.clear(); break;
      case DirectiveKind::AreaLightSource: {
        auto it = lightOfDirective.find(int(di));
        if (it != lightOfDirective.end()) {
          prevArea[size_t(it->second)] = current;
          current = it->second;
        }
        break;
      }
      default: break;
    }
  }
  for (size_t i = 0; i < scene.lights.size(); ++i) {
    const LightEntity &l = scene.lights[i];
    LightEditability &e = edit_[i];
    e.removable = e.scalable = true;
    auto no = [&](const std::string &why) {
      e.removable = e.scalable = false;
      e.reason = why;
    };
    const Directive *d = l.directive >= 0 && size_t(l.directive) < scene.directives.size()
                             ? &scene.directives[size_t(l.directive)] : nullptr;
    if (!d || !l.span.Valid() || !d->span.Valid()) { no("no source statement"); continue; }
    if (l.object >= 0) { no("inside an ObjectBegin block (instanced)"); continue; }
    if (d->crossesFiles) { no("statement continues across an Include boundary"); continue; }
    if (d->argSpans.empty()) { no("statement has no type string"); continue; }
    if (l.isArea && prevArea[i] >= 0) {
      e.removable = false;
      e.reason = "deleting it would make its shapes emit the enclosing scope's area light (" +
                 scene.Location(scene.lights[size_t(prevArea[i])].span) + ")";
    }
    const Param *sc = l.params.FindAnyType("scale");
    if (sc && sc->type == ParamType::Spectrum && !sc->strings.empty()) {
      e.scalable = false;
      e.reason = "its \"scale\" is a spectrum file, which cannot be multiplied in the text";
    }
    if (sc && IsSpectrumType(sc->type) && !sc->valueSpan.Valid()) {
      e.scalable = false;
      e.reason = "its \"scale\" has no source span";
    }
  }
}

RewriteResult SceneRewriter::Rewrite(const std::vector<float> &scales, const RewriteOptions &opt) const {
  std::vector<LightChange> changes(scales.size());
  for (size_t i = 0; i < scales.size(); ++i) changes[i].scale = scales[i];
  return Rewrite(changes, opt);
}

RewriteResult SceneRewriter::Rewrite(const std::vector<LightChange> &changes, const RewriteOptions &opt) const {
  const SceneDescription &sc = scene_;
  if (changes.size() != sc.lights.size())
    throw RewriteError("LSC rewriter: " + std::to_string(changes.size()) + " scales for " +
                       std::to_string(sc.lights.size()) + " lights");
  if (!opt.inPlace && opt.outputPath.empty()) throw RewriteError("LSC rewriter: no output path given");
  SpanEditor ed(sc.files);
  RewriteResult res;
  const int F = sc.files.Count();
  std::vector<char> lightEdit(static_cast<size_t>(F), 0);

  // ---- light edits ----
  for (size_t i = 0; i < sc.lights.size(); ++i) {
    const LightChange &change = changes[i];
    float s = change.scale;
    const LightEntity &l = sc.lights[i];
    if (!(s >= 0) || !std::isfinite(s))
      throw RewriteError("LSC rewriter: invalid scale " + std::to_string(s) + " for light " + std::to_string(i));
    for (float t : change.tint)
      if (!(t >= 0) || !std::isfinite(t))
        throw RewriteError("LSC rewriter: invalid tint " + std::to_string(t) + " for light " + std::to_string(i));
    if (!(change.kelvin >= 0) || !std::isfinite(change.kelvin))
      throw RewriteError("LSC rewriter: invalid temperature " + std::to_string(change.kelvin) + " K for light " +
                         std::to_string(i));
    const bool tinted = change.HasTint();
    if (s == 1.f && !tinted) continue;
    const LightEditability &e = edit_[i];
    const std::string where = sc.Location(l.span);
    // A new spectrum "scale": over a non-spectrum one (which pbrt-v3
    // ignores), else inserted after the light's type.
    auto SetScaleParam = [&](const Param *p, const std::string &ins) {
      if (p && p->span.Valid()) {
        ed.Replace(p->span, ins);
      } else {
        const SourceSpan &typeSpan = sc.directives[size_t(l.directive)].argSpans[0];
        ed.Insert(typeSpan.file, typeSpan.end, " " + ins);
      }
    };
    if (s == 0) {
      if (!e.removable) throw RewriteError(where + ": light cannot be removed: " + e.reason);
      ed.DeleteStatement(sc.directives[size_t(l.directive)].span);
      ++res.removedLights;
    } else if (tinted) {
      if (!e.scalable) throw RewriteError(where + ": light cannot be scaled: " + e.reason);
      Spectrum t(change.tint[0], change.tint[1], change.tint[2]);
      if (change.kelvin > 0) t = BlackbodyNormalized(change.kelvin);
      const Param *p = l.params.FindAnyType("scale");
      auto rgbText = [](const Spectrum &v) {
        return "\"rgb scale\" [" + FormatSceneNumber(v.r) + " " + FormatSceneNumber(v.g) + " " + FormatSceneNumber(v.b) + "]";
      };
      if (p && p->type == ParamType::RGB && p->numbers.size() == 3) {
        std::vector<double> v = p->numbers;
        for (int c = 0; c < 3; ++c) v[size_t(c)] = float(v[size_t(c)]) * (s * t[c]);
        ed.Replace(p->valueSpan, "[" + FormatSceneNumber(v[0]) + " " + FormatSceneNumber(v[1]) + " " +
                                     FormatSceneNumber(v[2]) + "]");
      } else if (p && IsSpectrumType(p->type)) {
        // xyz, blackbody or an inline sampled spectrum: its RGB, as the
        // renderer converts it, times s * t.
        Spectrum old;
        std::string err;
        if (!ConvertSpectrumParam(*p, &old, sc.searchDirectory, &err))
          throw RewriteError(where + ": light cannot be tinted: its \"scale\": " + err);
        ed.Replace(p->span, rgbText(old * (t * s)));
      } else {
        std::string ins = change.kelvin > 0 ? "\"blackbody scale\" [" + FormatSceneNumber(change.kelvin) + " " +
                                                  FormatSceneNumber(s) + "]"
                                            : rgbText(t * s);
        SetScaleParam(p, ins);
      }
      ++res.scaledLights;
    } else {
      if (!e.scalable) throw RewriteError(where + ": light cannot be scaled: " + e.reason);
      const Param *p = l.params.FindAnyType("scale");
      if (p && IsSpectrumType(p->type)) {
        std::vector<double> v = p->numbers;
        if (p->type == ParamType::RGB || p->type == ParamType::XYZ) {
          for (double &x : v) x *= s;
        } else if (p->type == ParamType::Blackbody) {  // (temperature, scale) pairs
          if (v.size() == 1) v.push_back(1.0);
          for (size_t k = 1; k < v.size(); k += 2) v[k] *= s;
        } else {  // sampled spectrum: (lambda, value) pairs
          for (size_t k = 1; k < v.size(); k += 2) v[k] *= s;
        }
        std::string text = "[";
        for (size_t k = 0; k < v.size(); ++k) {
          if (k) text += ' ';
          text += FormatSceneNumber(v[k]);
        }
        text += "]";
        ed.Replace(p->valueSpan, text);
      } else {
        std::string ss = FormatSceneNumber(s);
        std::string ins = "\"rgb scale\" [" + ss + " " + ss + " " + ss + "]";
        SetScaleParam(p, ins);
      }
      ++res.scaledLights;
    }
    lightEdit[size_t(l.span.file)] = 1;
  }

  // ---- which files are written, and where ----
  const std::string outPath = opt.inPlace ? sc.files.Get(0).path : opt.outputPath;
  const std::string outDir = fs::path(outPath).parent_path().string();
  const bool relocate = !opt.inPlace && Canon(outDir.empty() ? "." : outDir) !=
                                            Canon(sc.searchDirectory.empty() ? "." : sc.searchDirectory);
  std::vector<char> hasRelative(static_cast<size_t>(F), 0);
  if (relocate) {
    for (const Directive &d : sc.directives) {
      if (d.fileIndex < 0) continue;
      if (d.kind == DirectiveKind::Include && IsRelative(d.strings[0])) hasRelative[size_t(d.fileIndex)] = 1;
      for (const Param &p : d.params.Items())
        if (IsAssetPathParam(d, p))
          for (const std::string &s : p.strings)
            if (IsRelative(s)) hasRelative[size_t(d.fileIndex)] = 1;
    }
  }
  std::vector<char> write(static_cast<size_t>(F), 0);
  for (int f = 0; f < F; ++f) {
    if (!(lightEdit[size_t(f)] || hasRelative[size_t(f)])) continue;
    for (int g = f; g >= 0 && !write[size_t(g)]; g = sc.files.Get(g).includedFrom) write[size_t(g)] = 1;
  }
  if (!opt.inPlace) write[0] = 1;

  std::set<std::string> inputs;
  for (int f = 0; f < F; ++f) inputs.insert(Canon(sc.files.Get(f).path));
  std::vector<std::string> newPath(static_cast<size_t>(F));
  std::set<std::string> used;
  for (int f = 0; f < F; ++f) {
    if (!write[size_t(f)]) continue;
    if (opt.inPlace) {
      newPath[size_t(f)] = sc.files.Get(f).path;
      continue;
    }
    if (f == 0) {
      newPath[0] = outPath;
    } else {
      // An Include file, or a further top-level file (pbrt-v3 reads several
      // files given on the command line as one scene, in order).
      std::string stem = fs::path(sc.files.Get(f).path).stem().string();
      for (int k = 1;; ++k) {
        std::string name =
            stem + opt.includeSuffix + (k == 1 ? std::string(".pbrt") : std::to_string(k) + ".pbrt");
        std::string p = (fs::path(outDir) / name).string();
        if (!used.count(Canon(p)) && !inputs.count(Canon(p))) {
          newPath[size_t(f)] = p;
          break;
        }
      }
    }
    std::string c = Canon(newPath[size_t(f)]);
    if (inputs.count(c))
      throw RewriteError("LSC: output " + newPath[size_t(f)] +
                         " would overwrite an input file (choose another output or use in-place mode)");
    used.insert(c);
  }

  // ---- Include and asset path edits in written files ----
  if (!opt.inPlace) {
    for (const Directive &d : sc.directives) {
      if (d.fileIndex < 0 || !write[size_t(d.fileIndex)] || newPath[size_t(d.fileIndex)].empty()) continue;
      if (d.kind == DirectiveKind::Include && d.includedFile >= 0 && !d.argSpans.empty()) {
        int c = d.includedFile;
        if (write[size_t(c)])
          ed.Replace(d.argSpans[0], Quote(RelativeTo(newPath[size_t(c)], outDir)));
        else if (relocate && IsRelative(d.strings[0]))
          ed.Replace(d.argSpans[0], Quote(RelativeTo(sc.files.Get(c).path, outDir)));
      }
      if (!relocate) continue;
      for (const Param &p : d.params.Items()) {
        if (!IsAssetPathParam(d, p) || p.strings.size() != 1 || !IsRelative(p.strings[0])) continue;
        if (!p.valueSpan.Valid()) continue;
        ed.Replace(p.valueSpan, Quote(RelativeTo(sc.ResolvePath(p.strings[0]), outDir)));
      }
    }
  }

  // The files to render the result with, in the input's order.
  for (int f = 0; f < F; ++f)
    if (sc.files.Get(f).includedFrom < 0)
      res.topLevelFiles.push_back(!newPath[size_t(f)].empty() ? newPath[size_t(f)] : sc.files.Get(f).path);
  if (res.topLevelFiles.size() > 1) {
    std::string cmd;
    for (const std::string &t : res.topLevelFiles) cmd += " " + t;
    res.notes.push_back("the scene was read from " + std::to_string(res.topLevelFiles.size()) +
                        " top-level files; render the result with all of them, in this order:" + cmd);
  }

  std::map<int, std::string> texts;
  std::string err;
  if (!ed.Apply(&texts, &err)) throw RewriteError("LSC rewriter: " + err);
  for (int f = 0; f < F; ++f) {
    if (!write[size_t(f)] || newPath[size_t(f)].empty()) continue;
    auto it = texts.find(f);
    RewrittenFile rf;
    rf.sourceFile = f;
    rf.path = newPath[size_t(f)];
    rf.text = it != texts.end() ? it->second : sc.files.Get(f).text;
    if (opt.inPlace && it == texts.end()) continue;
    rf.replacesInput = opt.inPlace;
    res.files.push_back(std::move(rf));
  }
  return res;
}

void SceneRewriter::Write(const RewriteResult &result, bool newFilesOnly) {
  std::vector<std::unique_ptr<AtomicFile>> files;
  if (newFilesOnly)
    for (const RewrittenFile &f : result.files) {
      std::error_code ec;
      if (fs::exists(fs::symlink_status(f.path, ec)))
        throw RewriteError(f.path + ": exists; not replacing it (the output's name comes from the scene, which "
                                    "may not replace files; nothing was written)");
    }
  for (const RewrittenFile &f : result.files) {
    fs::path parent = fs::path(f.path).parent_path();
    const std::string dir = parent.empty() ? std::string(".") : parent.string();
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw RewriteError(f.path + ": output folder " + dir + " does not exist");
    if (access(dir.c_str(), W_OK) != 0) throw RewriteError(f.path + ": output folder " + dir + " is not writable");
    files.push_back(
        std::make_unique<AtomicFile>(f.path, (f.replacesInput ? unsigned(AtomicFile::kMayReplaceInput) : 0u) |
                                                 (newFilesOnly ? unsigned(AtomicFile::kNoReplace) : 0u)));
    std::ofstream os(files.back()->TempPath(), std::ios::binary | std::ios::trunc);
    os.write(f.text.data(), std::streamsize(f.text.size()));
    os.close();
    if (!os) throw RewriteError(f.path + ": cannot write (disk full or no permission)");  // temporaries removed
  }
  for (auto &a : files) {
    std::string err;
    if (!a->Commit(&err)) throw RewriteError(err);
  }
}

}  // namespace lsc
