#!/usr/bin/env bash
# Installs the Debian packages the project needs, and those named on the
# command line (e.g. scripts/install-deps.sh clang libclang-rt-dev for
# fuzz/run.sh); skips those already present.
set -euo pipefail
pkgs=(
  build-essential cmake pkg-config clang-format
  libeigen3-dev libhdf5-dev libvtk9-dev libcgal-dev libgmp-dev libmpfr-dev
  libcli11-dev libtomlplusplus-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  python3 python3-h5py python3-numpy python3-matplotlib python3-scipy
  xvfb
  "$@"
)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
