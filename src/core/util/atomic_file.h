// AtomicFile: write a file so that readers never see a partial result.
//
// Output goes to "<target>.tmp.<host>.<pid>" in the same directory (same
// file system, so rename() is atomic; the host name because two machines
// sharing a file system, a render farm, can have the same pid) and is renamed over the target by Commit().
// If the writer fails or the object is destroyed without Commit(), the
// temporary file is removed: a crashed or failed write leaves the old file
// (or none). Beyond that:
//  * the target is the file a symlink points to (followed to the end): the
//    link stays a link and the file it names is replaced;
//  * a replaced file keeps its permission bits and, where the process may
//    set them (root), its owner and group;
//  * the temporary is synced before the rename, so an error the file system
//    reports late (full disk, quota) fails the write instead of leaving a
//    short file;
//  * SIGINT, SIGTERM and SIGHUP remove the temporaries in progress before
//    the process dies (when those signals have their default action);
//    SIGKILL cannot be caught: the next write of the same file removes the
//    temporaries of this host's processes that no longer exist (and that
//    were not modified for a minute);
//  * with input protection on (util/input_files.h, lsc-pbrt turns it on),
//    a file the run has read is never replaced unless kMayReplaceInput.
#pragma once
#include <string>

namespace lsc {

class AtomicFile {
 public:
  enum Flags : unsigned {
    kNoReplace = 1,        // fail if the target exists (created in between too)
    kMayReplaceInput = 2,  // the caller means to replace a file it read (--lsc-in-place)
  };
  explicit AtomicFile(std::string path, unsigned flags = 0);
  ~AtomicFile();  // removes the temporary unless committed
  AtomicFile(const AtomicFile &) = delete;
  AtomicFile &operator=(const AtomicFile &) = delete;

  // Where the writer must write.
  const std::string &TempPath() const { return tempPath_; }
  // The path given, and the file it names after following symlinks.
  const std::string &FinalPath() const { return path_; }
  const std::string &TargetPath() const { return target_; }
  // Renames the temporary over the target. On failure removes the
  // temporary and sets *error ("<path>: <reason>").
  bool Commit(std::string *error);
  // Removes the temporary now (also done by the destructor).
  void Abort();

 private:
  std::string path_, target_, tempPath_;
  unsigned flags_ = 0;
  int slot_ = -1;  // in the signal handler's table of temporaries
  bool done_ = false;
};

// The file a path names after following symlinks (at most 40); the path
// itself when it is not a link. A dangling link gives the file it would create.
std::string ResolveSymlinks(const std::string &path);

}  // namespace lsc
