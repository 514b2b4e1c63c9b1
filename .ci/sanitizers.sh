#!/usr/bin/env bash
# SPDX-License-Identifier: Apache-2.0
#
# .ci/sanitizers.sh — the sanitizer jobs .ci/run calls after the ASan + UBSan suite, each
# in its own build folder so that build/bin/tessera stays the Release build:
#   tsan  ThreadSanitizer (build/tsan): a self-check (tests/tsan/race_canary.cpp must be
#         caught, its race-free twin must pass), then the core tests and the threaded
#         golden tests with tests/tsan/suppressions.txt (see tests/tsan/README.md);
#   fuzz  the libFuzzer target of the glTF/GLB loader (build/fuzz, clang-14): the
#         regression files, then FUZZ_SECONDS (default 150) of fuzzing (tests/fuzz/).
# Usage: .ci/sanitizers.sh [tsan|fuzz|all] (default all). Budget on 2 cores: about 10 min.
set -euo pipefail
cd "$(dirname "$0")/.."
job="${1:-all}"
step() { echo; echo "=== $1 ($(date +%T))"; }
t0=$(date +%s)

# The golden tests that exercise the threaded paths (front end chunks, bins, the agreement
# rows, Embree's trace rows) on small frames; the full golden suite is too slow under TSan.
tsan_golden_filter='Watertight.SliverFan*:Watertight.Convex*:Watertight.EyeInside*:Degenerate.*:Clipping.FloorThrough*:Clipping.VerticesAtW*:Orientation.*:DeepDepth.Surfaces*:FiniteOutputs.Hostile*'

# Runs a gtest binary as $(nproc) shards side by side (GTEST_TOTAL_SHARDS), each into its
# own log, printed after: TSan's tests are serial within a shard, so one process would keep
# one of CI's two cores idle. Fails if any shard does, after printing every log.
run_sharded() {
  local bin="$1" n status=0 i
  shift
  n="$(nproc)"
  local pids=()
  for ((i = 0; i < n; i++)); do
    GTEST_TOTAL_SHARDS="$n" GTEST_SHARD_INDEX="$i" "$bin" "$@" > "build/tsan/shard$i.log" 2>&1 &
    pids+=("$!")
  done
  for ((i = 0; i < n; i++)); do
    wait "${pids[$i]}" || status=1
    echo "--- shard $((i + 1)) of $n"
    cat "build/tsan/shard$i.log"
  done
  return "$status"
}

run_tsan() {
  step "ThreadSanitizer self-check (tests/tsan/race_canary.cpp)"
  mkdir -p build/tsan
  g++ -std=c++20 -O1 -g -fsanitize=thread tests/tsan/race_canary.cpp -ltbb -o build/tsan/race_canary
  export TSAN_OPTIONS="suppressions=$PWD/tests/tsan/suppressions.txt halt_on_error=1 second_deadlock_stack=1"
  build/tsan/race_canary clean
  if build/tsan/race_canary race > build/tsan/race_canary.log 2>&1; then
    cat build/tsan/race_canary.log
    echo "sanitizers.sh: TSan missed the canary's genuine race (broken TSan or a suppression too wide)"
    exit 1
  fi
  echo "sanitizers.sh: the canary's race was reported, as it must be"

  step "ThreadSanitizer build (build/tsan)"
  # Every ISA, avx512 included: the g++ 12.2 mask-spill miscompile that once made this
  # build read a bogus id in shadeBinT is guarded in simd/avx512/vmask16.h (movemask) and
  # explained in tests/tsan/README.md.
  # TESSERA_PARALLEL_BACKEND=std selects the renderer's plain std::thread scheduler: the
  # Debian oneTBB is not instrumented (tests/tsan/README.md). A tree without the option
  # ignores it (cmake warns) and TSan then reports TBB's hand-offs as races.
  cmake -S . -B build/tsan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTESSERA_WERROR=ON \
    -DTESSERA_SANITIZE=thread -DTESSERA_BUILD_BENCH=OFF -DTESSERA_PARALLEL_BACKEND=std
  cmake --build build/tsan --target tessera_core_tests tessera_golden_tests

  step "ThreadSanitizer: core tests"
  run_sharded build/tsan/bin/tessera_core_tests
  step "ThreadSanitizer: threaded golden tests"
  run_sharded build/tsan/bin/tessera_golden_tests --gtest_filter="$tsan_golden_filter"
}

run_fuzz() {
  step "glTF/GLB loader fuzzer (build/fuzz)"
  tests/fuzz/run_fuzzer.sh "${FUZZ_SECONDS:-150}"
}

case "$job" in
  tsan) run_tsan ;;
  fuzz) run_fuzz ;;
  all) run_tsan; run_fuzz ;;
  *) echo "usage: $0 [tsan|fuzz|all]" >&2; exit 2 ;;
esac
echo; echo "=== sanitizers.sh $job done in $(( $(date +%s) - t0 )) s"
