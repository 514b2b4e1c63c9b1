// SPDX-License-Identifier: Apache-2.0
//
// raster.h — stage 5 of 6. Rasterizes one bin: a coarse pass classifies each 8x8 tile a
// triangle's box touches (trivial reject / accept / partial, from the edge values at the
// tile's corner pixel centres), then the tile's 64 coverage bits, the depth test and the
// visibility-buffer write. In: BinGrid (stage 4), SetupTriangle[] (stage 3).
// Out: VisibilityBuffer pixels of that bin. One worker thread per bin.
#pragma once

#include <cstdint>
#include <vector>

#include "core/binner.h"
#include "core/frame_targets.h"
#include "core/kernels.h"
#include "core/triangle_setup.h"

namespace tessera {

/// Coarse classification of a tile against one triangle.
enum class TileClass : uint8_t { Reject, Accept, Partial };

/// The plain 64-bit per-pixel reference of the kernels' coarse and fine tests (tests use
/// it as an independent answer; the kernels in raster_isa.cpp must agree bit for bit).
/// Classifies the pixel-centre rectangle `tile` (inclusive min, exclusive max).
TileClass classifyTile(const SetupTriangle& tri, const RectPx& tile);

/// Coverage of the pixels of `tile` (at most 8x8; bit (y - tile.y0) * 8 + (x - tile.x0)),
/// exact by the fixed-point edge functions.
uint64_t tileCoverage(const SetupTriangle& tri, const RectPx& tile);

/// Per-thread scratch of the raster kernels: one bin, tile-major.
struct RasterScratch {
    std::vector<double> depth;
    std::vector<uint32_t> inst, prim;
    std::vector<double> tileFloor;  // per tile, for the deferred triangles
    // The back-face candidates' setup (RasterBinJob): positions, records, fragments.
    std::vector<uint32_t> candidateTriangles;
    std::vector<SetupTriangle> candidateRecords;
    std::vector<PixelFragment> candidateFragments;
    void reserveFor(int binSize);
    void reserveCandidates(size_t longestSpan);
};

/// Rasterizes every triangle of bin `bin` into `vb` with the kernel table's ISA: a fragment
/// replaces the stored one where nearer, or equally deep and earlier in (instId, primId)
/// order, the contract's submission order. So the winner of every pixel is the nearest
/// fragment, earliest in that order among equals, whatever order the triangles arrive in:
/// the front end may walk a mesh in its own order (triangle_order.h), defer, or bin
/// fragments, and the buffer stays the same. The in-order list first, then the bin's pixel
/// fragments (setup_triangle.h: each a depth test and a write, where its triangle as a
/// record would have cost the setup of a small triangle's tiles, about 340 instructions a
/// record on the Stanford dragon, callgrind), then the back-face candidates, then the
/// deferred triangles (BinGrid). What deferral buys: a deferred triangle cannot take a pixel
/// whose stored key is above its own nearest key, so it skips a tile whose farthest stored
/// key (its floor, computed once before the deferred list) is above that, and in the other
/// tiles leaves those pixels out before the coverage test (a compare per row group). On a
/// closed double-sided mesh that is most back faces: drawn after the front faces that hide
/// them, where in submission order the two interleave. A candidate (a back face small
/// enough to be a fragment or two) goes further: the front end did not set it up, and it is
/// set up here only where some pixel of its box holds a key not above its nearest (the
/// records kernel's own bound, so the test is exact); behind the front of a closed mesh
/// that is none, and it costs a few loads and compares instead of a record's setup, its
/// fragments and their binning. Called per worker thread on its own bin, with that
/// thread's scratch. Returns how many candidates were set up.
uint32_t rasterBin(const KernelTable& kernels, const BinGrid& grid, size_t bin, VisibilityBuffer& vb,
                   RasterScratch& scratch);

}  // namespace tessera
