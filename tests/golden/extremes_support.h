// SPDX-License-Identifier: Apache-2.0
//
// extremes_support.h — helpers of the geometry-extremes tests (extremes_test.cpp,
// depth_extremes_test.cpp): run the real front end (stages 1-4) on a scene and count,
// per pixel, how many set-up triangles cover each centre through the real tile functions
// of raster.h (dEQP fill-rule style), split by the shared facing rule. Main thread.
#pragma once

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <vector>

#include "core/camera.h"
#include "core/facing.h"
#include "core/front_end.h"
#include "core/raster.h"
#include "core/vertex_stage.h"
#include "scene/scene.h"

namespace tessera::test {

/// Stages 1-4 of one frame, as the Renderer runs them, but with every set-up triangle kept
/// as a record (no pixel fragments, front_end.h), which the analyses below read; the tests
/// compare them with the Renderer's visibility buffer, which the fragments feed.
struct FrontEndFrame {
    CameraSetup camera;
    FrameGeometry geometry;
    FrontEndScratch scratch;              // what the grid's entries point into
    std::vector<SetupTriangle> setup;     // every set-up triangle, in submission order
    BinGrid grid;
    FrontEndStats stats;
};

inline FrontEndFrame runFront(const scene::Scene& scene, int width, int height,
                              const CameraFlags& flags = {}) {
    FrontEndFrame f;
    f.camera = resolveCamera(scene, flags, width, height);
    f.geometry = transformVertices(scene, f.camera);
    FrontEndOptions records;
    records.pixelFragments = false;
    runFrontEnd(scene, f.geometry, kDefaultBinSize, f.scratch, f.grid, &f.stats, nullptr, nullptr, records);
    for (const auto& chunk : f.scratch.setup) f.setup.insert(f.setup.end(), chunk.begin(), chunk.end());
    return f;
}

/// Calls `covered(x, y)` for every pixel whose centre `t` covers, tile by tile over its
/// bounding box with classifyTile + tileCoverage (the scalar reference of the kernels).
/// Returns false when a tile classified Accept is not fully covered (a raster bug).
template <class F>
bool forEachCovered(const SetupTriangle& t, F&& covered) {
    bool ok = true;
    const int tx0 = t.bbox.x0 - t.bbox.x0 % kTileSize, ty0 = t.bbox.y0 - t.bbox.y0 % kTileSize;
    for (int ty = ty0; ty < t.bbox.y1; ty += kTileSize)
        for (int tx = tx0; tx < t.bbox.x1; tx += kTileSize) {
            const RectPx r{std::max(tx, t.bbox.x0), std::max(ty, t.bbox.y0),
                           std::min(tx + kTileSize, t.bbox.x1), std::min(ty + kTileSize, t.bbox.y1)};
            if (r.empty()) continue;
            const TileClass cls = classifyTile(t, r);
            if (cls == TileClass::Reject) continue;
            const uint64_t mask = tileCoverage(t, r);
            if (cls == TileClass::Accept) {
                uint64_t full = 0;
                for (int y = r.y0; y < r.y1; ++y)
                    for (int x = r.x0; x < r.x1; ++x) full |= 1ull << ((y - r.y0) * 8 + (x - r.x0));
                ok = ok && mask == full;
            }
            for (uint64_t m = mask; m; m &= m - 1) {
                const int bit = __builtin_ctzll(m);
                covered(r.x0 + bit % 8, r.y0 + bit / 8);
            }
        }
    return ok;
}

/// The shared facing rule of the ORIGINAL triangle a set-up record came from.
inline Facing facingOf(const scene::Scene& scene, const FrontEndFrame& f, const SetupTriangle& t) {
    const uint32_t d = f.geometry.drawOfInstance[t.instId];
    const scene::Primitive& prim = scene.primitives[scene.draws[d].primitive];
    const uint32_t* idx = &prim.indices[size_t(t.primId) * 3];
    const std::span<const glm::vec4> clip = f.geometry.posClip[d];
    return triangleFacing(clip[idx[0]], clip[idx[1]], clip[idx[2]], f.camera.width, f.camera.height,
                          scene.draws[d].mirrored);
}

/// Per pixel (row-major): how many set-up triangles cover its centre, and how many of
/// them are front- and back-facing. `acceptOk` is false if a tile classification lied.
struct CoverageCounts {
    int width = 0, height = 0;
    std::vector<int32_t> total, front, back;
    bool acceptOk = true;
    size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
};

/// Counts the coverage of the frame's set-up triangles; `keep` (optional) selects them
/// by instId.
inline CoverageCounts countCoverage(const scene::Scene& scene, const FrontEndFrame& f,
                                    const std::function<bool(uint32_t)>& keep = nullptr) {
    CoverageCounts c;
    c.width = f.camera.width;
    c.height = f.camera.height;
    const size_t n = size_t(c.width) * size_t(c.height);
    c.total.assign(n, 0);
    c.front.assign(n, 0);
    c.back.assign(n, 0);
    for (const SetupTriangle& t : f.setup) {
        if (keep && !keep(t.instId)) continue;
        const bool front = facingOf(scene, f, t) == Facing::Front;
        c.acceptOk = forEachCovered(t, [&](int x, int y) {
                         const size_t i = c.index(x, y);
                         ++c.total[i];
                         ++(front ? c.front : c.back)[i];
                     }) && c.acceptOk;
    }
    return c;
}

/// Seconds since `t0`, for the per-test timing lines.
inline double secondsSince(std::chrono::steady_clock::time_point t0) {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

}  // namespace tessera::test
