// OpenEXR helpers shared by the core's EXR readers and writers
// (image_io.cpp, light_group_exr.cpp). They use OpenEXR's C++ API (Imf)
// directly: OpenImageIO is only a module loaded for other formats
// (image/oiio_module_abi.h).
//
// Metadata types are those OpenImageIO 2.4 writes and reads, so that files
// stay interchangeable with it: string -> "string", int -> "int",
// string[] -> "stringvector", int[2] -> "v2i", int[3] -> "v3i".
#pragma once
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace lsc {

// True if the file exists and starts with OpenEXR's magic number.
bool HasExrMagic(const std::string &path);

// Compression by the name OpenImageIO and exrheader use ("none", "rle",
// "zips", "zip", "piz", "pxr24", "b44", "b44a", "dwaa", "dwab"), optionally
// with ":<level>" for zip/zips (zlib level) and dwaa/dwab (quality).
bool SetExrCompression(Imf::Header *header, const std::string &name, std::string *why);

// OpenEXR's worker threads (compression, decompression): once per process,
// one per hardware thread (what OpenImageIO used to set).
void InitExrThreads();

// Opens an EXR for reading (first part), scanline or tiled. On failure
// *why says what is wrong (without the path). Rejects deep and empty files.
bool OpenExrInput(const std::string &path, std::unique_ptr<Imf::InputFile> *in, std::string *why);

// Re-opens a file just written and checks that every pixel block and the
// offset table reached it. Needed because Imf::OutputFile writes its line
// offset table in the destructor and swallows any error there (disk full,
// quota): without this check a truncated EXR would be renamed into place.
bool ExrFileIsComplete(const std::string &path, std::string *why);

// Channel names of a header, in the file's (alphabetical) order.
std::vector<std::string> ExrChannelNames(const Imf::Header &header);

// A FrameBuffer slice for channel c of interleaved float rows: `rows` holds
// `channels` floats per pixel for the full data-window width, starting at
// absolute row y0.
Imf::Slice InterleavedFloatSlice(float *rows, const Imath::Box2i &dataWindow, int y0, int channels, int c);

// Metadata. Getters return the default when the attribute is absent or of
// another type; int arrays also accept a single int, string arrays a single
// string.
std::string ExrString(const Imf::Header &header, const char *name, const std::string &def = "");
int ExrInt(const Imf::Header &header, const char *name, int def);
std::vector<std::string> ExrStrings(const Imf::Header &header, const char *name);
std::vector<int64_t> ExrInts(const Imf::Header &header, const char *name);
void SetExrString(Imf::Header *header, const char *name, const std::string &value);
void SetExrInt(Imf::Header *header, const char *name, int value);
void SetExrStrings(Imf::Header *header, const char *name, const std::vector<std::string> &values);
// Two values -> v2i, three -> v3i (clamped to int32); other sizes are not
// representable in OpenEXR and are refused (false).
bool SetExrInts(Imf::Header *header, const char *name, const std::vector<int64_t> &values);
// capDate = now, "YYYY:MM:DD HH:MM:SS" local time (as OpenImageIO writes it).
void SetExrCapDate(Imf::Header *header);

}  // namespace lsc
