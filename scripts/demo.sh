#!/usr/bin/env bash
# Installs what is missing, builds, and runs the Light Source Cleaner on the
# bundled demo scene: renders the light groups, removes the lights that do not
# matter, writes results/demo/demo.lsc.pbrt plus an HTML/JSON report, and
# verifies the reduced scene by an independent render.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
"$root/scripts/install-deps.sh"
"$root/scripts/build.sh" lsc-pbrt
out=$root/results/demo
mkdir -p "$out"
# At the scene's own settings, default objective (render time): the LSC adds
# samples until its answer is confirmed, then measures the speed-up.
"${LSC_BUILD_DIR:-$root/build}/lsc-pbrt" --lsc --lsc-out "$out/demo.lsc.pbrt" \
  --outfile "$out/demo.exr" "$root/scenes/demo/demo.pbrt"
echo "demo: reduced scene in $out/demo.lsc.pbrt, report in $out/demo.lsc.html"
