// SPDX-License-Identifier: Apache-2.0
//
// inside_view.h — stage 1's whole-draw test: when the box of a primitive's positions, taken
// through the frame's object-to-clip matrix, lies inside the view frustum by more than
// stage 1's roundings can move a vertex, every vertex of the draw gets outcode 0 (clip.h),
// so the transform kernel skips that per-vertex classification (half of its instructions on
// the 4M height field, callgrind) and only snaps. Exact: the outcodes, snapped positions
// and clip rows are bit for bit those of the full test (tests/core/inside_view_test.cpp).
// The boxes are built once per scene; the test runs per draw, per frame, on the main thread.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "core/clip.h"
#include "scene/scene.h"

namespace tessera {

/// The object-space box of one primitive's positions. `usable` is false where the test
/// cannot vouch for every vertex: no positions, or one that is not finite.
struct PositionBox {
    glm::dvec3 lo{0.0}, hi{0.0};
    bool usable = false;
};
PositionBox positionBoxOf(const scene::Primitive& prim);
/// Every primitive's box (indexed like Scene::primitives), built on the pool.
std::vector<PositionBox> positionBoxes(const scene::Scene& scene);

/// True when every point of `box`, transformed as stage 1 does (float of the double
/// product objectToClip * (p, 1)), gets outcode 0 from clip.h's rules for these planes and
/// this viewport, and snaps (snap.h). False is always safe: the kernel then tests each
/// vertex.
bool boxInsideView(const PositionBox& box, const glm::dmat4& objectToClip, const ClipPlanes& planes, int width,
                   int height);

}  // namespace tessera
