#include "util/input_files.h"

#include <sys/stat.h>
#include <sys/vfs.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <set>
#include <utility>

namespace lsc {
namespace {

std::mutex gMutex;
std::set<std::pair<dev_t, ino_t>> gInputs;
std::atomic<bool> gProtect{false};

const char *FileKind(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISSOCK(m)) return "a socket";
  return "not a plain file";
}

}  // namespace

bool CheckInputFile(const std::string &path, std::string *why) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) {
    if (why) *why = errno == ENOENT ? "file not found" : std::string("cannot open: ") + std::strerror(errno);
    return false;
  }
  if (!S_ISREG(st.st_mode)) {
    if (why) *why = std::string("not a regular file (") + FileKind(st.st_mode) + ")";
    return false;
  }
  // /proc and /sys files stat as regular files of size 0 and hold whatever
  // the kernel generates (Include "/proc/self/environ").
  struct statfs fs;
  if (::statfs(path.c_str(), &fs) == 0 && (fs.f_type == 0x9fa0 /* proc */ || fs.f_type == 0x62656572 /* sysfs */)) {
    if (why) *why = "not a regular file (a /proc or /sys pseudo-file)";
    return false;
  }
  std::lock_guard<std::mutex> lock(gMutex);
  gInputs.insert({st.st_dev, st.st_ino});
  return true;
}

bool IsInputFile(const std::string &path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return false;
  std::lock_guard<std::mutex> lock(gMutex);
  return gInputs.count({st.st_dev, st.st_ino}) > 0;
}

void SetProtectInputFiles(bool on) { gProtect = on; }
bool ProtectInputFiles() { return gProtect; }

}  // namespace lsc
