// On-demand loading of the OpenImageIO module (see image/oiio_module_abi.h
// for why it is a module).
//
// The module is looked for, in order:
//   1. $LSC_OIIO_MODULE (a path; when set, nothing else is tried),
//   2. next to the running executable (/proc/self/exe's directory),
//   3. where the build put it (compile definition LSC_OIIO_MODULE_BUILD_PATH),
// so installed programs, test binaries in sub-directories and benchmarks all
// find it. It is loaded once per process, on the first call that needs it.
#pragma once
#include <string>
#include <vector>

#include "image/oiio_module_abi.h"

namespace lsc {

// The module's table, loading it on first use (thread-safe). On failure
// returns null and sets *error to which files were tried and why they could
// not be loaded; later calls fail the same way without retrying.
const LscOiioApi *OiioModule(std::string *error);

// True once the module has been loaded (tests check that EXR, PFM and PNG
// never need it).
bool OiioModuleLoaded();

// The paths tried, in order.
std::vector<std::string> OiioModuleCandidates();

}  // namespace lsc
