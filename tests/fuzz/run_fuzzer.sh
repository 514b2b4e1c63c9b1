#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
#
# run_fuzzer.sh — builds the libFuzzer target for the glTF/GLB loader (gltf_fuzzer.cpp +
# scene/gltf_loader.cpp + scene/gltf_validate.cpp, clang++-14 with
# -fsanitize=fuzzer,address,undefined) in build/fuzz, replays every regression file under
# tests/fuzz/regressions/, then fuzzes for SECONDS (default 150) from a seed corpus built
# at run time from ../shared/scenes in a temporary folder. Exits non-zero on any finding;
# the crashing input is left in build/fuzz/artifacts/ — minimise it (see the message)
# and add it to tests/fuzz/regressions/ together with the fix.
# Usage: [FUZZ_BUILD_DIR=DIR] tests/fuzz/run_fuzzer.sh [SECONDS]. Called by .ci/sanitizers.sh fuzz.
set -euo pipefail
cd "$(dirname "$0")/../.."
seconds="${1:-150}"
out="${FUZZ_BUILD_DIR:-build/fuzz}"  # its own folder, like build/asan: build/bin stays Release
shared="${TESSERA_SHARED_DIR:-../shared}"
mkdir -p "$out/obj" "$out/artifacts"

# The loader's sources only, each unit on its own core; the same -ffp-contract=off as the
# project. -O1 keeps ASan's reports precise and the exec rate high enough.
flags=(-std=c++20 -O1 -g -fno-omit-frame-pointer -ffp-contract=off -fsanitize=fuzzer,address,undefined
       -fno-sanitize-recover=all -I. -I/usr/include/stb)
objs=()
pids=()
for src in tests/fuzz/gltf_fuzzer.cpp scene/gltf_loader.cpp scene/gltf_validate.cpp; do
  obj="$out/obj/$(basename "$src" .cpp).o"
  objs+=("$obj")
  if [ ! -f "$obj" ] || [ "$src" -nt "$obj" ] || [ scene/gltf_loader.h -nt "$obj" ] || [ scene/gltf_validate.h -nt "$obj" ]; then
    clang++-14 "${flags[@]}" -c "$src" -o "$obj" & pids+=($!)
  fi
done
for p in "${pids[@]}"; do wait "$p"; done
clang++-14 "${flags[@]}" "${objs[@]}" -o "$out/gltf_fuzzer"

export ASAN_OPTIONS="detect_leaks=1:allocator_may_return_null=0:abort_on_error=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
limits=(-rss_limit_mb=2560 -malloc_limit_mb=2048 -timeout=20)

# 1. Every regression must load or be refused with a LoadError, cleanly.
regressions=()
for f in tests/fuzz/regressions/*; do
  case "$f" in *.md | */\*) ;; *) regressions+=("$f") ;; esac
done
if [ "${#regressions[@]}" -gt 0 ]; then
  echo "run_fuzzer: replaying ${#regressions[@]} regression file(s)"
  "$out/gltf_fuzzer" "${limits[@]}" "${regressions[@]}"
fi

# 2. Fuzz from the shared scenes (never copied into the repository).
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
python3 tests/fuzz/make_seeds.py "$shared/scenes" "$tmp/seeds"
mkdir -p "$tmp/corpus"
echo "run_fuzzer: fuzzing for $seconds s"
if ! "$out/gltf_fuzzer" "${limits[@]}" -max_total_time="$seconds" -max_len=65536 -print_final_stats=1 \
    -dict=tests/fuzz/gltf.dict -artifact_prefix="$out/artifacts/" "$tmp/corpus" "$tmp/seeds"; then
  echo "run_fuzzer: FINDING. The input is in $out/artifacts/. Minimise it with"
  echo "  $out/gltf_fuzzer -minimize_crash=1 -max_total_time=60 $out/artifacts/<file>"
  echo "and add it to tests/fuzz/regressions/ with the fix."
  exit 1
fi
