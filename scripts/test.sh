#!/usr/bin/env bash
# Installs what is missing, builds, and runs the whole test suite through ctest.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
# The report test opens the HTML report in headless Chromium.
LSC_WITH_CHROMIUM=${LSC_WITH_CHROMIUM:-1} "$root/scripts/install-deps.sh"
"$root/scripts/build.sh"
build=${LSC_BUILD_DIR:-$root/build}
cd "$build"
ctest --output-on-failure -j "${LSC_JOBS:-$(nproc)}" --timeout 900 "$@"
