// SPDX-License-Identifier: Apache-2.0
//
// clip.h — stage 2 of 6. Culls and clips one assembled triangle in our clip space
// (x, y, Z, w; camera.h): trivial frustum reject, then Sutherland-Hodgman against the
// near plane (Z >= znear), the far plane when finite (Z <= zfar) and the guard band, so
// that every output vertex can be snapped. Called per triangle by the geometry front end
// (renderer.cpp) on any worker thread; pure functions, no allocation.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "core/snap.h"

namespace tessera {

/// The planes a frame clips against, fixed per frame.
struct ClipPlanes {
    float znear = 0.1f;
    float zfar = 0.0f;       // 0 = infinite
    double guardX = 0.0;     // x/w range that keeps window x inside +-kGuardBandPx
    double guardXMinus = 0.0;
    double guardYPlus = 0.0, guardYMinus = 0.0;
    double coordinateLimit = 0.0;  // |x/w|, |y/w| beyond which a vertex is refused
};
ClipPlanes makeClipPlanes(double znear, double zfar, int width, int height);

enum class ClipResult : uint8_t {
    Outside,  // entirely outside one frustum plane: draw nothing
    Inside,   // needs no clipping: use the three input vertices as they are
    Clipped,  // `polygon` holds the visible part (count >= 3), as a fan from vertex 0
};

/// Per-vertex outcode bits (computed once per vertex in stage 1): which frustum sides a
/// vertex lies beyond (for trivial rejection: all three beyond the same side) and which
/// clip planes it violates or whether it cannot be snapped (then the triangle is clipped).
enum ClipOutcode : uint32_t {
    kOutRight = 1, kOutLeft = 2, kOutTop = 4, kOutBottom = 8,  // x > w, x < -w, y > w, y < -w
    kOutNear = 16, kOutFar = 32,                               // Z < znear, Z > zfar
    kOutGuard = 64,                                            // beyond the guard band
    kOutUnsnappable = 128,                                     // w <= 0 or not finite
    kOutBeyondLimit = 256,                                     // beyond kMaxCoordinatePx
    kRejectMask = kOutRight | kOutLeft | kOutTop | kOutBottom | kOutNear | kOutFar,
    kClipMask = kOutNear | kOutFar | kOutGuard | kOutUnsnappable,
};
uint32_t clipOutcode(const glm::vec4& posClip, const ClipPlanes& planes);

/// Stage 1's per-vertex decision for a clip-space vertex: its outcode, and its snapped
/// window position (kOutUnsnappable added where snapping fails; (0, 0) where unsnappable).
/// The transform kernels' scalar tail and the line quads' corners (vertex_stage.cpp).
inline uint32_t outcodeAndSnap(const glm::vec4& c, const ClipPlanes& planes, int width, int height,
                               SubpixelXY& snapped) {
    uint32_t code = clipOutcode(c, planes);
    snapped = SubpixelXY{0, 0};
    if (!(code & kOutUnsnappable) && !snapToSubpixel(clipToWindow(c.x, c.y, c.w, width, height), snapped))
        code |= kOutUnsnappable;
    if (code & kOutUnsnappable) snapped = SubpixelXY{0, 0};
    return code;
}

inline constexpr int kMaxClipVertices = 3 + 6;  // each plane adds at most one vertex

struct ClipPolygon {
    glm::vec4 v[kMaxClipVertices];
    int count = 0;
};

/// Classifies and, when needed, clips the triangle (c0, c1, c2). New vertices on an edge
/// are interpolated in double from the edge's endpoints taken in a canonical order (the
/// endpoint inside the plane first), so two triangles sharing an edge get
/// bit-identical new vertices and stay watertight. Vertex order (and so orientation) is
/// preserved.
ClipResult clipTriangle(const glm::vec4& c0, const glm::vec4& c1, const glm::vec4& c2,
                        const ClipPlanes& planes, ClipPolygon& polygon);

}  // namespace tessera
