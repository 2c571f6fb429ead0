#!/usr/bin/env bash
# Configures and builds lsc (Release, -O3) into build/ (or $LSC_BUILD_DIR).
# Arguments: targets to build (default: everything, benchmarks included).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${LSC_BUILD_DIR:-$root/build}
jobs=${LSC_JOBS:-$(nproc)}
# CI builds for a generic x86-64 so results do not depend on the build host's CPU flags.
# CI also treats compiler warnings as errors (LSC_WERROR; issue 15).
native=ON werror=OFF
[ "${CI:-}" = true ] && native=OFF werror=ON
# ccache, when installed, makes rebuilds (and builds of several checkouts of
# this repository: paths are taken relative to it) cheap; CI has none.
launcher=()
if command -v ccache >/dev/null 2>&1 && [ "${LSC_CCACHE:-1}" = 1 ]; then
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$root} CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Release -DLSC_NATIVE=$native -DLSC_WERROR=${LSC_WERROR:-$werror} "${launcher[@]}" >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build "$build" -j "$jobs" "${targets[@]}"
