// SPDX-License-Identifier: Apache-2.0
//
// bounds.h — the world-space box of a scene's drawn triangles, as the contract defines it
// for automatic framing (conventions.md "Camera"); `tessera info` prints the same box.
#pragma once

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace tessera::scene {

/// World-space box of every vertex of every drawn triangle primitive: float32 of the
/// double-precision world matrix times the position. Primitives without indices draw
/// nothing and are left out, and so are line primitives (the contract's box is of
/// triangle primitives).
struct Bounds {
    glm::vec3 min{0.0f}, max{0.0f};
    bool empty = true;
};
Bounds sceneBounds(const Scene& scene);

}  // namespace tessera::scene
