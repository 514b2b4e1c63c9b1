// SPDX-License-Identifier: Apache-2.0
//
// setup_isa.cpp — stages 2-3 kernel, compiled once per ISA: the cheap, exact decisions of
// assembly and setup for kLanes triangles per vector, straight from the index list and
// stage 1's per-vertex outcodes and snapped positions. A dense mesh's triangles are mostly
// back faces or a pixel or smaller, and most of the small ones cover no pixel centre;
// deciding all of that here, in vector lanes, keeps them off the scalar front end
// (front_end.cpp) and out of memory. A lane the kernel cannot decide exactly in 32-bit
// lanes (a vertex to clip or not snappable, an edge span of 128 px or more) is left to the
// scalar path, so no decision ever differs from the scalar front end's. Called
// by the front end on a batch of its chunk, any worker thread.
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>

#include "core/clip.h"
#include "core/facing.h"
#include "core/kernels.h"
#include "simd/simd.h"

namespace tessera::TESSERA_ISA_NS {

namespace {

// Edge spans below this many subpixels (128 px) keep every quantity below exact in int32:
// the doubled area's two products are below 2^30 each, and so are the two terms of an edge
// value at a pixel centre of the box (coefficient and offset both below 2^15).
constexpr int kSpanBits = 15;

// Edge a -> b at pixel centres (px, py), minus the top-left bias (makeEdge in
// triangle_setup.cpp): the same sign as its int64 value a*px + b*py + c, as an exact identity.
struct EdgeLanes {
    vintx a, b, ax, ay, bias;
};

TESSERA_FORCEINLINE EdgeLanes makeEdge(vintx ax, vintx ay, vintx bx, vintx by) {
    EdgeLanes e{ay - by, bx - ax, ax, ay, vintx(1)};
    // Top edge: horizontal, running in +x. Left edge: running in -y. Neither: bias 1.
    const vmaskx topOrLeft = ((ay == by) & (bx > ax)) | (by < ay);
    e.bias = select(topOrLeft, vintx(zero), vintx(1));
    return e;
}

TESSERA_FORCEINLINE vintx edgeAt(const EdgeLanes& e, vintx px, vintx py) {
    return e.a * (px - e.ax) + e.b * (py - e.ay) - e.bias;
}

TESSERA_FORCEINLINE vintx min3(vintx a, vintx b, vintx c) { return min(min(a, b), c); }
TESSERA_FORCEINLINE vintx max3(vintx a, vintx b, vintx c) { return max(max(a, b), c); }

// Twice the signed area of the snapped triangle, exact in int32 for spans below 2^kSpanBits
// (snappedArea2 in snap.h): negative is counter-clockwise on screen.
TESSERA_FORCEINLINE vintx doubledArea(const vintx x[3], const vintx y[3]) {
    return (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
}

// Box of pixel centres (x*256 + 128) in [min, max] of the three vertices, as
// setupSnappedTriangle floors it (an arithmetic shift is floor division by 256), clipped to
// the viewport: [x0, x1) x [y0, y1).
struct BoxLanes {
    vintx x0, y0, x1, y1;
};
TESSERA_FORCEINLINE BoxLanes centreBox(const vintx x[3], const vintx y[3], int width, int height) {
    const vintx minX = min3(x[0], x[1], x[2]), maxX = max3(x[0], x[1], x[2]);
    const vintx minY = min3(y[0], y[1], y[2]), maxY = max3(y[0], y[1], y[2]);
    return {max((minX + vintx(kSubpixelScale / 2 - 1)) >> kSubpixelBits, vintx(zero)),
            max((minY + vintx(kSubpixelScale / 2 - 1)) >> kSubpixelBits, vintx(zero)),
            min(((maxX - vintx(kSubpixelScale / 2)) >> kSubpixelBits) + vintx(1), vintx(width)),
            min(((maxY - vintx(kSubpixelScale / 2)) >> kSubpixelBits) + vintx(1), vintx(height))};
}

// The centres of each lane's box, row-major, one per step (mayCoverACentre's order), and
// whether the lane's triangle covers the current one: the walk of the small boxes that the
// classifier and the records kernel make.
struct CentreWalk {
    vintx px, py, rowStartFx, rowEndFx;
    explicit CentreWalk(const BoxLanes& box)
        : px((box.x0 << kSubpixelBits) + vintx(kSubpixelScale / 2)),
          py((box.y0 << kSubpixelBits) + vintx(kSubpixelScale / 2)),
          rowStartFx(px),
          rowEndFx(box.x1 << kSubpixelBits) {}
    // Inside means no edge value is negative: OR keeps any sign bit.
    vmaskx covers(const EdgeLanes& e0, const EdgeLanes& e1, const EdgeLanes& e2) const {
        return (edgeAt(e0, px, py) | edgeAt(e1, px, py) | edgeAt(e2, px, py)) >= vintx(zero);
    }
    void next() {
        px = px + vintx(kSubpixelScale);
        const vmaskx wrap = px > rowEndFx;
        px = select(wrap, rowStartFx, px);
        py = select(wrap, py + vintx(kSubpixelScale), py);
    }
};

TESSERA_FORCEINLINE vmaskx anyBit(vintx v, uint32_t bits) { return (v & vintx(int32_t(bits))) != vintx(zero); }

// An edge between two vertices beyond the exactness limit that may cross the view: both
// ends beyond the limit and not beyond one common side (front_end.cpp says why).
TESSERA_FORCEINLINE vmaskx farEdgeMayCrossView(vintx a, vintx b) {
    constexpr uint32_t kSides = kOutRight | kOutLeft | kOutTop | kOutBottom;
    const vintx both = a & b;
    return anyBit(both, kOutBeyondLimit) & ~anyBit(both, kSides);
}

// The kLanes triangles first + lane (lanes at or past `count` read triangle `first` again
// and are not reported). The rules and their order are the scalar front end's.
// kCandidates: job.candidates is set. A copy each, so that the single-sided draws' groups pay
// nothing for the candidates (callgrind, the dragon: 2% more of this kernel's instructions
// with the tests in every group). kOutcodes: !job.noOutcodes. A draw wholly inside the view
// volume (MetalRough's spheres, the dragon, the bunny) has no outcode to read, and its copy
// none of the rejects and clip tests that only outcodes can set.
template <bool kCandidates, bool kOutcodes>
void classifyGroup(const SetupClassifyJob& job, uint32_t first, uint32_t count) {
    const vmaskx valid = vintx(step) < vintx(int32_t(count));
    // The indices are contiguous: plain loads and shuffles, not three gathers (gathers are
    // what this kernel waits on, and these would head every dependency chain). The draw's
    // last, partial vector goes lane by lane, never reading past the index list.
    const uint32_t* tri = job.indices + size_t(first) * 3;
    vintx v[3];
    if (count >= uint32_t(kLanes)) {
        vfloatx f[3];
        loadDeinterleave3(reinterpret_cast<const float*>(tri), f[0], f[1], f[2]);
        for (int k = 0; k < 3; ++k) v[k] = asInt(f[k]);
    } else {
        alignas(64) int32_t index[3][kLanes];
        for (int l = 0; l < kLanes; ++l) {
            const uint32_t* t = uint32_t(l) < count ? tri + 3 * l : tri;
            for (int k = 0; k < 3; ++k) index[k][l] = int32_t(t[k]);
        }
        for (int k = 0; k < 3; ++k) v[k] = vintx::load(index[k]);
    }
    const int32_t* xy = &job.snapped->x;
    vintx x[3], y[3];
    for (int k = 0; k < 3; ++k)
        gatherPairs(xy, v[k], x[k], y[k]);  // (0, 0) where the vertex is unsnappable: unused

    // Stage 2's rejects that need no setup: a repeated vertex, all three vertices beyond
    // one frustum plane, an edge beyond the exactness limit that may cross the view.
    const vmaskx repeated = (v[0] == v[1]) | (v[1] == v[2]) | (v[0] == v[2]);
    vmaskx outside(false), refused(false), unsnappable(false), clip(false);
    if constexpr (kOutcodes) {
        const int32_t* outcodes = reinterpret_cast<const int32_t*>(job.outcode);
        vintx o[3];
        for (int k = 0; k < 3; ++k) o[k] = gather(outcodes, v[k]);
        outside = anyBit(o[0] & o[1] & o[2], kRejectMask);
        refused = farEdgeMayCrossView(o[0], o[1]) | farEdgeMayCrossView(o[1], o[2]) | farEdgeMayCrossView(o[2], o[0]);
        const vintx anyOut = o[0] | o[1] | o[2];
        unsnappable = anyBit(anyOut, kOutUnsnappable);
        clip = anyBit(anyOut, kClipMask);
    }

    const vintx minX = min3(x[0], x[1], x[2]), maxX = max3(x[0], x[1], x[2]);
    const vintx minY = min3(y[0], y[1], y[2]), maxY = max3(y[0], y[1], y[2]);
    // Spans as unsigned: one that wraps past 2^31 stays out of range, as it must.
    const vmaskx inRange = (srl(maxX - minX, kSpanBits) | srl(maxY - minY, kSpanBits)) == vintx(zero);

    // Facing (facing.h): the sign of the doubled snapped area, exact within range; negative
    // is a front face unless the node is mirrored.
    const vintx area2 = doubledArea(x, y);
    const vmaskx degenerate = area2 == vintx(zero);
    const vmaskx ccw = area2 < vintx(zero);
    const vmaskx back = ~degenerate & (job.mirrored ? ccw : ~ccw);
    const vmaskx culled = job.cullBackFaces ? back : vmaskx(false);

    // The lanes that reach setup in the scalar front end's order: not rejected by stage 2,
    // snappable, in range, not degenerate or culled, and needing no clipping.
    const vmaskx early = repeated | outside | refused;
    const vmaskx scalar = ~early & (unsnappable | ~inRange);
    const vmaskx faced = ~early & ~scalar;  // facing decided here
    const vmaskx toSetup = faced & ~degenerate & ~culled & ~clip;
    const vmaskx toScalar = scalar | (faced & ~degenerate & ~culled & clip);
    // The counted drops. The masks are disjoint but for the refused lanes, which a
    // repeated vertex or a trivial reject (stage 2's earlier rules) turn into uncounted drops.
    SetupClassifyResult& r = *job.result;
    r.refused += uint32_t(popcount(valid & refused & ~repeated & ~outside));
    r.culledBack += uint32_t(popcount(valid & faced & ~degenerate & culled));
    // A group with nothing to set up or hand on (a run of back faces, most often) is done:
    // what follows would only find that.
    if (none(valid & (toSetup | toScalar))) return;

    const BoxLanes box = centreBox(x, y, job.width, job.height);
    const vintx bx0 = box.x0, by0 = box.y0, bx1 = box.x1, by1 = box.y1;
    const vmaskx empty = (bx1 <= bx0) | (by1 <= by0);
    const vintx boxPixels = (bx1 - bx0) * (by1 - by0);  // < 2^15 within range
    const vmaskx small = ~empty & (boxPixels <= vintx(int32_t(kSmallBoxPixels)));

    // Clockwise order, as setup orders the edges: swap 1 and 2 where the area is negative.
    const vintx x1 = select(ccw, x[2], x[1]), y1 = select(ccw, y[2], y[1]);
    const vintx x2 = select(ccw, x[1], x[2]), y2 = select(ccw, y[1], y[2]);
    const EdgeLanes e0 = makeEdge(x[0], y[0], x1, y1);
    const EdgeLanes e1 = makeEdge(x1, y1, x2, y2);
    const EdgeLanes e2 = makeEdge(x2, y2, x[0], y[0]);

    // Walk the small boxes centre by centre until one is covered.
    vmaskx covered(false);
    const vmaskx walk = toSetup & small;
    CentreWalk centre(box);
    for (int32_t i = 0; i < int32_t(kSmallBoxPixels); ++i, centre.next()) {
        const vmaskx live = walk & ~covered & (vintx(i) < boxPixels);
        if (none(live)) break;
        covered |= live & centre.covers(e0, e1, e2);
    }

    // The survivors in lane order, and the drops for want of a covered centre.
    const vmaskx keep = valid & (toScalar | (toSetup & ~empty & ~(walk & ~covered)));
    const uint32_t scalarBits = movemask(toScalar);
    const uint32_t keepBits = movemask(keep);
    const uint32_t backBits = job.facing ? movemask(back) : 0u;
    // Back faces that may become fragments, their box in one bin: candidates (kernels.h),
    // for raster to set up only where nothing drawn before hides them.
    uint32_t candidateBits = 0;
    if constexpr (kCandidates) {
        const int s = job.binShift;
        const vmaskx oneBin = ((bx0 >> s) == ((bx1 - vintx(1)) >> s)) & ((by0 >> s) == ((by1 - vintx(1)) >> s));
        candidateBits = movemask(back & walk & covered & oneBin) & keepBits;
    }
    const uint32_t survivorBits = keepBits & ~candidateBits;
    // The lanes' vertex numbers, for the candidates' depth reads and the survivors' clip-row
    // prefetches below: stored once, where either needs them.
    alignas(64) int32_t vertex[3][kLanes];
    if (candidateBits || (job.clip && survivorBits))
        for (int k = 0; k < 3; ++k) store(vertex[k], v[k]);
    if (candidateBits) {
        // Each record's last two words as BackFaceCandidate lays them out (little-endian):
        // x0 | y0 << 16, and width | height << 8 with the unused half zero (a small box's
        // sides are at most kSmallBoxPixels). Stored as four words, not field by field.
        static_assert(offsetof(BackFaceCandidate, x0) == 8 && offsetof(BackFaceCandidate, y0) == 10 &&
                      offsetof(BackFaceCandidate, width) == 12 && offsetof(BackFaceCandidate, height) == 13 &&
                      offsetof(BackFaceCandidate, unused) == 14 && kSmallBoxPixels < 256);
        alignas(64) int32_t boxWords[2][kLanes];
        store(boxWords[0], bx0 | (by0 << 16));
        store(boxWords[1], (bx1 - bx0) | ((by1 - by0) << 8));
        // The least w (or z) read here, where the triangle's indices are at hand: in raster,
        // long after, these rows were cache misses, the test's largest cost (MetalRough).
        // By the candidates' own loads, not three gathers over every lane: the same time on
        // the EPYC VM (6 alternating pairs), and gathers are slow on Intel cores under the
        // GDS microcode (simd/avx512/vfloat16.h).
        const float* depth = job.candidateDepth;
        for (uint32_t bits = candidateBits; bits != 0; bits &= bits - 1) {
            const int l = __builtin_ctz(bits);
            const uint32_t position = first + uint32_t(l);
            const float d0 = depth[4 * size_t(uint32_t(vertex[0][l]))], d1 = depth[4 * size_t(uint32_t(vertex[1][l]))],
                        d2 = depth[4 * size_t(uint32_t(vertex[2][l]))];
            // Two minss steps (a < b ? a : b each), the nested choice's value in every case:
            // written as that choice, GCC branched on the data (bench/performance_log.md).
            const float near01 = d0 < d1 ? d0 : d1;
            const float nearest = near01 < d2 ? near01 : d2;
            const uint32_t record[4] = {position, std::bit_cast<uint32_t>(nearest), uint32_t(boxWords[0][l]),
                                        uint32_t(boxWords[1][l])};
            std::memcpy(&job.candidates[r.candidates++], record, sizeof(record));
            if (job.facing) job.facing[job.primIds ? job.primIds[position] : position] = uint8_t(Facing::Back);
        }
    }
    // The survivors left-packed in lane order. compressStore writes a whole vector: at most
    // `count` rounded up to kLanes entries in all, within the room kernels.h asks for.
    if (survivorBits) {
        const vintx entry = (vintx(int32_t(first)) + vintx(step)) |
                            select(toScalar, vintx(int32_t(kSurvivorScalar)), vintx(zero));
        r.survivors += uint32_t(compressStore(reinterpret_cast<int32_t*>(job.survivor + r.survivors), entry,
                                              vmaskx::fromBits(survivorBits)));
    }
    if (job.facing) {
        for (uint32_t bits = survivorBits & ~scalarBits; bits != 0; bits &= bits - 1) {
            const int l = __builtin_ctz(bits);
            const uint32_t position = first + uint32_t(l);
            job.facing[job.primIds ? job.primIds[position] : position] =
                uint8_t((backBits >> l) & 1u ? Facing::Back : Facing::Front);
        }
    }
    if (job.clip) {  // the records kernel's clip rows (kernels.h)
        for (uint32_t bits = survivorBits; bits != 0; bits &= bits - 1) {
            const int l = __builtin_ctz(bits);
            for (int k = 0; k < 3; ++k) __builtin_prefetch(job.clip + 4 * size_t(uint32_t(vertex[k][l])));
        }
    }
    r.noCentre += uint32_t(popcount(valid & walk & ~covered));
}

template <bool kCandidates, bool kOutcodes>
void classifyGroups(const SetupClassifyJob& job) {
    for (uint32_t done = 0; done < job.count; done += uint32_t(kLanes))
        classifyGroup<kCandidates, kOutcodes>(job, job.first + done, job.count - done);
}

}  // namespace

void classifySetup(const SetupClassifyJob& job) {
    *job.result = SetupClassifyResult{};
    if (job.candidates) {
        job.noOutcodes ? classifyGroups<true, false>(job) : classifyGroups<true, true>(job);
    } else {
        job.noOutcodes ? classifyGroups<false, false>(job) : classifyGroups<false, true>(job);
    }
}

namespace {

// glm's cross and dot, operation for operation (no FMA: -ffp-contract=off), so the bits are
// those of depthPlaneOf's glm expressions (triangle_setup.cpp).
struct dvec3x {
    vdoublex x, y, z;
};
TESSERA_FORCEINLINE dvec3x crossGlm(const dvec3x& a, const dvec3x& b) {
    return {a.y * b.z - b.y * a.z, a.z * b.x - b.z * a.x, a.x * b.y - b.x * a.y};
}
TESSERA_FORCEINLINE vdoublex dotGlm(const dvec3x& a, const dvec3x& b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
TESSERA_FORCEINLINE vmaskx finite(vdoublex v) { return abs(v) < vdoublex(__builtin_inf()); }

// The records of the kLanes triangles job.triangles[first + lane] (lanes at or past `count`
// repeat the first), appended at out[written]: setupSnappedTriangle's edges and box and
// depthPlaneOf's plane with the front end's key bounds, bit for bit; an edge-on plane drops
// the triangle, as the scalar front end does.
void setupGroup(const SetupRecordsJob& job, uint32_t first, uint32_t count, uint32_t& written) {
    const vintx lane(step);
    const vmaskx valid = lane < vintx(int32_t(count));
    alignas(64) int32_t triBuf[kLanes];
    if (count >= uint32_t(kLanes)) {  // a whole group: one load (a run holds no kSurvivorScalar entry)
        store(triBuf, vintx::loadu(reinterpret_cast<const int32_t*>(job.triangles + first)));
    } else {
        for (int l = 0; l < kLanes; ++l)
            triBuf[l] = int32_t(job.triangles[first + (uint32_t(l) < count ? uint32_t(l) : 0u)]);
    }
    // The triangles are in order: the group's last valid lane has the highest.
    const uint32_t lastTri = job.triangles[first + (count < uint32_t(kLanes) ? count : uint32_t(kLanes)) - 1];
    const vintx tri = vintx::load(triBuf);
    const vintx tri3 = tri * vintx(3);
    // Each lane's three indices: one row load, where the fourth word it also reads is
    // still in the list (the index gathers were most of this kernel's wait on the 4M
    // height field, perf); else gathers.
    vintx index[3];
    if (size_t(lastTri) * 3 + 3 < job.indexCount) {
        vfloatx row[4];
        gatherRows4<1>(reinterpret_cast<const float*>(job.indices), tri3, row[0], row[1], row[2], row[3]);
        for (int k = 0; k < 3; ++k) index[k] = asInt(row[k]);
    } else {
        for (int k = 0; k < 3; ++k) index[k] = gather(reinterpret_cast<const int32_t*>(job.indices), tri3 + vintx(k));
    }
    const int32_t* xy = &job.snapped->x;
    vintx x[3], y[3];
    dvec3x r[3];  // (x, y, w) of each clip-space vertex, in double
    vdoublex z[3] = {vdoublex(0.0), vdoublex(0.0), vdoublex(0.0)};  // orthographic only
    for (int k = 0; k < 3; ++k) {
        const vintx v = index[k];
        gatherPairs(xy, v, x[k], y[k]);
        vfloatx cx, cy, cz, cw;
        gatherRows4<4>(job.clip, v, cx, cy, cz, cw);  // one row of x y z w a vertex
        r[k] = {toDouble(cx), toDouble(cy), toDouble(cw)};
        if (!job.perspective) z[k] = toDouble(cz);
    }

    // Edges of the clockwise order (swap 1 and 2 where the snapped area is negative), as
    // the classifier's makeEdge builds them: a, b and the top-left bias here, c from them
    // in int64 below.
    const vmaskx ccw = doubledArea(x, y) < vintx(zero);
    const vintx ex[3] = {x[0], select(ccw, x[2], x[1]), select(ccw, x[1], x[2])};
    const vintx ey[3] = {y[0], select(ccw, y[2], y[1]), select(ccw, y[1], y[2])};
    alignas(64) int32_t edgeA[3][kLanes], edgeB[3][kLanes], edgeX[3][kLanes], edgeY[3][kLanes], bias[3][kLanes];
    EdgeLanes edges[3];
    for (int k = 0; k < 3; ++k) {
        const EdgeLanes& e = edges[k] = makeEdge(ex[k], ey[k], ex[(k + 1) % 3], ey[(k + 1) % 3]);
        store(edgeA[k], e.a);
        store(edgeB[k], e.b);
        store(edgeX[k], e.ax);
        store(edgeY[k], e.ay);
        store(bias[k], e.bias);
    }
    const BoxLanes centres = centreBox(x, y, job.width, job.height);
    alignas(64) int32_t box[4][kLanes];
    store(box[0], centres.x0);
    store(box[1], centres.y0);
    store(box[2], centres.x1);
    store(box[3], centres.y1);

    // depthPlaneOf: Cramer's rule over the rows (x_i, y_i, w_i), in glm's operation order.
    const vdoublex det = dotGlm(r[0], crossGlm(r[1], r[2]));
    const dvec3x colX{r[0].x, r[1].x, r[2].x}, colY{r[0].y, r[1].y, r[2].y}, colW{r[0].z, r[1].z, r[2].z};
    // One divide, then products: depthPlaneOf says why.
    const vdoublex invDet = vdoublex(1.0) / det;
    vdoublex a, b, c;
    if (job.perspective) {
        const dvec3x yw = crossGlm(colY, colW);
        a = (yw.x + yw.y + yw.z) * invDet;
        b = dotGlm(colX, dvec3x{colW.z - colW.y, colW.x - colW.z, colW.y - colW.x}) * invDet;
        c = dotGlm(colX, dvec3x{colY.y - colY.z, colY.z - colY.x, colY.x - colY.y}) * invDet;
    } else {
        // -z as a negation (times -1 is exact and keeps the sign of a zero).
        const vdoublex minus(-1.0);
        const dvec3x rhs{z[0] * minus, z[1] * minus, z[2] * minus};
        a = dotGlm(rhs, crossGlm(colY, colW)) * invDet;
        b = dotGlm(colX, crossGlm(rhs, colW)) * invDet;
        c = dotGlm(colX, crossGlm(colY, rhs)) * invDet;
    }
    const vdoublex kx = a * vdoublex(2.0 / double(job.width));
    const vdoublex ky = b * vdoublex(-2.0 / double(job.height));
    const vdoublex k0 = c - a + b;
    const vmaskx ok = valid & (abs(det) > vdoublex(0.0)) & finite(det) & finite(kx) & finite(ky) & finite(k0);
    // The key bounds: std::min and std::max over (k0, k1, k2), the first extreme winning,
    // which is what minpd(next, current) and maxpd(next, current) pick. In perspective the
    // keys are 1 / w with every w > 0 (a vertex with w <= 0 is unsnappable and clipped):
    // a correctly rounded 1 / w falls as w grows, so the bounds are 1 / max w and 1 / min w,
    // the same bits in two divides instead of three (double divides do not pipeline: they
    // were a third of this kernel's time).
    vdoublex keyMin, keyMax;
    if (job.perspective) {
        keyMin = vdoublex(1.0) / max(r[2].z, max(r[1].z, r[0].z));
        keyMax = vdoublex(1.0) / min(r[2].z, min(r[1].z, r[0].z));
    } else {
        vdoublex key[3];
        for (int k = 0; k < 3; ++k) key[k] = z[k] * vdoublex(-1.0);
        keyMin = min(key[2], min(key[1], key[0]));
        keyMax = max(key[2], max(key[1], key[0]));
    }
    alignas(64) double plane[5][kLanes];
    storeu(plane[0], k0);
    storeu(plane[1], kx);
    storeu(plane[2], ky);
    storeu(plane[3], keyMin);
    storeu(plane[4], keyMax);

    // Pixel fragments: the lanes whose small box has at most two covered centres (none is
    // possible only for triangles the classifier would have dropped), found by its walk,
    // and their keys by depthKeyAt's steps in its order (tile base, x step, y step, clamp;
    // tiles at multiples of kTileSize).
    uint32_t fragmentBits = 0;
    alignas(64) int32_t fragmentX[kMaxPixelFragments][kLanes], fragmentY[kMaxPixelFragments][kLanes];
    alignas(64) int32_t fragmentCount[kLanes];
    alignas(64) double fragmentKey[kMaxPixelFragments][kLanes];
    if (job.fragments) {
        // The int32 walk is exact for spans below 2^kSpanBits, which every triangle the
        // classifier keeps has; any other stays a record.
        const vintx spanX = max3(x[0], x[1], x[2]) - min3(x[0], x[1], x[2]);
        const vintx spanY = max3(y[0], y[1], y[2]) - min3(y[0], y[1], y[2]);
        const vmaskx inRange = (srl(spanX, kSpanBits) | srl(spanY, kSpanBits)) == vintx(zero);
        const vintx boxPixels = (centres.x1 - centres.x0) * (centres.y1 - centres.y0);
        const vmaskx walk = ok & inRange & (boxPixels <= vintx(int32_t(kSmallBoxPixels)));
        vintx count(zero), hitX[kMaxPixelFragments], hitY[kMaxPixelFragments];
        for (int j = 0; j < kMaxPixelFragments; ++j) hitX[j] = hitY[j] = vintx(zero);
        CentreWalk centre(centres);
        for (int32_t i = 0; i < int32_t(kSmallBoxPixels); ++i, centre.next()) {
            const vmaskx live = walk & (vintx(i) < boxPixels) & (count <= vintx(kMaxPixelFragments));
            if (none(live)) break;
            const vmaskx inside = live & centre.covers(edges[0], edges[1], edges[2]);
            for (int j = 0; j < kMaxPixelFragments; ++j) {
                const vmaskx slot = inside & (count == vintx(j));
                hitX[j] = select(slot, centre.px, hitX[j]);
                hitY[j] = select(slot, centre.py, hitY[j]);
            }
            count = select(inside, count + vintx(1), count);
        }
        const vmaskx asFragments = walk & (count <= vintx(kMaxPixelFragments));
        fragmentBits = movemask(asFragments);
        if (fragmentBits) {
            store(fragmentCount, count);
            const vintx tileMask(~(kTileSize - 1));
            for (int j = 0; j < kMaxPixelFragments; ++j) {
                const vintx fx = srl(hitX[j], kSubpixelBits), fy = srl(hitY[j], kSubpixelBits);  // centre -> pixel
                const vintx tx = fx & tileMask, ty = fy & tileMask;
                const vdoublex base = k0 + kx * (toDouble(tx) + vdoublex(0.5)) + ky * (toDouble(ty) + vdoublex(0.5));
                const vdoublex key = base + kx * toDouble(fx - tx) + ky * toDouble(fy - ty);
                storeu(fragmentKey[j], min(max(key, vdoublex::loadu(plane[3])), vdoublex::loadu(plane[4])));
                store(fragmentX[j], fx);
                store(fragmentY[j], fy);
            }
        }
    }

    // The fragment count in a local: through the job's pointer it was reloaded and stored
    // around every fragment written (the stores could alias it), a third of this loop.
    uint32_t fragments = job.fragments ? *job.fragmentCount : 0;
    const uint32_t okBits = movemask(ok);
    if (okBits != 0 && fragmentBits == okBits) {
        // Every kept lane as fragments, the common group of a dense mesh: each lane's slots
        // written in turn and kept by advancing the count, with no branch on the lanes' data
        // (the lanes before `count` only; the array has room for kMaxPixelFragments each).
        const int lanes = count < uint32_t(kLanes) ? int(count) : kLanes;
        const uint32_t instId = job.instId;
        PixelFragment* const out = job.fragments;
        for (int l = 0; l < lanes; ++l) {
            const uint32_t primId = job.primIds ? job.primIds[uint32_t(triBuf[l])] : uint32_t(triBuf[l]);
            const uint32_t keep = (okBits >> l) & 1u;
            for (int j = 0; j < kMaxPixelFragments; ++j) {
                out[fragments] = {fragmentKey[j][l], fragmentX[j][l], fragmentY[j][l], instId, primId};
                fragments += keep & uint32_t(j < fragmentCount[l]);
            }
        }
        *job.fragmentCount = fragments;
        return;
    }
    for (uint32_t bits = okBits; bits != 0; bits &= bits - 1) {
        const int l = __builtin_ctz(bits);
        const uint32_t primId = job.primIds ? job.primIds[uint32_t(triBuf[l])] : uint32_t(triBuf[l]);
        if ((fragmentBits >> l) & 1u) {
            for (int j = 0; j < fragmentCount[l]; ++j)
                job.fragments[fragments++] = {fragmentKey[j][l], fragmentX[j][l], fragmentY[j][l], job.instId,
                                              primId};
            continue;
        }
        SetupTriangle& t = job.out[written++];
        for (int k = 0; k < 3; ++k) {
            const int64_t ea = edgeA[k][l], eb = edgeB[k][l];
            t.edge[k] = {edgeA[k][l], edgeB[k][l], -(ea * edgeX[k][l] + eb * edgeY[k][l]) - bias[k][l]};
        }
        t.bbox = {box[0][l], box[1][l], box[2][l], box[3][l]};
        t.depth = {plane[0][l], plane[1][l], plane[2][l], plane[3][l], plane[4][l]};
        t.instId = job.instId;
        t.primId = primId;
    }
    if (job.fragments) *job.fragmentCount = fragments;
}

}  // namespace

uint32_t setupRecords(const SetupRecordsJob& job) {
    uint32_t written = 0;
    for (uint32_t done = 0; done < job.count; done += uint32_t(kLanes))
        setupGroup(job, done, job.count - done, written);
    return written;
}

}  // namespace tessera::TESSERA_ISA_NS
