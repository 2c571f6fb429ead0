#include "util/memory_limit.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>

namespace lsc {
namespace {

struct Limit {
  size_t bytes = SIZE_MAX;
  const char *name = "no limit";
};

void Lower(Limit *l, size_t bytes, const char *name) {
  if (bytes > 0 && bytes < l->bytes) *l = Limit{bytes, name};
}

Limit CurrentLimit() {
  Limit l;
  long pages = sysconf(_SC_PHYS_PAGES), page = sysconf(_SC_PAGESIZE);
  if (pages > 0 && page > 0) Lower(&l, size_t(pages) * size_t(page), "physical memory");
  rlimit r{};
  if (getrlimit(RLIMIT_AS, &r) == 0 && r.rlim_cur != RLIM_INFINITY) Lower(&l, size_t(r.rlim_cur), "ulimit -v");
  if (getrlimit(RLIMIT_DATA, &r) == 0 && r.rlim_cur != RLIM_INFINITY) Lower(&l, size_t(r.rlim_cur), "ulimit -d");
  // cgroup v2 (v1: memory.limit_in_bytes); "max" = none.
  for (const char *f : {"/sys/fs/cgroup/memory.max", "/sys/fs/cgroup/memory/memory.limit_in_bytes"}) {
    std::ifstream in(f);
    std::string s;
    if (in >> s && !s.empty() && s[0] >= '0' && s[0] <= '9') {
      unsigned long long v = std::strtoull(s.c_str(), nullptr, 10);
      if (v < (1ULL << 62)) Lower(&l, size_t(v), "the cgroup's memory limit");
      break;
    }
  }
  return l;
}

}  // namespace

size_t MemoryLimitBytes() { return CurrentLimit().bytes; }
std::string MemoryLimitName() { return CurrentLimit().name; }

std::string FormatBytes(size_t bytes) {
  char buf[48];
  const double b = double(bytes);
  if (b >= double(1ULL << 30)) std::snprintf(buf, sizeof buf, "%.1f GiB", b / double(1ULL << 30));
  else std::snprintf(buf, sizeof buf, "%.1f MiB", b / double(1ULL << 20));
  return buf;
}

size_t CurrentRSSBytes() {
  std::ifstream f("/proc/self/statm");
  size_t pages = 0, resident = 0;
  if (!(f >> pages >> resident)) return 0;
  long page = sysconf(_SC_PAGESIZE);
  return resident * size_t(page > 0 ? page : 4096);
}

bool CheckFitsInMemory(size_t bytes, const std::string &what, std::string *error) {
  const Limit l = CurrentLimit();
  const size_t held = CurrentRSSBytes();
  if (bytes <= l.bytes && held <= l.bytes - bytes) return true;
  if (error) {
    *error = what + " needs " + FormatBytes(bytes) + ", more than the " + FormatBytes(l.bytes) + " of " + l.name;
    if (bytes <= l.bytes) *error += " with the " + FormatBytes(held) + " this process already holds";
  }
  return false;
}

}  // namespace lsc
