#!/usr/bin/env bash
# The main job on the bundled default: installs packages, builds, and writes into OUTDIR (default
# <repo>/out)
#   - volume renderings of the Visible Human head stack (../shared/data/vhp-head): L*u*v* gradient
#     magnitude and eq. 18 opacity, side and top views, with and without a cut-away
#     (the built-in phantom where the shared data is absent), and
#   - the paper's Fig. 2, 6 and 8 images of a real slice (L*, u*, v* components, RGB and L*u*v*
#     gradient magnitudes, eq. 18 opacity).
#
#   bash scripts/run-main.sh [OUTDIR]
set -euo pipefail
# Transparent huge pages for large buffers (glibc 2.36 tunable): on VMs where a first touch of
# fresh memory is slow (about 3.5 s/GB with 4 KB pages on this kind of machine) it is 40x faster;
# elsewhere harmless. See docs/performance.md.
export GLIBC_TUNABLES="${GLIBC_TUNABLES:-glibc.malloc.hugetlb=1}"
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/out}"
build="${COLORVOL_BUILD_DIR:-$root/build}"
data="$root/../shared/data"

slice="$data/visible-woman/VisibleWomanHeadSlice.png"
extra=()
if [ ! -f "$slice" ]; then
  # Without the shared data folder, Debian ships the same slice with ITK's examples.
  slice="/usr/share/doc/insighttoolkit5-examples/examples/Data/VisibleWomanHeadSlice.png"
  extra+=(insighttoolkit5-examples)
fi
head="$data/vhp-head"
[ -f "$head/1020.jpg" ] || head="--phantom"

bash "$root/scripts/install-deps.sh" "${extra[@]}"
bash "$root/scripts/build.sh" --target ColorVolumeSliceExample ColorVolumeRenderExample
mkdir -p "$out"
"$build/Examples/ColorVolumeRenderExample" "$head" "$out" 512
"$build/Examples/ColorVolumeSliceExample" "$slice" "$out"
