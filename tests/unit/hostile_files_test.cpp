// Hostile input (issue 15): files the user did not name stay untouched, and
// the files they did name are written atomically whatever the format, the
// signal or the file system says (full disk, mode, owner, symlinks).
#include <doctest/doctest.h>

#include <signal.h>
#include <spawn.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>
#include <utime.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>
#include <vector>

#include "image/image_io.h"
#include "lsc/scene_rewriter.h"
#include "parser/parser.h"
#include "process_test_util.h"
#include "util/atomic_file.h"
#include "util/input_files.h"

extern char **environ;

namespace fs = std::filesystem;
using namespace lsc;
using namespace lsc::test;

namespace {

void WriteText(const std::string &path, const std::string &text) { std::ofstream(path, std::ios::binary) << text; }
bool Has(const RunResult &r, const std::string &s) { return r.output.find(s) != std::string::npos; }

std::string Scene(const std::string &world, int w = 16, int h = 16, int spp = 2, const std::string &options = "") {
  return "LookAt 0 0 -5  0 0 0  0 1 0\nCamera \"perspective\" \"float fov\" [ 40 ]\n"
         "Film \"image\" \"integer xresolution\" [ " +
         std::to_string(w) + " ] \"integer yresolution\" [ " + std::to_string(h) +
         " ]\nSampler \"random\" \"integer pixelsamples\" [ " + std::to_string(spp) + " ]\n" + options +
         "WorldBegin\nLightSource \"point\" \"point from\" [ 0 0 -3 ]\n" + world + "WorldEnd\n";
}

// "<out>.tmp.<host>.<pid>": util/atomic_file.h's temporary of process pid.
std::string TempOf(const std::string &out, long pid) {
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0 || !host[0]) std::snprintf(host, sizeof host, "host");
  for (char *c = host; *c; ++c)
    if (*c == '/' || *c == ' ') *c = '_';
  return out + ".tmp." + host + "." + std::to_string(pid);
}

// lsc-pbrt as a direct child (not through a shell: a non-interactive shell
// starts background jobs with SIGINT ignored).
pid_t Spawn(const std::vector<std::string> &args) {
  std::vector<char *> argv;
  std::string exe = LSC_PBRT_EXE;
  argv.push_back(exe.data());
  std::vector<std::string> copy = args;
  for (std::string &a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  pid_t pid = -1;
  int rc = posix_spawn(&pid, exe.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  REQUIRE(rc == 0);
  return pid;
}

}  // namespace

TEST_CASE("hostile: --outfile naming an input is refused and the input stays as it was") {
  ScopedTempDir d("lsc_hostile_in");
  const std::string scene = Scene("Shape \"sphere\"\n");
  WriteText(d / "scene.pbrt", scene);
  RunResult r = RunLscPbrt("--quiet --outfile " + d / "scene.pbrt" + " " + d / "scene.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "is a file this scene reads; refusing to overwrite it"), r.output);
  CHECK(ReadFileBytes(d / "scene.pbrt") == scene);

  // A texture the scene reads, named as the output: found when the render
  // is written (the build read it), refused there.
  Image tex(4, 4, 3);
  for (float &v : tex.pixels) v = 0.5f;
  std::string err;
  REQUIRE(WriteImage(d / "tex.png", tex, &err));
  const std::string before = ReadFileBytes(d / "tex.png");
  WriteText(d / "tex.pbrt", Scene("Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"tex.png\"\n"
                                  "Material \"matte\" \"texture Kd\" \"t\"\nShape \"sphere\"\n"));
  r = RunLscPbrt("--quiet --outfile " + d / "tex.png" + " " + d / "tex.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "refusing to replace a file this run reads"), r.output);
  CHECK(ReadFileBytes(d / "tex.png") == before);
  CHECK_FALSE(d.HasTempFiles());
}

TEST_CASE("hostile: --toply never replaces an existing PLY file") {
  ScopedTempDir d("lsc_hostile_toply");
  // The scene reads mesh_00001.ply, which --toply's first name would replace.
  const std::string mesh = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n"
                           "property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                           "-1 -1 0\n1 -1 0\n0 1 0\n3 0 1 2\n";
  WriteText(d / "mesh_00001.ply", mesh);
  WriteText(d / "scene.pbrt", Scene("Shape \"plymesh\" \"string filename\" \"mesh_00001.ply\"\n"
                                    "Shape \"trianglemesh\" \"integer indices\" [0 1 2] \"point P\" [0 0 1 1 0 1 0 1 1]\n"));
  RunResult r = RunShell("cd " + d.path.string() + " && " + LSC_PBRT_EXE + " --toply scene.pbrt");
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  CHECK(ReadFileBytes(d / "mesh_00001.ply") == mesh);
  CHECK(Has(r, "mesh_00001.ply exists; not replacing it"));
  CHECK(fs::exists(d / "mesh_00002.ply"));
  CHECK(Has(r, "\"string filename\" [ \"mesh_00002.ply\" ]"));
}

TEST_CASE("hostile: OpenImageIO formats on a full disk keep the old file, exit 1 and name it") {
  ScopedTempDir d("lsc_hostile_oiio");
  // 256x256 at 1 spp of a noisy scene: larger than 4 KiB in every format.
  WriteText(d / "scene.pbrt", Scene("Material \"matte\"\nShape \"sphere\"\n", 256, 256, 1));
  for (const char *ext : {"tga", "hdr", "tif", "jpg"}) {
    CAPTURE(ext);
    const std::string out = d / (std::string("out.") + ext);
    WriteText(out, "old");
    RunResult r = RunLscPbrtWithFileSizeLimit(4, "--quiet --outfile " + out + " " + d / "scene.pbrt");
    CHECK(r.exitCode == 1);
    CHECK_MESSAGE(Has(r, "error: " + out + ":"), r.output);
    CHECK(ReadFileBytes(out) == "old");
    CHECK_FALSE(d.HasTempFiles());
    // Without the limit the same write succeeds and reads back.
    r = RunLscPbrt("--quiet --outfile " + out + " " + d / "scene.pbrt");
    CHECK_MESSAGE(r.exitCode == 0, r.output);
    Image img;
    std::string err;
    CHECK_MESSAGE(ReadImage(out, &img, &err, false), err);
    CHECK(img.width == 256);
  }
}

TEST_CASE("hostile: SIGINT, SIGTERM and SIGHUP during a banded EXR render leave no temporary") {
  ScopedTempDir d("lsc_hostile_signal");
  // A budget of 1 MiB bands the film: rows stream into "<out>.tmp.<pid>".
  WriteText(d / "scene.pbrt", Scene("Material \"matte\"\nShape \"sphere\"\n", 400, 400, 256));
  for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
    CAPTURE(sig);
    const std::string out = d / "out.exr";
    WriteText(out, "old");
    pid_t pid = Spawn({"--quiet", "--nthreads", "1", "--film-memory", "1", "--outfile", out, d / "scene.pbrt"});
    const std::string temp = TempOf(out, pid);
    bool started = false;
    for (int i = 0; i < 600 && !started; ++i) {
      started = fs::exists(temp);
      if (!started) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    CHECK(started);
    kill(pid, sig);
    int status = 0;
    REQUIRE(waitpid(pid, &status, 0) == pid);
    CHECK(WIFSIGNALED(status));  // it still dies of the signal (exit status 128 + n)
    if (WIFSIGNALED(status)) CHECK(WTERMSIG(status) == sig);
    CHECK_FALSE(fs::exists(temp));
    CHECK(ReadFileBytes(out) == "old");
  }
}

TEST_CASE("hostile: a temporary left by a killed process is removed by the next write of the file") {
  ScopedTempDir d("lsc_hostile_stale");
  // SIGKILL cannot be caught: "<out>.tmp.<pid>" of a process that is gone
  // (and was not modified for a minute) goes at the next write.
  pid_t dead = Spawn({"--help"});
  int status;
  REQUIRE(waitpid(dead, &status, 0) == dead);
  const std::string out = d / "out.pfm", stale = TempOf(out, dead);
  const std::string live = TempOf(out, getppid());  // a process that exists
  const std::string fresh = TempOf(out, 999999999);  // no such pid, but just written
  const std::string other = out + ".tmp.otherhost." + std::to_string(dead);  // cannot be checked from here
  for (const std::string &t : {stale, live, fresh, other}) WriteText(t, "partial");
  struct utimbuf old{time(nullptr) - 120, time(nullptr) - 120};
  for (const std::string &t : {stale, live, other}) REQUIRE(utime(t.c_str(), &old) == 0);
  WriteText(d / "scene.pbrt", Scene("Shape \"sphere\"\n"));
  RunResult r = RunLscPbrt("--quiet --outfile " + out + " " + d / "scene.pbrt");
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  CHECK_FALSE(fs::exists(stale));
  CHECK(fs::exists(live));
  CHECK(fs::exists(fresh));
  CHECK(fs::exists(other));
}

TEST_CASE("hostile: rewriting an output keeps its mode and owner and writes through a symlink") {
  ScopedTempDir d("lsc_hostile_mode");
  WriteText(d / "scene.pbrt", Scene("Shape \"sphere\"\n"));
  const std::string out = d / "out.png";
  for (mode_t mode : {mode_t(0444), mode_t(0600), mode_t(0640)}) {
    CAPTURE(mode);
    WriteText(out, "old");
    REQUIRE(chmod(out.c_str(), mode) == 0);
    RunResult r = RunLscPbrt("--quiet --outfile " + out + " " + d / "scene.pbrt");
    CHECK_MESSAGE(r.exitCode == 0, r.output);
    struct stat st;
    REQUIRE(stat(out.c_str(), &st) == 0);
    CHECK((st.st_mode & 07777) == mode);
    CHECK(ReadFileBytes(out) != "old");
  }
  if (geteuid() == 0) {  // only root can give a file to someone else
    REQUIRE(chown(out.c_str(), 65534, 65534) == 0);
    RunResult r = RunLscPbrt("--quiet --outfile " + out + " " + d / "scene.pbrt");
    CHECK(r.exitCode == 0);
    struct stat st;
    REQUIRE(stat(out.c_str(), &st) == 0);
    CHECK(st.st_uid == 65534);
    CHECK(st.st_gid == 65534);
  } else {
    MESSAGE("not root: the owner part is skipped");
  }
  // A symlinked output stays a link; the file it names is replaced.
  fs::create_directories(d.path / "real");
  WriteText(d / "real/target.png", "old");
  fs::create_symlink("real/target.png", d.path / "link.png");
  RunResult r = RunLscPbrt("--quiet --outfile " + d / "link.png" + " " + d / "scene.pbrt");
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  CHECK(fs::is_symlink(d.path / "link.png"));
  CHECK(ReadFileBytes(d / "real/target.png") != "old");
  Image img;
  std::string err;
  CHECK_MESSAGE(ReadImage(d / "link.png", &img, &err, false), err);
  CHECK_FALSE(d.HasTempFiles());
  CHECK(CountAtomicTempFiles(d.path / "real") == 0);
}

TEST_CASE("hostile: AtomicFile with kNoReplace does not replace a file created meanwhile") {
  ScopedTempDir d("lsc_hostile_noreplace");
  const std::string path = d / "x.txt";
  AtomicFile af(path, AtomicFile::kNoReplace);
  WriteText(af.TempPath(), "new");
  WriteText(path, "someone else's");
  std::string err;
  CHECK_FALSE(af.Commit(&err));
  CHECK(err.find("exists; not replacing it") != std::string::npos);
  CHECK(ReadFileBytes(path) == "someone else's");
  CHECK_FALSE(d.HasTempFiles());
}

TEST_CASE("hostile: the rewriter escapes '\"' and '\\' in the file names it writes") {
  // Include "q\"uote.pbrt" was written back as Include "q"uote.lsc.pbrt":
  // the string ended at the quote and the rest was a parse error.
  ScopedTempDir d("lsc_hostile_quote");
  const std::string incName = "q\"uo\\te.pbrt", texName = "back\\sla\"sh.png";
  WriteText(d / incName, "LightSource \"point\" \"point from\" [ 0 0 -3 ]\n");
  WriteText(d / texName, "");
  WriteText(d / "scene.pbrt", Scene("Include \"q\\\"uo\\\\te.pbrt\"\n"
                                    "Texture \"t\" \"spectrum\" \"imagemap\" \"string filename\" \"back\\\\sla\\\"sh.png\"\n"
                                    "Shape \"sphere\"\n"));
  auto scene = ParseFiles({d / "scene.pbrt"});
  REQUIRE(scene->lights.size() == 2);
  REQUIRE(scene->files.Count() == 2);
  SceneRewriter rw(*scene);
  // Scale the included light (its file is rewritten beside the output) and
  // write the output in a subfolder (every relative path is rewritten).
  std::vector<float> scales(scene->lights.size(), 1.f);
  for (size_t i = 0; i < scene->lights.size(); ++i)
    if (scene->lights[i].span.file == 1) scales[i] = 0.5f;
  fs::create_directories(d.path / "out");
  RewriteOptions o;
  o.outputPath = d / "out/scene.lsc.pbrt";
  RewriteResult rr = rw.Rewrite(scales, o);
  SceneRewriter::Write(rr);
  auto out = ParseFiles({o.outputPath});
  for (const Diagnostic &dg : out->diagnostics) CHECK_MESSAGE(dg.severity != Diagnostic::Severity::Error, dg.message);
  REQUIRE(out->files.Count() == 2);
  CHECK(fs::path(out->files.Get(1).path).filename() == "q\"uo\\te.lsc.pbrt");
  CHECK(out->lights.size() == 2);
  bool sawTexture = false;
  for (const Directive &dr : out->directives)
    if (dr.kind == DirectiveKind::Texture)
      if (const Param *p = dr.params.FindAnyType("filename")) {
        sawTexture = true;
        CHECK(fs::equivalent(out->ResolvePath(p->strings[0]), d / texName));
      }
  CHECK(sawTexture);
}
TEST_CASE("hostile: with input protection on, in-place rewriting still replaces the inputs it means to") {
  // lsc-pbrt refuses to replace any file the run read (AtomicFile::Commit);
  // --lsc-in-place and --lsc-apply in place are the one exception, and
  // only for the files the rewriter rewrites in place.
  ScopedTempDir d("lsc_hostile_inplace");
  WriteText(d / "lights.pbrt", "LightSource \"point\" \"point from\" [ 1 1 -3 ]\n");
  WriteText(d / "scene.pbrt", Scene("Include \"lights.pbrt\"\nShape \"sphere\"\n"));
  struct Protect {  // as lsc-pbrt's main() does; off again whatever happens below
    Protect() { SetProtectInputFiles(true); }
    ~Protect() { SetProtectInputFiles(false); }
  } protect;
  auto scene = ParseFiles({d / "scene.pbrt"});  // registers both files as inputs
  REQUIRE(scene->lights.size() == 2);
  SceneRewriter rw(*scene);
  std::vector<float> scales(scene->lights.size(), 1.f);
  for (size_t i = 0; i < scales.size(); ++i)
    if (scene->lights[i].span.file == 1) scales[i] = 0.5f;
  // Not in place, over an input: refused (by the rewriter, and by AtomicFile
  // if it were not).
  AtomicFile over(d / "lights.pbrt");
  WriteText(over.TempPath(), "x");
  std::string err;
  CHECK_FALSE(over.Commit(&err));
  CHECK_MESSAGE(err.find("refusing to replace a file this run reads") != std::string::npos, err);
  RewriteOptions o;
  o.inPlace = true;
  RewriteResult rr = rw.Rewrite(scales, o);
  REQUIRE(rr.files.size() == 1);
  CHECK(rr.files[0].replacesInput);
  CHECK_NOTHROW(SceneRewriter::Write(rr));
  CHECK(ReadFileBytes(d / "lights.pbrt").find("\"rgb scale\" [0.5 0.5 0.5]") != std::string::npos);
  CHECK_FALSE(d.HasTempFiles());
}

TEST_CASE("hostile: a scene cannot choose which files the LSC replaces") {
  // Integrator "lsc" "string lsc.outfile" "/elsewhere/victim.txt" overwrote
  // victim.txt (and .json, .html) during a plain render; "lsc.in-place"
  // rewrote a file the scene Includes by absolute path.
  ScopedTempDir d("lsc_hostile_scene_out");
  WriteText(d / "victim.txt", "precious");
  WriteText(d / "taken.pbrt", "precious");
  WriteText(d / "lights.pbrt", "LightSource \"point\" \"point from\" [ 1 1 -3 ]\n");
  struct Case {
    const char *name, *integrator, *message;
  } cases[] = {
      {"txt", "\"string lsc.outfile\" \"VICTIM\"",
       "txt.pbrt:5:18: error: \"lsc.outfile\" \"VICTIM\": a scene may name only a new .pbrt file"},
      {"exists", "\"string lsc.out\" \"TAKEN\"", "exists.pbrt:5:18: error: \"lsc.out\" \"TAKEN\": TAKEN exists"},
      {"inplace", "\"bool lsc.in-place\" \"true\"",
       "inplace.pbrt:5:18: error: \"lsc.in-place\": a scene cannot ask to rewrite its own files"},
  };
  auto expand = [&](std::string s) {
    for (auto [key, value] : {std::pair<std::string, std::string>{"VICTIM", d / "victim.txt"},
                              {"TAKEN", d / "taken.pbrt"}})
      for (size_t p; (p = s.find(key)) != std::string::npos;) s.replace(p, key.size(), value);
    return s;
  };
  for (const Case &c : cases) {
    CAPTURE(c.name);
    const std::string scene = d / (std::string(c.name) + ".pbrt");
    WriteText(scene, Scene("Include \"" + d / "lights.pbrt" + "\"\nShape \"sphere\"\n", 16, 16, 2,
                           expand(std::string("Integrator \"lsc\" ") + c.integrator + "\n")));
    const std::string before = ReadFileBytes(scene);
    RunResult r = RunLscPbrt("--quiet --outfile " + d / "out.exr" + " " + scene);
    CHECK(r.exitCode == 1);
    CHECK_MESSAGE(Has(r, expand(c.message)), r.output);
    CHECK(ReadFileBytes(d / "victim.txt") == "precious");
    CHECK(ReadFileBytes(d / "taken.pbrt") == "precious");
    CHECK(ReadFileBytes(d / "lights.pbrt") == "LightSource \"point\" \"point from\" [ 1 1 -3 ]\n");
    CHECK(ReadFileBytes(scene) == before);
    for (const char *f : {"victim.json", "victim.html", "taken.json", "taken.html", "out.exr"})
      CHECK_FALSE(fs::exists(d.path / f));
  }
  // A new .pbrt is fine: the LSC writes it and its report beside it.
  WriteText(d / "fresh.pbrt", Scene("Include \"" + d / "lights.pbrt" + "\"\nShape \"sphere\"\n", 16, 16, 2,
                                    "Integrator \"lsc\" \"string lsc.out\" \"" + d / "new.pbrt" + "\"\n"));
  RunResult r = RunLscPbrt("--quiet --lsc-max-spp 64 --lsc-verify off " + d / "fresh.pbrt");
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  CHECK(fs::exists(d / "new.json"));
  // ... but not twice.
  r = RunLscPbrt("--quiet --lsc-max-spp 64 --lsc-verify off " + d / "fresh.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, " exists; a scene may not replace files"), r.output);
}

TEST_CASE("hostile: a plain render of a scene with Integrator lsc never replaces an earlier answer") {
  // The default output <stem>.lsc.pbrt (and .json, .html) is the scene's
  // choice when only the scene asks for the LSC: an existing file there was
  // replaced by a plain render. It stays unless the command line names the
  // output (--lsc-out), asks for the LSC (--lsc) or allows it (--lsc-overwrite).
  ScopedTempDir d("lsc_hostile_default_out");
  const std::string scene = d / "plain.pbrt";
  WriteText(scene, Scene("Shape \"sphere\"\n", 16, 16, 2, "Integrator \"lsc\"\n"));
  const std::string flags = "--quiet --lsc-max-spp 64 --lsc-verify off ";
  for (const char *existing : {"plain.lsc.pbrt", "plain.lsc.json", "plain.lsc.html"}) {
    CAPTURE(existing);
    WriteText(d / existing, "precious");
    RunResult r = RunLscPbrt("--quiet --outfile " + d / "out.exr" + " " + scene);
    CHECK(r.exitCode == 1);
    CHECK_MESSAGE(Has(r, "plain.pbrt:5:1: error: Integrator \"lsc\" writes its answer as " + d / "plain.lsc.pbrt" +
                             " (the default output), but " + d / existing + " exists; a scene may not replace files"),
                  r.output);
    CHECK_MESSAGE(Has(r, "--lsc-overwrite"), r.output);
    CHECK(ReadFileBytes(d / existing) == "precious");
    CHECK_FALSE(fs::exists(d / "out.exr"));  // stopped before rendering
    for (const char *f : {"plain.lsc.pbrt", "plain.lsc.json", "plain.lsc.html"})
      if (std::string(f) != existing) CHECK_FALSE(fs::exists(d.path / f));
    fs::remove(d / existing);
  }
  // No earlier answer: written. A second plain render refuses to replace it.
  RunResult r = RunLscPbrt("--lsc-objective lights " + flags + scene);
  REQUIRE_MESSAGE(r.exitCode == 0, r.output);
  REQUIRE(fs::exists(d / "plain.lsc.pbrt"));
  WriteText(d / "plain.lsc.pbrt", "edited by hand");
  // (--lsc-objective is a command-line LSC flag: use the scene's settings only.)
  WriteText(scene, Scene("Shape \"sphere\"\n", 16, 16, 2,
                         "Integrator \"lsc\" \"string lsc.objective\" \"lights\" \"integer lsc.max-spp\" 64 "
                         "\"bool lsc.verify\" \"false\"\n"));
  r = RunLscPbrt("--quiet " + scene);
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, " exists; a scene may not replace files"), r.output);
  CHECK(ReadFileBytes(d / "plain.lsc.pbrt") == "edited by hand");
  // --lsc-overwrite allows it (a permission, not a request: the scene asked for the LSC).
  r = RunLscPbrt("--quiet --lsc-overwrite " + scene);
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  CHECK(ReadFileBytes(d / "plain.lsc.pbrt").find("WorldBegin") != std::string::npos);
  // --lsc on the command line: its documented default output is replaced, as an image output is.
  WriteText(d / "plain.lsc.pbrt", "edited by hand");
  r = RunLscPbrt("--quiet --lsc " + scene);
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  CHECK(ReadFileBytes(d / "plain.lsc.pbrt").find("WorldBegin") != std::string::npos);
  // --lsc-out names it: replaced.
  WriteText(d / "plain.lsc.pbrt", "edited by hand");
  r = RunLscPbrt("--quiet --lsc-out " + d / "plain.lsc.pbrt" + " " + scene);
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  CHECK(ReadFileBytes(d / "plain.lsc.pbrt").find("WorldBegin") != std::string::npos);
  // A scene cannot grant itself the permission.
  WriteText(d / "self.pbrt",
            Scene("Shape \"sphere\"\n", 16, 16, 2, "Integrator \"lsc\" \"bool lsc.overwrite\" \"true\"\n"));
  r = RunLscPbrt("--quiet " + d / "self.pbrt");
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, "self.pbrt:5:18: error: unknown lsc setting 'overwrite'"), r.output);
  CHECK(d.HasTempFiles() == false);
}

TEST_CASE("hostile: an LSC output named by the scene never replaces the Include copies beside it") {
  // The rewritten copy of a changed Include file goes beside the output as
  // <stem>.lsc.pbrt; with a scene-named output it must be new like the
  // others, or nothing is written.
  ScopedTempDir d("lsc_hostile_include_copy");
  // A light behind the sphere: the camera sees nothing of it, the LSC removes it.
  WriteText(d / "lights.pbrt", "LightSource \"point\" \"point from\" [ 0 0 30 ]\n");
  WriteText(d / "lights.lsc.pbrt", "precious");
  const std::string scene = d / "inc.pbrt";
  WriteText(scene, Scene("Include \"lights.pbrt\"\nShape \"sphere\"\n", 16, 16, 2,
                         "Integrator \"lsc\" \"string lsc.out\" \"" + d / "new.pbrt" +
                             "\" \"string lsc.objective\" \"lights\" \"integer lsc.max-spp\" 64 "
                             "\"bool lsc.verify\" \"false\"\n"));
  RunResult r = RunLscPbrt("--quiet " + scene);
  CHECK(r.exitCode == 1);
  CHECK_MESSAGE(Has(r, d / "lights.lsc.pbrt" + ": exists; not replacing it"), r.output);
  CHECK(ReadFileBytes(d / "lights.lsc.pbrt") == "precious");
  for (const char *f : {"new.pbrt", "new.json", "new.html"}) CHECK_FALSE(fs::exists(d.path / f));
  CHECK_FALSE(d.HasTempFiles());
  // With --lsc-overwrite the answer is written, the Include copy included.
  r = RunLscPbrt("--quiet --lsc-overwrite " + scene);
  CHECK_MESSAGE(r.exitCode == 0, r.output);
  CHECK(fs::exists(d / "new.pbrt"));
  CHECK(ReadFileBytes(d / "lights.lsc.pbrt").find("precious") == std::string::npos);
  CHECK(ReadFileBytes(d / "lights.pbrt") == "LightSource \"point\" \"point from\" [ 0 0 30 ]\n");
}
