#!/usr/bin/env bash
# Builds the four libFuzzer targets (clang, ASan + UBSan, in ${COLORVOL_FUZZ_BUILD_DIR:-<repo>/build-fuzz})
# and runs each for a bounded time, starting from the committed seeds (Testing/Data/Fuzz/<target>/)
# and the corpus earlier runs grew (build-fuzz/corpus/<target>/). Writes OUTDIR/fuzz-report.md
# (executions, corpus size, coverage, crashes) and keeps every crashing input in OUTDIR/crashes/.
# Exit status 1 when a target crashed: copy the input into Testing/Data/Fuzz/<target>/ as a
# regression test (the test suite replays those folders) and fix the cause.
#
#   bash scripts/run-fuzzers.sh [SECONDS_PER_TARGET [OUTDIR]]     (default 60 s, build-fuzz/report)
#
# COLORVOL_FUZZ_TARGETS="a b" runs only those targets; COLORVOL_FUZZ_RUNS=N stops a target after N
# executions (when SECONDS_PER_TARGET does not stop it first): the campaign of docs/fuzzing.md runs
# colorvolOptionsFuzzer with COLORVOL_FUZZ_RUNS=1000000.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
build="${COLORVOL_FUZZ_BUILD_DIR:-$root/build-fuzz}"
out="${2:-$build/report}"
bash "$root/scripts/install-deps.sh"
if ! command -v clang++ > /dev/null || ! ls /usr/lib/llvm-*/lib/clang/*/lib/linux/libclang_rt.fuzzer-x86_64.a > /dev/null 2>&1; then
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang libclang-rt-dev > /dev/null
fi
mkdir -p "$build" "$out/crashes"
out="$(cd "$out" && pwd)"
CC=clang CXX=clang++ cmake -S "$root" -B "$build" -DCOLORVOL_BUILD_FUZZERS=ON -DCOLORVOL_BUILD_TESTING=OFF \
  -DCOLORVOL_BUILD_EXAMPLES=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo > "$build/configure.log" 2>&1 \
  || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j "${COLORVOL_JOBS:-2}"
export GLIBC_TUNABLES=glibc.malloc.hugetlb=1
# alloc_dealloc_mismatch=0: ITK 5.2's JPEGImageIO::Read (built by GCC, not instrumented) trips a
# false new-vs-delete[] report in the clang build only; the GCC ASan build replays the same
# inputs cleanly (ctest fuzz.*). detect_leaks=0: libFuzzer would count ITK's factory singletons.
export ASAN_OPTIONS=detect_leaks=0:alloc_dealloc_mismatch=0:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1:suppressions="$root/scripts/ubsan-suppressions.txt"
status=0
{
  echo "# Fuzzing report"
  echo
  echo "$(date -u +%Y-%m-%d) on $(nproc) cores, ${seconds} s per target, libFuzzer (clang $(clang++ --version | head -1 | grep -o '[0-9][0-9.]*' | head -1)) with ASan + UBSan."
  echo
  echo "| target | executions | exec/s | corpus (inputs) | coverage (edges) | crashes |"
  echo "|---|---:|---:|---:|---:|---:|"
} > "$out/fuzz-report.md"
runs=()
if [ -n "${COLORVOL_FUZZ_RUNS:-}" ]; then runs=(-runs="$COLORVOL_FUZZ_RUNS"); fi
for target in ${COLORVOL_FUZZ_TARGETS:-colorvolArgumentsFuzzer colorvolOptionsFuzzer colorvolSliceStackFuzzer itkOpenImageIOImageIOFuzzer}; do
  corpus="$build/corpus/$target"
  artifacts="$out/crashes/$target"
  mkdir -p "$corpus" "$artifacts"
  log="$out/$target.log"
  echo "fuzzing $target for $seconds s"
  set +e
  (cd "$build" && "$build/Testing/Fuzz/$target" -max_total_time="$seconds" "${runs[@]}" -timeout=30 -rss_limit_mb=4096 \
    -max_len=65536 -print_final_stats=1 -close_fd_mask=3 -artifact_prefix="$artifacts/" \
    "$corpus" "$root/Testing/Data/Fuzz/$target") > "$log" 2>&1
  rc=$?
  set -e
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || echo 0)
  speed=$(grep -o 'stat::average_exec_per_sec: *[0-9]*' "$log" | tail -1 | grep -o '[0-9]*$' || echo 0)
  cov=$(grep -o 'cov: [0-9]*' "$log" | tail -1 | grep -o '[0-9]*' || echo 0)
  inputs=$(find "$corpus" -type f | wc -l)
  crashes=$(find "$artifacts" -type f | wc -l)
  echo "| $target | ${execs:-0} | ${speed:-0} | $inputs | ${cov:-0} | $crashes |" >> "$out/fuzz-report.md"
  if [ "$rc" -ne 0 ] || [ "$crashes" -ne 0 ]; then
    status=1
    echo "$target: crashed (exit $rc); inputs in $artifacts, log $log" >&2
    grep -m3 -E 'ERROR: |SUMMARY: |broken promise' "$log" >&2 || true
  fi
done
echo >> "$out/fuzz-report.md"
echo "Logs and crashing inputs: the files next to this report." >> "$out/fuzz-report.md"
cat "$out/fuzz-report.md"
exit $status
