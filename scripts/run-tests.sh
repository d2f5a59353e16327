#!/usr/bin/env bash
# Installs packages, builds everything and runs every test (GoogleTest suites and the install
# test) with CTest.
#
#   bash scripts/run-tests.sh
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${COLORVOL_BUILD_DIR:-$root/build}"
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"
ctest --test-dir "$build" --output-on-failure -j "${COLORVOL_JOBS:-2}"
