#!/usr/bin/env bash
# Builds the project with AddressSanitizer + UndefinedBehaviorSanitizer in its own build folder
# (${COLORVOL_ASAN_BUILD_DIR:-<repo>/build-asan}) and runs every test under it. Any sanitizer
# report aborts the process, so it fails its test.
#
#   bash scripts/run-sanitized-tests.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${COLORVOL_ASAN_BUILD_DIR:-$root/build-asan}"
bash "$root/scripts/install-deps.sh"
mkdir -p "$build"
# -O1 -g1 (line tables, enough for the sanitizers' stack traces) compiles in half the time of
# -O2 -g under both sanitizers; it is the optimisation level AddressSanitizer recommends.
cmake -S "$root" -B "$build" -DCOLORVOL_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g1 -DNDEBUG" > "$build/configure.log" 2>&1 \
  || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j "${COLORVOL_JOBS:-2}"
# The style and install tests do not exercise the code: they run in the normal build. Both passes
# use scripts/lsan-suppressions.txt and scripts/ubsan-suppressions.txt (third-party reports only,
# each explained there).
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:suppressions="$root/scripts/ubsan-suppressions.txt" \
  LSAN_OPTIONS=suppressions="$root/scripts/lsan-suppressions.txt":print_suppressions=0 \
  ctest --test-dir "$build" --output-on-failure -j "${COLORVOL_JOBS:-2}" -E "ClangFormat|ColorVolInstallConsumer|colorvol|fuzz\."
# The tool's tests and the fuzz replays read corrupt PNGs through OpenImageIO, which leaks there
# (scripts/lsan-suppressions.txt); the suppression needs whole allocation stacks.
ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:fast_unwind_on_malloc=0 \
  LSAN_OPTIONS=suppressions="$root/scripts/lsan-suppressions.txt":print_suppressions=0 \
  UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:suppressions="$root/scripts/ubsan-suppressions.txt" \
  ctest --test-dir "$build" --output-on-failure -j "${COLORVOL_JOBS:-2}" -R "colorvol|fuzz\."
