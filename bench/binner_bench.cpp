// SPDX-License-Identifier: Apache-2.0
//
// binner_bench.cpp — stage 4 micro-benchmarks. `Bin/<class>`: triangles per second through
// binTriangles (per chunk of 4096, as the front end cuts them) and the ordered
// mergeBinLists, over set-up triangles of one size class spread over a 1920x1080 frame
// of 64-pixel bins. Benches never assert.
#include <algorithm>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/micro_common.h"
#include "core/binner.h"

namespace tb = tessera::bench;

namespace {

constexpr int kWidth = 1920, kHeight = 1080;
constexpr size_t kTriangles = 65536;
constexpr uint32_t kChunkTriangles = 4096;  // core/front_end.cpp's chunk size

void benchBin(benchmark::State& state, const tb::TriangleClass& cls, int binSize) {
    const std::vector<tessera::SetupTriangle> tris = tb::setupAll(
        tb::makeClipTriangles(cls, kTriangles, kWidth, kHeight, {0, 0, kWidth, kHeight}, binSize), kWidth, kHeight);
    const uint32_t n = uint32_t(tris.size());
    tessera::BinGrid grid;
    std::vector<tessera::ThreadBinLists> chunks((n + kChunkTriangles - 1) / kChunkTriangles);
    // The front end's order: reset the grid (keeps capacity), bin each chunk into its own
    // lists, then merge in chunk order.
    auto binFrame = [&] {
        grid.reset(kWidth, kHeight, binSize);
        for (size_t c = 0; c < chunks.size(); ++c) {
            chunks[c].clear();
            const uint32_t first = uint32_t(c) * kChunkTriangles;
            tessera::binTriangles(grid, tris.data(), first, std::min(kChunkTriangles, n - first), chunks[c]);
        }
        tessera::mergeBinLists(grid, chunks);
    };
    // One untimed frame grows the lists, so the timed ones reuse them as later frames do.
    binFrame();
    for (auto _ : state) {
        binFrame();
        benchmark::ClobberMemory();
    }
    size_t entries = 0;
    for (const auto& list : grid.lists) entries += list.size();
    state.counters["tris"] = tb::rate(state, double(n));
    state.counters["bin_entries"] = tb::rate(state, double(entries));
    state.counters["bins_per_tri"] = double(entries) / double(n ? n : 1);
}

}  // namespace

int main(int argc, char** argv) {
    const auto run = tb::initialize(argc, argv, tessera::kDefaultBinSize,
                                    std::to_string(kWidth) + "x" + std::to_string(kHeight));
    if (!run) return 1;
    const tb::Options& options = run->options;

    for (const tb::TriangleClass* cls : {&tb::kTiny, &tb::kSmall, &tb::kMedium, &tb::kLarge}) {
        auto* b = benchmark::RegisterBenchmark((std::string("Bin/") + cls->name).c_str(), [cls](benchmark::State& s) {
            benchBin(s, *cls, tessera::kDefaultBinSize);
        });
        tb::applyTiming(b->Unit(benchmark::kMicrosecond), options);
    }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
