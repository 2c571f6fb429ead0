#!/usr/bin/env bash
# Installs the Debian packages lsc needs, only those that are missing.
# Idempotent: does nothing (not even `apt-get update`) when all are present.
set -euo pipefail
packages=(build-essential cmake pkg-config libembree-dev libopenimageio-dev libopenexr-dev libpng-dev
          zlib1g-dev doctest-dev libtbb-dev python3
          # OpenImageIO's CMake config checks for its tools (iconvert, ...).
          openimageio-tools)
if [ "${LSC_WITH_CHROMIUM:-0}" = 1 ]; then packages+=(chromium); fi
# The benchmarks' plots (bench/README.md).
if [ "${LSC_WITH_BENCH:-0}" = 1 ]; then packages+=(gnuplot-nox); fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "install-deps: installing ${missing[*]}" >&2
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
# Update the package lists only when an install from the current lists fails
# (a fresh machine has empty lists; a kept one usually has usable ones).
if ! $SUDO apt-get install -y --no-install-recommends "${missing[@]}"; then
  $SUDO apt-get update
  $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
