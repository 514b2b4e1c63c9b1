#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
#
# install_deps.sh — installs the Debian 12 packages Tessera needs, only those missing.
# Called by setup.sh and test.sh; safe to run again (it does nothing when all are present).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libglm-dev libembree-dev libtbb-dev libopenexr-dev libimath-dev
  libtinygltf-dev nlohmann-json3-dev libstb-dev zlib1g-dev
  libgtest-dev libbenchmark-dev
  clang-14 libclang-rt-14-dev
  libegl-dev libopengl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri python3-matplotlib
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
echo "installing: ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
