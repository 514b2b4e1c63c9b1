// SPDX-License-Identifier: Apache-2.0
//
// facing.cpp — the facing rule of facing.h. Any thread; pure function.
#include "core/facing.h"

#include "core/snap.h"

namespace tessera {

Facing triangleFacing(const glm::vec4& c0, const glm::vec4& c1, const glm::vec4& c2, int width,
                      int height, bool mirrored) {
    bool front;
    SubpixelXY s0, s1, s2;
    if (c0.w > 0.0f && c1.w > 0.0f && c2.w > 0.0f &&
        snapToSubpixel(clipToWindow(c0.x, c0.y, c0.w, width, height), s0) &&
        snapToSubpixel(clipToWindow(c1.x, c1.y, c1.w, width, height), s1) &&
        snapToSubpixel(clipToWindow(c2.x, c2.y, c2.w, width, height), s2)) {
        const int64_t area2 = snappedArea2(s0, s1, s2);
        if (area2 == 0) return Facing::Degenerate;
        front = area2 < 0;  // counter-clockwise on screen (y down)
    } else {
        // det[x y w] = w0 w1 w2 * (NDC area, y up): positive = counter-clockwise.
        const glm::dvec3 r0(c0.x, c0.y, c0.w), r1(c1.x, c1.y, c1.w), r2(c2.x, c2.y, c2.w);
        const double det = glm::dot(r0, glm::cross(r1, r2));
        if (det == 0.0 || !(det == det)) return Facing::Degenerate;
        front = det > 0.0;
    }
    if (mirrored) front = !front;
    return front ? Facing::Front : Facing::Back;
}

}  // namespace tessera
