// SPDX-License-Identifier: Apache-2.0
//
// triangle_setup.h — stage 3 of 6. Snaps a (clipped) triangle to 1/256 pixel and builds
// what raster needs: fixed-point edge equations with the top-left rule folded in, the
// pixel bounding box, and the depth-key plane. In: clip-space vertices from stage 2.
// Out: SetupTriangle, appended in submission order and binned by stage 4.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "core/types.h"

#include "core/setup_triangle.h"

namespace tessera {

/// Depth key of a clip-space vertex: 1/w for perspective, -Z for orthographic.
inline double depthKeyOf(const glm::vec4& posClip, bool perspective) {
    return perspective ? 1.0 / double(posClip.w) : -double(posClip.z);
}

/// Solves the plane of the original triangle (false when it is seen edge-on).
bool depthPlaneOf(const glm::vec4& c0, const glm::vec4& c1, const glm::vec4& c2, int width,
                  int height, bool perspective, DepthPlane& plane);

/// Snaps the three clip-space vertices and fills `out`. Returns false (nothing to draw)
/// when a vertex cannot be snapped, the snapped area is zero, or no pixel centre of the
/// viewport lies in the snapped bounding box. Orientation does not matter for coverage:
/// both windings cover the same pixels. Any worker thread.
bool setupTriangle(const glm::vec4& c0, const glm::vec4& c1, const glm::vec4& c2, int width,
                   int height, const DepthPlane& depth, uint32_t instId, uint32_t primId,
                   SetupTriangle& out);

/// Stores the depth plane (and its float steps) in a set-up triangle.
inline void setDepthPlane(SetupTriangle& t, const DepthPlane& plane) {
    t.depth = plane;
}

/// The part of setupTriangle after snapping: vertices already in subpixel window
/// coordinates. Same return rule. (Tests feed the contract's fill-rule vectors through it.)
bool setupSnappedTriangle(const SubpixelXY s[3], const DepthPlane& depth, int width, int height,
                          uint32_t instId, uint32_t primId, SetupTriangle& out);

}  // namespace tessera
