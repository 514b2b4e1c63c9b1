// SPDX-License-Identifier: Apache-2.0
//
// setup_bench.cpp — stage 3 micro-benchmarks. `Setup/<class>`: triangles per second through
// the scalar setup path (setupSnappedTriangle, then depthPlaneOf) on pre-snapped vertices of
// one size class. `Classify/<isa>/<class>` and `Records/<isa>/<class>`: the stages 2-3
// kernels of every runnable ISA on the same classes. `FrontEnd/sphere:<N>`: stages 2-4
// (runFrontEnd) on a transformed procedural sphere. Benches never assert.
#include <algorithm>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/micro_common.h"
#include "core/camera.h"
#include "core/front_end.h"
#include "core/kernels.h"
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

// One size class as a draw for the stages 2-3 kernels: its own vertices, snapped (stage 1),
// every outcode 0 (the triangles lie in the window), and its index list.
struct KernelInput {
    std::vector<glm::vec4> clip;
    std::vector<tessera::SubpixelXY> snapped;
    std::vector<uint32_t> outcode, indices, all;  // all: every triangle number, in order
    std::vector<uint32_t> survivor;
};
KernelInput kernelInput(const tb::TriangleClass& cls) {
    const std::vector<tb::ClipTriangle> tris =
        tb::makeClipTriangles(cls, kTrianglesPerIteration, kWidth, kHeight, {0, 0, kWidth, kHeight},
                              tessera::kDefaultBinSize);
    KernelInput in;
    for (const tb::ClipTriangle& t : tris) {
        tessera::SubpixelXY s[3];
        if (!tb::snapTriangle(t, kWidth, kHeight, s)) continue;
        for (int k = 0; k < 3; ++k) {
            in.indices.push_back(uint32_t(in.clip.size()));
            in.clip.push_back(t.c[k]);
            in.snapped.push_back(s[k]);
        }
    }
    in.outcode.assign(in.clip.size(), 0);
    for (uint32_t t = 0; t < in.indices.size() / 3; ++t) in.all.push_back(t);
    in.survivor.resize(in.all.size() + 16);
    return in;
}

// `Classify/<isa>/<class>`: the classifier kernel (setup_isa.cpp) over the whole draw, in
// the front end's batches, culling back faces; what survives is reported.
void benchClassify(benchmark::State& state, const tessera::KernelTable& kernels, const tb::TriangleClass& cls) {
    KernelInput in = kernelInput(cls);
    const uint32_t n = uint32_t(in.all.size());
    uint32_t survivors = 0;
    for (auto _ : state) {
        survivors = 0;
        for (uint32_t first = 0; first < n; first += 256) {
            tessera::SetupClassifyJob job;
            job.indices = in.indices.data();
            job.first = first;
            job.count = std::min(256u, n - first);
            job.outcode = in.outcode.data();
            job.noOutcodes = false;
            job.snapped = in.snapped.data();
            job.width = kWidth;
            job.height = kHeight;
            job.mirrored = false;
            job.cullBackFaces = true;
            job.survivor = in.survivor.data() + first;
            tessera::SetupClassifyResult result;
            job.result = &result;
            kernels.classifySetup(job);
            survivors += result.survivors;
        }
        benchmark::ClobberMemory();
    }
    state.counters["tris"] = tb::rate(state, double(n));
    state.SetLabel(std::to_string(n ? 100 * uint64_t(survivors) / n : 0) + "% kept");
}

// `Records/<isa>/<class>`: the records kernel (setup_isa.cpp) on every triangle of the class
// (both windings: it orders the edges itself), records written to memory.
void benchRecords(benchmark::State& state, const tessera::KernelTable& kernels, const tb::TriangleClass& cls) {
    KernelInput in = kernelInput(cls);
    std::vector<tessera::SetupTriangle> out(in.all.size());
    uint32_t written = 0;
    for (auto _ : state) {
        tessera::SetupRecordsJob job;
        job.indices = in.indices.data();
        job.indexCount = in.indices.size();
        job.triangles = in.all.data();
        job.count = uint32_t(in.all.size());
        job.snapped = in.snapped.data();
        job.clip = &in.clip[0].x;
        job.width = kWidth;
        job.height = kHeight;
        job.perspective = true;
        job.instId = 0;
        job.out = out.data();
        written = kernels.setupRecords(job);
        benchmark::DoNotOptimize(out.data());
        benchmark::ClobberMemory();
    }
    state.counters["tris"] = tb::rate(state, double(in.all.size()));
    state.SetLabel(std::to_string(in.all.empty() ? 0 : 100 * uint64_t(written) / in.all.size()) + "% written");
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
    state.counters["fragments"] = tb::rate(state, double(stats.pixelFragments));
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
    // Registered at run time: the ISA list is a fact of this CPU and build.
    for (tessera::Isa isa : tb::runnableIsas()) {
        const tessera::KernelTable& kernels = tessera::selectKernels(isa);
        for (const tb::TriangleClass* cls : {&tb::kTiny, &tb::kSmall, &tb::kMedium, &tb::kLarge}) {
            const std::string suffix = std::string(tessera::isaName(isa)) + "/" + cls->name;
            auto* c = benchmark::RegisterBenchmark(("Classify/" + suffix).c_str(), [&kernels, cls](benchmark::State& st) {
                benchClassify(st, kernels, *cls);
            });
            tb::applyTiming(c->Unit(benchmark::kMicrosecond), options);
            auto* r = benchmark::RegisterBenchmark(("Records/" + suffix).c_str(), [&kernels, cls](benchmark::State& st) {
                benchRecords(st, kernels, *cls);
            });
            tb::applyTiming(r->Unit(benchmark::kMicrosecond), options);
        }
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
