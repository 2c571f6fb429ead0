#include "util/atomic_file.h"

#include <dirent.h>
#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <mutex>

#include "util/input_files.h"

namespace lsc {
namespace {

// ---- temporaries removed by SIGINT / SIGTERM / SIGHUP ----------------------
// Fixed storage: the handler may only touch memory that is never freed, and
// only call async-signal-safe functions (unlink, signal, raise).
constexpr int kSlots = 64;
constexpr size_t kSlotPath = 4096;
std::atomic<int> gSlotState[kSlots];  // 0 free, 1 being filled, 2 live
char gSlotPath[kSlots][kSlotPath];

void RemoveLiveTemps() {
  for (int i = 0; i < kSlots; ++i)
    if (gSlotState[i].load() == 2) ::unlink(gSlotPath[i]);
}

void OnFatalSignal(int sig) {
  RemoveLiveTemps();
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void InstallHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    // A library that calls exit() mid-write (libjpeg's default error
    // handler does) skips the destructors: remove the temporaries then too.
    std::atexit(RemoveLiveTemps);
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction old{};
      if (sigaction(sig, nullptr, &old) != 0 || old.sa_handler != SIG_DFL || (old.sa_flags & SA_SIGINFO)) continue;
      struct sigaction sa{};
      sa.sa_handler = OnFatalSignal;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = SA_RESETHAND;
      sigaction(sig, &sa, nullptr);
    }
  });
}

int RegisterTemp(const std::string &path) {
  if (path.size() >= kSlotPath) return -1;
  for (int i = 0; i < kSlots; ++i) {
    int expected = 0;
    if (gSlotState[i].compare_exchange_strong(expected, 1)) {
      std::memcpy(gSlotPath[i], path.c_str(), path.size() + 1);
      gSlotState[i].store(2);
      return i;
    }
  }
  return -1;  // more than kSlots writes at once: the stale-temp sweep covers it
}

void UnregisterTemp(int slot) {
  if (slot >= 0) gSlotState[slot].store(0);
}

std::string DirName(const std::string &p) {
  size_t s = p.find_last_of('/');
  if (s == std::string::npos) return ".";
  return s == 0 ? "/" : p.substr(0, s);
}

std::string BaseName(const std::string &p) {
  size_t s = p.find_last_of('/');
  return s == std::string::npos ? p : p.substr(s + 1);
}

// This host's name as it goes into a temporary's name.
std::string HostName() {
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0 || !host[0]) std::strcpy(host, "host");
  for (char *c = host; *c; ++c)
    if (*c == '/' || *c == ' ') *c = '_';
  return host;
}

// Temporaries "<base>.tmp.<host>.<pid>" of this host's processes that are
// gone (and that were not modified for a minute: a pid of another PID
// namespace looks gone too). Other hosts' pids cannot be checked.
void RemoveStaleTemps(const std::string &target) {
  const std::string dir = DirName(target), prefix = BaseName(target) + ".tmp." + HostName() + ".";
  DIR *d = ::opendir(dir.c_str());
  if (!d) return;
  const time_t now = std::time(nullptr);
  while (dirent *e = ::readdir(d)) {
    const char *name = e->d_name;
    if (std::strncmp(name, prefix.c_str(), prefix.size()) != 0) continue;
    const char *digits = name + prefix.size();
    if (!*digits || std::strspn(digits, "0123456789") != std::strlen(digits) || std::strlen(digits) > 9) continue;
    const pid_t pid = pid_t(std::atol(digits));
    if (pid <= 0 || pid == ::getpid()) continue;
    if (::kill(pid, 0) == 0 || errno != ESRCH) continue;
    const std::string path = dir + "/" + name;
    struct stat st;
    if (::lstat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || now - st.st_mtime < 60) continue;
    ::unlink(path.c_str());
  }
  ::closedir(d);
}

bool SyncFile(const std::string &path, std::string *why) {
  int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    *why = std::string("cannot reopen the temporary file: ") + std::strerror(errno);
    return false;
  }
  bool ok = ::fsync(fd) == 0;
  if (!ok) *why = std::string("write error: ") + std::strerror(errno);
  ::close(fd);
  return ok;
}

}  // namespace

std::string ResolveSymlinks(const std::string &path) {
  std::string p = path;
  for (int hop = 0; hop < 40; ++hop) {
    struct stat st;
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p;
    char buf[4096];
    ssize_t n = ::readlink(p.c_str(), buf, sizeof buf - 1);
    if (n <= 0) return p;
    std::string link(buf, size_t(n));
    p = link[0] == '/' ? link : DirName(p) + "/" + link;
  }
  return p;  // a loop: rename() replaces the last link, open() would fail
}

AtomicFile::AtomicFile(std::string path, unsigned flags) : path_(std::move(path)), flags_(flags) {
  InstallHandlers();
  target_ = ResolveSymlinks(path_);
  // The host name too: on a shared file system (a render farm) two
  // processes on different machines can have the same pid.
  tempPath_ = target_ + ".tmp." + HostName() + "." + std::to_string(long(getpid()));
  RemoveStaleTemps(target_);
  slot_ = RegisterTemp(tempPath_);
}

AtomicFile::~AtomicFile() { Abort(); }

void AtomicFile::Abort() {
  if (done_) return;
  done_ = true;
  std::remove(tempPath_.c_str());  // may not exist: nothing to report
  UnregisterTemp(slot_);
  slot_ = -1;
}

bool AtomicFile::Commit(std::string *error) {
  if (done_) {
    if (error) *error = path_ + ": internal error: AtomicFile committed twice or after abort";
    return false;
  }
  auto fail = [&](const std::string &why) {
    if (error) *error = path_ + ": " + why;
    Abort();
    return false;
  };
  if (!(flags_ & kMayReplaceInput) && ProtectInputFiles() && IsInputFile(target_))
    return fail("refusing to replace a file this run reads (an input of the scene or the command line)");
  std::string why;
  if (!SyncFile(tempPath_, &why)) return fail(why);
  struct stat old;
  if (::stat(target_.c_str(), &old) == 0 && S_ISREG(old.st_mode)) {
    // Keep what the replaced file had: permission bits and, when allowed, owner.
    ::chmod(tempPath_.c_str(), old.st_mode & 07777);
    if (::chown(tempPath_.c_str(), old.st_uid, old.st_gid) != 0) (void)::chown(tempPath_.c_str(), uid_t(-1), old.st_gid);
    if (old.st_mode & (S_ISUID | S_ISGID)) ::chmod(tempPath_.c_str(), old.st_mode & 07777);  // chown clears them
  }
  if (flags_ & kNoReplace) {
    // link() fails with EEXIST instead of replacing (renameat2 NOREPLACE
    // is not on every file system).
    if (::link(tempPath_.c_str(), target_.c_str()) != 0) {
      int e = errno;
      return fail(e == EEXIST ? std::string("exists; not replacing it") : std::string("cannot create: ") + std::strerror(e));
    }
    ::unlink(tempPath_.c_str());
  } else if (std::rename(tempPath_.c_str(), target_.c_str()) != 0) {
    int e = errno;
    return fail(std::string("cannot rename temporary file into place: ") + std::strerror(e));
  }
  done_ = true;
  UnregisterTemp(slot_);
  slot_ = -1;
  return true;
}

}  // namespace lsc
