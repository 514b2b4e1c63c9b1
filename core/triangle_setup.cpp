// SPDX-License-Identifier: Apache-2.0
//
// triangle_setup.cpp — stage 3: snapping, edge equations, bounding box, depth plane.
// Any worker thread; pure per-triangle function.
#include "core/triangle_setup.h"

#include <algorithm>
#include <cmath>

#include "core/snap.h"

namespace tessera {

namespace {

// Floor division by the subpixel scale for the bounding box (the sign matters for
// guard-band coordinates): an arithmetic shift, since the scale is a power of two.
int64_t floorToPixel(int64_t a) { return a >> kSubpixelBits; }

// Edge a -> b of a triangle ordered clockwise on screen (positive snapped area, y down).
// E(p) = (bx - ax)(py - ay) - (by - ay)(px - ax): positive on the inside.
EdgeEquation makeEdge(SubpixelXY a, SubpixelXY b) {
    EdgeEquation e;
    e.a = int32_t(int64_t(a.y) - int64_t(b.y));  // fits: snapped within kSnapLimitPx (types.h)
    e.b = int32_t(int64_t(b.x) - int64_t(a.x));
    e.c = -(int64_t(e.a) * a.x + int64_t(e.b) * a.y);
    // Top edge: horizontal, running in +x. Left edge: running in -y (upwards).
    const bool top = a.y == b.y && b.x > a.x;
    const bool left = b.y < a.y;
    if (!top && !left) e.c -= 1;  // centres exactly on this edge are outside
    return e;
}

}  // namespace

bool depthPlaneOf(const glm::vec4& c0, const glm::vec4& c1, const glm::vec4& c2, int width,
                  int height, bool perspective, DepthPlane& plane) {
    // Rows (x_i, y_i, w_i) in double; right-hand side key_i * w_i (1 for perspective).
    const glm::dvec3 r0(c0.x, c0.y, c0.w), r1(c1.x, c1.y, c1.w), r2(c2.x, c2.y, c2.w);
    const double det = glm::dot(r0, glm::cross(r1, r2));
    if (det == 0.0 || !std::isfinite(det)) return false;
    // Cramer's rule with the columns of M = rows r_i: solution (a, b, c) for ndc x, y, 1.
    const glm::dvec3 colX(r0.x, r1.x, r2.x), colY(r0.y, r1.y, r2.y), colW(r0.z, r1.z, r2.z);
    auto det3 = [](const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
        return glm::dot(a, glm::cross(b, c));
    };
    // One divide, then products: the kernels solve 16 planes at once, and double divides do
    // not pipeline (five a plane were a fifth of the records kernel's time). |det| lies in
    // about [1e-150, 1e117] for float inputs, so 1 / det neither overflows nor underflows,
    // and each quotient is within 1.5 ulp of the divided one.
    const double invDet = 1.0 / det;
    double a, b, c;
    if (perspective) {
        // rhs = (1, 1, 1): glm's dot and cross (same operation order) with the exact
        // products by 1 left out, so the bits are those of det3 with rhs.
        const glm::dvec3 yw = glm::cross(colY, colW);
        a = (yw.x + yw.y + yw.z) * invDet;
        b = glm::dot(colX, glm::dvec3(colW.z - colW.y, colW.x - colW.z, colW.y - colW.x)) * invDet;
        c = glm::dot(colX, glm::dvec3(colY.y - colY.z, colY.z - colY.x, colY.x - colY.y)) * invDet;
    } else {
        const glm::dvec3 rhs(-double(c0.z), -double(c1.z), -double(c2.z));
        a = det3(rhs, colY, colW) * invDet;
        b = det3(colX, rhs, colW) * invDet;
        c = det3(colX, colY, rhs) * invDet;
    }
    // ndc x = 2 x_w / W - 1, ndc y = 1 - 2 y_w / H: kx = a * (2 / W), the scale once a frame.
    plane.kx = a * (2.0 / width);
    plane.ky = b * (-2.0 / height);
    plane.k0 = c - a + b;
    if (!std::isfinite(plane.kx) || !std::isfinite(plane.ky) || !std::isfinite(plane.k0)) return false;
    return true;
}

bool setupTriangle(const glm::vec4& c0, const glm::vec4& c1, const glm::vec4& c2, int width,
                   int height, const DepthPlane& depth, uint32_t instId, uint32_t primId,
                   SetupTriangle& out) {
    const glm::vec4* c[3] = {&c0, &c1, &c2};
    SubpixelXY s[3];
    for (int i = 0; i < 3; ++i) {
        if (!(c[i]->w > 0.0f)) return false;
        if (!snapToSubpixel(clipToWindow(c[i]->x, c[i]->y, c[i]->w, width, height), s[i]))
            return false;
    }
    return setupSnappedTriangle(s, depth, width, height, instId, primId, out);
}

bool setupSnappedTriangle(const SubpixelXY s[3], const DepthPlane& depth, int width, int height,
                          uint32_t instId, uint32_t primId, SetupTriangle& out) {
    const int64_t area2 = snappedArea2(s[0], s[1], s[2]);
    if (area2 == 0) return false;

    // Bounding box of pixel centres: centre x*256 + 128 in [min, max].
    const int64_t minX = std::min({s[0].x, s[1].x, s[2].x}), maxX = std::max({s[0].x, s[1].x, s[2].x});
    const int64_t minY = std::min({s[0].y, s[1].y, s[2].y}), maxY = std::max({s[0].y, s[1].y, s[2].y});
    const int64_t half = kSubpixelScale / 2;
    RectPx box;
    box.x0 = int32_t(std::max<int64_t>(0, floorToPixel(minX - half + kSubpixelScale - 1)));
    box.y0 = int32_t(std::max<int64_t>(0, floorToPixel(minY - half + kSubpixelScale - 1)));
    box.x1 = int32_t(std::min<int64_t>(width, floorToPixel(maxX - half) + 1));
    box.y1 = int32_t(std::min<int64_t>(height, floorToPixel(maxY - half) + 1));
    if (box.empty()) return false;

    // Edges of the clockwise order (swap 1 and 2 for a counter-clockwise triangle).
    const int i1 = area2 > 0 ? 1 : 2, i2 = area2 > 0 ? 2 : 1;
    out.edge[0] = makeEdge(s[0], s[i1]);
    out.edge[1] = makeEdge(s[i1], s[i2]);
    out.edge[2] = makeEdge(s[i2], s[0]);
    out.bbox = box;
    out.instId = instId;
    out.primId = primId;

    setDepthPlane(out, depth);
    return true;
}

}  // namespace tessera
