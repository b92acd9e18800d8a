#!/usr/bin/env bash
# Installs every Debian package meshlm needs. Idempotent: does nothing when all
# are present, so `make test` can call it on every run.
set -euo pipefail

PACKAGES=(
  cmake g++ make ccache pkg-config
  libtorch-dev libopenblas0-openmp libgloo-dev libdnnl-dev
  libeigen3-dev libhdf5-dev libyaml-cpp-dev libopenmesh-dev
  nlohmann-json3-dev libcli11-dev
  libopenvdb-dev libboost-dev libtinygltf-dev libnanoflann-dev libassimp-dev
  catch2 libbenchmark-dev
  python3 python3-numpy python3-torch
  protobuf-compiler
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
