// SPDX-License-Identifier: Apache-2.0
//
// bounds.cpp — sceneBounds (bounds.h). Main thread, once per command.
#include "scene/bounds.h"

namespace tessera::scene {

Bounds sceneBounds(const Scene& scene) {
    Bounds b;
    for (const Draw& draw : scene.draws) {
        const Primitive& prim = scene.primitives[draw.primitive];
        // The contract's box is of triangle primitives' vertices: line primitives (drawn
        // as quads since the contract was written) are left out, as they were then.
        if (prim.indices.empty() || prim.lineSegments) continue;
        for (const glm::vec3& p : prim.positions) {
            const glm::vec3 w = glm::vec3(draw.world * glm::dvec4(glm::dvec3(p), 1.0));
            b.min = b.empty ? w : glm::min(b.min, w);
            b.max = b.empty ? w : glm::max(b.max, w);
            b.empty = false;
        }
    }
    return b;
}

}  // namespace tessera::scene
