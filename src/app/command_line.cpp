#include "app/command_line.h"

#include "lsc/lsc_settings.h"

#include <cerrno>
#include <cstdlib>

namespace lsc {
namespace {

bool ParseInt(const std::string &s, long long lo, long long hi, long long *v) {
  if (s.empty()) return false;
  char *end = nullptr;
  errno = 0;
  long long x = std::strtoll(s.c_str(), &end, 10);
  if (errno || *end || x < lo || x > hi) return false;
  *v = x;
  return true;
}

bool ParseFloat(const std::string &s, float *v) {
  if (s.empty()) return false;
  char *end = nullptr;
  errno = 0;
  float x = std::strtof(s.c_str(), &end);
  if (errno || *end) return false;
  *v = x;
  return true;
}

// --lsc-* flags that take no value.
bool IsLscSwitch(const std::string &name) { return name == "in-place"; }

}  // namespace

std::string UsageText() {
  return R"(usage: lsc-pbrt [<options>] <filename.pbrt...>
Rendering options (as pbrt-v3):
  --help               Print this help text.
  --nthreads <num>     Use specified number of threads for rendering.
  --outfile <filename> Write the final image to the given filename.
  --quick              Automatically reduce a number of quality settings to
                       render more quickly.
  --quiet              Suppress all text output other than error messages.
  --verbose            Print more information while rendering.
  --cropwindow <x0> <x1> <y0> <y1>
                       Render only the given crop window of the image
                       (fractions of the image, as Film "cropwindow").
  --spp <n>            Override the sampler's pixel samples.
  --seed <n>           Seed for every random choice (default 0).
  --permissive         Render even when the scene has errors (each is
                       reported; a default replaces the bad value), as
                       pbrt-v3 does. Without it an error means exit code 1
                       and no image.
Reformatting options:
  --cat                Print a reformatted version of the input file(s) to
                       standard output. Does not render an image.
  --toply              Print a reformatted version of the input file(s) to
                       standard output and convert all triangle meshes to PLY
                       files. Does not render an image.
Light groups:
  --list-lights        List the scene's lights (id, type, group, file:line,
                       power estimate) and exit.
  --lightgroups on|off With an EXR output, write each light group as a layer
                       "<group>.R/G/B" (default on).
  --film-memory <MiB>  Memory budget of the film's light-group buffers
                       (default 1024; 0 = unlimited). A larger film is
                       rendered in bands of rows that stream into the EXR
                       (same image, bit for bit); bdpt, mlt, sppm and the
                       LSC keep the whole film and warn.
  --halves on|off      Keep two half-sample sets (the first and the second half
                       of each pixel's samples) and write them as layers
                       halfA.<group>, halfB.<group> (default off; the LSC
                       fits on one and checks on the other).
Rendering on a cluster (README "Rendering on a cluster"):
  --sample-range <A:B | i/n>
                       Render only units [A, B) of the integrator's split unit
                       (samples of every pixel; mlt: chains; sppm: iterations),
                       or part i of n equal parts, into a partial EXR holding
                       unnormalised sums (needs an .exr output).
  --merge <out.exr> <part.exr>...
                       Merge partial renders of one scene into the file a
                       single render would write; an error names any missing
                       or overlapping range, or a part of another scene.
  --merge-incomplete   With --merge: write the union of an incomplete set as a
                       partial render instead of failing.
Light Source Cleaner:
  --lsc                Render the light groups, find the fewest lights (with
                       scales) that leave the image perceptually unchanged,
                       and write <scene>.lsc.pbrt plus a report.
  --lsc-out <path>     Output scene file (default <scene>.lsc.pbrt).
  --lsc-overwrite      Let the LSC's outputs that the scene names (Integrator
                       "lsc" "string lsc.out", or <scene>.lsc.pbrt when only
                       the scene asks for the LSC) replace existing files;
                       without it such a run stops before rendering.
  --lsc-buffers <exr>  Skip rendering: optimise over the light-group layers of
                       an EXR written by an earlier render of the same scene.
  --lsc-<setting> <v>  Any Light Source Cleaner setting (list below).
Light mixer:
  --mixer              Write <scene>.mixer.html: relight the render in a browser
                       (every light group's on/off, solo, gain and colour),
                       from --lsc-buffers or a new render; with --lsc, the
                       LSC's answer is a preset of the page.
  --mixer-out <path>   The page's path.
  --lsc-apply <json>   Rewrite the scene with a choice saved by the page
                       (gains and tints) and verify it as the LSC does
                       (--lsc-out, --lsc-verify, --lsc-in-place apply).
)" + LscSettingsHelp();
}

bool ParseCommandLine(int argc, char **argv, CommandLine *cl, std::string *error) {
  auto need = [&](int &i, int n, const std::string &opt) -> bool {
    if (i + n >= argc) {
      *error = "option " + opt + " expects " + std::to_string(n) + " value" + (n > 1 ? "s" : "");
      return false;
    }
    return true;
  };
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    // pbrt-v3 accepts both --opt value and --opt=value.
    std::string inlineValue;
    bool hasInline = false;
    if (a.rfind("--", 0) == 0) {
      size_t eq = a.find('=');
      if (eq != std::string::npos) {
        inlineValue = a.substr(eq + 1);
        a = a.substr(0, eq);
        hasInline = true;
      }
    }
    auto value = [&](std::string *v) -> bool {
      if (hasInline) { *v = inlineValue; return true; }
      if (!need(i, 1, a)) return false;
      *v = argv[++i];
      return true;
    };
    std::string v;
    long long n;
    if (a == "--help" || a == "-h") cl->help = true;
    else if (a == "--quick") cl->quick = true;
    else if (a == "--quiet") cl->quiet = true;
    else if (a == "--verbose" || a == "-v") cl->verbose = true;
    else if (a == "--cat") cl->cat = true;
    else if (a == "--toply") cl->toPly = true;
    else if (a == "--list-lights") cl->listLights = true;
    else if (a == "--lsc") cl->lsc = cl->lscFlag = true;
    else if (a == "--lsc-overwrite") cl->lscOverwrite = true;  // a permission: runs nothing by itself
    else if (a == "--mixer") cl->mixer = true;
    else if (a == "--merge-incomplete") cl->mergeIncomplete = true;
    else if (a == "--permissive") cl->permissive = true;
    else if (a == "--nthreads" || a == "--outfile" || a == "--spp" || a == "--seed" ||
             a == "--lightgroups" || a == "--lsc-buffers" || a == "--film-memory" || a == "--halves" ||
             a == "--sample-range" || a == "--merge" || a == "--mixer-out" || a == "--lsc-apply") {
      if (!value(&v)) return false;
      // A file name or a number, never empty ("" fell back to the default).
      if (v.empty()) { *error = a + " expects a value, got an empty string"; return false; }
      if (a == "--nthreads") {
        if (!ParseInt(v, 0, 4096, &n)) { *error = "--nthreads expects a thread count, got '" + v + "'"; return false; }
        cl->nThreads = int(n);
      } else if (a == "--outfile") {
        cl->outFile = v;
      } else if (a == "--spp") {
        if (!ParseInt(v, 1, 1 << 24, &n)) { *error = "--spp expects a positive sample count, got '" + v + "'"; return false; }
        cl->spp = int(n);
      } else if (a == "--seed") {
        if (!ParseInt(v, 0, (1LL << 62), &n)) { *error = "--seed expects a non-negative integer, got '" + v + "'"; return false; }
        cl->seed = uint64_t(n);
      } else if (a == "--lightgroups") {
        if (v != "on" && v != "off") { *error = "--lightgroups expects on or off, got '" + v + "'"; return false; }
        cl->lightGroups = v == "on";
      } else if (a == "--halves") {
        if (v != "on" && v != "off") { *error = "--halves expects on or off, got '" + v + "'"; return false; }
        cl->halves = v == "on";
      } else if (a == "--sample-range") {
        std::string why;
        if (!ParseSampleRange(v, &cl->sampleRange, &why)) { *error = "--sample-range " + why; return false; }
      } else if (a == "--merge") {
        cl->mergeOut = v;
      } else if (a == "--film-memory") {
        if (!ParseInt(v, 0, 1LL << 40, &n)) {
          *error = "--film-memory expects a budget in MiB (0 = unlimited), got '" + v + "'";
          return false;
        }
        cl->filmMemoryMiB = n;
      } else if (a == "--mixer-out") {
        cl->mixerOut = v;
      } else if (a == "--lsc-apply") {
        cl->lscApply = v;
      } else {
        cl->lscBuffers = v;
        cl->lsc = true;
      }
    } else if (a == "--cropwindow") {
      if (!need(i, 4, a)) return false;
      for (int k = 0; k < 4; ++k) {
        std::string s = argv[++i];
        if (!ParseFloat(s, &cl->crop[k]) || cl->crop[k] < 0 || cl->crop[k] > 1) {
          *error = "--cropwindow expects four numbers in [0,1], got '" + s + "'";
          return false;
        }
      }
      if (cl->crop[0] >= cl->crop[1] || cl->crop[2] >= cl->crop[3]) {
        *error = "--cropwindow expects x0 < x1 and y0 < y1";
        return false;
      }
      cl->haveCrop = true;
    } else if (a.rfind("--lsc-", 0) == 0) {
      std::string name = a.substr(6);
      if (IsLscSwitch(name)) {
        cl->lscSettings[name] = "true";
      } else {
        if (!value(&v)) return false;
        // An empty value fell back to the default (--lsc-out "" wrote
        // <scene>.lsc.pbrt): no setting takes an empty string.
        if (v.empty()) { *error = a + " expects a value, got an empty string"; return false; }
        cl->lscSettings[name] = v;
      }
      cl->lsc = true;
    } else if (a.size() > 1 && a[0] == '-') {
      *error = "unknown option '" + a + "' (see --help)";
      return false;
    } else {
      cl->files.push_back(a);
    }
  }
  if (cl->sampleRange.active && cl->lsc)
    return *error = "--sample-range renders a part of a render; run the LSC on the merged parts "
                    "(--merge, then --lsc-buffers)", false;
  if (!cl->mergeOut.empty() && (cl->lsc || cl->sampleRange.active || cl->cat || cl->toPly || cl->listLights))
    return *error = "--merge takes only partial renders (and --merge-incomplete, --quiet)", false;
  if (cl->mergeIncomplete && cl->mergeOut.empty()) return *error = "--merge-incomplete needs --merge", false;
  return true;
}

}  // namespace lsc
