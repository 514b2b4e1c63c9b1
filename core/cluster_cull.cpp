// SPDX-License-Identifier: Apache-2.0
//
// cluster_cull.cpp — the cluster back-face test of cluster_cull.h, and its bounds.
//
// Why it is exact. Stage 2 decides a triangle's facing from the sign of its doubled area
// after snapping to 1/256 px (facing.h). Let c_i = M (P_i, 1) be the ideal clip (x, y, w)
// of the object-space vertices P_i, M the draw's double object-to-clip matrix and E its
// null point, the eye in object space (M (E, 1) has x = y = w = 0). Then
//   det[c_0; c_1; c_2] = det(M3) D,  D = (P_0 - E) . N,  N = (P_1 - P_0) x (P_2 - P_0),
// and the ideal doubled area in subpixels is areaScale * D / (w_0 w_1 w_2) in magnitude,
// a back face where D > 0 (for mirrored draws too: the world matrix flips both the winding
// on screen and the facing rule). Snapping moves each window coordinate by at most delta
// (half a subpixel plus stage 1's float roundings, bounded below), which changes the
// doubled area of a triangle whose edge components are at most Ex, Ey by at most
// 4 delta (Ex + Ey) + 8 delta^2. A cluster whose every triangle has an ideal area above
// that, on the back side, keeps the back-face verdict after snapping. The bounds below
// hold for every triangle of a cluster at once: D >= minArea2 (|c - E| - r) cos T, with T
// the angle of the cone around the view direction, w <= wMax, and the edge spans from the
// longest edge. Vertices must have w > 0 and snap (so that the facing rule takes its
// snapped branch), which the bounds check too. Orthographic cameras and double-sided
// materials are not tested (never culled here).
#include "core/cluster_cull.h"

#include <algorithm>
#include <cmath>

#include "core/scheduler.h"
#include "core/types.h"

namespace tessera {

namespace {

// Relative slack on quantities computed in double from float inputs (rounding ~1e-16).
constexpr double kSlack = 1e-12;

// The bounds of triangles [first, end) of the index list `indices` (3 per triangle).
ClusterBounds boundsOf(const scene::Primitive& prim, const uint32_t* indices, uint32_t first, uint32_t end) {
    ClusterBounds b;
    glm::dvec3 lo(INFINITY), hi(-INFINITY), normalSum(0.0);
    double minArea2 = INFINITY, maxEdge = 0.0;
    bool any = false;
    for (uint32_t t = first; t < end; ++t) {
        const uint32_t* idx = indices + size_t(t) * 3;
        if (idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2]) continue;  // always dropped
        const glm::dvec3 p0(prim.positions[idx[0]]), p1(prim.positions[idx[1]]), p2(prim.positions[idx[2]]);
        const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
        const glm::dvec3 n = glm::cross(e1, e2);
        const double len = glm::length(n);
        // A zero area with distinct vertices may snap to either facing; and the rounding of
        // the cross product (~4 ulp of |e1| |e2| a component) must stay far below its length.
        const double err = 4e-16 * glm::length(e1) * glm::length(e2);
        if (!(len > 0.0) || !std::isfinite(len) || err > 1e-6 * len) return ClusterBounds{};
        any = true;
        for (const glm::dvec3& p : {p0, p1, p2}) {
            lo = glm::min(lo, p);
            hi = glm::max(hi, p);
        }
        normalSum += n / len;
        minArea2 = std::min(minArea2, len - 2.0 * err);
        maxEdge = std::max({maxEdge, glm::length(e1), glm::length(e2), glm::length(p2 - p1)});
    }
    const double sumLen = glm::length(normalSum);
    if (!any || !(sumLen > 0.0) || !(minArea2 > 0.0)) return ClusterBounds{};
    b.axis = normalSum / sumLen;
    b.centre = (lo + hi) * 0.5;
    double radius = 0.0, cosAngle = 1.0;
    for (uint32_t t = first; t < end; ++t) {
        const uint32_t* idx = indices + size_t(t) * 3;
        if (idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2]) continue;
        const glm::dvec3 p0(prim.positions[idx[0]]), p1(prim.positions[idx[1]]), p2(prim.positions[idx[2]]);
        const glm::dvec3 e1 = p1 - p0, e2 = p2 - p0;
        const glm::dvec3 n = glm::cross(e1, e2);
        const double len = glm::length(n);
        const double err = 4e-16 * glm::length(e1) * glm::length(e2);
        // The normal's direction is known to err / len radians.
        cosAngle = std::min(cosAngle, glm::dot(n / len, b.axis) - 2.0 * err / len - kSlack);
        for (const glm::dvec3& p : {p0, p1, p2}) radius = std::max(radius, glm::length(p - b.centre));
    }
    if (!(cosAngle > 0.0)) return ClusterBounds{};
    b.radius = radius * (1.0 + kSlack) + kSlack * glm::length(b.centre);
    b.cosAngle = cosAngle;
    b.sinAngle = std::min(1.0, std::sqrt(std::max(0.0, 1.0 - cosAngle * cosAngle)) + kSlack);
    b.minArea2 = minArea2 * (1.0 - kSlack);
    b.maxEdge = maxEdge * (1.0 + kSlack);
    b.cullable = true;
    return b;
}

glm::dvec3 row3(const glm::dmat4& m, int r) { return {m[0][r], m[1][r], m[2][r]}; }

}  // namespace

std::vector<ClusterBounds> clusterBoundsOf(const scene::Primitive& prim, const TriangleOrder* order) {
    const uint32_t n = prim.triangleCount();
    const uint32_t* indices = order && !order->empty() ? order->indices.data() : prim.indices.data();
    std::vector<ClusterBounds> out((n + kClusterTriangles - 1) / kClusterTriangles);
    parallelFor(size_t(0), out.size(), [&](size_t c) {
        const uint32_t first = uint32_t(c) * kClusterTriangles;
        out[c] = boundsOf(prim, indices, first, std::min(n, first + kClusterTriangles));
    });
    return out;
}

ClusterCulling buildClusterCulling(const scene::Scene& scene, const TriangleOrders* order) {
    ClusterCulling c;
    c.order = order;
    c.perPrimitive.resize(scene.primitives.size());
    std::vector<bool> wanted(scene.primitives.size(), false);
    // Not line primitives: their quads are built per frame, and their object-space
    // triangles have no area (scene.h), so no bound of them says anything.
    for (const scene::Draw& d : scene.draws)
        if (!scene.materialOf(d).doubleSided && scene.primitives[d.primitive].lineSegments == 0)
            wanted[d.primitive] = true;
    for (size_t p = 0; p < scene.primitives.size(); ++p)
        if (wanted[p]) c.perPrimitive[p] = clusterBoundsOf(scene.primitives[p], order ? order->of(p) : nullptr);
    return c;
}

ClusterCullFrame clusterCullFrame(const CameraSetup& camera, const CameraMatrices& matrices,
                                  const scene::Draw& draw, bool doubleSided) {
    ClusterCullFrame f;
    if (doubleSided || camera.projection != scene::Projection::Perspective) return f;
    // The matrix stage 1 transforms with (vertex_stage.cpp), its rows x, y, w.
    f.objectToClip = matrices.worldToClip * draw.world;
    const glm::dmat4& m = f.objectToClip;
    const glm::dvec3 rx = row3(m, 0), ry = row3(m, 1), rw = row3(m, 3);
    const glm::dvec3 t(m[3][0], m[3][1], m[3][3]);
    // E solves [rx; ry; rw] E = -t (Cramer's rule through the adjugate's rows).
    const glm::dvec3 a0 = glm::cross(ry, rw), a1 = glm::cross(rw, rx), a2 = glm::cross(rx, ry);
    const double det = glm::dot(rx, a0);
    if (!(std::fabs(det) > 0.0) || !std::isfinite(det)) return f;
    // inverse = [a0 a1 a2] / det (columns), so E = -(a0 t.x + a1 t.y + a2 t.z) / det.
    f.eye = -(a0 * t.x + a1 * t.y + a2 * t.z) / det;
    if (!std::isfinite(f.eye.x) || !std::isfinite(f.eye.y) || !std::isfinite(f.eye.z)) return f;
    f.halfWidthSub = double(kSubpixelScale) * double(camera.width) * 0.5;
    f.halfHeightSub = double(kSubpixelScale) * double(camera.height) * 0.5;
    f.areaScale = f.halfWidthSub * f.halfHeightSub * std::fabs(det);
    // How far E may be from the exact null point: its condition number times rounding.
    const double invNorm = std::sqrt(glm::dot(a0, a0) + glm::dot(a1, a1) + glm::dot(a2, a2)) / std::fabs(det);
    const double norm = std::sqrt(glm::dot(rx, rx) + glm::dot(ry, ry) + glm::dot(rw, rw));
    f.rowNormX = glm::length(rx);
    f.rowNormY = glm::length(ry);
    f.rowNormW = glm::length(rw);
    f.eyeError = 1e-14 * invNorm * (norm * glm::length(f.eye) + glm::length(t));
    f.enabled = std::isfinite(f.areaScale) && std::isfinite(f.eyeError);
    return f;
}

bool clusterIsBackFacing(const ClusterBounds& cl, const ClusterCullFrame& f) {
    if (!f.enabled || !cl.cullable) return false;
    const glm::dmat4& m = f.objectToClip;
    const glm::dvec3 rx = row3(m, 0), ry = row3(m, 1), rw = row3(m, 3);
    const glm::dvec3& c = cl.centre;
    const double r = cl.radius + f.eyeError;

    // The view cone: every P - E within asin(r / |c - E|) of c - E, every normal within the
    // cluster's cone of its axis; all of it less than 90 degrees from every normal. First,
    // as most clusters that fail, fail here; its first step, the cheapest, rejects a cluster
    // whose axis faces the eye.
    const glm::dvec3 v = c - f.eye;
    const double along = glm::dot(v, cl.axis);
    if (!(along > 0.0)) return false;
    const double dist = glm::length(v);
    if (!(dist > r)) return false;
    const double cosA = along / dist;
    const double sinA = std::sqrt(std::max(0.0, 1.0 - cosA * cosA));
    const double sinB = r / dist, cosB = std::sqrt(std::max(0.0, 1.0 - sinB * sinB));
    const double cosAB = cosA * cosB - sinA * sinB, sinAB = sinA * cosB + cosA * sinB;
    if (!(cosAB > 0.0)) return false;
    const double cosT = cosAB * cl.cosAngle - sinAB * cl.sinAngle - kSlack;
    if (!(cosT > 0.0)) return false;

    // w over the bounding sphere: positive, so every vertex takes the snapped facing rule.
    const double nx = f.rowNormX, ny = f.rowNormY, nw = f.rowNormW;
    const double wc = glm::dot(rw, c) + m[3][3];
    const double wMin = wc - r * nw, wMax = wc + r * nw;
    if (!(wMin > 0.0)) return false;
    // |x / w| and |y / w| over the sphere, and every vertex within the snapping limit.
    const double xc = glm::dot(rx, c) + m[3][0], yc = glm::dot(ry, c) + m[3][1];
    const double ndcX = (std::fabs(xc) + r * nx) / wMin, ndcY = (std::fabs(yc) + r * ny) / wMin;
    constexpr double kLimit = 0.99 * kSnapLimitPx * kSubpixelScale;
    if (!((ndcX + 1.0) * f.halfWidthSub < kLimit) || !((ndcY + 1.0) * f.halfHeightSub < kLimit)) return false;

    // The largest edge component on screen: for P, Q in the sphere and |P - Q| <= maxEdge,
    // |x_P / w_P - x_Q / w_Q| <= maxEdge (|x_P / w_P| |rw| + |rx|) / w_Q.
    const double ex = f.halfWidthSub * cl.maxEdge * (ndcX * nw + nx) / wMin;
    const double ey = f.halfHeightSub * cl.maxEdge * (ndcY * nw + ny) / wMin;
    // Snapping's reach: half a subpixel, plus stage 1's float roundings (the clip
    // coordinates rounded once from double, then x / w + 1, / 2, * W in float: at most 5 ulp
    // of (|ndc| + 1), taken as 8), plus the double products' rounding (~2^-51 of the terms).
    auto sumAbs = [&](int row) {
        return std::fabs(m[0][row]) * (std::fabs(c.x) + r) + std::fabs(m[1][row]) * (std::fabs(c.y) + r) +
               std::fabs(m[2][row]) * (std::fabs(c.z) + r) + std::fabs(m[3][row]);
    };
    constexpr double kUlp = 1.0 / 16777216.0, kDoubleUlp = 1.0 / 281474976710656.0;  // 2^-24, 2^-48
    const double sw = sumAbs(3);
    const double dx = 0.5 + f.halfWidthSub * (8.0 * kUlp * (ndcX + 1.0) + kDoubleUlp * (sumAbs(0) + ndcX * sw) / wMin);
    const double dy = 0.5 + f.halfHeightSub * (8.0 * kUlp * (ndcY + 1.0) + kDoubleUlp * (sumAbs(1) + ndcY * sw) / wMin);
    const double delta = std::max(dx, dy);

    const double dMin = cl.minArea2 * (dist - r) * cosT;
    const double areaMin = f.areaScale * dMin / (wMax * wMax * wMax);
    const double change = 4.0 * delta * (ex + ey) + 8.0 * delta * delta;
    return areaMin > 1.01 * change + 1.0;
}

}  // namespace tessera
