// SPDX-License-Identifier: Apache-2.0
//
// front_end.h — the geometry front end: stages 2 (assemble, cull, clip), 3 (setup) and 4
// (bin) fused per chunk of triangles, on the thread pool. In: FrameGeometry (stage 1).
// Out: SetupTriangle[] in submission order and the BinGrid over them. Main thread drives it.
#pragma once

#include <cstdint>
#include <memory>
#include <new>
#include <utility>
#include <vector>

#include "core/binner.h"
#include "core/cluster_cull.h"
#include "core/frame_memory.h"
#include "core/kernels.h"
#include "core/triangle_setup.h"
#include "core/vertex_stage.h"
#include "scene/scene.h"

namespace tessera {

struct KernelTable;

/// Counters of one front-end run.
struct FrontEndStats {
    uint64_t trianglesIn = 0;      // assembled from the index lists
    uint64_t culledBackFace = 0;   // single-sided back faces
    uint64_t clusterCulled = 0;    // triangles of clusters dropped whole (cluster_cull.h)
    uint64_t clipped = 0;          // triangles that needed the clipper
    uint64_t refusedBeyondLimit = 0;  // an edge beyond kMaxCoordinatePx that may cross the view
    uint64_t coverNoCentre = 0;    // small triangles dropped before setup: no pixel centre inside
    uint64_t setupTriangles = 0;   // records handed to raster (clipped pieces count apart)
    uint64_t binEntries = 0;       // (bin, triangle) pairs
    uint64_t deferredEntries = 0;  // of those, double-sided back faces deferred (BinGrid)
    uint64_t pixelFragments = 0;   // covered centres binned as fragments (BinGrid), not as
                                   // records (not in binEntries)
    uint64_t backFaceCandidates = 0;  // small double-sided back faces put off to raster's
                                      // test (BinGrid::candidates), not set up here
    uint64_t candidatesSetUp = 0;  // of those, set up by raster (Renderer: the rest lay
                                   // behind what the bin held); not counted in runFrontEnd
};

/// What the front end may reorder or resolve early. The image is the same either way:
/// raster's tie rule compares (instId, primId), the contract's submission order, not the
/// order in which triangles reach a bin (raster.h).
struct FrontEndOptions {
    /// Bin the back faces of double-sided draws into the grid's deferred lists, which raster
    /// draws last, skipping the tiles already nearer than them.
    bool deferBackFaces = true;
    /// Bin the triangles that cover one or two pixel centres as those pixels' fragments
    /// (setup_triangle.h PixelFragment): a depth test each in raster, not a record.
    bool pixelFragments = true;
    /// Where set (to the geometry's own table, FacingTable::FrontEnd), the front end sets
    /// the Facing entry of every triangle it sets up, from the facing it decides anyway.
    std::vector<std::span<uint8_t>>* facing = nullptr;
    /// Where set, each primitive's triangles are walked in this order (triangle_order.h);
    /// records and fragments keep their primIds. `clusters` must then be built for the
    /// same order (buildClusterCulling's `order`): other cluster bounds are not used.
    const TriangleOrders* order = nullptr;
    /// With deferBackFaces and pixelFragments: the small back faces of double-sided draws
    /// go to raster as candidates (setup_triangle.h BackFaceCandidate), set up there only
    /// where the keys already under their box do not hide them.
    bool backFaceCandidates = true;
};

// The per-chunk arrays leave resize()'s new elements unwritten (frame_memory.h
// UnwrittenAllocator): the setup kernels write every field of each record they append, and
// zeroing 112-byte records first cost 4% of a 1M-triangle frame (perf, MetalRough, 1 thread).

/// One chunk's set-up triangles, in submission order.
using SetupRecords = std::vector<SetupTriangle, UnwrittenAllocator<SetupTriangle>>;
/// One chunk's pixel fragments (setup_triangle.h), in submission order.
using PixelFragments = std::vector<PixelFragment, UnwrittenAllocator<PixelFragment>>;
/// One chunk's back-face candidates (setup_triangle.h), in submission order.
using BackFaceCandidates = std::vector<BackFaceCandidate, UnwrittenAllocator<BackFaceCandidate>>;

/// What the front end keeps between frames: the set-up triangles, one array per chunk (the
/// bins point into them, so they are never copied), and the per-chunk bin lists.
struct FrontEndScratch {
    std::vector<SetupRecords> setup;  // per chunk
    std::vector<PixelFragments> fragments;  // per chunk
    std::vector<BackFaceCandidates> candidates;  // per chunk
    std::vector<SetupRecordsJob> candidateSources;  // per chunk: its draw's records job
    std::vector<ThreadBinLists> bins;               // per chunk
};

/// Runs stages 2-4 into `grid`, whose entries point into `scratch.setup` until the next
/// call. Buffers are reused between frames to avoid reallocation and page faults.
/// `kernels`: the table whose setup classifier to use (default: selectKernels()).
/// `clusters`: the scene's cluster bounds (buildClusterCulling), or null to test every
/// triangle on its own; the result is the same either way.
void runFrontEnd(const scene::Scene& scene, const FrameGeometry& geometry, int binSize,
                 FrontEndScratch& scratch, BinGrid& grid, FrontEndStats* stats,
                 const KernelTable* kernels = nullptr, const ClusterCulling* clusters = nullptr,
                 FrontEndOptions options = {});

}  // namespace tessera
