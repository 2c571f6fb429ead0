// AtomicFile: write a file so that readers never see a partial result.
//
// Output goes to "<path>.tmp.<host>.<pid>" in the same directory (same file system,
// so rename() is atomic) and is renamed over <path> by Commit(). If the
// writer fails or the object is destroyed without Commit(), the temporary
// file is removed: a crashed or failed write leaves the old file (or none).
#pragma once
#include <string>

namespace lsc {

class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // removes the temporary unless committed
  AtomicFile(const AtomicFile &) = delete;
  AtomicFile &operator=(const AtomicFile &) = delete;

  // Where the writer must write.
  const std::string &TempPath() const { return tempPath_; }
  const std::string &FinalPath() const { return path_; }
  // Renames the temporary over the final path. On failure removes the
  // temporary and sets *error ("<path>: <reason>").
  bool Commit(std::string *error);
  // Removes the temporary now (also done by the destructor).
  void Abort();

 private:
  std::string path_, tempPath_;
  bool done_ = false;
};

}  // namespace lsc
