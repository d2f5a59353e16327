#!/usr/bin/env bash
# Builds and runs the Google Benchmark programs (not tests), writing JSON and a console table
# into OUTDIR (default <repo>/out/benchmarks). Medians of 5 repetitions.
#
#   bash scripts/run-benchmarks.sh [OUTDIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/out/benchmarks}"
build="${COLORVOL_BUILD_DIR:-$root/build}"
bash "$root/scripts/install-deps.sh" libbenchmark-dev
mkdir -p "$build"
cmake -S "$root" -B "$build" -DCOLORVOL_BUILD_BENCHMARKS=ON > "$build/configure.log" 2>&1 \
  || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j "${COLORVOL_JOBS:-2}" --target ColorVolumeLuvBenchmark
mkdir -p "$out"
"$build/Testing/Benchmarks/ColorVolumeLuvBenchmark" --benchmark_repetitions=5 \
  --benchmark_report_aggregates_only=true --benchmark_out="$out/luv.json" --benchmark_out_format=json \
  | tee "$out/luv.txt"
