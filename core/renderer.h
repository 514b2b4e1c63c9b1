// SPDX-License-Identifier: Apache-2.0
//
// renderer.h — the public facade of core/: runs stage 1 (transform), the front end
// (stages 2-4), then raster and shade per bin (stages 5-6) on the thread pool.
// Main thread calls render(); the stages fan out to oneTBB.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "core/camera.h"
#include "core/frame_targets.h"
#include "core/front_end.h"
#include "core/kernels.h"
#include "core/raster.h"
#include "core/shade_data_build.h"
#include "core/shade_view.h"
#include "core/triangle_order.h"
#include "core/vertex_stage.h"
#include "scene/scene.h"

namespace tessera {

struct RenderOptions {
    int threads = 0;                 // 0 = all cores
    int binSize = kDefaultBinSize;   // pixels, a multiple of kTileSize
    bool normalLayer = false;        // write N.X/N.Y/N.Z
    bool albedoLayer = false;        // write albedo.R/G/B
    std::optional<Isa> isa;          // force a kernel ISA (else TESSERA_ISA, else the best)
    bool specialise = true;          // shade with the kernel for just the streams used
                                     // (false: the generic kernel, to measure the saving)
    std::optional<bool> clusterCulling;  // drop back-facing 64-triangle clusters whole
                                         // (exact: the same image): forced on or off (else
                                         // unless oneFrame; off to measure the saving)
    bool insideView = true;          // stage 1 skips the outcode tests of draws wholly in
                                     // view (inside_view.h; exact likewise)
    std::optional<bool> spatialOrder;  // the front end walks meshes' triangles along a
                                       // Morton curve: forced on or off (else, unless
                                       // oneFrame, where it narrows clusters,
                                       // triangle_order.h; exact likewise)
    bool oneFrame = false;           // the renderer draws one frame (tessera render): the
                                     // per-scene structures that pay back only over frames,
                                     // the spatial order and the cluster bounds, are built
                                     // only where forced: for the dragon they cost
                                     // ~0.15 s, and save ~1.1 ms a frame (README, Usage).
    bool deferBackFaces = true;      // raster double-sided back faces last, past a depth
                                     // floor per tile (raster.h; exact likewise)
    bool pixelFragments = true;      // triangles of one or two pixel centres binned as
                                     // those pixels' fragments (front_end.h; exact likewise)
    bool backFaceCandidates = true;  // with both above, small double-sided back faces set
                                     // up in raster only where not hidden (raster.h; exact)
    std::optional<bool> shadePrefetch;  // shading fetches rows ahead: forced on or off (else
                                        // by the streams' size, shade_data.h; exact likewise)
    ShadeOptions shading;            // what R, G, B show (shade_view.h): the contract's
                                     // Blinn-Phong by default, else a debug view or model
};

/// Whether a renderer with these options walks meshes along the Morton curve where it
/// narrows clusters (spatialOrders): the one rule for the renderer and for the tools that
/// load a scene with its vertices in that walk's order (orderVerticesAlongWalks).
inline bool takesSpatialOrder(const RenderOptions& o) { return o.spatialOrder.value_or(!o.oneFrame); }

/// Wall-clock milliseconds per stage of the last frame, and counters.
struct FrameStats {
    double transformMs = 0, frontEndMs = 0, rasterShadeMs = 0, totalMs = 0;
    FrontEndStats frontEnd;
};

/// Renders frames of one scene. Keeps its scratch (setup records, bins) between frames.
class Renderer {
public:
    Renderer(const scene::Scene& scene, const RenderOptions& options);

    /// Renders one frame into `vb` and `targets` (resized as needed). Main thread.
    void render(const CameraSetup& camera, VisibilityBuffer& vb, FrameTargets& targets,
                FrameStats* stats = nullptr);

    /// Stages 1-5 only: the visibility buffer without shading (tests, validation).
    void rasterize(const CameraSetup& camera, VisibilityBuffer& vb, FrameStats* stats = nullptr);

    /// The geometry of the last frame (for shading a ray-cast buffer the same way), its
    /// facing table whole: a frame sets only its set-up triangles' entries
    /// (FacingTable::FrontEnd), and the first call after it sets the rest (fillFacing).
    const FrameGeometry& geometry();

    /// The triangle orders the front end walks (empty where none was built).
    const TriangleOrders& triangleOrders() const { return orders_; }
    /// Whether the front end tests clusters (RenderOptions::clusterCulling).
    bool culls() const { return culls_; }

    /// The ISA of the kernels this renderer runs.
    Isa isa() const { return kernels_->isa; }

private:
    void runStages(const CameraSetup& camera, VisibilityBuffer& vb, FrameTargets* targets,
                   FrameStats* stats);

    const scene::Scene& scene_;
    RenderOptions options_;
    FrameGeometry geometry_;
    bool facingWhole_ = true;  // geometry_.facing has every entry of this frame (geometry())
    TriangleOrders orders_;    // built once, per primitive (options_.spatialOrder)
    bool culls_ = false;       // options_.clusterCulling resolved
    ClusterCulling clusters_;  // built once where culls_, for single-sided draws, of the
                               // order the front end walks
    std::vector<PositionBox> boxes_;  // built once, per primitive (options_.insideView)
    FrontEndScratch frontEnd_;
    BinGrid grid_;
    const KernelTable* kernels_;
    ShadeData shadeData_;
};

/// Shades a whole visibility buffer (e.g. one filled by the ray caster), bin by bin on the
/// pool, with the same shading kernel raster uses (pass the same ISA as the Renderer's, or
/// leave both to the default). `targets` must be sized to the buffer.
void shadeFrame(const scene::Scene& scene, const FrameGeometry& geometry,
                const VisibilityBuffer& vb, FrameTargets& targets, int binSize = kDefaultBinSize,
                std::optional<Isa> isa = std::nullopt, const ShadeOptions& shading = {});

}  // namespace tessera
