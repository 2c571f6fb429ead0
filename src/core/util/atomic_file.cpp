#include "util/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <unistd.h>

namespace lsc {

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  // The host name too: on a shared file system (a render farm) two
  // processes on different machines can have the same pid.
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0 || !host[0]) std::strcpy(host, "host");
  for (char *c = host; *c; ++c)
    if (*c == '/' || *c == ' ') *c = '_';
  tempPath_ = path_ + ".tmp." + host + "." + std::to_string(long(getpid()));
}

AtomicFile::~AtomicFile() { Abort(); }

void AtomicFile::Abort() {
  if (done_) return;
  done_ = true;
  std::remove(tempPath_.c_str());  // may not exist: nothing to report
}

bool AtomicFile::Commit(std::string *error) {
  if (done_) {
    if (error) *error = path_ + ": internal error: AtomicFile committed twice or after abort";
    return false;
  }
  if (std::rename(tempPath_.c_str(), path_.c_str()) != 0) {
    int e = errno;
    if (error) *error = path_ + ": cannot rename temporary file into place: " + std::strerror(e);
    Abort();
    return false;
  }
  done_ = true;
  return true;
}

}  // namespace lsc
