// SPDX-License-Identifier: Apache-2.0
//
// inside_view.cpp — the whole-draw test of inside_view.h.
//
// Why it is exact. Stage 1 gives vertex p the clip row c = float(M (p, 1)), M evaluated in
// double in glm's order (transform_isa.cpp). Component r of M (p, 1) is affine in p, so
// over the box its extremes sit at the corners; and stage 1's value differs from the
// exact one by at most B_r (2^-24 + 4 * 2^-53) < B_r 2^-23, where B_r = sum_j |M_jr|
// max(|lo_j|, |hi_j|) + |M_3r| bounds the terms. So where, at every corner, w - x, w + x,
// w - y, w + y, w, z - znear (and zfar - z) exceed the bounds of the roundings of the
// components involved (taken four times over, which also covers the rounding of the
// corner values here), every vertex's float row has |x| <= w, |y| <= w, w > 0 and
// znear <= z (<= zfar): clip.h's side, near and far bits are clear. The rest follow from
// the planes and the viewport, checked first: a guard band at least as wide as the view
// (guardX >= 1, ...: guardX * w, rounded, is then at least w >= x, and likewise for the
// other three), a coordinate limit of at least 1, and a viewport within the snap limit
// (|x / w| <= 1 keeps the window position inside [0, W], which then snaps).
#include "core/inside_view.h"

#include <algorithm>
#include <cmath>

#include "core/scheduler.h"
#include "core/types.h"

namespace tessera {

namespace {

// Four times the bound on stage 1's rounding of a component (2^-23 of its terms' bound).
constexpr double kMargin = 4.0 * 0x1p-23;

}  // namespace

PositionBox positionBoxOf(const scene::Primitive& prim) {
    PositionBox b;
    if (prim.positions.empty()) return b;
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    bool finite = true;
    for (const glm::vec3& p : prim.positions)
        for (int k = 0; k < 3; ++k) {
            finite = finite && std::isfinite(p[k]);
            lo[k] = std::min(lo[k], double(p[k]));
            hi[k] = std::max(hi[k], double(p[k]));
        }
    b.lo = lo;
    b.hi = hi;
    b.usable = finite;
    return b;
}

std::vector<PositionBox> positionBoxes(const scene::Scene& scene) {
    std::vector<PositionBox> out(scene.primitives.size());
    parallelFor(size_t(0), out.size(), [&](size_t p) { out[p] = positionBoxOf(scene.primitives[p]); });
    return out;
}

bool boxInsideView(const PositionBox& box, const glm::dmat4& m, const ClipPlanes& planes, int width, int height) {
    if (!box.usable) return false;
    if (!(planes.guardX >= 1.0 && planes.guardXMinus <= -1.0 && planes.guardYPlus >= 1.0 &&
          planes.guardYMinus <= -1.0 && planes.coordinateLimit >= 1.0))
        return false;
    if (!(width > 0 && height > 0 && double(width) <= kSnapLimitPx && double(height) <= kSnapLimitPx)) return false;

    // B_r for the rows x, y, z, w (glm is column-major: m[j][r] is row r, column j).
    const glm::dvec3 reach(std::max(std::fabs(box.lo.x), std::fabs(box.hi.x)),
                           std::max(std::fabs(box.lo.y), std::fabs(box.hi.y)),
                           std::max(std::fabs(box.lo.z), std::fabs(box.hi.z)));
    double bound[4];
    for (int r = 0; r < 4; ++r) {
        bound[r] = std::fabs(m[3][r]);
        for (int j = 0; j < 3; ++j) bound[r] += std::fabs(m[j][r]) * reach[j];
        if (!std::isfinite(bound[r])) return false;
    }
    const double ex = kMargin * bound[0], ey = kMargin * bound[1], ez = kMargin * bound[2], ew = kMargin * bound[3];
    const double znear = double(planes.znear), zfar = double(planes.zfar);
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec4 p((corner & 1) ? box.hi.x : box.lo.x, (corner & 2) ? box.hi.y : box.lo.y,
                           (corner & 4) ? box.hi.z : box.lo.z, 1.0);
        const glm::dvec4 c = m * p;
        // Written so that a NaN anywhere fails every test.
        const bool inside = c.w - c.x > ew + ex && c.w + c.x > ew + ex && c.w - c.y > ew + ey &&
                            c.w + c.y > ew + ey && c.w > ew && c.z - znear > ez &&
                            (!(zfar > 0.0) || zfar - c.z > ez);
        if (!inside) return false;
    }
    return true;
}

}  // namespace tessera
