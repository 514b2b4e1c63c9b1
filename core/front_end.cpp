// SPDX-License-Identifier: Apache-2.0
//
// front_end.cpp — stages 2-4 fused per chunk (front_end.h). Chunks are fixed by the
// scene, not by the thread count, and their bin lists are merged in chunk order, so every
// bin list is identical for any number of threads.
#include "core/front_end.h"

#include <algorithm>
#include <cmath>

#include "core/scheduler.h"

#include "core/clip.h"
#include "core/facing.h"

namespace tessera {

namespace {

inline constexpr uint32_t kChunkTriangles = 4096;

struct Chunk {
    uint32_t draw = 0, first = 0, count = 0;
    std::vector<SetupTriangle>& out;
    FrontEndStats stats;
};

inline bool farEdgeMayCrossView(uint32_t a, uint32_t b) {
    constexpr uint32_t kSides = kOutRight | kOutLeft | kOutTop | kOutBottom;
    return (a & b & kOutBeyondLimit) && !(a & b & kSides);
}

// Stage 2 + 3 for one chunk of one draw's triangles.
void processChunk(const scene::Scene& scene, const FrameGeometry& g, const ClipPlanes& planes,
                  Chunk& chunk) {
    const scene::Draw& draw = scene.draws[chunk.draw];
    const scene::Primitive& prim = scene.primitives[draw.primitive];
    const scene::Material& material = scene.materialOf(draw);
    const std::vector<glm::vec4>& clip = g.posClip[chunk.draw];
    const int W = g.camera.width, H = g.camera.height;
    const bool perspective = g.camera.projection == scene::Projection::Perspective;
    chunk.out.clear();
    const std::vector<SubpixelXY>& snapped = g.snapped[chunk.draw];
    const std::vector<uint32_t>& outcode = g.outcode[chunk.draw];
    for (uint32_t t = chunk.first; t < chunk.first + chunk.count; ++t) {
        const uint32_t* idx = &prim.indices[size_t(t) * 3];
        ++chunk.stats.trianglesIn;
        if (idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2]) continue;  // zero area
        // Trivial reject: all three vertices beyond the same frustum plane.
        const uint32_t o0 = outcode[idx[0]], o1 = outcode[idx[1]], o2 = outcode[idx[2]];
        if (o0 & o1 & o2 & kRejectMask) continue;
        // An edge between two vertices beyond the exactness limit of clipping (types.h) is
        // known only to ~2^-53 of its length: if it may cross the view (its ends are not
        // beyond one common side), the triangle is refused and counted, never drawn wrong.
        if (farEdgeMayCrossView(o0, o1) || farEdgeMayCrossView(o1, o2) || farEdgeMayCrossView(o2, o0)) {
            ++chunk.stats.refusedBeyondLimit;
            continue;
        }
        // Culling uses the facing of the whole original triangle (facing.h).
        const Facing facing = Facing(g.facing[chunk.draw][t]);
        if (facing == Facing::Degenerate) continue;
        if (facing == Facing::Back && !material.doubleSided) {
            ++chunk.stats.culledBackFace;
            continue;
        }
        const glm::vec4& c0 = clip[idx[0]];
        const glm::vec4& c1 = clip[idx[1]];
        const glm::vec4& c2 = clip[idx[2]];

        SetupTriangle st;
        if (!((o0 | o1 | o2) & kClipMask)) {
            // The common case: snapped already, no clipping. Edges and box first, so that a
            // triangle covering no pixel centre costs no depth-plane solve.
            const SubpixelXY s[3] = {snapped[idx[0]], snapped[idx[1]], snapped[idx[2]]};
            if (!setupSnappedTriangle(s, DepthPlane{}, W, H, draw.instId, t, st)) continue;
            if (!mayCoverACentre(st)) {
                ++chunk.stats.coverNoCentre;
                continue;
            }
            DepthPlane depth;
            if (!depthPlaneOf(c0, c1, c2, W, H, perspective, depth)) continue;  // edge-on
            const double k0 = depthKeyOf(c0, perspective), k1 = depthKeyOf(c1, perspective),
                         k2 = depthKeyOf(c2, perspective);
            depth.keyMin = std::min({k0, k1, k2});
            depth.keyMax = std::max({k0, k1, k2});
            setDepthPlane(st, depth);
            chunk.out.push_back(st);
            continue;
        }

        ClipPolygon poly;
        const ClipResult cr = clipTriangle(c0, c1, c2, planes, poly);
        if (cr == ClipResult::Outside) continue;
        // One depth plane for the whole original triangle, bounded by its visible vertices.
        DepthPlane depth;
        if (!depthPlaneOf(c0, c1, c2, W, H, perspective, depth)) continue;  // edge-on
        const glm::vec4 corners[3] = {c0, c1, c2};
        const glm::vec4* visible = cr == ClipResult::Inside ? corners : poly.v;
        const int nVisible = cr == ClipResult::Inside ? 3 : poly.count;
        double lo = INFINITY, hi = -INFINITY;
        for (int i = 0; i < nVisible; ++i) {
            const double k = depthKeyOf(visible[i], perspective);
            lo = std::min(lo, k);
            hi = std::max(hi, k);
        }
        depth.keyMin = lo;
        depth.keyMax = hi;
        ++chunk.stats.clipped;
        if (cr == ClipResult::Inside) {
            if (setupTriangle(c0, c1, c2, W, H, depth, draw.instId, t, st)) chunk.out.push_back(st);
            continue;
        }
        for (int i = 1; i + 1 < poly.count; ++i)
            if (setupTriangle(poly.v[0], poly.v[i], poly.v[i + 1], W, H, depth, draw.instId, t, st))
                chunk.out.push_back(st);
    }
}

}  // namespace

void runFrontEnd(const scene::Scene& scene, const FrameGeometry& g, int binSize,
                 FrontEndScratch& scratch, BinGrid& grid, FrontEndStats* stats) {
    const ClipPlanes planes = makeClipPlanes(g.camera.znear, g.camera.infiniteFar() ? 0.0 : g.camera.zfar,
                                             g.camera.width, g.camera.height);
    size_t chunkCount = 0;
    for (const scene::Draw& d : scene.draws)
        chunkCount += (scene.primitives[d.primitive].triangleCount() + kChunkTriangles - 1) / kChunkTriangles;
    scratch.setup.resize(chunkCount);
    scratch.bins.resize(chunkCount);
    std::vector<Chunk> chunks;
    chunks.reserve(chunkCount);
    for (uint32_t d = 0; d < scene.draws.size(); ++d) {
        const uint32_t n = scene.primitives[scene.draws[d].primitive].triangleCount();
        for (uint32_t first = 0; first < n; first += kChunkTriangles)
            chunks.push_back(Chunk{d, first, std::min(kChunkTriangles, n - first), scratch.setup[chunks.size()], {}});
    }
    grid.reset(g.camera.width, g.camera.height, binSize);

    // Stages 2-4 per chunk, in parallel; each chunk bins into its own lists.
    parallelFor(size_t(0), chunks.size(), [&](size_t i) {
        processChunk(scene, g, planes, chunks[i]);
        ThreadBinLists& bins = scratch.bins[i];
        for (auto& list : bins.lists) list.clear();
        binTriangles(grid, chunks[i].out.data(), 0, uint32_t(chunks[i].out.size()), bins);
    });
    // Merge in chunk order: every bin keeps submission order.
    mergeBinLists(grid, scratch.bins);

    if (stats) {
        *stats = {};
        for (const Chunk& c : chunks) {
            stats->trianglesIn += c.stats.trianglesIn;
            stats->culledBackFace += c.stats.culledBackFace;
            stats->clipped += c.stats.clipped;
            stats->refusedBeyondLimit += c.stats.refusedBeyondLimit;
            stats->coverNoCentre += c.stats.coverNoCentre;
            stats->setupTriangles += c.out.size();
        }
        for (const auto& l : grid.lists) stats->binEntries += l.size();
    }
}

}  // namespace tessera
