#!/usr/bin/env bash
# The sanitizer pass (issue 15), a nightly job: it does not fit CI's 15-minute budget
# (the instrumented build alone takes longer on two cores).
#
#  1. Builds lsc-pbrt and lsc_tests with AddressSanitizer + UndefinedBehaviorSanitizer
#     (-DLSC_SANITIZE=ON, -O1 -g, assertions on) into its own build tree, build-sanitize/
#     (or $LSC_SANITIZE_BUILD_DIR), with $CXX (default: the system c++, GCC on Debian).
#  2. Runs the unit tests of the parser, the hostile-input suites, PLY, images/EXR, the
#     command line and --toply (LSC_SANITIZE_TESTS: doctest --source-file patterns,
#     comma-separated; "all" runs every test). The tests start lsc-pbrt from the same
#     tree, so the processes they spawn are instrumented too.
#  3. With clang, builds the libFuzzer targets (tests/fuzz) and replays the seed corpora
#     (tests/fuzz/corpus, corpus_ply) once; LSC_FUZZ_SECONDS=N also fuzzes each target
#     for N seconds (default 0: replay only).
#
# Every sanitizer report is written to build-sanitize/sanitizer-logs/ (log_path), not
# only to stderr: a test that expects lsc-pbrt to exit 1 would otherwise pass on a
# child that died of a report. The pass fails when a test fails or any report exists.
# Reports are listed at the end. Environment: LSC_JOBS (build jobs, default nproc).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${LSC_SANITIZE_BUILD_DIR:-$root/build-sanitize}
jobs=${LSC_JOBS:-$(nproc)}
tests=${LSC_SANITIZE_TESTS:-"*parser_*,*hostile_*,*ply_test*,*image_io_test*,*light_group_exr_test*,*film_banded_test*,*texture_imagemap_test*,*toply_test*,*cli_test*"}
fuzz_seconds=${LSC_FUZZ_SECONDS:-0}
logs=$build/sanitizer-logs

launcher=()
if command -v ccache >/dev/null 2>&1 && [ "${LSC_CCACHE:-1}" = 1 ]; then
  export CCACHE_BASEDIR=${CCACHE_BASEDIR:-$root} CCACHE_NOHASHDIR=${CCACHE_NOHASHDIR:-1}
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
fi
shared=()
[ -n "${LSC_SHARED_DIR:-}" ] && shared=(-DLSC_SHARED_DIR="$LSC_SHARED_DIR")

echo "== sanitize: building into $build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g" \
  -DLSC_SANITIZE=ON -DLSC_NATIVE=OFF -DLSC_WERROR=OFF "${launcher[@]}" "${shared[@]}" >/dev/null
cmake --build "$build" -j "$jobs" --target lsc-pbrt lsc_tests

rm -rf "$logs"
mkdir -p "$logs"
# allocator_may_return_null: a refused huge allocation throws std::bad_alloc as it does
# without ASan (the limits tests check the message), instead of ASan aborting.
export ASAN_OPTIONS="log_path=$logs/asan:detect_leaks=1:allocator_may_return_null=1:detect_stack_use_after_return=0:abort_on_error=0:exitcode=86${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="log_path=$logs/ubsan:print_stacktrace=1:halt_on_error=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
# Leaks in the libraries' own start-up (TBB's worker threads, OpenImageIO's plugin
# registry) are not ours.
supp=$root/scripts/sanitize-lsan.supp
[ -f "$supp" ] && export LSAN_OPTIONS="suppressions=$supp${LSAN_OPTIONS:+:$LSAN_OPTIONS}"

status=0
filter=()
[ "$tests" != all ] && filter=("--source-file=$tests")
echo "== sanitize: unit tests (${tests})"
(cd "$root" && "$build/tests/lsc_tests" "${filter[@]}" --no-intro=true) || status=1

if command -v clang++ >/dev/null 2>&1; then
  echo "== sanitize: fuzz targets over their seed corpora"
  fuzz=$build/fuzz
  if CC=clang CXX=clang++ cmake -S "$root/tests/fuzz" -B "$fuzz" "${launcher[@]}" >/dev/null &&
     cmake --build "$fuzz" -j "$jobs"; then
    (cd "$fuzz" && ./parser_fuzz -runs=0 "$root/tests/fuzz/corpus") || status=1
    (cd "$fuzz" && ./ply_fuzz -runs=0 "$root/tests/fuzz/corpus_ply") || status=1
  else
    echo "== sanitize: the fuzz targets do not build" >&2
    status=1
    fuzz_seconds=0
  fi
  if [ "$fuzz_seconds" -gt 0 ]; then
    mkdir -p "$fuzz/corpus-run" "$fuzz/corpus-run-ply"
    (cd "$fuzz" && ./parser_fuzz -max_total_time="$fuzz_seconds" -max_len=4096 -timeout=10 -rss_limit_mb=2048 \
      -dict="$root/tests/fuzz/pbrt.dict" corpus-run "$root/tests/fuzz/corpus") || status=1
    (cd "$fuzz" && ./ply_fuzz -max_total_time="$fuzz_seconds" -max_len=65536 -timeout=10 -rss_limit_mb=2048 \
      corpus-run-ply "$root/tests/fuzz/corpus_ply") || status=1
  fi
else
  echo "== sanitize: no clang++, fuzz corpora not replayed"
fi

reports=$(find "$logs" -type f | sort)
if [ -n "$reports" ]; then
  echo "== sanitize: sanitizer reports:"
  for f in $reports; do
    echo "--- $f"
    head -n 40 "$f"
  done
  status=1
fi
[ $status = 0 ] && echo "== sanitize: clean" || echo "== sanitize: FAILED"
exit $status
