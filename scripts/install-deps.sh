#!/usr/bin/env bash
# Installs the Debian packages dynkern needs to build, test and benchmark.
# Idempotent: packages already installed are skipped, and nothing is done
# (not even `apt-get update`) when everything is present.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libopenblas-dev liblapacke-dev libsuitesparse-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev nlohmann-json3-dev libfmt-dev
  liborocos-kdl-dev libnanoflann-dev
  libxsimd-dev
  liburdfdom-dev libkdl-parser-dev
  libopenmpi-dev openmpi-bin libscalapack-openmpi-dev libhdf5-openmpi-dev
  pybind11-dev python3-dev python3-pytest
  clang libclang-rt-14-dev libomp-dev ccache
  python3 python3-numpy python3-scipy python3-sklearn python3-matplotlib
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q '^install ok installed$'; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages already installed"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo_cmd=()
if [ "$(id -u)" -ne 0 ]; then sudo_cmd=(sudo); fi
export DEBIAN_FRONTEND=noninteractive
"${sudo_cmd[@]}" apt-get update -qq
"${sudo_cmd[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
