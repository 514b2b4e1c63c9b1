// SPDX-License-Identifier: Apache-2.0
//
// binner.h — stage 4 of 6. Sorts set-up triangles into square bins (64x64 pixels by
// default). In: SetupTriangle[] in submission order (stage 3). Out: BinGrid, one list per
// bin, consumed by raster (stage 5) with one worker thread per bin.
#pragma once

#include <cstdint>
#include <vector>

#include "core/triangle_setup.h"

namespace tessera {

/// Per bin, the triangles whose bounding box touches it, in submission order (needed for
/// the contract's depth-tie rule and a deterministic image), in two lists: `lists`, and
/// `deferred` for the back faces of double-sided draws that the front end sets aside (its
/// `deferBackFaces`), which raster draws after the bin's other triangles (raster.h says
/// why and how that keeps the image). Entries point into the front end's per-chunk setup
/// arrays, which stay put until the frame is rasterized. And per bin the pixel fragments
/// (setup_triangle.h) of the triangles that cover one or two centres, where the front end
/// asks for them: spans of the chunks' own per-bin arrays (ThreadBinLists), not copies,
/// which raster reads in place (their order is irrelevant to it, raster.h). And likewise
/// the back-face candidates (setup_triangle.h BackFaceCandidate) whose boxes lie in the bin.
struct BinGrid {
    int binSize = kDefaultBinSize;  // pixels; a multiple of kTileSize
    int binsX = 0, binsY = 0;
    int width = 0, height = 0;
    std::vector<std::vector<const SetupTriangle*>> lists;     // binsY * binsX, row-major
    std::vector<std::vector<const SetupTriangle*>> deferred;  // the same bins
    std::vector<std::vector<FragmentSpan>> fragments;         // the same bins
    std::vector<std::vector<CandidateSpan>> candidates;       // the same bins
    // mergeBinLists' scratch: per bin, the chunks with entries for it, in chunk order.
    std::vector<std::vector<uint32_t>> sourceChunks;

    void reset(int width, int height, int binSize);
    RectPx binRect(int bx, int by) const;
    size_t binCount() const { return lists.size(); }
    bool binEmpty(size_t bin) const {
        return lists[bin].empty() && deferred[bin].empty() && fragments[bin].empty() && candidates[bin].empty();
    }
};

/// A thread's private lists for a contiguous chunk of triangles, merged in chunk order.
/// `touched` names the bins whose lists (either kind) are not empty, in the order they were first
/// appended to: a chunk of a dense mesh touches a handful of a 1080p frame's 510 bins,
/// and the merge and the clear visit only those (visiting every list of every chunk,
/// 977 x 510 for the 4M-triangle height field, was 6% of its frame: perf).
struct ThreadBinLists {
    std::vector<std::vector<const SetupTriangle*>> lists, deferred;
    std::vector<std::vector<PixelFragment>> fragments;
    std::vector<std::vector<BackFaceCandidate>> candidates;
    const SetupRecordsJob* candidateSource = nullptr;  // the chunk's draw's (CandidateSpan)
    std::vector<uint32_t> touched;
    std::vector<uint8_t> isTouched;  // per bin: in `touched` (one byte to test, not three lists)

    /// Empties the touched lists (keeping their capacity) and `touched`.
    void clear();
};

/// Appends each triangle of tris[first, first + count) to every bin its pixel
/// bounding box overlaps. Called per worker thread on a contiguous chunk; writes only to
/// `lists`, which that thread owns. `facing`, where not null, is the chunk's draw's Facing
/// per primId (facing.h): its back faces go to the deferred lists.
void binTriangles(const BinGrid& grid, const SetupTriangle* tris, uint32_t first, uint32_t count,
                  ThreadBinLists& lists, const uint8_t* facing = nullptr);

/// Appends each fragment to the list of the bin of its pixel (lists.fragments).
void binFragments(const BinGrid& grid, const PixelFragment* fragments, uint32_t count, ThreadBinLists& lists);

/// Appends each candidate to the list of the bin that holds its box, `source` its draw's
/// records job (CandidateSpan).
void binCandidates(const BinGrid& grid, const BackFaceCandidate* candidates, uint32_t count,
                   const SetupRecordsJob* source, ThreadBinLists& lists);

/// Concatenates chunk lists into the grid, chunk by chunk: submission order is kept
/// whatever the thread count; the fragments as spans of the chunks' arrays, which must
/// stay untouched until the grid is rasterized. Parallel over bins.
void mergeBinLists(BinGrid& grid, const std::vector<ThreadBinLists>& chunks);

}  // namespace tessera
