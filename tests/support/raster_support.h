// SPDX-License-Identifier: Apache-2.0
//
// raster_support.h — test helpers: counting how often each pixel is covered by a set of
// set-up triangles (dEQP fill-rule style), through the real tile functions of raster.h,
// and running the real bin + raster path on a list of triangles.
#pragma once

#include <cstring>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/binner.h"
#include "core/frame_targets.h"
#include "core/kernels.h"
#include "core/raster.h"
#include "core/triangle_setup.h"

namespace tessera::test {

/// A constant depth plane (every pixel gets `key`).
inline DepthPlane flatDepth(double key) {
    DepthPlane p;
    p.k0 = key;
    p.keyMin = p.keyMax = key;
    return p;
}

/// Per pixel (row-major), how many triangles cover its centre, via classifyTile and
/// tileCoverage over every tile of the image.
inline std::vector<int> coverageCount(const std::vector<SetupTriangle>& tris, int width, int height) {
    std::vector<int> count(size_t(width) * size_t(height), 0);
    for (const SetupTriangle& t : tris) {
        for (int ty = 0; ty < height; ty += kTileSize)
            for (int tx = 0; tx < width; tx += kTileSize) {
                RectPx tile{tx, ty, std::min(tx + kTileSize, width), std::min(ty + kTileSize, height)};
                RectPx clipped{std::max(tile.x0, t.bbox.x0), std::max(tile.y0, t.bbox.y0),
                               std::min(tile.x1, t.bbox.x1), std::min(tile.y1, t.bbox.y1)};
                if (clipped.empty()) continue;
                const TileClass cls = classifyTile(t, clipped);
                if (cls == TileClass::Reject) continue;
                uint64_t mask = tileCoverage(t, clipped);
                if (cls == TileClass::Accept) {
                    // Accept must mean every pixel of the rectangle is covered.
                    uint64_t full = 0;
                    for (int y = clipped.y0; y < clipped.y1; ++y)
                        for (int x = clipped.x0; x < clipped.x1; ++x)
                            full |= 1ull << ((y - clipped.y0) * 8 + (x - clipped.x0));
                    if (mask != full) return {};  // signals a classification bug
                }
                for (int bit = 0; bit < 64; ++bit)
                    if (mask >> bit & 1)
                        ++count[size_t(clipped.y0 + bit / 8) * size_t(width) + size_t(clipped.x0 + bit % 8)];
            }
    }
    return count;
}

/// The fragments of bin `bin`, its spans concatenated in order.
inline std::vector<PixelFragment> binFragments(const BinGrid& grid, size_t bin) {
    std::vector<PixelFragment> out;
    for (const FragmentSpan& s : grid.fragments[bin]) out.insert(out.end(), s.data, s.data + s.count);
    return out;
}

/// Bins and rasterizes `tris` (in order) into a fresh visibility buffer; with `facing` (a
/// Facing per primId), its back faces through the bins' deferred lists; with `fragments`,
/// the triangles that pixelFragmentsOf turns into pixel fragments as those (front_end.h).
inline VisibilityBuffer rasterizeAll(const std::vector<SetupTriangle>& tris, int width, int height,
                                     int binSize = kDefaultBinSize, Isa isa = Isa::Scalar,
                                     const uint8_t* facing = nullptr, bool fragments = false) {
    BinGrid grid;
    grid.reset(width, height, binSize);
    std::vector<ThreadBinLists> lists(1);
    std::vector<SetupTriangle> records;
    std::vector<PixelFragment> pixels;
    for (const SetupTriangle& t : tris) {
        PixelFragment f[kMaxPixelFragments];
        const int n = fragments ? pixelFragmentsOf(t, f) : -1;
        if (n < 0)
            records.push_back(t);
        else
            pixels.insert(pixels.end(), f, f + n);
    }
    binTriangles(grid, records.data(), 0, uint32_t(records.size()), lists[0], facing);
    binFragments(grid, pixels.data(), uint32_t(pixels.size()), lists[0]);
    mergeBinLists(grid, lists);
    VisibilityBuffer vb;
    vb.resize(width, height);
    vb.clear();
    RasterScratch scratch;
    const KernelTable& kernels = selectKernels(isa);
    for (size_t b = 0; b < grid.binCount(); ++b) rasterBin(kernels, grid, b, vb, scratch);
    return vb;
}

/// Expects two visibility buffers to hold the same ids and depth-key bits.
inline void expectSameBuffers(const VisibilityBuffer& a, const VisibilityBuffer& b, const std::string& what) {
    EXPECT_EQ(a.instId, b.instId) << what;
    EXPECT_EQ(a.primId, b.primId) << what;
    ASSERT_EQ(a.depthKey.size(), b.depthKey.size()) << what;
    EXPECT_EQ(std::memcmp(a.depthKey.data(), b.depthKey.data(), a.depthKey.size() * sizeof(double)), 0) << what;
}

}  // namespace tessera::test
