// SPDX-License-Identifier: Apache-2.0
//
// transform_bench.cpp — stage 1 micro-benchmarks. `Transform/<isa>/<scene>`, for every ISA
// this CPU runs: transformVertices (positions to clip space, outcodes, snapping, the facing
// table of double-sided draws) into a FrameGeometry that keeps its arrays between
// iterations, as a Renderer's does; `TransformInsideView/<isa>/<scene>` the same with the
// scene's position boxes, as a Renderer runs it: draws wholly in view skip the per-vertex
// outcode tests (inside_view.h; both scenes are, at their framing camera). Counter:
// vertices per second. The scenes are the dense ones: the 1M-triangle sphere and
// the 4M-triangle height field, both with normals. Benches never assert.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/micro_common.h"
#include "core/camera.h"
#include "core/inside_view.h"
#include "core/vertex_stage.h"
#include "scene/procedural.h"

namespace tb = tessera::bench;

namespace {

constexpr int kWidth = 1920, kHeight = 1080;

struct TransformInput {
    tessera::scene::Scene scene;
    tessera::CameraSetup camera;
    std::vector<tessera::PositionBox> boxes;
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
    in->boxes = tessera::positionBoxes(in->scene);
    for (const tessera::scene::Draw& d : in->scene.draws)
        in->vertices += double(in->scene.primitives[d.primitive].positions.size());
    return *in;
}

void benchTransform(benchmark::State& state, const tessera::KernelTable& kernels, const std::string& sceneName,
                    bool withBoxes) {
    const TransformInput& in = transformInput(sceneName);
    const std::vector<tessera::PositionBox>* boxes = withBoxes ? &in.boxes : nullptr;
    const tessera::FacingTable facing = tessera::FacingTable::Every;
    tessera::FrameGeometry g;
    tessera::transformVertices(in.scene, in.camera, g, &kernels, facing, boxes);  // sizes the arrays once
    for (auto _ : state) {
        tessera::transformVertices(in.scene, in.camera, g, &kernels, facing, boxes);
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

    const std::vector<std::string> scenes = {"sphere:1000000", "heightfield:4000000"};
    tb::registerPerIsaAndScene("Transform", scenes, options,
                               [](benchmark::State& s, const tessera::KernelTable& k, const std::string& n) {
                                   benchTransform(s, k, n, false);
                               });
    tb::registerPerIsaAndScene("TransformInsideView", scenes, options,
                               [](benchmark::State& s, const tessera::KernelTable& k, const std::string& n) {
                                   benchTransform(s, k, n, true);
                               });
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
