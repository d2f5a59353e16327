#!/usr/bin/env bash
# Builds and runs the Google Benchmark programs (not tests) and writes into OUTDIR (default
# <repo>/out/benchmarks): one JSON per program, benchmarks.csv (every figure), report.md (the
# tables, the floors with PASS/FAIL) and gnuplot plots (SVG). Every figure is the
# median of repeated runs; ratios are taken between figures of the same run.
#
#   bash scripts/run-benchmarks.sh [OUTDIR]
#
# COLORVOL_BENCHMARK_SCALE=0 skips the Visible-Male-size runs (streamed opacity, about 3-5 minutes and
# 5 GB of scratch disk in $TMPDIR or COLORVOL_BENCHMARK_SCRATCH; rendered in bricks, about 15 minutes).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/out/benchmarks}"
build="${COLORVOL_BUILD_DIR:-$root/build}"
# Peers (OpenCV, VTK + Xvfb for its OpenGL context), plots and the report script.
bash "$root/scripts/install-deps.sh" libbenchmark-dev libopencv-dev libvtk9-dev xvfb xauth gnuplot-nox python3
mkdir -p "$build" "$out"
cmake -S "$root" -B "$build" -DCOLORVOL_BUILD_BENCHMARKS=ON > "$build/configure-benchmarks.log" 2>&1 \
  || { cat "$build/configure-benchmarks.log"; exit 1; }
grep "Benchmarks:" "$build/configure-benchmarks.log" || true
programs=(ColorVolumeLuvBenchmark ColorVolumeOpacityBenchmark ColorVolumeRenderBenchmark ColorVolumePipelineBenchmark)
cmake --build "$build" -j "${COLORVOL_JOBS:-2}" --target "${programs[@]}" colorvol
data="${COLORVOL_DATA_DIR:-$root/../shared/data}"
# Transparent huge pages for large buffers: on this kind of VM a first touch of fresh memory costs
# about 3.5 s/GB with 4 KB pages and 0.08 s/GB with 2 MB pages (docs/performance.md).
export GLIBC_TUNABLES="${GLIBC_TUNABLES:-glibc.malloc.hugetlb=1}"
bin="$build/Testing/Benchmarks"
run() { # name program [args...]
  local name="$1"; shift
  echo "== $name" >&2
  "$@" --benchmark_out="$out/$name.json" --benchmark_out_format=json | tee "$out/$name.txt"
}
# Repetitions in random order across a program's benchmarks: this VM has slow phases of tens of
# seconds, which would otherwise fall on whole benchmarks (and on one side of a ratio).
reps=(--benchmark_repetitions="${COLORVOL_BENCHMARK_REPETITIONS:-5}" --benchmark_report_aggregates_only=true
  --benchmark_enable_random_interleaving=true)
run luv "$bin/ColorVolumeLuvBenchmark" "${reps[@]}"
run opacity "$bin/ColorVolumeOpacityBenchmark" "${reps[@]}"
if command -v xvfb-run > /dev/null; then
  run render xvfb-run -a -s "-screen 0 1024x768x24" "$bin/ColorVolumeRenderBenchmark" "${reps[@]}"
else
  echo "xvfb-run not found: the VTK peer is skipped" >&2
  run render "$bin/ColorVolumeRenderBenchmark" "${reps[@]}"
fi
run growth "$bin/ColorVolumePipelineBenchmark" --benchmark_filter=Growth --benchmark_report_aggregates_only=true
run stack "$bin/ColorVolumePipelineBenchmark" --benchmark_filter=Stack --benchmark_report_aggregates_only=true
if [ "${COLORVOL_BENCHMARK_SCALE:-1}" != 0 ]; then
  run scale "$bin/ColorVolumePipelineBenchmark" --benchmark_filter=Scale
  run bricks "$bin/ColorVolumePipelineBenchmark" --benchmark_filter=BrickedRender
else
  rm -f "$out/scale.json" "$out/bricks.json"
fi
# colorvol.dask on a LocalCluster of 1 and 2 worker processes, from a zarr store of the phantom
# (scratch: COLORVOL_BENCHMARK_SCRATCH or $TMPDIR); the Visible-Male-size store is 13 GB.
scratch="${COLORVOL_BENCHMARK_SCRATCH:-${TMPDIR:-/tmp}}/colorvol-dask"
mkdir -p "$scratch"
dask_bench() { # SIZE BRICK WORKERS REPEAT
  echo "== dask $1" >&2
  PYTHONPATH="$build/Wrapping/Python" "$python" "$root/Testing/Benchmarks/colorvol_dask_benchmark.py" \
    --size "$1" --brick "$2" --workers "$3" --repeat "$4" --store "$scratch/phantom_$1.zarr" --out "$out" | tee "$out/dask_$1.txt"
}
# The interpreter the bindings were built for (CMake's choice: it has NumPy).
python="$(sed -n 's/^Python3_EXECUTABLE:FILEPATH=//p' "$build/CMakeCache.txt")"
if [ -n "$python" ] && [ -n "$(ls "$build"/Wrapping/Python/colorvol/_colorvol*.so 2> /dev/null)" ]; then
  dask_bench 512x512x256 64 1,2 3
  if [ "${COLORVOL_BENCHMARK_SCALE:-1}" != 0 ]; then
    dask_bench 2048x1216x1871 128 2 1
  fi
fi
# colorvol view's frames over HTTP: the head stack (whole in memory) and a phantom over its
# --memory-budget (brick by brick).
view_bench() { # NAME INPUT...
  local name="$1"
  shift
  echo "== view $name" >&2
  "${python:-python3}" "$root/Testing/Benchmarks/colorvol_view_benchmark.py" --tool "$build/Examples/colorvol/colorvol" \
    -- "$@" | tee "$out/view_$name.txt"
}
if [ -f "$data/vhp-head/1020.jpg" ]; then
  view_bench head "$data/vhp-head" --spacing 1.32,1.32,5 --direction 1,-1,-1 --tf luv-dot18
fi
view_bench bricked phantom:1024x608x512 --memory-budget 1G --tf luv-dot18
# The JSONs name the programs by their path in the build folder, not on this machine.
sed -i -E 's|"executable": "[^"]*/(Testing/Benchmarks/[^"/]*)"|"executable": "\1"|' "$out"/*.json
python3 "$root/scripts/benchmark-report.py" "$out"
echo "benchmarks: wrote $out/report.md, $out/benchmarks.csv and $out/*.svg" >&2
