// Rendering on a farm, the parts that need no renderer: --sample-range's
// syntax and arithmetic (film/render_part.h), the scene hash that ties the
// parts to one scene (parser/scene_hash.h), partial light-group EXRs and
// their exact merge (image/light_group_exr.h, MergePartialExrs) with its
// errors. Parts rendered by the real renderer are checked in
// farm_render_test.cpp and, on Slurm, by tests/slurm/slurm_test.sh.
#include <doctest/doctest.h>

#include <ImfInputFile.h>
#include <ImfStringAttribute.h>

#include <filesystem>
#include <random>

#include "file_test_util.h"
#include "image/exr_file.h"
#include "image/light_group_exr.h"
#include "parser/parser.h"
#include "parser/scene_hash.h"

using namespace lsc;

namespace {

struct TempDir : test::ScopedTempDir {
  TempDir() : ScopedTempDir("lsc_farm_merge_test") {}
};

TEST_CASE("farm: --sample-range syntax and equal parts") {
  SampleRangeRequest r;
  std::string why;
  REQUIRE(ParseSampleRange("4:12", &r, &why));
  CHECK_FALSE(r.byPart);
  CHECK(r.Resolve(16) == SampleRange{4, 12});
  REQUIRE(ParseSampleRange("2/3", &r, &why));
  CHECK(r.byPart);
  // Parts of 16 in 3: 5, 5, 6 units; together exactly 0:16.
  SampleRangeRequest p;
  int64_t at = 0;
  for (int i = 0; i < 3; ++i) {
    REQUIRE(ParseSampleRange(std::to_string(i) + "/3", &p, &why));
    SampleRange s = p.Resolve(16);
    CHECK(s.begin == at);
    CHECK(s.Size() >= 5);
    CHECK(s.Size() <= 6);
    at = s.end;
  }
  CHECK(at == 16);
  // More parts than units: some parts are empty, none overlap.
  REQUIRE(ParseSampleRange("0/5", &p, &why));
  CHECK(p.Resolve(2).Size() == 0);
  for (const char *bad : {"", "4", "8:4", "-1:3", "3/3", "1/0", "a:b", "1:2:3", "1/2:3", "+1:2"}) {
    CAPTURE(bad);
    CHECK_FALSE(ParseSampleRange(bad, &r, &why));
    CHECK(!why.empty());
  }
}

TEST_CASE("farm: ranges, gaps and their text") {
  RenderPart part;
  part.unit = "samples";
  part.total = 16;
  part.ranges = NormalizeRanges({{8, 12}, {0, 4}, {4, 6}});
  CHECK(FormatRanges(part.ranges) == "0:6,8:12");
  CHECK(part.Covered() == 10);
  CHECK(FormatRanges(part.Missing()) == "6:8,12:16");
  std::vector<SampleRange> back;
  REQUIRE(ParseRanges("0:6,8:12", &back));
  CHECK(back == part.ranges);
  CHECK_FALSE(ParseRanges("0:6,", &back));
  CHECK_FALSE(ParseRanges("6:0", &back));
}

const char *kScene = R"(LookAt 0 1 -5  0 0 0  0 1 0
Camera "perspective" "float fov" [ 40 ]
Film "image" "integer xresolution" [ 32 ] "integer yresolution" [ 24 ]
Sampler "halton" "integer pixelsamples" [ 16 ]
WorldBegin
LightSource "point" "rgb I" [ 1 2 3 ] "point from" [ 0 2 0 ]
Material "matte" "rgb Kd" [ 0.5 0.5 0.5 ]
Shape "sphere" "float radius" [ 1 ]
WorldEnd
)";

std::string HashOf(const std::string &text) {
  return SceneHashString(*ParseString(text, "scene.pbrt", "."));
}

TEST_CASE("farm: the scene hash is of what the scene says, not of its formatting") {
  const std::string h = HashOf(kScene);
  CHECK(h.size() == 16);
  // Spacing, comments, brackets around single values, 2 vs 2.0, synonyms,
  // parameter order: the same scene.
  CHECK(HashOf(R"(# a comment
LookAt 0 1 -5 0 0 0 0 1 0   Camera "perspective" "float fov" 40
Film "image" "integer yresolution" 24 "integer xresolution" 32
Sampler "halton" "integer pixelsamples" 16
WorldBegin
  LightSource "point" "color I" [ 1.0 2 3e0 ] "point3 from" [ 0 2 0 ]
  Material "matte" "rgb Kd" [ .5 .5 .5 ]
  Shape "sphere" "float radius" 1
WorldEnd)") == h);
  // --cat's normalised text is the same scene too.
  CHECK(HashOf(FormatScene(*ParseString(kScene, "scene.pbrt", "."))) == h);
  // Any change of content is another scene.
  std::string s = kScene;
  for (auto [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"[ 1 2 3 ]", "[ 1 2 3.001 ]"},
           {"pixelsamples\" [ 16 ]", "pixelsamples\" [ 32 ]"},
           {"\"float radius\" [ 1 ]", "\"float radius\" [ 1 ] \"float zmax\" [ 0.5 ]"},
           {"\"matte\"", "\"plastic\""},
           {"LightSource", "AttributeBegin LightSource"},
       }) {
    std::string t = s;
    REQUIRE(t.find(from) != std::string::npos);
    t.replace(t.find(from), from.size(), to);
    if (to.rfind("AttributeBegin", 0) == 0) t.replace(t.find("Material"), 0, "AttributeEnd\n");
    CAPTURE(to);
    CHECK(HashOf(t) != h);
  }
}

// A part's accumulators: integer-valued sums and weights (their float sums
// are exact in any order, so merged parts must equal the whole bit for bit,
// which isolates the merge's bookkeeping from rounding).
struct Parts {
  LightGroupImage whole;
  std::vector<LightGroupImage> parts;
};

Parts MakeParts(const std::vector<SampleRange> &ranges, bool splats, unsigned seed) {
  std::vector<LightGroup> groups = {{"key", {0}}, {"fill", {1, 3}}, {"sky", {}}};
  const int W = 9, H = 7, NH = 2, total = 16;
  Parts P;
  P.whole = LightGroupImage(W, H, groups, NH);
  P.whole.fullWidth = 20;
  P.whole.fullHeight = 10;
  P.whole.originX = 3;
  P.whole.originY = 2;
  P.whole.samplesPerPixel = total;
  P.whole.seed = 77;
  if (splats) {
    P.whole.AllocateSplats();
    P.whole.splatScale = {0.375f, 0.625f};
  }
  std::mt19937 rng(seed);
  for (const SampleRange &r : ranges) {
    LightGroupImage p = P.whole.EmptyLike(H);
    p.part.unit = "samples";
    p.part.total = total;
    p.part.ranges = {r};
    for (int h = 0; h < NH; ++h)
      for (int i = 0; i < p.NumPixels(); ++i) {
        // Samples of this part that fall in half h (first / second half of 0:16).
        int64_t n = std::max<int64_t>(0, std::min<int64_t>(r.end, h ? total : total / 2) -
                                             std::max<int64_t>(r.begin, h ? total / 2 : 0));
        p.Weight(h)[i] = float(n * int64_t(rng() % 5));
        for (int g = 0; g < p.NumGroups(); ++g)
          for (int c = 0; c < 3; ++c) {
            p.Sum(h, g)[i * 3 + c] = n ? float(rng() % 1000) : 0.f;
            if (splats) p.Splat(h, g)[i * 3 + c] = n ? float(rng() % 64) : 0.f;
          }
      }
    for (int h = 0; h < NH; ++h) {
      for (int i = 0; i < p.NumPixels(); ++i) P.whole.Weight(h)[i] += p.Weight(h)[i];
      for (int g = 0; g < p.NumGroups(); ++g)
        for (int i = 0; i < p.NumPixels() * 3; ++i) {
          P.whole.Sum(h, g)[i] += p.Sum(h, g)[i];
          if (splats) P.whole.Splat(h, g)[i] += p.Splat(h, g)[i];
        }
    }
    P.parts.push_back(std::move(p));
  }
  P.whole.FoldSplats();
  return P;
}

ExrWriteOptions Meta(const std::string &hash = "00000000feedf00d") {
  ExrWriteOptions o;
  o.sceneHash = hash;
  o.integrator = "path";
  o.settings = "quick=0";
  return o;
}

std::vector<std::string> WriteParts(const TempDir &dir, const Parts &P, const std::string &prefix = "part") {
  std::vector<std::string> files;
  for (size_t i = 0; i < P.parts.size(); ++i) {
    std::string f = dir / (prefix + std::to_string(i) + ".exr"), err;
    REQUIRE_MESSAGE(WriteLightGroupExr(f, P.parts[i], &err, Meta()), err);
    files.push_back(f);
  }
  return files;
}

// Every channel and every lsc: attribute of two EXRs, compared.
void CheckSameFile(const std::string &a, const std::string &b) {
  std::unique_ptr<Imf::InputFile> fa, fb;
  std::string why;
  REQUIRE_MESSAGE(OpenExrInput(a, &fa, &why), why);
  REQUIRE_MESSAGE(OpenExrInput(b, &fb, &why), why);
  const Imf::Header &ha = fa->header(), &hb = fb->header();
  CHECK(ha.dataWindow() == hb.dataWindow());
  CHECK(ha.displayWindow() == hb.displayWindow());
  std::vector<std::string> ca = ExrChannelNames(ha), cb = ExrChannelNames(hb);
  REQUIRE(ca == cb);
  for (auto it = ha.begin(); it != ha.end(); ++it) {
    std::string n = it.name();
    if (n.rfind("lsc:", 0) != 0) continue;
    CAPTURE(n);
    REQUIRE(hb.find(n) != hb.end());
    CHECK(std::string(it.attribute().typeName()) == hb.find(n).attribute().typeName());
  }
  for (auto it = hb.begin(); it != hb.end(); ++it)
    if (std::string(it.name()).rfind("lsc:", 0) == 0) CHECK(ha.find(it.name()) != ha.end());
  for (const char *n : {"lsc:spp", "lsc:seed", "lsc:halfSpp", "lsc:groups", "lsc:groupLights", "lsc:halves",
                        "lsc:sceneHash", "lsc:integrator", "lsc:settings"}) {
    CAPTURE(n);
    CHECK(ExrString(ha, n) == ExrString(hb, n));
    CHECK(ExrStrings(ha, n) == ExrStrings(hb, n));
    CHECK(ExrInts(ha, n) == ExrInts(hb, n));
  }
  const Imath::Box2i dw = ha.dataWindow();
  const int W = dw.max.x - dw.min.x + 1, H = dw.max.y - dw.min.y + 1, C = int(ca.size());
  std::vector<float> pa(size_t(W) * size_t(H) * size_t(C)), pb(pa.size());
  Imf::FrameBuffer ba, bb;
  for (int c = 0; c < C; ++c) {
    ba.insert(ca[size_t(c)], InterleavedFloatSlice(pa.data(), dw, dw.min.y, C, c));
    bb.insert(ca[size_t(c)], InterleavedFloatSlice(pb.data(), dw, dw.min.y, C, c));
  }
  fa->setFrameBuffer(ba);
  fa->readPixels(dw.min.y, dw.max.y);
  fb->setFrameBuffer(bb);
  fb->readPixels(dw.min.y, dw.max.y);
  size_t differ = 0;
  for (size_t i = 0; i < pa.size(); ++i) differ += std::memcmp(&pa[i], &pb[i], sizeof(float)) != 0;
  CHECK(differ == 0);
}

}  // namespace

TEST_CASE("farm: a part's EXR holds its accumulators and is refused as buffers") {
  TempDir dir;
  Parts P = MakeParts({{0, 6}, {6, 16}}, true, 1);
  std::vector<std::string> files = WriteParts(dir, P);
  std::unique_ptr<Imf::InputFile> f;
  std::string why;
  REQUIRE(OpenExrInput(files[0], &f, &why));
  const Imf::Header &h = f->header();
  CHECK(ExrString(h, "lsc:sampleRanges") == "0:6");
  CHECK(ExrString(h, "lsc:rangeUnit") == "samples");
  CHECK(ExrString(h, "lsc:rangeTotal") == "16");
  CHECK(ExrString(h, "lsc:splatScale") == "0.375 0.625");
  CHECK(ExrInt(h, "lsc:spp", 0) == 16);  // the whole render's
  std::vector<std::string> ch = ExrChannelNames(h);
  for (const char *n : {"R", "G", "B", "sumA.key.R", "sumB.sky.B", "weightA", "weightB", "splatA.fill.G", "splatB.key.R"})
    CHECK_MESSAGE(std::find(ch.begin(), ch.end(), n) != ch.end(), n);
  CHECK(std::find(ch.begin(), ch.end(), "key.R") == ch.end());
  LightGroupImage img;
  CHECK_FALSE(ReadLightGroupExr(files[0], &img, &why));
  CHECK(why.find("partial render") != std::string::npos);
  CHECK(why.find("--merge") != std::string::npos);
}

TEST_CASE("farm: merged parts are the file of the whole render") {
  for (bool splats : {false, true}) {
    CAPTURE(splats);
    TempDir dir;
    // Unequal parts, given out of order; one part straddles the halves.
    Parts P = MakeParts({{0, 3}, {3, 11}, {11, 12}, {12, 16}}, splats, 2);
    std::vector<std::string> files = WriteParts(dir, P);
    std::swap(files[0], files[3]);
    std::string whole = dir / "whole.exr", merged = dir / "merged.exr", err;
    REQUIRE_MESSAGE(WriteLightGroupExr(whole, P.whole, &err, Meta()), err);
    PartialMergeReport rep;
    REQUIRE_MESSAGE(MergePartialExrs(files, merged, {}, &rep, &err), err);
    CHECK(rep.complete);
    CHECK(FormatRanges(rep.part.ranges) == "0:16");
    CheckSameFile(whole, merged);
    CHECK_FALSE(dir.HasTempFiles());
    // The merged file is ordinary buffers again.
    LightGroupImage img;
    LightGroupExrInfo info;
    REQUIRE_MESSAGE(ReadLightGroupExr(merged, &img, &err, {}, &info), err);
    CHECK(img.NumHalves() == 2);
    CHECK(info.sceneHash == "00000000feedf00d");
  }
}

TEST_CASE("farm: merging in steps (--merge-incomplete) gives the same file") {
  TempDir dir;
  Parts P = MakeParts({{0, 4}, {4, 8}, {8, 12}, {12, 16}}, true, 3);
  std::vector<std::string> f = WriteParts(dir, P);
  std::string a = dir / "a.exr", b = dir / "b.exr", all = dir / "all.exr", direct = dir / "direct.exr", err;
  PartialMergeOptions inc;
  inc.allowIncomplete = true;
  PartialMergeReport rep;
  REQUIRE_MESSAGE(MergePartialExrs({f[0], f[2]}, a, inc, &rep, &err), err);
  CHECK_FALSE(rep.complete);
  CHECK(FormatRanges(rep.missing) == "4:8,12:16");
  std::unique_ptr<Imf::InputFile> in;
  REQUIRE(OpenExrInput(a, &in, &err));
  CHECK(ExrString(in->header(), "lsc:sampleRanges") == "0:4,8:12");
  REQUIRE_MESSAGE(MergePartialExrs({f[1], f[3]}, b, inc, &rep, &err), err);
  REQUIRE_MESSAGE(MergePartialExrs({a, b}, all, {}, &rep, &err), err);
  CHECK(rep.complete);
  REQUIRE_MESSAGE(MergePartialExrs(f, direct, {}, &rep, &err), err);
  CheckSameFile(direct, all);
}

TEST_CASE("farm: merge errors name the gap, the overlap, the other scene") {
  TempDir dir;
  Parts P = MakeParts({{0, 4}, {4, 8}, {8, 12}, {12, 16}}, false, 4);
  std::vector<std::string> f = WriteParts(dir, P);
  std::string out = dir / "out.exr", err;
  PartialMergeReport rep;
  auto fails = [&](const std::vector<std::string> &in, const std::string &expect) {
    err.clear();
    CHECK_FALSE(MergePartialExrs(in, out, {}, &rep, &err));
    CAPTURE(err);
    CHECK(err.find(expect) != std::string::npos);
    CHECK_FALSE(std::filesystem::exists(out));
  };
  // A gap: which samples are missing.
  fails({f[0], f[1], f[3]}, "missing samples 8:12 of 0:16");
  fails({f[3]}, "missing samples 0:12 of 0:16");
  // The same part twice, and overlapping parts of two splits.
  fails({f[0], f[1], f[1], f[2], f[3]}, "overlap");
  Parts Q = MakeParts({{2, 6}}, false, 5);
  std::vector<std::string> q = WriteParts(dir, Q, "other");
  fails({f[0], q[0], f[1], f[2], f[3]}, "samples 2:6 overlap samples 0:4");
  // Another scene, seed, resolution; a complete render; nothing at all.
  auto variant = [&](const std::string &name, auto edit, ExrWriteOptions o) {
    LightGroupImage p = P.parts[2];
    edit(p);
    std::string path = dir / name;
    REQUIRE(WriteLightGroupExr(path, p, &err, o));
    return path;
  };
  std::string other = variant("scene.exr", [](LightGroupImage &) {}, Meta("1111111111111111"));
  fails({f[0], f[1], other, f[3]}, "another scene");
  std::string seed = variant("seed.exr", [](LightGroupImage &p) { p.seed = 78; }, Meta());
  fails({f[0], f[1], seed, f[3]}, "another seed");
  std::string crop = variant("crop.exr", [](LightGroupImage &p) { p.originX = 4; }, Meta());
  fails({f[0], f[1], crop, f[3]}, "image windows");
  std::string whole = variant("whole.exr", [](LightGroupImage &p) { p.part = RenderPart(); }, Meta());
  fails({f[0], f[1], whole, f[3]}, "not a partial render");
  fails({}, "no partial renders");
  fails({f[0], dir / "nope.exr"}, "nope.exr");
}
