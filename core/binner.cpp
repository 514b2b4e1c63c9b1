// SPDX-License-Identifier: Apache-2.0
//
// binner.cpp — stage 4: bounding-box binning into per-chunk lists and their ordered merge.
#include "core/binner.h"

#include <algorithm>
#include <utility>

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
        for (auto& l : fragments) l.clear();
        for (auto& l : candidates) l.clear();
    } else {
        lists.assign(n, {});
        deferred.assign(n, {});
        fragments.assign(n, {});
        candidates.assign(n, {});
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
        fragments[bin].clear();
        candidates[bin].clear();
        isTouched[bin] = 0;
    }
    touched.clear();
}

namespace {

// A bin is touched when its first entry of any kind arrives.
inline void touch(ThreadBinLists& lists, uint32_t bin) {
    if (lists.isTouched[bin]) return;
    lists.isTouched[bin] = 1;
    lists.touched.push_back(bin);
}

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
                touch(lists, bin);
                kind[bin].push_back(&tris[i]);
            }
    }
}

// Another grid than the lists were made for: nothing of the old one is kept.
void fitGrid(const BinGrid& grid, ThreadBinLists& lists) {
    if (lists.lists.size() == grid.binCount()) return;
    lists.lists.assign(grid.binCount(), {});
    lists.deferred.assign(grid.binCount(), {});
    lists.fragments.assign(grid.binCount(), {});
    lists.candidates.assign(grid.binCount(), {});
    lists.isTouched.assign(grid.binCount(), 0);
    lists.touched.clear();
}

}  // namespace

void binTriangles(const BinGrid& grid, const SetupTriangle* tris, uint32_t first, uint32_t count,
                  ThreadBinLists& lists, const uint8_t* facing) {
    fitGrid(grid, lists);
    if (facing)
        binInto<true>(grid, tris, first, count, lists, facing);
    else
        binInto<false>(grid, tris, first, count, lists, nullptr);
}

namespace {

// Appends each of items[0, count) to the list of `kind` of the bin of its pixel (xy(item)).
// A shift where the bin size is a power of two (the default is): the two divisions per
// fragment were most of this loop. Neighbouring triangles' fragments mostly share a bin
// (MetalRough's in runs of 5.8): the bin's list is looked up and touched once a run.
template <class T, class PixelOf>
void binByPixel(const BinGrid& grid, const T* items, uint32_t count, ThreadBinLists& lists,
                std::vector<std::vector<T>> ThreadBinLists::*kind, PixelOf xy) {
    fitGrid(grid, lists);
    const int shift = (grid.binSize & (grid.binSize - 1)) == 0 ? __builtin_ctz(unsigned(grid.binSize)) : -1;
    uint32_t lastBin = ~0u;
    std::vector<T>* list = nullptr;
    for (uint32_t i = 0; i < count; ++i) {
        const auto [x, y] = xy(items[i]);
        const uint32_t bx = shift >= 0 ? uint32_t(x) >> shift : uint32_t(x) / uint32_t(grid.binSize);
        const uint32_t by = shift >= 0 ? uint32_t(y) >> shift : uint32_t(y) / uint32_t(grid.binSize);
        const uint32_t bin = by * uint32_t(grid.binsX) + bx;
        if (bin != lastBin) {
            touch(lists, bin);
            list = &(lists.*kind)[bin];
            lastBin = bin;
        }
        list->push_back(items[i]);
    }
}

}  // namespace

void binFragments(const BinGrid& grid, const PixelFragment* fragments, uint32_t count, ThreadBinLists& lists) {
    binByPixel(grid, fragments, count, lists, &ThreadBinLists::fragments,
               [](const PixelFragment& f) { return std::pair<int32_t, int32_t>(f.x, f.y); });
}

void binCandidates(const BinGrid& grid, const BackFaceCandidate* candidates, uint32_t count,
                   const SetupRecordsJob* source, ThreadBinLists& lists) {
    lists.candidateSource = source;
    binByPixel(grid, candidates, count, lists, &ThreadBinLists::candidates,
               [](const BackFaceCandidate& c) { return std::pair<int32_t, int32_t>(c.x0, c.y0); });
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
    const auto merge = [&](size_t bin, auto gridKind, auto chunkKind) {
        auto& dst = (grid.*gridKind)[bin];
        size_t total = dst.size();
        for (uint32_t c : sources[bin]) total += (chunks[c].*chunkKind)[bin].size();
        dst.reserve(total);
        for (uint32_t c : sources[bin]) {
            const auto& src = (chunks[c].*chunkKind)[bin];
            dst.insert(dst.end(), src.begin(), src.end());
        }
    };
    parallelFor(size_t(0), grid.binCount(), [&](size_t bin) {
        merge(bin, &BinGrid::lists, &ThreadBinLists::lists);
        merge(bin, &BinGrid::deferred, &ThreadBinLists::deferred);
        // Fragments: 24 bytes each, a large share of a dense frame's bin entries; copied,
        // they were 5% of MetalRough's instructions (callgrind).
        for (uint32_t c : sources[bin]) {
            const std::vector<PixelFragment>& src = chunks[c].fragments[bin];
            if (!src.empty()) grid.fragments[bin].push_back({src.data(), uint32_t(src.size())});
            const std::vector<BackFaceCandidate>& candidates = chunks[c].candidates[bin];
            if (!candidates.empty())
                grid.candidates[bin].push_back(
                    {candidates.data(), uint32_t(candidates.size()), chunks[c].candidateSource});
        }
    });
}

}  // namespace tessera
