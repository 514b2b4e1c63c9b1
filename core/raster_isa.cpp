// SPDX-License-Identifier: Apache-2.0
//
// raster_isa.cpp — stage 5 kernel, compiled once per ISA (TESSERA_ISA_NS = scalar, sse41,
// avx2, avx512). Per bin: coarse tile classification from the edge values at tile corners
// (scalar, 64-bit), 8x8 tile coverage (SIMD, 32-bit, when the triangle's edge steps fit;
// else the exact 64-bit scalar loop), the depth test in double (frame_targets.h says why)
// and the write of depth + ids, kLanes pixels at a time, into a tile-major scratch that is
// copied out to the row-major visibility buffer at the end; the bin's deferred triangles
// last, only where they may be nearer (raster.h). Integer coverage and a fixed
// order of IEEE double operations (no FMA) make every ISA's buffer bit-identical to the
// scalar build's. One worker thread per bin.
#include <cstdint>
#include <cstring>

#include "core/kernels.h"
#include "simd/simd.h"
#include "simd/stream.h"

namespace tessera::TESSERA_ISA_NS {
namespace {

constexpr int kTilePixels = kTileSize * kTileSize;
constexpr int kGroups = kTilePixels / kLanes;  // row groups per tile: 16, 8 or 4
static_assert(kTilePixels % kLanes == 0, "a tile must be a whole number of row groups");

// Lane offsets of row group g: pixel p = g * kLanes + lane sits at (p % 8, p / 8).
struct GroupOffsets {
    vintx dx[kGroups], dy[kGroups];
    vdoublex ddx[kGroups], ddy[kGroups];
};

TESSERA_FORCEINLINE GroupOffsets makeOffsets() {
    GroupOffsets o;
    for (int g = 0; g < kGroups; ++g) {
        const vintx p = vintx(step) + vintx(g * kLanes);
        o.dx[g] = p & vintx(kTileSize - 1);
        o.dy[g] = p >> 3;
        o.ddx[g] = toDouble(o.dx[g]);
        o.ddy[g] = toDouble(o.dy[g]);
    }
    return o;
}

// Bits of the pixels of `r` (inclusive min, exclusive max) within the tile at (tx, ty).
TESSERA_FORCEINLINE uint64_t rectMask(const RectPx& r, int tx, int ty) {
    const int w = r.x1 - r.x0, h = r.y1 - r.y0;
    const uint64_t row = (w >= 8 ? 0xFFull : ((1ull << w) - 1)) << (r.x0 - tx);
    uint64_t m = 0;
    for (int y = 0; y < h; ++y) m |= row << ((r.y0 - ty + y) * kTileSize);
    return m;
}

enum class TileClass { Reject, Accept, Partial };

// A linear function's extremes over a rectangle of pixel centres sit at its corners.
TESSERA_FORCEINLINE TileClass classify(const SetupTriangle& t, const RectPx& r) {
    const int64_t x0 = pixelCentreFx(r.x0), x1 = pixelCentreFx(r.x1 - 1);
    const int64_t y0 = pixelCentreFx(r.y0), y1 = pixelCentreFx(r.y1 - 1);
    bool accept = true;
    for (const EdgeEquation& e : t.edge) {
        if (e.at(e.a >= 0 ? x1 : x0, e.b >= 0 ? y1 : y0) < 0) return TileClass::Reject;
        accept = accept && e.at(e.a >= 0 ? x0 : x1, e.b >= 0 ? y0 : y1) >= 0;
    }
    return accept ? TileClass::Accept : TileClass::Partial;
}

// Exact 64-bit coverage of the 8x8 tile at (tx, ty): the fallback for long edges.
uint64_t coverageScalar64(const SetupTriangle& t, int tx, int ty) {
    uint64_t mask = 0;
    for (int y = 0; y < kTileSize; ++y)
        for (int x = 0; x < kTileSize; ++x) {
            const int64_t px = pixelCentreFx(tx + x), py = pixelCentreFx(ty + y);
            if ((t.edge[0].at(px, py) | t.edge[1].at(px, py) | t.edge[2].at(px, py)) >= 0)
                mask |= 1ull << (y * kTileSize + x);
        }
    return mask;
}

// Edge values over the tile in 32-bit lanes: e = e(tile origin) + a' dx + b' dy with
// a' = 256 a, b' = 256 b. Exact when |e(origin)| + 7 (|a'| + |b'|) < 2^31 for all edges.
// Only the row groups that `wanted` (the box's pixels) touches are evaluated: a triangle of
// a pixel or two covers one or two of a tile's 8 rows.
TESSERA_FORCEINLINE bool coverageSimd(const SetupTriangle& t, int tx, int ty, const GroupOffsets& o,
                                      uint64_t wanted, uint64_t& mask) {
    int32_t e0[3], sa[3], sb[3];
    const int64_t px = pixelCentreFx(tx), py = pixelCentreFx(ty);
    for (int k = 0; k < 3; ++k) {
        const int64_t e = t.edge[k].at(px, py);
        const int64_t a = int64_t(t.edge[k].a) * kSubpixelScale, b = int64_t(t.edge[k].b) * kSubpixelScale;
        const int64_t reach = (e < 0 ? -e : e) + 7 * ((a < 0 ? -a : a) + (b < 0 ? -b : b));
        if (reach >= (int64_t(1) << 31)) return false;
        e0[k] = int32_t(e);
        sa[k] = int32_t(a);
        sb[k] = int32_t(b);
    }
    mask = 0;
    for (int g = 0; g < kGroups; ++g) {
        if (!((wanted >> (g * kLanes)) & ((1ull << kLanes) - 1))) continue;
        const vintx v0 = vintx(e0[0]) + vintx(sa[0]) * o.dx[g] + vintx(sb[0]) * o.dy[g];
        const vintx v1 = vintx(e0[1]) + vintx(sa[1]) * o.dx[g] + vintx(sb[1]) * o.dy[g];
        const vintx v2 = vintx(e0[2]) + vintx(sa[2]) * o.dx[g] + vintx(sb[2]) * o.dy[g];
        // Inside means no edge value is negative: OR keeps any sign bit.
        const vmaskx inside = (v0 | v1 | v2) >= vintx(zero);
        mask |= uint64_t(movemask(inside)) << (g * kLanes);
    }
    return true;
}

// Triangles whose part of the bin is a few pixels (most of a dense mesh's) go pixel by
// pixel: the same exact 64-bit edge test and the same double key as the tile path
// (depthKeyAt: tile base, then the steps, then the clamp, in the same order), so the
// buffer is bit-identical; the tile machinery would evaluate whole 8x8 tiles for them.
constexpr int kSmallAreaPixels = 4;

// How many triangles ahead rasterBin prefetches their records.
constexpr uint32_t kPrefetchAhead = 8;
// Fragments ahead in a span whose line is prefetched: a bin's fragments were written by the
// front end long before, and their loads were a fifth of raster's samples on MetalRough.
constexpr uintptr_t kFragmentPrefetchAhead = 16;

// A fragment at a depth tie (key == old) wins where the stored pixel's triangle comes later
// in (instId, primId) order, the contract's submission order (raster.h), whatever order the
// two arrived in; never over the background (no triangle's key is -inf).
TESSERA_FORCEINLINE bool winsTie(uint32_t inst, uint32_t prim, uint32_t oldInst, uint32_t oldPrim) {
    return oldInst != kNoId && (inst < oldInst || (inst == oldInst && prim < oldPrim));
}
TESSERA_FORCEINLINE bool winsTie(const SetupTriangle& t, uint32_t oldInst, uint32_t oldPrim) {
    return winsTie(t.instId, t.primId, oldInst, oldPrim);
}

// The tiles [itx0, itx1] x [ity0, ity1] of the bin all have a floor (raster.h) above the
// triangle's nearest key: none of their pixels can take it.
TESSERA_FORCEINLINE bool belowFloors(const SetupTriangle& t, const double* floor, int tilesX, int itx0, int itx1,
                                     int ity0, int ity1) {
    for (int ity = ity0; ity <= ity1; ++ity)
        for (int itx = itx0; itx <= itx1; ++itx)
            if (!(t.depth.keyMax < floor[ity * tilesX + itx])) return false;
    return true;
}

template <bool kDeferred>
TESSERA_FORCEINLINE void smallTriangle(const RasterBinJob& job, const SetupTriangle& t, const RectPx& area,
                                       int tilesX) {
    const RectPx& bin = job.binRect;
    for (int y = area.y0; y < area.y1; ++y)
        for (int x = area.x0; x < area.x1; ++x) {
            const int i = tileMajorIndex(x - bin.x0, y - bin.y0, tilesX);
            // A deferred triangle cannot take a pixel already nearer than all of it.
            if (kDeferred && t.depth.keyMax < job.scratchDepth[i]) continue;
            const int64_t px = pixelCentreFx(x), py = pixelCentreFx(y);
            if ((t.edge[0].at(px, py) | t.edge[1].at(px, py) | t.edge[2].at(px, py)) < 0) continue;
            const int tx = bin.x0 + (x - bin.x0) / kTileSize * kTileSize;
            const int ty = bin.y0 + (y - bin.y0) / kTileSize * kTileSize;
            const double key = depthKeyAt(t, tx, ty, x, y);
            const bool wins = key > job.scratchDepth[i] ||
                              (key == job.scratchDepth[i] && winsTie(t, job.scratchInst[i], job.scratchPrim[i]));
            if (wins) {
                job.scratchDepth[i] = key;
                job.scratchInst[i] = t.instId;
                job.scratchPrim[i] = t.primId;
            }
        }
}

// One triangle into the bin's scratch, tile by tile; ties by winsTie. kDeferred: a triangle
// of the second pass, which leaves out the pixels already nearer than all of it (before
// coverage: most of a hidden back face's tiles then cost a compare per row group).
template <bool kDeferred>
TESSERA_FORCEINLINE void rasterTriangle(const RasterBinJob& job, const SetupTriangle& t, int tilesX,
                                        const GroupOffsets& o) {
    const RectPx& bin = job.binRect;
    // The part of the bin the triangle's box covers, tile by tile.
    const RectPx area{t.bbox.x0 > bin.x0 ? t.bbox.x0 : bin.x0, t.bbox.y0 > bin.y0 ? t.bbox.y0 : bin.y0,
                      t.bbox.x1 < bin.x1 ? t.bbox.x1 : bin.x1, t.bbox.y1 < bin.y1 ? t.bbox.y1 : bin.y1};
    if (area.empty()) return;
    const int itx0 = (area.x0 - bin.x0) / kTileSize, itx1 = (area.x1 - 1 - bin.x0) / kTileSize;
    const int ity0 = (area.y0 - bin.y0) / kTileSize, ity1 = (area.y1 - 1 - bin.y0) / kTileSize;
    const bool small = (area.x1 - area.x0) * (area.y1 - area.y0) <= kSmallAreaPixels;
    if constexpr (kDeferred) {
        // A small triangle's one to four tiles at once; a larger one's below, tile by tile.
        if (small && belowFloors(t, job.scratchTileFloor, tilesX, itx0, itx1, ity0, ity1)) return;
    }
    if (small) return smallTriangle<kDeferred>(job, t, area, tilesX);
    const vdoublex dDx(t.depth.kx), dDy(t.depth.ky);
    const vdoublex keyMin(t.depth.keyMin), keyMax(t.depth.keyMax);
    const vintx inst(int32_t(t.instId)), prim(int32_t(t.primId));
    for (int ity = ity0; ity <= ity1; ++ity) {
        for (int itx = itx0; itx <= itx1; ++itx) {
            const int tx = bin.x0 + itx * kTileSize, ty = bin.y0 + ity * kTileSize;
            const RectPx r{area.x0 > tx ? area.x0 : tx, area.y0 > ty ? area.y0 : ty,
                           area.x1 < tx + kTileSize ? area.x1 : tx + kTileSize,
                           area.y1 < ty + kTileSize ? area.y1 : ty + kTileSize};
            const int tileBase = (ity * tilesX + itx) * kTilePixels;
            uint64_t mask = rectMask(r, tx, ty);
            if constexpr (kDeferred) {
                if (t.depth.keyMax < job.scratchTileFloor[ity * tilesX + itx]) continue;
                uint64_t open = 0;
                for (int g = 0; g < kGroups; ++g)
                    if ((mask >> (g * kLanes)) & ((1ull << kLanes) - 1))
                        open |= uint64_t(movemask(~(vdoublex::loadu(job.scratchDepth + tileBase + g * kLanes) >
                                                    keyMax)))
                                << (g * kLanes);
                mask &= open;
                if (!mask) continue;
            }
            const TileClass cls = classify(t, r);
            if (cls == TileClass::Reject) continue;
            if (cls == TileClass::Partial) {
                uint64_t cover;
                if (!coverageSimd(t, tx, ty, o, mask, cover)) cover = coverageScalar64(t, tx, ty);
                mask &= cover;
            }
            if (!mask) continue;

            // Depth test and write, one row group at a time (see depthKeyAt).
            const vdoublex base(t.depth.at(tx + 0.5, ty + 0.5));
            for (int g = 0; g < kGroups; ++g) {
                const uint32_t bits = uint32_t(mask >> (g * kLanes)) & uint32_t((1ull << kLanes) - 1);
                if (!bits) continue;
                // max then min: the key is never NaN, so this is the clamp of depthKeyAt.
                const vdoublex key = min(max(base + dDx * o.ddx[g] + dDy * o.ddy[g], keyMin), keyMax);
                // Read, blend, write: the scratch is this thread's, and vmaskmov stores
                // are slow on AMD cores (perf, Triangle.gltf: the raster kernel's top
                // samples); the lanes that fail keep their bits.
                double* depth = job.scratchDepth + tileBase + g * kLanes;
                int32_t* instOut = reinterpret_cast<int32_t*>(job.scratchInst) + tileBase + g * kLanes;
                int32_t* primOut = reinterpret_cast<int32_t*>(job.scratchPrim) + tileBase + g * kLanes;
                const vdoublex old = vdoublex::loadu(depth);
                const vmaskx nearer = key > old;
                vmaskx pass = vmaskx::fromBits(bits) & nearer;
                // Ties (neither nearer nor farther: keys are never NaN), lane by lane: rare.
                uint32_t ties = bits & movemask(~nearer & ~(key < old));
                if (ties) {
                    uint32_t won = 0;
                    for (; ties != 0; ties &= ties - 1) {
                        const int l = __builtin_ctz(ties);
                        if (winsTie(t, uint32_t(instOut[l]), uint32_t(primOut[l]))) won |= 1u << l;
                    }
                    pass = pass | vmaskx::fromBits(won);
                }
                storeu(depth, select(pass, key, old));
                storeu(instOut, select(pass, inst, vintx::loadu(instOut)));
                storeu(primOut, select(pass, prim, vintx::loadu(primOut)));
            }
        }
    }
}

// The floor of every tile of the bin: its farthest stored key (the background's -inf until
// all 64 pixels are drawn), the bound rasterTriangle<true> tests first.
TESSERA_FORCEINLINE void computeTileFloors(const RasterBinJob& job, int tiles) {
    for (int tile = 0; tile < tiles; ++tile) {
        const double* depth = job.scratchDepth + tile * kTilePixels;
        vdoublex m = vdoublex::loadu(depth);
        for (int g = 1; g < kGroups; ++g) m = min(m, vdoublex::loadu(depth + g * kLanes));
        alignas(64) double lanes[kLanes];
        storeu(lanes, m);
        double floor = lanes[0];
        for (int l = 1; l < kLanes; ++l) floor = lanes[l] < floor ? lanes[l] : floor;
        job.scratchTileFloor[tile] = floor;
    }
}

// Fragments into the scratch. A fragment is a small triangle's one covered pixel: its key
// already clamped, so the depth test and the tie rule are all that is left.
TESSERA_FORCEINLINE void drawFragments(const RasterBinJob& job, const PixelFragment* data, uint32_t count, int tilesX) {
    const RectPx& bin = job.binRect;
    for (uint32_t n = 0; n < count; ++n) {
        // As an integer address: past the span's end a prefetch is harmless, pointer
        // arithmetic is not.
        __builtin_prefetch(reinterpret_cast<const void*>(reinterpret_cast<uintptr_t>(data + n) +
                                                         kFragmentPrefetchAhead * sizeof(PixelFragment)));
        const PixelFragment& f = data[n];
        const int i = tileMajorIndex(f.x - bin.x0, f.y - bin.y0, tilesX);
        const double old = job.scratchDepth[i];
        if (f.key > old || (f.key == old && winsTie(f.instId, f.primId, job.scratchInst[i], job.scratchPrim[i]))) {
            job.scratchDepth[i] = f.key;
            job.scratchInst[i] = f.instId;
            job.scratchPrim[i] = f.primId;
        }
    }
}

// Of the candidates c[0, n) (n <= kLanes), those that may show, their positions appended
// to `kept` in order, their count returned. A candidate's fragments and pixels lie in its
// box, and every key its setup can give is at most the records kernel's keyMax: 1 / min w,
// or max -z = -(min z) orthographic, from the least w or z the classifier stored (the
// conversion to double is exact and min commutes with it: the same bits). Stored keys only
// grow. So where every pixel of the box already holds a key above that bound, nothing of
// the triangle can be drawn (a tie needs equal keys), and it is dropped unset-up: exact.
uint32_t keepCandidates(const RasterBinJob& job, bool perspective, const BackFaceCandidate* c, uint32_t n,
                        int tilesX, uint32_t* kept) {
    // The candidates' four words as rows (lanes past n read the first again): filled lane by
    // lane into arrays, the vector loads of those stalled on their store forwarding (perf).
    static_assert(sizeof(BackFaceCandidate) == 4 * sizeof(float));
    const vintx lane(step);
    const vmaskx valid = lane < vintx(int32_t(n));
    vfloatx row[4];
    gatherRows4<4>(reinterpret_cast<const float*>(c), select(valid, lane, vintx(zero)), row[0], row[1], row[2], row[3]);
    const vintx position = asInt(row[0]);
    const vintx corner = asInt(row[2]), size = asInt(row[3]);  // x0 | y0 << 16, width | height << 8
    const vintx x0 = (corner & vintx(0xFFFF)) - vintx(job.binRect.x0);  // from the bin's first pixel
    const vintx y0 = srl(corner, 16) - vintx(job.binRect.y0);
    const vintx width = size & vintx(0xFF), height = srl(size, 8) & vintx(0xFF);
    const vintx pixels = width * height;
    const vdoublex least = toDouble(row[1]);
    alignas(64) double bound[kLanes];
    storeu(bound, perspective ? vdoublex(1.0) / least : least * vdoublex(-1.0));
    // First the tile floors (the farthest key of each tile, computed before the candidates:
    // keys only grow, so a floor stays a lower bound): a box in one tile whose floor is above
    // the bound is hidden without its pixels, as most are behind a closed mesh's front.
    uint32_t hidden = movemask(valid), walking = hidden;
    alignas(64) int32_t at[kLanes];
    const vmaskx oneTile = ((x0 >> 3) == ((x0 + width - vintx(1)) >> 3)) & ((y0 >> 3) == ((y0 + height - vintx(1)) >> 3));
    store(at, (y0 >> 3) * vintx(tilesX) + (x0 >> 3));
    for (uint32_t bits = walking & movemask(oneTile); bits != 0; bits &= bits - 1) {
        const int l = __builtin_ctz(bits);
        walking &= ~(uint32_t(job.scratchTileFloor[at[l]] > bound[l]) << l);
    }
    // The others' pixels row by row, a lane dropping out at its first pixel that may show.
    vintx dx(zero), dy(zero);
    for (int i = 0; i < int(kSmallBoxPixels); ++i) {
        const uint32_t live = walking & movemask(vintx(i) < pixels);
        if (live == 0) break;
        const vintx x = x0 + dx, y = y0 + dy;
        const vintx tile = (y >> 3) * vintx(tilesX) + (x >> 3);  // tileMajorIndex, kTileSize 8
        store(at, (tile << 6) + ((y & vintx(7)) << 3) + (x & vintx(7)));
        // Lane by lane (the lanes' loads in a vector would stall likewise): a live lane
        // stays hidden where its pixel's key is above its bound.
        uint32_t shows = 0;
        for (uint32_t bits = live; bits != 0; bits &= bits - 1) {
            const int l = __builtin_ctz(bits);
            shows |= uint32_t(!(job.scratchDepth[at[l]] > bound[l])) << l;
        }
        hidden &= ~shows;
        walking &= ~shows;
        dx = dx + vintx(1);
        const vmaskx wrap = dx == width;
        dx = select(wrap, vintx(zero), dx);
        dy = select(wrap, dy + vintx(1), dy);
    }
    alignas(64) int32_t positions[kLanes];
    store(positions, position);
    uint32_t count = 0;
    for (uint32_t bits = movemask(valid) & ~hidden; bits != 0; bits &= bits - 1)
        kept[count++] = uint32_t(positions[__builtin_ctz(bits)]);
    return count;
}
static_assert(kTileSize == 8, "keepCandidates computes tileMajorIndex with shifts");

// The candidates of the bin (RasterBinJob): each span's that may show set up by the records
// kernel of this ISA, then drawn as any fragments and records are.
void drawCandidates(const RasterBinJob& job, int tiles, int tilesX, const GroupOffsets& o) {
    computeTileFloors(job, tiles);
    uint32_t setUp = 0;
    for (uint32_t s = 0; s < job.candidateSpans; ++s) {
        const CandidateSpan& span = job.candidates[s];
        uint32_t kept = 0;
        for (uint32_t first = 0; first < span.count; first += uint32_t(kLanes)) {
            const uint32_t n = span.count - first < uint32_t(kLanes) ? span.count - first : uint32_t(kLanes);
            kept += keepCandidates(job, span.source->perspective, span.data + first, n, tilesX,
                                   job.candidateTriangles + kept);
        }
        if (kept == 0) continue;
        SetupRecordsJob r = *span.source;
        r.triangles = job.candidateTriangles;
        r.count = kept;
        r.out = job.candidateRecords;
        uint32_t fragmentCount = 0;
        r.fragments = job.candidateFragments;
        r.fragmentCount = &fragmentCount;
        const uint32_t records = setupRecords(r);
        drawFragments(job, job.candidateFragments, fragmentCount, tilesX);
        for (uint32_t i = 0; i < records; ++i) rasterTriangle<false>(job, job.candidateRecords[i], tilesX, o);
        setUp += kept;
    }
    if (job.candidatesSetUp) *job.candidatesSetUp = setUp;
}

// dst[0, n) = src[0, n), 32-bit words: streamed by whole vectors where dst is vector-aligned,
// else (and for the tail) ordinary stores.
TESSERA_FORCEINLINE void streamRow(float* dst, const float* src, int n) {
    int i = 0;
    if ((reinterpret_cast<uintptr_t>(dst) & (sizeof(float) * kLanes - 1)) == 0)
        for (; i + kLanes <= n; i += kLanes) stream(dst + i, vfloatx::load(src + i));
    for (; i < n; ++i) dst[i] = src[i];
}

void rasterBin(const RasterBinJob& job) {
    const RectPx& bin = job.binRect;
    const int tilesX = (bin.x1 - bin.x0 + kTileSize - 1) / kTileSize;
    const int tilesY = (bin.y1 - bin.y0 + kTileSize - 1) / kTileSize;
    const int scratchPixels = tilesX * tilesY * kTilePixels;
    // Clear: background everywhere (kBackgroundDepthKey, kNoId).
    for (int i = 0; i < scratchPixels; i += kLanes) {
        storeu(job.scratchDepth + i, vdoublex(-__builtin_inf()));
        storeu(reinterpret_cast<int32_t*>(job.scratchInst) + i, vintx(-1));
        storeu(reinterpret_cast<int32_t*>(job.scratchPrim) + i, vintx(-1));
    }
    const GroupOffsets o = makeOffsets();

    // The records were written by the front end long before (a dense frame's are tens of
    // MB): fetch a few ahead, every cache line of each (112 bytes: two or three).
    const auto prefetch = [](const SetupTriangle* const* list, uint32_t count, uint32_t n) {
        if (n + kPrefetchAhead < count) {
            const char* ahead = reinterpret_cast<const char*>(list[n + kPrefetchAhead]);
            __builtin_prefetch(ahead);
            __builtin_prefetch(ahead + 64);
            __builtin_prefetch(ahead + sizeof(SetupTriangle) - 1);
        }
    };
    for (uint32_t n = 0; n < job.triangleCount; ++n) {
        prefetch(job.triangles, job.triangleCount, n);
        rasterTriangle<false>(job, *job.triangles[n], tilesX, o);
    }
    // The fragments, before the candidates and the deferred triangles, which the keys they
    // store may hide.
    for (uint32_t s = 0; s < job.fragmentSpans; ++s) drawFragments(job, job.fragments[s].data, job.fragments[s].count, tilesX);
    if (job.candidateSpans > 0) drawCandidates(job, tilesX * tilesY, tilesX, o);
    if (job.deferredCount > 0) {
        computeTileFloors(job, tilesX * tilesY);
        for (uint32_t n = 0; n < job.deferredCount; ++n) {
            prefetch(job.deferred, job.deferredCount, n);
            rasterTriangle<true>(job, *job.deferred[n], tilesX, o);
        }
    }
    // Copy out, image row by image row: the bin's tile rows gathered into one contiguous row
    // segment (in L1), then streamed to the visibility buffer, which is not read again while
    // the bin is hot (shading reads the scratch, shade_isa.cpp): no read for ownership of
    // the VB's lines, the largest cost of a bin with one big triangle (perf, Triangle.gltf).
    // Where a row segment is not vector-aligned (an image width not a multiple of 16), or
    // at its unaligned tail, ordinary stores. Streaming moves bits only (doubles and ids
    // as float lanes), so the buffer is the same either way.
    // (The pointers in locals: the stores could alias `job`, forcing reloads.)
    double* const depthKey = job.depthKey;
    uint32_t* const instId = job.instId;
    uint32_t* const primId = job.primId;
    const double* const scratchDepth = job.scratchDepth;
    const uint32_t* const scratchInst = job.scratchInst;
    const uint32_t* const scratchPrim = job.scratchPrim;
    const size_t stride = size_t(job.stride);
    // A bin row goes in pieces of up to 8 tiles (64 pixels; bins may be larger).
    constexpr int kPieceTiles = 8;
    alignas(64) double rowDepth[kPieceTiles * kTileSize];
    alignas(64) uint32_t rowInst[kPieceTiles * kTileSize], rowPrim[kPieceTiles * kTileSize];
    for (int y = bin.y0; y < bin.y1; ++y) {
        for (int piece = 0; piece < tilesX; piece += kPieceTiles) {
            const int tiles = tilesX - piece < kPieceTiles ? tilesX - piece : kPieceTiles;
            for (int t = 0; t < tiles; ++t) {
                const int src = tileMajorIndex((piece + t) * kTileSize, y - bin.y0, tilesX);
                if (depthKey) std::memcpy(rowDepth + t * kTileSize, scratchDepth + src, kTileSize * sizeof(double));
                std::memcpy(rowInst + t * kTileSize, scratchInst + src, kTileSize * sizeof(uint32_t));
                std::memcpy(rowPrim + t * kTileSize, scratchPrim + src, kTileSize * sizeof(uint32_t));
            }
            const int x = bin.x0 + piece * kTileSize;
            const int n = (bin.x1 - x) < tiles * kTileSize ? bin.x1 - x : tiles * kTileSize;
            const size_t dst = size_t(y) * stride + size_t(x);
            if (depthKey)
                streamRow(reinterpret_cast<float*>(depthKey + dst), reinterpret_cast<const float*>(rowDepth), 2 * n);
            streamRow(reinterpret_cast<float*>(instId + dst), reinterpret_cast<const float*>(rowInst), n);
            streamRow(reinterpret_cast<float*>(primId + dst), reinterpret_cast<const float*>(rowPrim), n);
        }
    }
    simd::streamFence();
}

}  // namespace

const KernelTable& kernelTable() {
    static constexpr KernelTable kTable{kThisIsa, &rasterBin, &shadeBin, &transformPositions,
                                         &classifySetup, &setupRecords, &facingTriangles};
    return kTable;
}

}  // namespace tessera::TESSERA_ISA_NS
