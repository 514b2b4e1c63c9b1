#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
#
# test.sh — the README's second command: installs what is missing, builds the Release
# tree in build/ with warnings as errors, and runs the whole test suite with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/install_deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DTESSERA_WERROR=ON
cmake --build build
ctest --test-dir build --output-on-failure -j "$(nproc)" "$@"
