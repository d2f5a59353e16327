#!/usr/bin/env bash
# Configures and builds the project in ${COLORVOL_BUILD_DIR:-<repo>/build}. Extra arguments are
# passed to `cmake --build` (e.g. --target NAME).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${COLORVOL_BUILD_DIR:-$root/build}"
mkdir -p "$build"
cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}" > "$build/configure.log" 2>&1 \
  || { cat "$build/configure.log"; exit 1; }
cmake --build "$build" -j "${COLORVOL_JOBS:-2}" "$@"
