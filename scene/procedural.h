// SPDX-License-Identifier: Apache-2.0
//
// procedural.h — built-in scenes: the demo scene `tessera render` draws without a file,
// and the analytic test and benchmark scenes (fans, grids, spheres, boxes). Main thread.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include <glm/glm.hpp>

#include "scene/line_primitive.h"  // makeLineQuads, for built-in scenes of lines
#include "scene/scene.h"

namespace tessera::scene {

/// Adds a primitive and one draw of it (next instId) with the given world matrix.
uint32_t addMesh(Scene& scene, Primitive primitive, const glm::dmat4& world = glm::dmat4(1.0));

/// UV sphere of `rings` x `segments` quads (2 triangles each), outward normals, unit radius.
Primitive makeSphere(int rings, int segments);
/// Axis-aligned unit cube [-0.5, 0.5]^3, 12 triangles, flat normals, counter-clockwise outside.
Primitive makeCube();
/// Grid of nx x ny quads on z = 0 spanning [0, 1]^2, vertices jittered by `jitter` of a cell
/// (deterministic in `seed`), normals +Z; shared vertices, so it is watertight.
Primitive makeGrid(int nx, int ny, float jitter = 0.0f, uint32_t seed = 1);
/// Fan of `count` triangles around the origin in the z = 0 plane, radius 1.
Primitive makeFan(int count);
/// Height field of nx x ny quads over [-1, 1]^2 (y up), smooth bumps.
Primitive makeHeightField(int nx, int ny);

/// The axes: the unit segments from the origin along +X, +Y, +Z, each white at the origin
/// and red, green or blue at its end, and a cube of edge 0.5 at (1, 1, 1) (for depth).
Scene makeAxesScene();

/// The demo scene: a few spheres and a box on a floor, three lights of every kind.
Scene makeDemoScene();

/// Built-in scenes by name ("demo", "axes", "sphere:N" with N triangles, "heightfield:N",
/// "cube", "fan:N", "grid:N"), for `tessera render builtin:NAME`. Throws
/// std::invalid_argument for an unknown name.
Scene makeBuiltinScene(const std::string& name);

}  // namespace tessera::scene
