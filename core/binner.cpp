// SPDX-License-Identifier: Apache-2.0
//
// binner.cpp — stage 4: bounding-box binning into per-chunk lists and their ordered merge.
#include "core/binner.h"

#include <algorithm>

#include "core/facing.h"
#include "core/scheduler.h"

namespace tessera {

void BinGrid::reset(int w, int h, int size) {
    width = w;
    height = h;
    binSize = size;
    binsX = (w + size - 1) / size;
    binsY = (h + size - 1) / size;
    const size_t n = size_t(binsX) * size_t(binsY);
    if (lists.size() == n) {
        for (auto& l : lists) l.clear();  // keep the capacity of the last frame
        for (auto& l : deferred) l.clear();
    } else {
        lists.assign(n, {});
        deferred.assign(n, {});
    }
}

RectPx BinGrid::binRect(int bx, int by) const {
    RectPx r;
    r.x0 = bx * binSize;
    r.y0 = by * binSize;
    r.x1 = std::min(width, r.x0 + binSize);
    r.y1 = std::min(height, r.y0 + binSize);
    return r;
}

void ThreadBinLists::clear() {
    for (uint32_t bin : touched) {
        lists[bin].clear();
        deferred[bin].clear();
    }
    touched.clear();
}

namespace {

// binTriangles' loop; kSplit: a facing table sends back faces to the deferred lists (a
// separate copy, so that the common single-sided case pays nothing for it: callgrind,
// dragon, 15% more binning instructions with the test in every iteration).
template <bool kSplit>
void binInto(const BinGrid& grid, const SetupTriangle* tris, uint32_t first, uint32_t count, ThreadBinLists& lists,
             const uint8_t* facing) {
    for (uint32_t i = first; i < first + count; ++i) {
        const RectPx& b = tris[i].bbox;
        const bool deferred = kSplit && facing[tris[i].primId] == uint8_t(Facing::Back);
        std::vector<std::vector<const SetupTriangle*>>& kind = deferred ? lists.deferred : lists.lists;
        const int bx0 = b.x0 / grid.binSize, bx1 = (b.x1 - 1) / grid.binSize;
        const int by0 = b.y0 / grid.binSize, by1 = (b.y1 - 1) / grid.binSize;
        for (int by = by0; by <= by1; ++by)
            for (int bx = bx0; bx <= bx1; ++bx) {
                const uint32_t bin = uint32_t(by) * uint32_t(grid.binsX) + uint32_t(bx);
                std::vector<const SetupTriangle*>& list = kind[bin];
                // A bin is touched when the first entry of either kind arrives.
                if (list.empty() && (deferred ? lists.lists : lists.deferred)[bin].empty())
                    lists.touched.push_back(bin);
                list.push_back(&tris[i]);
            }
    }
}

}  // namespace

void binTriangles(const BinGrid& grid, const SetupTriangle* tris, uint32_t first, uint32_t count,
                  ThreadBinLists& lists, const uint8_t* facing) {
    if (lists.lists.size() != grid.binCount()) {  // another grid: nothing of the old one is kept
        lists.lists.assign(grid.binCount(), {});
        lists.deferred.assign(grid.binCount(), {});
        lists.touched.clear();
    }
    if (facing)
        binInto<true>(grid, tris, first, count, lists, facing);
    else
        binInto<false>(grid, tris, first, count, lists, nullptr);
}

void mergeBinLists(BinGrid& grid, const std::vector<ThreadBinLists>& chunks) {
    // Each bin's source chunks, in chunk order: one pass over the touched bins (a few per
    // chunk), on this thread; then the copies, parallel over bins.
    std::vector<std::vector<uint32_t>>& sources = grid.sourceChunks;
    sources.resize(grid.binCount());
    for (std::vector<uint32_t>& s : sources) s.clear();
    for (uint32_t c = 0; c < chunks.size(); ++c)
        for (uint32_t bin : chunks[c].touched)
            if (bin < sources.size()) sources[bin].push_back(c);
    const auto merge = [&](size_t bin, std::vector<std::vector<const SetupTriangle*>> BinGrid::*gridKind,
                           std::vector<std::vector<const SetupTriangle*>> ThreadBinLists::*chunkKind) {
        std::vector<const SetupTriangle*>& dst = (grid.*gridKind)[bin];
        size_t total = dst.size();
        for (uint32_t c : sources[bin]) total += (chunks[c].*chunkKind)[bin].size();
        dst.reserve(total);
        for (uint32_t c : sources[bin]) {
            const std::vector<const SetupTriangle*>& src = (chunks[c].*chunkKind)[bin];
            dst.insert(dst.end(), src.begin(), src.end());
        }
    };
    parallelFor(size_t(0), grid.binCount(), [&](size_t bin) {
        merge(bin, &BinGrid::lists, &ThreadBinLists::lists);
        merge(bin, &BinGrid::deferred, &ThreadBinLists::deferred);
    });
}

}  // namespace tessera
