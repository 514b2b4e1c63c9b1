// SPDX-License-Identifier: Apache-2.0
//
// line_quad.h — the lecture notes' line quad: segment p q of width w pixels is the quad
// q - w/2 u, q + w/2 u, p + w/2 u, p - w/2 u, with u the unit normal of q - p in window
// space. Stage 1 builds every line primitive's quads each frame from its clip-space ends
// (vertex_stage.cpp), and the Embree reference builds its own from its double-precision
// transform (tools/embree_visibility.cpp) with this same rule. Pure function; any thread.
#pragma once

#include <cmath>

#include <glm/glm.hpp>

namespace tessera {

/// The part of segment (a, b), clip space, at or beyond znear (clip z is the view depth),
/// and where it starts and ends along the segment (sa <= sb in [0, 1]). False where the
/// whole segment is nearer than znear.
inline bool visiblePart(const glm::dvec4& a, const glm::dvec4& b, double znear, glm::dvec4& va, glm::dvec4& vb,
                        double& sa, double& sb) {
    sa = 0.0;
    sb = 1.0;
    if (a.z < znear && b.z < znear) return false;
    if (a.z < znear) sa = (znear - a.z) / (b.z - a.z);
    if (b.z < znear) sb = (a.z - znear) / (a.z - b.z);
    va = sa > 0.0 ? a + (b - a) * sa : a;
    vb = sb < 1.0 ? a + (b - a) * sb : b;
    return true;
}

/// Window coordinates (x right, y down, pixels) of a clip-space point in front of the eye.
inline glm::dvec2 windowOf(const glm::dvec4& c, int width, int height) {
    return {(c.x / c.w + 1.0) * 0.5 * double(width), (1.0 - c.y / c.w) * 0.5 * double(height)};
}

/// The clip-space corners of the line quad of segment (a, b), `width` pixels wide, in the
/// order of scene.h's Primitive::lineSegments (corners 0, 1 at a; 2, 3 at b), in double:
/// the quad of the segment's part at or beyond znear (an end behind the eye gives no window
/// direction, and a quad through the eye plane would cross itself), each corner its end
/// moved in clip space by the window offset times its end's w. The sides are ordered so
/// that the quad faces the camera (facing.h: a negative doubled window area is a front
/// face, unless `mirrored`), so culling never drops a line. Returns false, all corners at
/// a, where nothing is left to draw: the whole segment nearer than znear, or its visible
/// ends at one window point. (Shading does not read the corners' attributes: a line's
/// colour comes from its place along the segment, lineParameterAt.)
inline bool lineQuadCorners(const glm::dvec4& a, const glm::dvec4& b, double znear, int width, int height,
                            double lineWidth, bool mirrored, glm::dvec4 corners[4]) {
    const auto none = [&] {
        for (int k = 0; k < 4; ++k) corners[k] = a;
        return false;
    };
    glm::dvec4 va, vb;
    double sa, sb;
    if (!visiblePart(a, b, znear, va, vb, sa, sb)) return none();
    const glm::dvec2 d = windowOf(vb, width, height) - windowOf(va, width, height);
    const double length = std::sqrt(d.x * d.x + d.y * d.y);
    if (!(length > 0.0) || !std::isfinite(length)) return none();
    // Window (x right, y down): with u = (-dy, dx) / length the quad (a - u, a + u, b + u)
    // has doubled area 2 (u x d) = -2 length, a front face unless mirrored.
    glm::dvec2 u(-d.y / length, d.x / length);
    if (mirrored) u = -u;
    // Half the width along u, as a clip offset per unit of w.
    const double h = 0.5 * lineWidth;
    const glm::dvec2 ndc(u.x * h * 2.0 / double(width), -u.y * h * 2.0 / double(height));
    const auto offset = [&](const glm::dvec4& c, double side) {
        return glm::dvec4(c.x + side * ndc.x * c.w, c.y + side * ndc.y * c.w, c.z, c.w);
    };
    corners[0] = offset(va, -1.0);
    corners[1] = offset(va, 1.0);
    corners[2] = offset(vb, 1.0);
    corners[3] = offset(vb, -1.0);
    return true;
}

/// Where along segment (a, b) (0 at a, 1 at b) the pixel centre `centre` (window
/// coordinates) lies: its projection onto the visible part's window image, taken back to
/// the segment hyperbolically (through 1 / w, the lecture notes' perspective
/// interpolation), clamped to [0, 1]. Every backend's shading of a line pixel calls it.
inline double lineParameterAt(const glm::dvec4& a, const glm::dvec4& b, double znear, int width, int height,
                              const glm::dvec2& centre) {
    glm::dvec4 va, vb;
    double sa, sb;
    if (!visiblePart(a, b, znear, va, vb, sa, sb)) return 0.0;
    const glm::dvec2 pa = windowOf(va, width, height), d = windowOf(vb, width, height) - pa;
    const double length2 = d.x * d.x + d.y * d.y;
    if (!(length2 > 0.0)) return sa;
    const double t = std::fmin(1.0, std::fmax(0.0, ((centre.x - pa.x) * d.x + (centre.y - pa.y) * d.y) / length2));
    const double s = (t / vb.w) / ((1.0 - t) / va.w + t / vb.w);
    return sa + s * (sb - sa);
}

}  // namespace tessera
