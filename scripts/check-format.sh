#!/usr/bin/env bash
# Checks that the C++ lines changed against a base follow .clang-format, without
# reformatting the tree: only the changed lines are looked at (git clang-format --diff),
# so the hand-formatted code around them stays as it is.
#
#   scripts/check-format.sh [--fix] [BASE]
#
# BASE (a commit; default $LSC_FORMAT_BASE, else the merge-base of HEAD with main, or
# HEAD~1 on main itself) is compared with the working tree: committed and uncommitted
# changes alike. Exit 0 when the changed lines are formatted, 1 with the diff clang-format
# would make (apply it with --fix, which runs git clang-format on the same lines), 2 on a
# usage error or when clang-format is missing (0 with a message when there is no default
# base, as in a clone of depth 1). Generated files (the Sobol and CIE tables,
# scripts/gen_*.py) are not checked. Environment: LSC_CLANG_FORMAT (default clang-format).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
cd "$root"
fix=0
if [ "${1:-}" = --fix ]; then fix=1; shift; fi
base=${1:-${LSC_FORMAT_BASE:-}}
given=$base
binary=${LSC_CLANG_FORMAT:-clang-format}
if ! command -v "$binary" >/dev/null 2>&1 || ! git clang-format -h >/dev/null 2>&1; then
  echo "check-format: needs $binary and git clang-format (Debian: apt-get install clang-format)" >&2
  exit 2
fi
if [ -z "$base" ]; then
  branch=$(git rev-parse --abbrev-ref HEAD)
  if [ "$branch" != main ] && git rev-parse -q --verify main >/dev/null; then
    base=$(git merge-base main HEAD)
  else
    base=HEAD~1
  fi
fi
if ! git rev-parse -q --verify "$base^{commit}" >/dev/null; then
  if [ -z "$given" ]; then
    # A clone without history (depth 1): no default base to compare with.
    echo "check-format: no base commit ($base; a shallow clone?): nothing checked; give one as BASE" >&2
    exit 0
  fi
  echo "check-format: base '$base' is not a commit" >&2
  exit 2
fi
# The C++ files only; generated tables are not formatted.
paths=(-- 'src/*.cpp' 'src/*.h' 'tests/*.cpp' 'tests/*.h' 'bench/*.cpp' 'bench/*.h'
       ':(exclude)src/core/sampler/sobol_directions.cpp' ':(exclude)src/core/spectrum/cie_data.cpp')
if [ $fix = 1 ]; then
  git clang-format --binary "$binary" --extensions cpp,h "$base" "${paths[@]}"
  exit 0
fi
out=$(git clang-format --binary "$binary" --extensions cpp,h --diff "$base" "${paths[@]}" 2>&1) || true
if printf '%s\n' "$out" | grep -q '^diff --git'; then
  printf '%s\n' "$out"
  echo "check-format: lines changed since $(git rev-parse --short "$base") are not formatted as .clang-format says;" \
       "the diff above fixes them (scripts/check-format.sh --fix $base)" >&2
  exit 1
fi
if printf '%s\n' "$out" | grep -qi 'error'; then
  printf '%s\n' "$out" >&2
  exit 2
fi
echo "check-format: the lines changed since $(git rev-parse --short "$base") are formatted"
