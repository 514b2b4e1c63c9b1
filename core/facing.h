// SPDX-License-Identifier: Apache-2.0
//
// facing.h — which side of a triangle the viewer sees, decided once per original
// triangle and shared by the rasterizer (culling, stage 2) and by shading of every
// backend (a back face of a double-sided material gets its normal negated), so that an
// agreeing pixel gets bit-identical colour from raster and ray casting.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "core/clip.h"
#include "core/snap.h"
#include "core/types.h"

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

/// The same rule from stage 1's per-vertex outputs for the triangle of vertices idx[0..2]:
/// the snapped area from `snapped` where no outcode (clip.h) has kOutUnsnappable, else
/// triangleFacing on `clip`. What the front end's scalar path and the shading of
/// double-sided draws use (the classifier kernel, setup_isa.cpp, decides the common case).
/// Inline: the shading of a double-sided million-triangle mesh calls it per triangle.
inline Facing vertexFacing(const uint32_t idx[3], const glm::vec4* clip, const SubpixelXY* snapped,
                           const uint32_t* outcode, int width, int height, bool mirrored) {
    if ((outcode[idx[0]] | outcode[idx[1]] | outcode[idx[2]]) & kOutUnsnappable)
        return triangleFacing(clip[idx[0]], clip[idx[1]], clip[idx[2]], width, height, mirrored);
    const int64_t area2 = snappedArea2(snapped[idx[0]], snapped[idx[1]], snapped[idx[2]]);
    if (area2 == 0) return Facing::Degenerate;
    return (area2 < 0) != mirrored ? Facing::Front : Facing::Back;
}

}  // namespace tessera
