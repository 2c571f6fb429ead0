#!/usr/bin/env bash
# Installs the Debian packages lsc needs, only those that are missing.
# Idempotent: does nothing (not even `apt-get update`) when all are present.
# LSC_WITH_CHROMIUM=1 adds Chromium and the browser tests' npm packages.
set -euo pipefail
packages=(build-essential cmake pkg-config libembree-dev libopenimageio-dev libopenexr-dev libpng-dev
          zlib1g-dev doctest-dev libtbb-dev python3
          # OpenImageIO's CMake config checks for its tools (iconvert, ...).
          openimageio-tools)
if [ "${LSC_WITH_CHROMIUM:-0}" = 1 ]; then packages+=(chromium); fi
# scripts/check-format.sh (CI): clang-format and git clang-format.
if [ "${LSC_WITH_FORMAT:-0}" = 1 ]; then packages+=(clang-format); fi
# The benchmarks' plots (bench/README.md).
if [ "${LSC_WITH_BENCH:-0}" = 1 ]; then packages+=(gnuplot-nox); fi
# The browser tests drive Chromium with playwright-core from npm (at the
# end); Debian's nodejs and npm only where the machine has no node of its own.
if [ "${LSC_WITH_CHROMIUM:-0}" = 1 ] && ! command -v npm >/dev/null 2>&1; then packages+=(nodejs npm); fi
# The farm test (tests/slurm) runs a single-node Slurm: optional, because a
# machine without them (no root, no network) only skips that test.
optional=()
if [ "${LSC_WITH_SLURM:-0}" = 1 ]; then optional+=(slurmctld slurmd slurm-client munge); fi

missing_of() {
  local p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
export DEBIAN_FRONTEND=noninteractive
updated=0
# Update the package lists only when an install from the current lists fails
# (a fresh machine has empty lists; a kept one usually has usable ones).
install() {
  $SUDO apt-get install -y --no-install-recommends "$@" && return 0
  if [ $updated = 0 ]; then
    updated=1
    $SUDO apt-get update || return 1
    $SUDO apt-get install -y --no-install-recommends "$@" && return 0
  fi
  return 1
}
mapfile -t missing < <(missing_of "${packages[@]}")
if [ ${#missing[@]} -gt 0 ]; then
  echo "install-deps: installing ${missing[*]}" >&2
  install "${missing[@]}"
fi
if [ ${#optional[@]} -gt 0 ]; then
  mapfile -t missing < <(missing_of "${optional[@]}")
  if [ ${#missing[@]} -gt 0 ]; then
    echo "install-deps: installing ${missing[*]} (optional)" >&2
    # (The test starts its own daemons with its own configuration; a munged
    # that the packages started is used, and left running.)
    install "${missing[@]}" ||
      echo "install-deps: warning: could not install ${missing[*]}; the Slurm test will be skipped" >&2
  fi
fi
# tests/browser: playwright-core at the version package-lock.json pins
# (npm ci: exactly the lock), only when it is not there yet. It drives the
# system's Chromium and never downloads a browser of its own.
if [ "${LSC_WITH_CHROMIUM:-0}" = 1 ]; then
  browser="$(cd "$(dirname "$0")/.." && pwd)/tests/browser"
  want=$(sed -n 's/.*"playwright-core": "\([0-9.]*\)".*/\1/p' "$browser/package.json")
  have=$(cd "$browser" && node -p "require('./node_modules/playwright-core/package.json').version" 2>/dev/null || true)
  if [ "$want" != "$have" ]; then
    echo "install-deps: npm ci in tests/browser (playwright-core $want)" >&2
    (cd "$browser" && PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm ci --no-audit --no-fund --loglevel=error)
  fi
fi
