#!/usr/bin/env bash
# Installs packages, builds everything and runs every test (GoogleTest suites and the install
# test) with CTest.
#
#   bash scripts/run-tests.sh
set -euo pipefail
# Transparent huge pages for large buffers (glibc 2.36 tunable): on VMs where a first touch of
# fresh memory is slow (about 3.5 s/GB with 4 KB pages on this kind of machine) it is 40x faster;
# elsewhere harmless. See docs/performance.md.
export GLIBC_TUNABLES="${GLIBC_TUNABLES:-glibc.malloc.hugetlb=1}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${COLORVOL_BUILD_DIR:-$root/build}"
bash "$root/scripts/install-deps.sh"
bash "$root/scripts/build.sh"
ctest --test-dir "$build" --output-on-failure -j "${COLORVOL_JOBS:-2}"
