#!/usr/bin/env bash
# SPDX-License-Identifier: GPL-3.0-or-later
# bootstrap.sh: install the exact Debian 12 packages geardyn's build, tests and report need.
# Idempotent: packages already installed are skipped, and apt is not touched when none is missing.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkgconf git
  libfyaml-dev        # YAML case files, with the line of every node
  libcjson-dev        # JSON output
  libgsl-dev          # quadrature, interpolation, root finding, RNG
  libfftw3-dev        # spectra
  liblapacke-dev libopenblas-dev   # eigenproblems (modes)
  libhdf5-dev         # time-series output
  zlib1g-dev          # the writer deflates the time series' chunks itself (src/io/series.c)
  libplplot-dev plplot-driver-cairo   # PNG/SVG figures
  libopenmpi-dev openmpi-bin          # sweeps across machines
  clang libclang-rt-14-dev            # libFuzzer targets
  valgrind
  python3             # the CLI tests parse JSON outputs with its json module
  python3-numpy       # the Python package geardyn (python/geardyn): its arrays
  python3-pytest      # the Python package's suite (tests/python)
  python3-h5py        # which reads timeseries.h5 as a plain h5py user does
  python3-matplotlib  # the figures of examples/python
)
if [ "${GD_WITH_BROWSER:-0}" = 1 ]; then
  packages+=(chromium)   # headless screenshot of the report
fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "bootstrap: all ${#packages[@]} packages present"
  exit 0
fi
echo "bootstrap: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
