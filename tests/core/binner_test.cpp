// SPDX-License-Identifier: Apache-2.0
//
// binner_test.cpp — stage 4 against a plain reference: every bin's merged lists hold exactly
// the triangles whose box overlaps the bin, in submission order, whatever the chunking, the
// back faces of a facing table in the deferred list and the rest in the other; and chunk
// lists reused across frames (cleared through their touched bins only) and across a
// change of grid keep nothing of the frame before. Pixel fragments: every one in the bin of
// its pixel, once, in chunk order.
#include <algorithm>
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

// Fragments in runs (neighbouring triangles' pixels, as the front end writes them) and
// scattered single ones, over grids whose bin size is and is not a power of two; chunks
// reused from frame to frame.
TEST(Binner, FragmentsGoToTheBinOfTheirPixelInChunkOrder) {
    std::mt19937 rng(11);
    std::vector<ThreadBinLists> chunks;
    BinGrid grid;
    struct Frame {
        int width, height, binSize;
        size_t fragments, chunkSize;
    };
    const Frame frames[] = {{517, 301, 64, 5000, 700}, {517, 301, 64, 3000, 3000}, {1030, 620, 48, 6000, 512}};
    for (const Frame& f : frames) {
        std::vector<PixelFragment> fragments(f.fragments);
        std::uniform_int_distribution<int> x(0, f.width - 1), y(0, f.height - 1), step(-1, 2);
        int px = x(rng), py = y(rng);
        for (size_t i = 0; i < fragments.size(); ++i) {
            if (i % 40 == 0) {  // a new run somewhere else
                px = x(rng);
                py = y(rng);
            } else {  // a walk to a neighbour, crossing bin edges now and then
                px = std::clamp(px + step(rng), 0, f.width - 1);
                py = std::clamp(py + (i % 3 == 0 ? step(rng) : 0), 0, f.height - 1);
            }
            fragments[i] = {double(i), px, py, uint32_t(i % 5), uint32_t(i)};
        }
        grid.reset(f.width, f.height, f.binSize);
        chunks.resize((f.fragments + f.chunkSize - 1) / f.chunkSize);
        for (size_t c = 0; c < chunks.size(); ++c) {
            chunks[c].clear();
            const size_t first = c * f.chunkSize;
            binFragments(grid, fragments.data() + first, uint32_t(std::min(f.chunkSize, f.fragments - first)),
                         chunks[c]);
        }
        mergeBinLists(grid, chunks);
        // The plain answer: per bin, the fragments whose pixel is in it, in array order.
        std::vector<std::vector<const PixelFragment*>> want(grid.binCount());
        for (const PixelFragment& p : fragments)
            want[size_t(p.y / f.binSize) * size_t(grid.binsX) + size_t(p.x / f.binSize)].push_back(&p);
        for (size_t b = 0; b < grid.binCount(); ++b) {
            std::vector<uint32_t> got, wantIds;  // primIds: each fragment's own
            for (const FragmentSpan& span : grid.fragments[b]) {
                ASSERT_GT(span.count, 0u);
                for (uint32_t n = 0; n < span.count; ++n) {
                    const PixelFragment& p = span.data[n];
                    ASSERT_LT(p.primId, fragments.size());
                    const PixelFragment& original = fragments[p.primId];
                    EXPECT_TRUE(p.key == original.key && p.x == original.x && p.y == original.y &&
                                p.instId == original.instId)
                        << "fragment " << p.primId;
                    got.push_back(p.primId);
                }
            }
            for (const PixelFragment* p : want[b]) wantIds.push_back(p->primId);
            EXPECT_EQ(got, wantIds) << f.width << "x" << f.height << " bin " << b;
            EXPECT_EQ(grid.binEmpty(b), want[b].empty());
        }
    }
}

}  // namespace
}  // namespace tessera
