// SPDX-License-Identifier: Apache-2.0
//
// setup_triangle.h — the hand-off record of stage 3 (triangle setup) to stages 4-5 (bin,
// raster): fixed-point edge equations, bounding box, depth plane, ids. Plain data with no
// GLM and no std templates, so the per-ISA raster kernels (raster_isa.cpp) can include it.
#pragma once

#include <cstdint>

#include "core/types.h"

namespace tessera {

/// Edge function E(x, y) = a*x + b*y + c over subpixel coordinates, >= 0 inside. `c` has
/// the top-left rule folded in (minus 1 on edges that are neither top nor left), so that
/// ">= 0" means "strictly inside, or on a top or left edge" (conventions.md). `a` and `b`
/// are differences of two snapped coordinates, within +-2 * kSnapLimitPx * kSubpixelScale
/// < 2^31 (types.h), so int32 holds them: 16 bytes an edge, not 24 (the records are the
/// front end's largest memory traffic). Arithmetic with them goes through int64 (`at`).
struct EdgeEquation {
    int32_t a = 0, b = 0;
    int64_t c = 0;
    int64_t at(int64_t xFx, int64_t yFx) const { return int64_t(a) * xFx + int64_t(b) * yFx + c; }
};
static_assert(sizeof(EdgeEquation) == 16);

/// The depth key (frame_targets.h) as a plane over window coordinates, from the UNSNAPPED
/// original triangle: key * w is affine in object space, so key is linear in screen space
/// with coefficients solving [x_i y_i w_i] (a, b, c) = key_i * w_i over the clip-space
/// vertices (homogeneous rasterization, Olano & Greer 1997). Exact up to the float
/// vertices; needs no clipping and no snapped positions, so snapping moves no depth.
/// `keyMin`/`keyMax` bound it over the visible part: covered centres a snapping step
/// outside the true triangle, or slivers with steep planes, never extrapolate past them.
struct DepthPlane {
    double k0 = 0, kx = 0, ky = 0;  // key(x, y) = k0 + kx * x + ky * y, window pixels
    double keyMin = 0, keyMax = 0;
    double at(double xPx, double yPx) const { return k0 + kx * xPx + ky * yPx; }
};

/// A triangle ready for raster. The depth key at pixel (x, y) of a tile whose first pixel
/// is (tx, ty), all in double: base = plane.at(tx + 0.5, ty + 0.5) once per tile, then
/// clamp(base + kx * (x - tx) + ky * (y - ty), keyMin, keyMax) (frame_targets.h says why
/// double).
struct SetupTriangle {
    EdgeEquation edge[3];   // subpixel units, top-left rule applied
    RectPx bbox;            // pixels whose centre may be covered, clipped to the viewport
    DepthPlane depth;       // depth key plane and its bounds
    uint32_t instId;
    uint32_t primId;        // index in the source primitive (survives clipping)
};
static_assert(sizeof(SetupTriangle) == 112, "no padding: the setup tests compare records byte for byte");

/// Depth key of pixel (x, y) within the tile starting at (tx, ty): the one formula raster
/// uses (and tests re-evaluate).
inline double depthKeyAt(const SetupTriangle& t, int tx, int ty, int x, int y) {
    const double base = t.depth.at(tx + 0.5, ty + 0.5);
    double key = base + t.depth.kx * double(x - tx) + t.depth.ky * double(y - ty);
    key = key > t.depth.keyMin ? key : t.depth.keyMin;  // maxpd, then minpd, as the kernels do
    return key < t.depth.keyMax ? key : t.depth.keyMax;
}

/// The centre of pixel index `p` in subpixel units.
inline int64_t pixelCentreFx(int32_t p) {
    return int64_t(p) * kSubpixelScale + kSubpixelScale / 2;
}

/// Boxes of at most this many pixels are tested centre by centre before setup finishes.
inline constexpr int64_t kSmallBoxPixels = 8;

/// False when the triangle's box is small and no pixel centre in it is covered (the same
/// exact edge test raster makes); true otherwise. Lets the front end drop the many
/// sub-pixel triangles of dense meshes that cover no centre before their depth plane is
/// solved and their record stored and binned: the record traffic, not the test, is what
/// such triangles cost.
inline bool mayCoverACentre(const SetupTriangle& t) {
    const RectPx& r = t.bbox;
    if (int64_t(r.x1 - r.x0) * int64_t(r.y1 - r.y0) > kSmallBoxPixels) return true;
    for (int32_t y = r.y0; y < r.y1; ++y)
        for (int32_t x = r.x0; x < r.x1; ++x) {
            const int64_t px = pixelCentreFx(x), py = pixelCentreFx(y);
            if ((t.edge[0].at(px, py) | t.edge[1].at(px, py) | t.edge[2].at(px, py)) >= 0) return true;
        }
    return false;
}

/// A covered pixel centre of a triangle that covers one or two (pixelFragmentsOf): most of
/// a dense mesh's set-up triangles, which as records cost raster far more than their
/// pixels. Resolved by the binner (binner.h), drawn by raster after a bin's in-order
/// triangles with the tie rule of the deferred ones (raster.h), so the buffer is the one
/// the record would give. 24 bytes, where a record is 112.
struct PixelFragment {
    double key;     // depthKeyAt at the pixel (its tile's origin a multiple of kTileSize)
    int32_t x, y;   // the pixel
    uint32_t instId, primId;
};
static_assert(sizeof(PixelFragment) == 24);

/// A run of fragments in place: one chunk's for one bin (binner.h).
struct FragmentSpan {
    const PixelFragment* data;
    uint32_t count;
};

/// A small back face of a double-sided draw, its setup put off until raster has drawn its
/// bin's other triangles and fragments (binner.h): most such faces of a closed mesh lie
/// behind front faces already drawn, and a test of the keys stored under its box against
/// its largest key (raster.h) drops those before they cost a record or fragments. Its box
/// of pixel centres (the classifier's, at most kSmallBoxPixels) lies in one bin. 16 bytes.
struct BackFaceCandidate {
    uint32_t position;  // in the front end's order of its draw (triangle_order.h)
    float nearest;      // the least clip w of its vertices (orthographic: the least clip z),
                        // from which raster computes the records kernel's keyMax
    uint16_t x0, y0;    // the box's first pixel (kMaxImageSize: 65536 a side)
    uint8_t width, height;
    uint16_t unused;
};
static_assert(sizeof(BackFaceCandidate) == 16);

struct SetupRecordsJob;  // kernels.h

/// A run of candidates in place: one chunk's for one bin, and the records job of their
/// draw (all but its triangles and outputs), which raster runs on those that may show.
struct CandidateSpan {
    const BackFaceCandidate* data;
    uint32_t count;
    const SetupRecordsJob* source;
};

/// The most fragments a triangle becomes; one that covers more stays a record.
inline constexpr int kMaxPixelFragments = 2;

/// The covered centres of `t` as fragments, in row-major order, when its box is small
/// (kSmallBoxPixels) and they are at most kMaxPixelFragments: their count, 0 included (a
/// record that covers no centre draws nothing). Otherwise -1: `t` stays a record. The
/// same exact edge test as raster, and the key of raster's small-triangle path: tiles sit
/// at multiples of kTileSize because bins do (binner.h).
inline int pixelFragmentsOf(const SetupTriangle& t, PixelFragment out[kMaxPixelFragments]) {
    const RectPx& r = t.bbox;
    if (int64_t(r.x1 - r.x0) * int64_t(r.y1 - r.y0) > kSmallBoxPixels) return -1;
    int n = 0;
    for (int32_t y = r.y0; y < r.y1; ++y)
        for (int32_t x = r.x0; x < r.x1; ++x) {
            const int64_t px = pixelCentreFx(x), py = pixelCentreFx(y);
            if ((t.edge[0].at(px, py) | t.edge[1].at(px, py) | t.edge[2].at(px, py)) < 0) continue;
            if (n == kMaxPixelFragments) return -1;
            const int32_t tx = x - x % kTileSize, ty = y - y % kTileSize;  // x, y >= 0
            out[n++] = {depthKeyAt(t, tx, ty, x, y), x, y, t.instId, t.primId};
        }
    return n;
}

}  // namespace tessera
