// SPDX-License-Identifier: Apache-2.0
//
// transform_bench.cpp — stage 1 micro-benchmarks. `Transform/<isa>/<scene>`, for every ISA
// this CPU runs: transformVertices (positions to clip space, outcodes, snapping, world
// normals, the facing table of double-sided draws) into a FrameGeometry that keeps its
// arrays between iterations, as a Renderer's does. Counter: vertices per second. The
// scenes are the dense ones: the 1M-triangle sphere and the 4M-triangle height
// field, both with normals. Benches never assert.
#include <map>
#include <memory>
#include <string>

#include <benchmark/benchmark.h>

#include "bench/micro_common.h"
#include "core/camera.h"
#include "core/vertex_stage.h"
#include "scene/procedural.h"

namespace tb = tessera::bench;

namespace {

constexpr int kWidth = 1920, kHeight = 1080;

struct TransformInput {
    tessera::scene::Scene scene;
    tessera::CameraSetup camera;
    double vertices = 0;
};

// Built on first use, so a filter that leaves a scene out never pays for it.
const TransformInput& transformInput(const std::string& name) {
    static std::map<std::string, std::unique_ptr<TransformInput>> cache;
    std::unique_ptr<TransformInput>& in = cache[name];
    if (in) return *in;
    in = std::make_unique<TransformInput>();
    in->scene = tessera::scene::makeBuiltinScene(name);
    in->camera = tessera::resolveCamera(in->scene, {}, kWidth, kHeight);
    for (const tessera::scene::Draw& d : in->scene.draws)
        in->vertices += double(in->scene.primitives[d.primitive].positions.size());
    return *in;
}

void benchTransform(benchmark::State& state, const tessera::KernelTable& kernels, const std::string& sceneName) {
    const TransformInput& in = transformInput(sceneName);
    tessera::FrameGeometry g;
    tessera::transformVertices(in.scene, in.camera, g, &kernels);  // sizes the arrays once
    for (auto _ : state) {
        tessera::transformVertices(in.scene, in.camera, g, &kernels);
        benchmark::DoNotOptimize(g.clipRows.data());
        benchmark::ClobberMemory();
    }
    state.counters["vertices"] = tb::rate(state, in.vertices);
}

}  // namespace

int main(int argc, char** argv) {
    const auto run = tb::initialize(argc, argv, tessera::kDefaultBinSize,
                                    std::to_string(kWidth) + "x" + std::to_string(kHeight));
    if (!run) return 1;
    const tb::Options& options = run->options;

    tb::registerPerIsaAndScene("Transform", {"sphere:1000000", "heightfield:4000000"}, options, benchTransform);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
