// lsc-pbrt's command line: pbrt-v3's options plus lsc's own (--spp, --seed,
// light groups and the Light Source Cleaner's --lsc-* flags).
#pragma once
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "film/render_part.h"

namespace lsc {

struct CommandLine {
  std::vector<std::string> files;   // empty: read the scene from standard input
  int nThreads = 0;                 // 0: all cores
  std::string outFile;
  bool quick = false, quiet = false, verbose = false;
  bool cat = false, toPly = false, help = false, listLights = false;
  int spp = -1;
  uint64_t seed = 0;
  bool haveCrop = false;
  float crop[4] = {0, 1, 0, 1};
  bool lightGroups = true;
  long long filmMemoryMiB = 1024;   // --film-memory: film budget in MiB, 0 = unlimited
  bool halves = false;              // --halves on: keep and write the two half-sample sets

  // Rendering on a farm (README "Rendering on a cluster").
  SampleRangeRequest sampleRange;   // --sample-range A:B | i/n: render a part
  std::string mergeOut;             // --merge OUT: merge the parts given as files into OUT
  bool mergeIncomplete = false;     // --merge-incomplete: a gap is not an error (writes a part)
  bool permissive = false;          // --permissive: render despite errors, as pbrt-v3

  // Light Source Cleaner.
  bool lsc = false;
  std::string lscBuffers;           // optimise over an existing EXR instead of rendering
  std::map<std::string, std::string> lscSettings;  // "--lsc-foo V" -> {"foo", "V"}
  bool lscFlag = false;             // "--lsc" itself was given (not only --lsc-* settings)
  bool lscOverwrite = false;        // --lsc-overwrite: LSC outputs named by the scene may replace files

  // The light mixer (app/mixer_command.h).
  bool mixer = false;               // --mixer: write the mixer page
  std::string mixerOut;             // --mixer-out: its path (default <scene>.mixer.html)
  std::string lscApply;             // --lsc-apply CHOICE.json: rewrite the scene with the page's choice
};

// Parses argv; on error returns false with a message naming the option.
bool ParseCommandLine(int argc, char **argv, CommandLine *cl, std::string *error);
std::string UsageText();

}  // namespace lsc
