#!/usr/bin/env bash
# Installs the Debian 12 packages the toolkit, its tests and its examples need. Idempotent: when
# every package is already installed it does nothing (no apt-get update).
set -euo pipefail

PACKAGES=(
  cmake g++ make pkg-config
  libinsighttoolkit5-dev      # ITK 5.2: pipeline, filters, image IO
  libopenimageio-dev          # OpenImageIO 2.4: per-channel color comparison, more formats
  openimageio-tools           # oiiotool / idiff
  libgtest-dev                # GoogleTest 1.12
  clang-format                # style check (ITK 5.2 settings)
  python3-dev python3-numpy pybind11-dev  # the Python package (Wrapping/Python)
  python3-dask python3-distributed python3-zarr  # colorvol.dask
  python3-pytest python3-pil  # its tests (Testing/Python)
  libcpp-httplib-dev          # colorvol view's HTTP server
  chromium chromium-driver python3-selenium  # colorvol view's page tested in a browser (Testing/View)
)
PACKAGES+=("$@")

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

SUDO=""
if [ "$(id -u)" -ne 0 ]; then
  SUDO="sudo"
fi
echo "install-deps: installing ${missing[*]}" >&2
$SUDO apt-get update -q
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q "${missing[@]}"
