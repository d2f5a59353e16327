#!/usr/bin/env bash
# The main job on the bundled default: installs packages, builds, and writes the paper's Fig. 2,
# 6 and 8 images (L*, u*, v* components, RGB and L*u*v* gradient magnitudes, eq. 18 opacity) of a
# real Visible Human slice into OUTDIR (default <repo>/out).
#
#   bash scripts/run-main.sh [OUTDIR]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:-$root/out}"
build="${COLORVOL_BUILD_DIR:-$root/build}"

slice="$root/../shared/data/visible-woman/VisibleWomanHeadSlice.png"
extra=()
if [ ! -f "$slice" ]; then
  # Without the shared data folder, Debian ships the same slice with ITK's examples.
  slice="/usr/share/doc/insighttoolkit5-examples/examples/Data/VisibleWomanHeadSlice.png"
  extra+=(insighttoolkit5-examples)
fi
bash "$root/scripts/install-deps.sh" "${extra[@]}"
bash "$root/scripts/build.sh" --target ColorVolumeSliceExample
mkdir -p "$out"
"$build/Examples/ColorVolumeSliceExample" "$slice" "$out"
