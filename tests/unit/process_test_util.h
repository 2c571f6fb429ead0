// Helpers for tests that run the lsc-pbrt executable (LSC_PBRT_EXE) in a
// child process: its exit code and output, and a simulated full disk.
#pragma once
#include <doctest/doctest.h>

#include <sys/wait.h>

#include <cstdint>
#include <cstdio>
#include <string>

#include "file_test_util.h"

namespace lsc::test {

// Built with AddressSanitizer (scripts/sanitize.sh): lsc-pbrt then cannot start
// under `ulimit -v` (ASan reserves terabytes of address space for its shadow
// memory), so tests that need an address-space limit run without it or skip.
#if defined(__SANITIZE_ADDRESS__)
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif

struct RunResult {
  int exitCode = -1;   // 128 when the process did not exit normally
  std::string output;  // stdout + stderr
};

// Runs a shell command line and collects its stdout and stderr.
inline RunResult RunShell(const std::string &command) {
  RunResult r;
  FILE *p = popen((command + " 2>&1").c_str(), "r");
  REQUIRE(p != nullptr);
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  int status = pclose(p);
  r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : 128;
  return r;
}

// lsc-pbrt with `args`; `env` ("NAME=value ...") is set for it alone.
inline RunResult RunLscPbrt(const std::string &args, const std::string &env = "") {
  return RunShell((env.empty() ? "" : env + " ") + std::string(LSC_PBRT_EXE) + " " + args);
}

// lsc-pbrt under a file-size limit of `kib` KiB (bash's ulimit -f) with
// SIGXFSZ ignored: every write past the limit fails with EFBIG, as on a full
// disk. `args` must not contain double quotes.
inline RunResult RunLscPbrtWithFileSizeLimit(uintmax_t kib, const std::string &args) {
  return RunShell("bash -c \"trap '' XFSZ; ulimit -f " + std::to_string(kib) + "; exec " +
                  std::string(LSC_PBRT_EXE) + " " + args + "\"");
}

}  // namespace lsc::test
