// SPDX-License-Identifier: Apache-2.0
//
// setup_isa.cpp — stage 3 kernel, compiled once per ISA: the cheap, exact rejects of
// triangle setup for unclipped triangles, kLanes triangles per vector. Most triangles of a
// dense mesh are a pixel or smaller and most of those cover no pixel centre; deciding that
// here, before any record is built, is what keeps them off the scalar setup path
// (triangle_setup.cpp) and out of memory. A lane the kernel cannot decide exactly in 32-bit
// lanes goes to the scalar path, so the verdict never differs from what scalar setup and
// mayCoverACentre (setup_triangle.h) decide. Called by the front end (front_end.cpp) on a
// batch of its chunk, any worker thread.
#include <cstdint>

#include "core/kernels.h"
#include "simd/simd.h"

namespace tessera::TESSERA_ISA_NS {

namespace {

// Edge spans below this many subpixels (16 px) keep every quantity below in int32: edge
// coefficients < 2^12, offsets from a vertex to a centre of the box < 2^13, so each edge
// value is below 2^26 in magnitude, and the doubled area below 2^25.
constexpr int kSpanBits = 12;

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

// Verdicts of kLanes candidates starting at `first` (the arrays are padded to whole vectors).
void classifyGroup(const SetupClassifyJob& job, uint32_t first) {
    const int32_t* xy = &job.snapped->x;
    vintx x[3], y[3];
    for (int k = 0; k < 3; ++k) {
        const vintx v = vintx::loadu(reinterpret_cast<const int32_t*>(job.vertex[k] + first));
        x[k] = gather(xy, v + v);
        y[k] = gather(xy, v + v + vintx(1));
    }
    const vintx minX = min3(x[0], x[1], x[2]), maxX = max3(x[0], x[1], x[2]);
    const vintx minY = min3(y[0], y[1], y[2]), maxY = max3(y[0], y[1], y[2]);
    // Spans as unsigned: one that wraps past 2^31 stays out of range, as it must.
    const vmaskx inRange = (srl(maxX - minX, kSpanBits) | srl(maxY - minY, kSpanBits)) == vintx(zero);

    // Twice the signed area, exact in int32 within range (snappedArea2 in snap.h).
    const vintx area2 = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);

    // Box of pixel centres (x*256 + 128) in [min, max], as setupSnappedTriangle floors it:
    // an arithmetic shift is floor division by 256. Clipped to the viewport.
    const vintx bx0 = max((minX + vintx(kSubpixelScale / 2 - 1)) >> kSubpixelBits, vintx(zero));
    const vintx by0 = max((minY + vintx(kSubpixelScale / 2 - 1)) >> kSubpixelBits, vintx(zero));
    const vintx bx1 = min(((maxX - vintx(kSubpixelScale / 2)) >> kSubpixelBits) + vintx(1), vintx(job.width));
    const vintx by1 = min(((maxY - vintx(kSubpixelScale / 2)) >> kSubpixelBits) + vintx(1), vintx(job.height));
    const vmaskx empty = (bx1 <= bx0) | (by1 <= by0) | (area2 == vintx(zero));
    const vintx boxPixels = (bx1 - bx0) * (by1 - by0);  // < 2^10 within range
    const vmaskx small = ~empty & (boxPixels <= vintx(int32_t(kSmallBoxPixels)));

    // Clockwise order, as setup orders the edges: swap 1 and 2 where the area is negative.
    const vmaskx ccw = area2 < vintx(zero);
    const vintx x1 = select(ccw, x[2], x[1]), y1 = select(ccw, y[2], y[1]);
    const vintx x2 = select(ccw, x[1], x[2]), y2 = select(ccw, y[1], y[2]);
    const EdgeLanes e0 = makeEdge(x[0], y[0], x1, y1);
    const EdgeLanes e1 = makeEdge(x1, y1, x2, y2);
    const EdgeLanes e2 = makeEdge(x2, y2, x[0], y[0]);

    // Walk the small boxes centre by centre, row-major, as mayCoverACentre does.
    vmaskx covered(false);
    vintx px = (bx0 << kSubpixelBits) + vintx(kSubpixelScale / 2);
    vintx py = (by0 << kSubpixelBits) + vintx(kSubpixelScale / 2);
    const vintx rowStartFx = px, rowEndFx = bx1 << kSubpixelBits;
    const vmaskx active = inRange & small;
    for (int32_t i = 0; i < int32_t(kSmallBoxPixels); ++i) {
        const vmaskx live = active & (vintx(i) < boxPixels);
        if (none(live)) break;
        // Inside means no edge value is negative: OR keeps any sign bit.
        const vintx e = edgeAt(e0, px, py) | edgeAt(e1, px, py) | edgeAt(e2, px, py);
        covered |= live & (e >= vintx(zero));
        px = px + vintx(kSubpixelScale);
        const vmaskx wrap = px > rowEndFx;
        px = select(wrap, rowStartFx, px);
        py = select(wrap, py + vintx(kSubpixelScale), py);
    }

    // Decided lanes: an empty box or zero area (dropped without a count), or a small box
    // with no covered centre. Everything else is set up by the scalar path.
    const uint32_t dropEmpty = movemask(inRange & empty);
    const uint32_t dropNoCentre = movemask(active & ~covered);
    for (int l = 0; l < kLanes; ++l) {
        const uint32_t bit = 1u << l;
        job.verdict[first + uint32_t(l)] = uint8_t((dropEmpty & bit) != 0      ? SetupVerdict::DropEmpty
                                                   : (dropNoCentre & bit) != 0 ? SetupVerdict::DropNoCentre
                                                                               : SetupVerdict::Setup);
    }
}

}  // namespace

void classifySetup(const SetupClassifyJob& job) {
    for (uint32_t first = 0; first < job.count; first += uint32_t(kLanes)) classifyGroup(job, first);
}

}  // namespace tessera::TESSERA_ISA_NS
