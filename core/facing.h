// SPDX-License-Identifier: Apache-2.0
//
// facing.h — which side of a triangle the viewer sees, decided once per original
// triangle and shared by the rasterizer (culling, stage 2) and by shading of every
// backend (a back face of a double-sided material gets its normal negated), so that an
// agreeing pixel gets bit-identical colour from raster and ray casting.
#pragma once

#include <glm/glm.hpp>

namespace tessera {

enum class Facing : uint8_t { Front, Back, Degenerate };

/// conventions.md "Facing": the sign of the snapped area when all three vertices can be
/// snapped (w > 0, inside the snap limit), exactly as setup sees them. For a triangle that
/// must be clipped first (it crosses the near plane or leaves the guard band) its snapped
/// vertices do not exist; then the sign of det[x y w] of the clip-space vertices decides,
/// which equals the screen orientation of every visible (w > 0) part of the triangle.
/// `mirrored`: the node's world matrix has a negative determinant (glTF flips winding).
Facing triangleFacing(const glm::vec4& c0, const glm::vec4& c1, const glm::vec4& c2,
                      int width, int height, bool mirrored);

}  // namespace tessera
