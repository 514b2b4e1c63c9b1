#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
#
# setup.sh — the README's first command: installs what is missing, builds the Release
# tree in build/ (build/bin/tessera), and renders the built-in demo scene to
# out/demo.exr and out/demo.png.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install_deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build
mkdir -p out
build/bin/tessera render -o out/demo.exr
build/bin/tessera render -o out/demo.png
echo "demo rendered: out/demo.exr (HDR, all channels) and out/demo.png (preview)"
