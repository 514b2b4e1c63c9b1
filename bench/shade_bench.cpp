// SPDX-License-Identifier: Apache-2.0
//
// shade_bench.cpp — stage 6 micro-benchmarks. `Shade/<isa>/<scene>`, for every ISA this CPU
// runs: shadeRectKernel bin by bin over a full 1920x1080 visibility buffer that
// Renderer::rasterize produced once (builtin demo scene, 1M-triangle sphere, and the shared
// DamagedHelmet, whose three 2048x2048 textures the kernel samples per lane). Counter:
// covered (shaded) pixels per second; background pixels are written but cost little.
// Benches never assert.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/micro_common.h"
#include "core/binner.h"
#include "core/camera.h"
#include "core/frame_targets.h"
#include "core/renderer.h"
#include "core/shade.h"
#include "core/shade_data_build.h"
#include "scene/gltf_loader.h"
#include "scene/procedural.h"

namespace tb = tessera::bench;

namespace {

constexpr int kWidth = 1920, kHeight = 1080;

// A scene rasterized once, and the flat shading data of that frame. Built on first use, so
// a filter that leaves a scene out never pays for it. Never moved: `shade.frame` points
// into `shade`.
struct ShadeInput {
    tessera::scene::Scene scene;
    std::unique_ptr<tessera::Renderer> renderer;
    tessera::VisibilityBuffer vb;
    tessera::ShadeData shade;
    std::vector<tessera::RectPx> bins;
    double covered = 0;
};

const ShadeInput& shadeInput(const std::string& name) {
    static std::map<std::string, std::unique_ptr<ShadeInput>> cache;
    std::unique_ptr<ShadeInput>& in = cache[name];
    if (in) return *in;
    in = std::make_unique<ShadeInput>();
    in->scene = name.ends_with(".glb") ? tessera::scene::loadGltf(std::string(TESSERA_SHARED_DIR) + "/scenes/" + name)
                                       : tessera::scene::makeBuiltinScene(name);
    const tessera::CameraSetup camera = tessera::resolveCamera(in->scene, {}, kWidth, kHeight);
    // The VB is bit-identical for every ISA, so the default kernels make it for all.
    in->renderer = std::make_unique<tessera::Renderer>(in->scene, tessera::RenderOptions{});
    in->renderer->rasterize(camera, in->vb);
    tessera::buildShadeData(in->scene, in->renderer->geometry(), in->shade);
    // The renderer's schedule: one rectangle per bin, each shaded right after its raster.
    tessera::BinGrid grid;
    grid.reset(kWidth, kHeight, tessera::kDefaultBinSize);
    for (int by = 0; by < grid.binsY; ++by)
        for (int bx = 0; bx < grid.binsX; ++bx) in->bins.push_back(grid.binRect(bx, by));
    for (size_t i = 0; i < in->vb.instId.size(); ++i) in->covered += in->vb.covered(i) ? 1 : 0;
    return *in;
}

void benchShade(benchmark::State& state, const tessera::KernelTable& kernels, const std::string& sceneName) {
    const ShadeInput& in = shadeInput(sceneName);
    tessera::FrameTargets targets;
    targets.resize(kWidth, kHeight, false, false);
    for (auto _ : state) {
        for (const tessera::RectPx& r : in.bins) tessera::shadeRectKernel(kernels, in.shade.frame, in.vb, r, targets);
        benchmark::DoNotOptimize(targets.rgba.data());
        benchmark::ClobberMemory();
    }
    state.counters["pixels"] = tb::rate(state, in.covered);
    state.counters["frame_px"] = tb::rate(state, double(kWidth) * double(kHeight));
    state.counters["coverage_%"] = 100.0 * in.covered / (double(kWidth) * double(kHeight));
}

}  // namespace

int main(int argc, char** argv) {
    const auto run = tb::initialize(argc, argv, tessera::kDefaultBinSize,
                                    std::to_string(kWidth) + "x" + std::to_string(kHeight));
    if (!run) return 1;
    const tb::Options& options = run->options;

    tb::registerPerIsaAndScene("Shade", {"demo", "sphere:1000000", "DamagedHelmet/DamagedHelmet.glb"}, options, benchShade);
    benchmark::RunSpecifiedBenchmarks();
    benchmark::Shutdown();
    return 0;
}
