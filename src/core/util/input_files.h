// The files a run reads. Every reader (scene files, PLY meshes, images,
// spectra, lens and BSDF tables, EXR buffers) checks its file here first:
//  * only regular files are read: a FIFO, /dev/zero or a directory would
//    block, never end or fail obscurely (Include, plymesh, imagemap and
//    --lsc-mask alike);
//  * each file read is remembered (device and inode), so that an output
//    of the same run never replaces one of its inputs (the scene itself as
//    --outfile, a mesh the scene reads) when protection is on (lsc-pbrt
//    turns it on; AtomicFile::Commit checks it).
#pragma once
#include <string>

namespace lsc {

// True when `path` is a regular file (symlinks followed); registers it as
// an input. Otherwise false with *why ("not a regular file (a character
// device)", "file not found", ...).
bool CheckInputFile(const std::string &path, std::string *why);

// True when `path` (symlinks followed) is a file registered by CheckInputFile.
bool IsInputFile(const std::string &path);

// Whether AtomicFile refuses to replace an input (default off: a test or a
// benchmark may write, read and rewrite the same file; lsc-pbrt turns it on).
void SetProtectInputFiles(bool on);
bool ProtectInputFiles();

}  // namespace lsc
