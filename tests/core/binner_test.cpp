// SPDX-License-Identifier: Apache-2.0
//
// binner_test.cpp — stage 4 against a plain reference: every bin's merged lists hold exactly
// the triangles whose box overlaps the bin, in submission order, whatever the chunking, the
// back faces of a facing table in the deferred list and the rest in the other; and chunk
// lists reused across frames (cleared through their touched bins only) and across a
// change of grid keep nothing of the frame before.
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/binner.h"
#include "core/facing.h"

namespace tessera {
namespace {

std::vector<SetupTriangle> randomBoxes(std::mt19937& rng, size_t n, int width, int height) {
    std::uniform_int_distribution<int> x(0, width - 1), y(0, height - 1), size(1, 90);
    std::vector<SetupTriangle> tris(n);
    for (size_t i = 0; i < n; ++i) {
        RectPx& b = tris[i].bbox;
        b.x0 = x(rng);
        b.y0 = y(rng);
        b.x1 = std::min(width, b.x0 + (i % 7 == 0 ? 4 * size(rng) : size(rng) / 8 + 1));
        b.y1 = std::min(height, b.y0 + (i % 5 == 0 ? 3 * size(rng) : size(rng) / 8 + 1));
        tris[i].primId = uint32_t(i);
    }
    return tris;
}

// The triangles of each bin by a scan of every (bin, triangle) pair, in submission order:
// those whose facing (by primId) is `deferred` ? Back : anything else.
std::vector<std::vector<const SetupTriangle*>> reference(const BinGrid& grid, const std::vector<SetupTriangle>& tris,
                                                         const std::vector<uint8_t>& facing, bool deferred) {
    std::vector<std::vector<const SetupTriangle*>> want(grid.binCount());
    for (int by = 0; by < grid.binsY; ++by)
        for (int bx = 0; bx < grid.binsX; ++bx) {
            const RectPx r = grid.binRect(bx, by);
            for (const SetupTriangle& t : tris) {
                const bool back = !facing.empty() && facing[t.primId] == uint8_t(Facing::Back);
                if (back == deferred && t.bbox.x0 < r.x1 && r.x0 < t.bbox.x1 && t.bbox.y0 < r.y1 && r.y0 < t.bbox.y1)
                    want[size_t(by) * size_t(grid.binsX) + size_t(bx)].push_back(&t);
            }
        }
    return want;
}

TEST(Binner, MergedListsAreThePlainScanInSubmissionOrderAcrossFrames) {
    std::mt19937 rng(5);
    std::vector<ThreadBinLists> chunks;  // reused from frame to frame, as the front end's
    BinGrid grid;
    struct Frame {
        int width, height, binSize;
        size_t triangles, chunkSize;
    };
    // Frames 2 and 3 reuse the chunks of the frame before on the same grid; frame 4 changes
    // the grid (more bins), frame 5 goes back to fewer, with fewer triangles and chunks.
    const Frame frames[] = {{517, 301, 64, 3000, 256}, {517, 301, 64, 2000, 128}, {517, 301, 64, 2500, 700},
                            {1030, 620, 32, 4000, 333}, {300, 200, 64, 900, 1000}};
    for (const Frame& f : frames) {
        const std::vector<SetupTriangle> tris = randomBoxes(rng, f.triangles, f.width, f.height);
        // Every other frame with a facing table (all three values), so reused chunk lists
        // also go from deferred entries to none and back.
        std::vector<uint8_t> facing;
        if ((&f - frames) % 2 == 1) {
            std::uniform_int_distribution<int> side(0, 2);
            for (size_t i = 0; i < f.triangles; ++i) facing.push_back(uint8_t(side(rng)));
        }
        grid.reset(f.width, f.height, f.binSize);
        chunks.resize((f.triangles + f.chunkSize - 1) / f.chunkSize);
        for (size_t c = 0; c < chunks.size(); ++c) {
            chunks[c].clear();
            const size_t first = c * f.chunkSize;
            binTriangles(grid, tris.data(), uint32_t(first), uint32_t(std::min(f.chunkSize, f.triangles - first)),
                         chunks[c], facing.empty() ? nullptr : facing.data());
        }
        mergeBinLists(grid, chunks);
        const auto want = reference(grid, tris, facing, false), wantDeferred = reference(grid, tris, facing, true);
        ASSERT_EQ(grid.lists.size(), want.size());
        ASSERT_EQ(grid.deferred.size(), want.size());
        size_t entries = 0, deferredEntries = 0;
        for (size_t b = 0; b < want.size(); ++b) {
            EXPECT_EQ(grid.lists[b], want[b]) << f.width << "x" << f.height << " bin " << b;
            EXPECT_EQ(grid.deferred[b], wantDeferred[b]) << f.width << "x" << f.height << " bin " << b;
            EXPECT_EQ(grid.binEmpty(b), want[b].empty() && wantDeferred[b].empty());
            entries += want[b].size();
            deferredEntries += wantDeferred[b].size();
        }
        EXPECT_GT(entries, f.triangles / 2);  // the boxes span bins: both cases are compared
        if (!facing.empty()) {
            EXPECT_GT(deferredEntries, f.triangles / 4);
        }
    }
}

}  // namespace
}  // namespace tessera
