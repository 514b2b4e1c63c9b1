// SPDX-License-Identifier: Apache-2.0
//
// renderer.cpp — the frame loop (renderer.h): transform, front end, then raster + shade
// per bin while the bin is hot in cache. Bins are independent, so any schedule of them
// gives the same image.
#include "core/renderer.h"

#include <atomic>
#include <chrono>
#include <memory>
#include <stdexcept>

#include "core/scheduler.h"

#include "core/raster.h"
#include "core/shade.h"
#include "core/shade_data_build.h"

namespace tessera {

namespace {

double msSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}


void checkSize(int width, int height) {
    if (width <= 0 || height <= 0 || width > kMaxImageSize || height > kMaxImageSize)
        throw std::invalid_argument("image size " + std::to_string(width) + "x" +
                                    std::to_string(height) + " is outside 1.." +
                                    std::to_string(kMaxImageSize) + " per side");
}

// Each worker thread's raster scratch, reused across bins and frames.
RasterScratch& rasterScratch() {
    thread_local RasterScratch scratch;
    return scratch;
}

}  // namespace

Renderer::Renderer(const scene::Scene& scene, const RenderOptions& options)
    : scene_(scene), options_(options), kernels_(&selectKernels(options.isa)) {
    if (options_.binSize <= 0 || options_.binSize % kTileSize != 0)
        throw std::invalid_argument("bin size must be a positive multiple of " +
                                    std::to_string(kTileSize));
    // Sorting and bounding a mesh's triangles costs far more than one frame of it; a
    // position box a primitive, far less (inside_view.h), and it pays in the first frame.
    const bool manyFrames = !options_.oneFrame;
    if (takesSpatialOrder(options_)) orders_ = spatialOrders(scene_, options_.spatialOrder.has_value());
    culls_ = options_.clusterCulling.value_or(manyFrames);
    if (culls_) clusters_ = buildClusterCulling(scene_, &orders_);
    if (options_.insideView) boxes_ = positionBoxes(scene_);
}

void Renderer::render(const CameraSetup& camera, VisibilityBuffer& vb, FrameTargets& targets,
                      FrameStats* stats) {
    runStages(camera, vb, &targets, stats);
}

const FrameGeometry& Renderer::geometry() {
    if (!facingWhole_) {
        const ThreadCap cap(options_.threads);  // the renderer's threads, as its frames
        fillFacing(scene_, geometry_, kernels_);
        facingWhole_ = true;
    }
    return geometry_;
}

void Renderer::rasterize(const CameraSetup& camera, VisibilityBuffer& vb, FrameStats* stats) {
    runStages(camera, vb, nullptr, stats);
}

void Renderer::runStages(const CameraSetup& camera, VisibilityBuffer& vb, FrameTargets* targets,
                         FrameStats* stats) {
    checkSize(camera.width, camera.height);
    const ThreadCap cap(options_.threads);
    const auto t0 = std::chrono::steady_clock::now();
    FrameStats local;

    // The facing table's entries: the front end sets those of the triangles it sets up,
    // the only ones this frame bins as back faces or shades (vertex_stage.h FacingTable).
    transformVertices(scene_, camera, geometry_, kernels_, FacingTable::FrontEnd,
                      options_.insideView ? &boxes_ : nullptr);
    facingWhole_ = false;
    local.transformMs = msSince(t0);

    const auto t1 = std::chrono::steady_clock::now();
    runFrontEnd(scene_, geometry_, options_.binSize, frontEnd_, grid_, &local.frontEnd, kernels_,
                culls_ ? &clusters_ : nullptr,
                FrontEndOptions{options_.deferBackFaces, options_.pixelFragments, &geometry_.facing,
                                &orders_, options_.backFaceCandidates});
    local.frontEndMs = msSince(t1);

    const auto t2 = std::chrono::steady_clock::now();
    // Shading reads stage 1's vertex streams in place (FrameGeometry's flat arrays), and the
    // facing entries the front end set.
    if (targets)
        buildShadeData(scene_, geometry_, shadeData_, options_.specialise, options_.shadePrefetch, options_.shading);
    vb.resize(camera.width, camera.height, vb.keepDepthKey || !targets);
    if (targets) targets->resize(camera.width, camera.height, options_.normalLayer, options_.albedoLayer);
    std::atomic<uint64_t> candidatesSetUp{0};
    parallelFor(size_t(0), grid_.binCount(), [&](size_t bin) {
        const RectPx rect = grid_.binRect(int(bin % size_t(grid_.binsX)), int(bin / size_t(grid_.binsX)));
        if (grid_.binEmpty(bin)) {
            // Nothing drawn here: background written once, nothing read back (the kernels
            // would clear a scratch, copy it out and shade it into the same bytes).
            vb.clear(rect);
            if (targets) targets->writeBackground(rect);
            return;
        }
        // Raster (the kernel clears the bin itself), then shade the bin from the raster
        // scratch while it is hot (the VB copy is streamed out, not read back).
        RasterScratch& scratch = rasterScratch();
        const uint32_t setUp = rasterBin(*kernels_, grid_, bin, vb, scratch);
        if (setUp) candidatesSetUp.fetch_add(setUp, std::memory_order_relaxed);
        if (targets) shadeRectKernel(*kernels_, shadeData_.frame, vb, rect, *targets, &scratch);
    });
    local.rasterShadeMs = msSince(t2);
    local.frontEnd.candidatesSetUp = candidatesSetUp.load();
    local.totalMs = msSince(t0);
    if (stats) *stats = local;
}

void shadeFrame(const scene::Scene& scene, const FrameGeometry& geometry,
                const VisibilityBuffer& vb, FrameTargets& targets, int binSize,
                std::optional<Isa> isa, const ShadeOptions& shading) {
    if (vb.depthKey.size() != vb.instId.size())
        throw std::invalid_argument("shadeFrame: the visibility buffer has no depth keys (keepDepthKey was off)");
    const KernelTable& kernels = selectKernels(isa);
    ShadeData data;
    buildShadeData(scene, geometry, data, true, std::nullopt, shading);
    BinGrid grid;
    grid.reset(vb.width, vb.height, binSize);
    parallelFor(size_t(0), grid.binCount(), [&](size_t bin) {
        shadeRectKernel(kernels, data.frame, vb,
                        grid.binRect(int(bin % size_t(grid.binsX)), int(bin / size_t(grid.binsX))), targets);
    });
}

}  // namespace tessera
