// SPDX-License-Identifier: Apache-2.0
//
// raster.cpp — stage 5: coarse tile classification, 8x8 tile coverage, depth test, VB
// write. The plain scalar reference tests and the dispatch to the per-ISA kernel.
#include "core/raster.h"

#include <algorithm>

namespace tessera {

TileClass classifyTile(const SetupTriangle& tri, const RectPx& tile) {
    const int64_t xMin = pixelCentreFx(tile.x0), xMax = pixelCentreFx(tile.x1 - 1);
    const int64_t yMin = pixelCentreFx(tile.y0), yMax = pixelCentreFx(tile.y1 - 1);
    bool accept = true;
    for (const EdgeEquation& e : tri.edge) {
        // A linear function's extremes over a rectangle sit at its corners: the corner
        // that maximises E decides rejection, the one that minimises it acceptance.
        const int64_t eMax = e.at(e.a >= 0 ? xMax : xMin, e.b >= 0 ? yMax : yMin);
        if (eMax < 0) return TileClass::Reject;
        const int64_t eMin = e.at(e.a >= 0 ? xMin : xMax, e.b >= 0 ? yMin : yMax);
        accept = accept && eMin >= 0;
    }
    return accept ? TileClass::Accept : TileClass::Partial;
}

uint64_t tileCoverage(const SetupTriangle& tri, const RectPx& tile) {
    uint64_t mask = 0;
    // Edge values at the tile's first pixel centre, stepped by a (x) and b (y) per pixel.
    int64_t row[3];
    for (int k = 0; k < 3; ++k) row[k] = tri.edge[k].at(pixelCentreFx(tile.x0), pixelCentreFx(tile.y0));
    for (int y = tile.y0; y < tile.y1; ++y) {
        int64_t e[3] = {row[0], row[1], row[2]};
        for (int x = tile.x0; x < tile.x1; ++x) {
            if ((e[0] | e[1] | e[2]) >= 0)  // no sign bit set: inside all three edges
                mask |= uint64_t(1) << ((y - tile.y0) * kTileSize + (x - tile.x0));
            for (int k = 0; k < 3; ++k) e[k] += int64_t(tri.edge[k].a) * kSubpixelScale;
        }
        for (int k = 0; k < 3; ++k) row[k] += int64_t(tri.edge[k].b) * kSubpixelScale;
    }
    return mask;
}

void RasterScratch::reserveFor(int binSize) {
    const size_t n = size_t(binSize) * size_t(binSize);
    if (depth.size() < n) {
        depth.resize(n);
        inst.resize(n);
        prim.resize(n);
        tileFloor.resize(n / (kTileSize * kTileSize));
    }
}

void RasterScratch::reserveCandidates(size_t longestSpan) {
    if (candidateTriangles.size() >= longestSpan) return;
    candidateTriangles.resize(longestSpan);
    candidateRecords.resize(longestSpan);
    candidateFragments.resize(size_t(kMaxPixelFragments) * longestSpan);
}

uint32_t rasterBin(const KernelTable& kernels, const BinGrid& grid, size_t bin, VisibilityBuffer& vb,
                   RasterScratch& scratch) {
    scratch.reserveFor(grid.binSize);
    const std::vector<const SetupTriangle*>& list = grid.lists[bin];
    RasterBinJob job;
    job.binRect = grid.binRect(int(bin % size_t(grid.binsX)), int(bin / size_t(grid.binsX)));
    job.triangles = list.data();
    job.triangleCount = uint32_t(list.size());
    if (bin < grid.deferred.size()) {
        job.deferred = grid.deferred[bin].data();
        job.deferredCount = uint32_t(grid.deferred[bin].size());
    }
    if (bin < grid.fragments.size()) {
        job.fragments = grid.fragments[bin].data();
        job.fragmentSpans = uint32_t(grid.fragments[bin].size());
    }
    job.depthKey = vb.depthKey.empty() ? nullptr : vb.depthKey.data();  // null: not kept
    job.instId = vb.instId.data();
    job.primId = vb.primId.data();
    job.stride = vb.width;
    job.scratchDepth = scratch.depth.data();
    job.scratchInst = scratch.inst.data();
    job.scratchPrim = scratch.prim.data();
    job.scratchTileFloor = scratch.tileFloor.data();
    uint32_t candidatesSetUp = 0;
    if (bin < grid.candidates.size() && !grid.candidates[bin].empty()) {
        size_t longest = 0;
        for (const CandidateSpan& span : grid.candidates[bin]) longest = std::max(longest, size_t(span.count));
        scratch.reserveCandidates(longest);
        job.candidates = grid.candidates[bin].data();
        job.candidateSpans = uint32_t(grid.candidates[bin].size());
        job.candidateTriangles = scratch.candidateTriangles.data();
        job.candidateRecords = scratch.candidateRecords.data();
        job.candidateFragments = scratch.candidateFragments.data();
        job.candidatesSetUp = &candidatesSetUp;
    }
    kernels.rasterBin(job);
    return candidatesSetUp;
}

}  // namespace tessera
