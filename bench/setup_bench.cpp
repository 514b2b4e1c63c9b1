// SPDX-License-Identifier: Apache-2.0
//
// setup_bench.cpp — stage 3 micro-benchmarks. `Setup/<class>`: triangles per second through
// the front end's unclipped setup path (setupSnappedTriangle, then depthPlaneOf) on
// pre-snapped vertices of one size class. `FrontEnd/sphere:<N>`: stages 2-4 (runFrontEnd)
// on a transformed procedural sphere. Benches never assert.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/micro_common.h"
#include "core/camera.h"
#include "core/front_end.h"
#include "core/vertex_stage.h"
#include "scene/procedural.h"

namespace tb = tessera::bench;

namespace {

constexpr int kWidth = 1920, kHeight = 1080;
constexpr size_t kTrianglesPerIteration = 65536;

void benchSetup(benchmark::State& state, const tb::TriangleClass& cls) {
    const std::vector<tb::ClipTriangle> tris =
        tb::makeClipTriangles(cls, kTrianglesPerIteration, kWidth, kHeight, {0, 0, kWidth, kHeight},
                              tessera::kDefaultBinSize);
    // Snapping belongs to stage 1 (once per vertex), so it stays out of the timed loop.
    std::vector<tessera::SubpixelXY> snapped(tris.size() * 3);
    std::vector<uint8_t> snappedOk(tris.size());
    for (size_t i = 0; i < tris.size(); ++i) snappedOk[i] = tb::snapTriangle(tris[i], kWidth, kHeight, &snapped[i * 3]);
    std::vector<tessera::SetupTriangle> out(tris.size());
    size_t kept = 0;
    for (auto _ : state) {
        kept = 0;
        for (size_t i = 0; i < tris.size(); ++i) {
            if (!snappedOk[i]) continue;
            // Written in place like the front end's push_back, so the stores are timed too.
            if (tb::setupLikeFrontEnd(tris[i], &snapped[i * 3], kWidth, kHeight, uint32_t(i), out[kept])) ++kept;
        }
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    state.counters["tris"] = tb::rate(state, double(tris.size()));
    state.SetLabel(std::to_string(100 * kept / tris.size()) + "% set up");
}

// The sphere and its stage-1 output, built once per size on first use (not timed, and
// not at all when a filter leaves the benchmark out).
struct SphereFrame {
    tessera::scene::Scene scene;
    tessera::FrameGeometry geometry;
};
const SphereFrame& sphereFrame(long triangles) {
    static std::map<long, std::unique_ptr<SphereFrame>> cache;
    std::unique_ptr<SphereFrame>& f = cache[triangles];
    if (!f) {
        f = std::make_unique<SphereFrame>();
        f->scene = tessera::scene::makeBuiltinScene("sphere:" + std::to_string(triangles));
        const tessera::CameraSetup camera = tessera::resolveCamera(f->scene, {}, kWidth, kHeight);
        tessera::transformVertices(f->scene, camera, f->geometry);
    }
    return *f;
}

void benchFrontEnd(benchmark::State& state, long triangles) {
    const SphereFrame& f = sphereFrame(triangles);
    tessera::FrontEndScratch scratch;
    tessera::BinGrid grid;
    tessera::FrontEndStats stats;
    // One untimed run so that the timed ones reuse their buffers, as frames after the first do.
    tessera::runFrontEnd(f.scene, f.geometry, tessera::kDefaultBinSize, scratch, grid, &stats);
    for (auto _ : state) {
        tessera::runFrontEnd(f.scene, f.geometry, tessera::kDefaultBinSize, scratch, grid, &stats);
        benchmark::ClobberMemory();
    }
    state.counters["tris"] = tb::rate(state, double(stats.trianglesIn));
    state.counters["setup"] = tb::rate(state, double(stats.setupTriangles));
    state.counters["bin_entries"] = tb::rate(state, double(stats.binEntries));
}

}  // namespace

int main(int argc, char** argv) {
    const auto run = tb::initialize(argc, argv, tessera::kDefaultBinSize,
                                    std::to_string(kWidth) + "x" + std::to_string(kHeight));
    if (!run) return 1;
    const tb::Options& options = run->options;

    for (const tb::TriangleClass* cls : {&tb::kTiny, &tb::kSmall, &tb::kMedium, &tb::kLarge}) {
        auto* b = benchmark::RegisterBenchmark((std::string("Setup/") + cls->name).c_str(),
                                               [cls](benchmark::State& s) { benchSetup(s, *cls); });
        tb::applyTiming(b->Unit(benchmark::kMicrosecond), options);
    }
    for (long n : {10000L, 100000L, 1000000L}) {
        auto* b = benchmark::RegisterBenchmark(("FrontEnd/sphere:" + std::to_string(n)).c_str(),
                                               [n](benchmark::State& s) { benchFrontEnd(s, n); });
        tb::applyTiming(b->Unit(benchmark::kMillisecond), options);
    }
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
