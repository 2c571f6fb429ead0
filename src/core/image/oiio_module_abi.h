// The C interface between the core and the OpenImageIO module (lsc_oiio).
//
// OpenImageIO as packaged by Debian links ~260 shared libraries (ffmpeg,
// OpenCV, GDAL, ...); resolving them costs ~0.5 s and ~100 MB at start-up.
// The core therefore reads and writes EXR, PFM and PNG itself and reaches
// OpenImageIO only through this table, in a module that it dlopen()s the
// first time another format (TGA, JPEG, HDR, TIFF, ...) is needed
// (image/oiio_module.h). Only C types cross the boundary, so the module and
// the core need no common C++ ABI beyond the C calling convention.
//
// Errors: functions return 0 on failure and write a NUL-terminated message
// (without the file name) into err[0 .. errSize).
#pragma once
#include <stddef.h>

#define LSC_OIIO_ABI_VERSION 1
// The module's only exported symbol: returns its function table.
#define LSC_OIIO_ENTRY_POINT "lsc_oiio_api"

extern "C" {

struct LscOiioImageInfo {
  int width, height;     // data window size
  int x, y;              // data window origin
  int fullX, fullY;      // display window origin
  int fullWidth, fullHeight;
  int fileChannels;      // channels in the file
  int channels;          // leading unlayered channels to read (1..4)
  int alphaChannel;      // index of alpha among `channels`, -1 if none
  int depth;             // > 1 for volume images
  char format[32];       // OpenImageIO's format name ("png", "targa", ...)
};

struct LscOiioApi {
  int abiVersion;            // LSC_OIIO_ABI_VERSION
  const char *oiioVersion;   // OpenImageIO's version string
  // Opens `path` for reading (straight, unassociated alpha). Returns a handle
  // or null.
  void *(*openInput)(const char *path, struct LscOiioImageInfo *info, char *err, size_t errSize);
  // Reads the first `channels` channels of the whole image as float,
  // interleaved, row 0 = top: width * height * channels values.
  int (*readPixels)(void *handle, int channels, float *out, char *err, size_t errSize);
  void (*closeInput)(void *handle);
  // The format OpenImageIO writes for this file name into format[0 ..
  // formatSize) ("png", "tiff", "hdr", ...).
  int (*writerFormat)(const char *name, char *format, size_t formatSize, char *err, size_t errSize);
  // Writes a width x height x channels image; the plugin is chosen from
  // `name`, the bytes go to `filePath` (a temporary of an atomic write).
  // isFloat: data is float (stored as float), else uint8. Channel names:
  // 1 Y, 2 Y A, 3 R G B, 4 R G B A (straight alpha).
  int (*writeImage)(const char *name, const char *filePath, int width, int height, int channels, int isFloat,
                    const void *data, char *err, size_t errSize);
};

typedef const struct LscOiioApi *(*LscOiioEntryPoint)(void);

}  // extern "C"
