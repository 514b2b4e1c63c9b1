// SPDX-License-Identifier: Apache-2.0
//
// clip.cpp — stage 2: frustum reject and homogeneous clipping (clip.h).
// Any worker thread; pure per-triangle functions.
#include "core/clip.h"

#include <algorithm>
#include <cmath>

#include "core/types.h"

namespace tessera {

ClipPlanes makeClipPlanes(double znear, double zfar, int width, int height) {
    ClipPlanes p;
    p.znear = float(znear);
    p.zfar = zfar > 0.0 && std::isfinite(zfar) ? float(zfar) : 0.0f;
    // x_w = (x/w + 1)/2 * W stays within [-G, G] while x/w lies in [-2G/W - 1, 2G/W - 1].
    p.guardX = 2.0 * kGuardBandPx / width - 1.0;
    p.guardXMinus = -2.0 * kGuardBandPx / width - 1.0;
    // y_w = (1 - y/w)/2 * H within [-G, G] while y/w lies in [1 - 2G/H, 1 + 2G/H].
    p.guardYPlus = 1.0 + 2.0 * kGuardBandPx / height;
    p.guardYMinus = 1.0 - 2.0 * kGuardBandPx / height;
    p.coordinateLimit = 2.0 * kMaxCoordinatePx / std::max(width, height);
    return p;
}

namespace {

// Signed distances of a point to each clip plane, >= 0 inside. Affine in the point, so
// linear interpolation along an edge finds the crossing.
enum Plane { kNear, kFar, kGuardRight, kGuardLeft, kGuardTop, kGuardBottom, kPlaneCount };

double planeDistance(const glm::dvec4& v, int plane, const ClipPlanes& p) {
    switch (plane) {
        case kNear: return v.z - p.znear;
        case kFar: return p.zfar - v.z;
        case kGuardRight: return p.guardX * v.w - v.x;
        case kGuardLeft: return v.x - p.guardXMinus * v.w;
        case kGuardTop: return p.guardYPlus * v.w - v.y;      // window y >= -G
        default: return v.y - p.guardYMinus * v.w;            // window y <= G
    }
}

// The crossing of edge (a, b) with a plane, interpolated from the endpoint INSIDE the
// plane. That order is canonical (inside or outside belongs to the point, not to the
// triangle), so two triangles sharing the edge get bit-identical vertices; and starting
// from the inside point keeps the result exact when the outside one is astronomically far
// (from the far end, t rounds to 1 and the new vertex collapses onto the near one).
glm::dvec4 intersect(glm::dvec4 a, glm::dvec4 b, int plane, const ClipPlanes& p) {
    if (planeDistance(a, plane, p) < 0.0) std::swap(a, b);
    const double da = planeDistance(a, plane, p);
    const double db = planeDistance(b, plane, p);
    const double t = da / (da - db);
    return a + t * (b - a);
}

bool outsideAll(const glm::vec4* c, int plane, const ClipPlanes& p) {
    for (int i = 0; i < 3; ++i)
        if (planeDistance(glm::dvec4(c[i]), plane, p) >= 0.0) return false;
    return true;
}

}  // namespace

uint32_t clipOutcode(const glm::vec4& v, const ClipPlanes& planes) {
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z) || !std::isfinite(v.w))
        return kOutUnsnappable;
    uint32_t code = 0;
    if (v.x > v.w) code |= kOutRight;
    if (v.x < -v.w) code |= kOutLeft;
    if (v.y > v.w) code |= kOutTop;
    if (v.y < -v.w) code |= kOutBottom;
    const glm::dvec4 d(v);
    if (planeDistance(d, kNear, planes) < 0.0) code |= kOutNear;
    if (planes.zfar > 0.0f && planeDistance(d, kFar, planes) < 0.0) code |= kOutFar;
    for (int plane = kGuardRight; plane <= kGuardBottom; ++plane)
        if (planeDistance(d, plane, planes) < 0.0) code |= kOutGuard;
    if (!(v.w > 0.0f)) code |= kOutUnsnappable;
    // Window distance from the centre, in pixels: |x / w| * max(W, H) / 2 (approximately).
    if (v.w > 0.0f && std::max(std::fabs(d.x), std::fabs(d.y)) > planes.coordinateLimit * d.w)
        code |= kOutBeyondLimit;
    return code;
}

ClipResult clipTriangle(const glm::vec4& c0, const glm::vec4& c1, const glm::vec4& c2,
                        const ClipPlanes& planes, ClipPolygon& polygon) {
    const glm::vec4 c[3] = {c0, c1, c2};
    // Non-finite input cannot be placed anywhere: draw nothing.
    for (const glm::vec4& v : c)
        if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z) ||
            !std::isfinite(v.w))
            return ClipResult::Outside;

    // Trivial reject against the view frustum (x, y within [-w, w]) and near/far.
    auto allBeyond = [&](auto outside) {
        return outside(c[0]) && outside(c[1]) && outside(c[2]);
    };
    if (allBeyond([](const glm::vec4& v) { return v.x > v.w; }) ||
        allBeyond([](const glm::vec4& v) { return v.x < -v.w; }) ||
        allBeyond([](const glm::vec4& v) { return v.y > v.w; }) ||
        allBeyond([](const glm::vec4& v) { return v.y < -v.w; }))
        return ClipResult::Outside;
    if (outsideAll(c, kNear, planes)) return ClipResult::Outside;
    const bool finiteFar = planes.zfar > 0.0f;
    if (finiteFar && outsideAll(c, kFar, planes)) return ClipResult::Outside;

    // Which planes does some vertex violate? None: the common, unclipped case.
    bool active[kPlaneCount] = {};
    bool any = false;
    for (int plane = 0; plane < kPlaneCount; ++plane) {
        if (plane == kFar && !finiteFar) continue;
        for (const glm::vec4& v : c)
            if (planeDistance(glm::dvec4(v), plane, planes) < 0.0) active[plane] = true;
        any = any || active[plane];
    }
    if (!any) return ClipResult::Inside;

    // Sutherland-Hodgman, one plane at a time, in double.
    glm::dvec4 bufA[kMaxClipVertices], bufB[kMaxClipVertices];
    glm::dvec4* in = bufA;
    glm::dvec4* out = bufB;
    int n = 3;
    for (int i = 0; i < 3; ++i) in[i] = glm::dvec4(c[i]);
    for (int plane = 0; plane < kPlaneCount && n >= 3; ++plane) {
        if (!active[plane]) continue;
        int m = 0;
        for (int i = 0; i < n; ++i) {
            const glm::dvec4& a = in[i];
            const glm::dvec4& b = in[(i + 1) % n];
            const double da = planeDistance(a, plane, planes);
            const double db = planeDistance(b, plane, planes);
            if (da >= 0.0) out[m++] = a;
            if ((da >= 0.0) != (db >= 0.0) && m < kMaxClipVertices)
                out[m++] = intersect(a, b, plane, planes);
        }
        n = m;
        std::swap(in, out);
    }
    if (n < 3) return ClipResult::Outside;
    polygon.count = n;
    for (int i = 0; i < n; ++i) polygon.v[i] = glm::vec4(in[i]);
    return ClipResult::Clipped;
}

}  // namespace tessera
