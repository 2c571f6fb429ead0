#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite through ctest.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# The report test opens the HTML report in headless Chromium; the farm test
# (tests/slurm) runs a single-node Slurm.
LSC_WITH_CHROMIUM=${LSC_WITH_CHROMIUM:-1} LSC_WITH_SLURM=${LSC_WITH_SLURM:-1} "$root/scripts/install-deps.sh"
# The tests need the app and the test binary; benchmarks build on demand.
"$root/scripts/build.sh" lsc-pbrt lsc_tests
build=${LSC_BUILD_DIR:-$root/build}
cd "$build"
ctest --output-on-failure -j "${LSC_JOBS:-$(nproc)}" --timeout 900 "$@"
