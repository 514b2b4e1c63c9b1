// SPDX-License-Identifier: Apache-2.0
//
// extreme_scenes.h — procedural scenes at the edges of what the pipeline must handle
// (issue #4): sliver fans, one-pixel grids, closed meshes with shared vertices, sub-pixel
// and zero-area triangles, vertices 1e12+ pixels away, geometry through the near plane,
// surfaces 1e-6 apart at deep depth ranges, far-from-origin scenes and mirrored instances.
// Plain scene data (GLM only). Built on the main thread by tests/golden/extremes_test.cpp.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace tessera::scene::extreme {

// --- Closed meshes: every edge shared by exactly two triangles, by index ----------------

/// Icosahedron subdivided `subdivisions` times (20 * 4^n triangles), vertices projected to
/// the unit sphere and shared between triangles, counter-clockwise seen from outside,
/// outward unit normals. Closed and convex.
Primitive makeIcosphere(int subdivisions);

/// The box [-0.5, 0.5]^3 with its 8 corners shared, 12 triangles counter-clockwise seen
/// from outside, no normals (shading falls back to the face normal). Closed and convex.
Primitive makeClosedBox();

/// The same primitive with every triangle's winding reversed (clockwise fronts).
Primitive reversedWinding(Primitive primitive);

/// Directed edges that are not matched by exactly one opposite edge, with vertices at
/// bit-identical positions merged: 0 for a closed, consistently oriented mesh (split
/// vertices along seams allowed). Triangles that collapse under the merge are ignored.
uint64_t openOrNonManifoldEdges(const Primitive& primitive);

// --- Cameras -----------------------------------------------------------------------------

/// An orthographic camera that maps world (x, y, z) to window (x, height - y): one world
/// unit per pixel, looking down -Z from z = `eyeZ`, so view depth Z = eyeZ - z. Scenes
/// built "in pixel space" use it.
Camera pixelOrthoCamera(int width, int height, double eyeZ = 1000.0);

/// A perspective camera at `eye` looking at `target` (+Y up), yfov in degrees.
Camera perspectiveCamera(const glm::dvec3& eye, const glm::dvec3& target, double yfovDeg,
                         double znear, double zfar = 0.0);

// --- Watertightness ----------------------------------------------------------------------

/// A fan of `count` slivers around one vertex at window (cx, cy) (pixel space, see
/// pixelOrthoCamera), rim radius `radiusPx`. The rim angles are jittered (fixed seed) and
/// every 97th triangle is made 1e-4 of the mean angle wide, so the fan mixes slivers of
/// every width. Front-facing; one draw.
Scene makeSliverFanScene(int count, int width, int height, double cx, double cy, double radiusPx);

/// A grid of nx x ny quads (2 triangles each) with shared, jittered vertices covering the
/// window rectangle `rectPx` = (x0, y0, x1, y1) (pixel space); boundary vertices are not
/// jittered, so the covered region is exactly the rectangle. Front-facing; one draw.
Scene makePixelGridScene(int nx, int ny, int width, int height, const glm::dvec4& rectPx,
                         float jitter, uint32_t seed);

/// Closed convex solids in a row seen from outside with a perspective camera: an
/// icosphere, a box, a flattened and rotated icosphere, a small distant icosphere.
/// `doubleSided`: whether their material culls back faces.
Scene makeConvexSolidsScene(bool doubleSided);

/// A fan of `count` triangles around a vertex at the image centre whose rim lies
/// `rimDistancePx` pixels away (pixel space): every triangle is clipped by the guard band,
/// and neighbours share the clipped edges. Covers the whole window exactly once.
Scene makeHugeFanScene(int count, int width, int height, double rimDistancePx);

// --- Sub-pixel and degenerate triangles ---------------------------------------------------

/// Triangles that cover no pixel centre (inside one pixel off its centre, around pixel
/// corners, long slivers between two rows of centres, a centre on a right or bottom edge),
/// plus a few that each cover exactly one known centre (a centre on a left or top edge,
/// a tiny triangle around a centre). All vertices lie on the 1/256-pixel grid in pixel
/// space. `expectedCovered` receives, per covered pixel, (x, y, primId).
Scene makeSubPixelScene(int width, int height, uint32_t seed, std::vector<glm::ivec3>* expectedCovered);

/// Triangles of zero area: collinear (including a line through pixel centres and one
/// across the whole window), repeated indices, coincident positions under distinct
/// indices, zero area after snapping, and non-finite (NaN, +-inf) positions. Pixel space;
/// single-sided and double-sided draws of the same primitive.
Scene makeZeroAreaScene(int width, int height);

// --- Clipping ------------------------------------------------------------------------------

/// A floor of `cells` x `cells` shared-vertex quads spanning `sizeM` metres around the
/// point below the eye, seen from `eyeHeightM` above it: triangles cross the near plane
/// and pass behind the eye. Camera looks along -Z, slightly down.
Scene makeFloorThroughEyeScene(int cells, double sizeM, double eyeHeightM, double znear);

/// An orthographic camera like pixelOrthoCamera but centred on the world origin: world
/// (x, y) is window (x + width / 2, height / 2 - y). With power-of-two image sizes the
/// clip-space transform is exact for every float position.
Camera centredOrthoCamera(int width, int height, double eyeZ = 1000.0);

/// One triangle per entry of `log2DistancesPx` (instId i for entry i, centredOrthoCamera):
/// vertices (-d, -s d), (d, s d) and (0, d) with d = 2^k pixels and slope s = `slopes`[i],
/// an odd multiple of a power of two below 1, so every coordinate is an exact float, the
/// edge y = s x crosses the window through its centre and no pixel centre lies on it. The
/// triangle covers the part of the window above that edge (world y up). Draw i sits at
/// z = i, so later triangles are nearer and none ties in depth.
Scene makeFarVertexScene(int width, int height, const std::vector<int>& log2DistancesPx,
                         const std::vector<double>& slopes);

/// Triangles with one vertex at a view depth close to zero (+-1e-30, +-1e-45, +-0) or
/// behind the eye (-5, and -1e30 when `farBehind`), the other two at depth 3, plus one
/// triangle with a vertex exactly at the eye (edge-on: draws nothing, always the last
/// draw). Perspective camera at the origin looking down -Z with the given znear.
Scene makeNearZeroWScene(double znear, bool farBehind = true);

// --- Depth ---------------------------------------------------------------------------------

/// Pairs of parallel, tilted quads at view distances `distances`, the second surface of
/// each pair `relativeGap` of the distance behind the first; each pair occupies its own
/// column of a 2:1 image, with the farther surface submitted first in the upper half and
/// the nearer first in the lower half. Camera at the origin looking down -Z (yfov 40
/// degrees), with `znear` and `zfar` (0 = infinite). Draws 2k / 2k + 1 are the far / near
/// surface of pair k in the upper half, draws 2n + 2k / 2n + 2k + 1 the near / far surface
/// of pair k in the lower half (n pairs).
Scene makeDepthPairsScene(const std::vector<double>& distances, double relativeGap, double znear,
                          double zfar);

/// Two large planes crossing at a shallow angle at view distance `distance`: their
/// relative Z difference sweeps through 0 along the image's x axis, so every gap from
/// 1e-9 to 1e-4 occurs. Used to measure the depth key's resolution.
Scene makeCrossingPlanesScene(double distance, double znear, double zfar);

// --- Scale and orientation -------------------------------------------------------------------

/// The same small world (an icosphere, a box and a floor grid, vertices on a 1/16 m grid,
/// about 60 m across) with float32 positions `offsetM` metres from the origin along
/// (1, 0.5, -0.75) / |..|, and a perspective camera at the same relative place (double).
/// `throughNode`: the offset sits in the node matrix (double) instead of the positions.
Scene makeOffsetScene(double offsetM, bool throughNode);

/// Boxes in a row: plain, mirrored in x, mirrored in x, y and z, rotated 180 degrees by
/// two mirrors, reversed winding, reversed winding + mirrored in x, each single-sided.
/// Draws in that order; `insideOut` receives per draw whether the viewer must see its
/// inside (far faces): exactly the reversed windings, since glTF's rule (a negative
/// determinant reverses the front-face winding) makes mirroring change nothing.
Scene makeMirroredInstancesScene(std::vector<bool>* insideOut);

}  // namespace tessera::scene::extreme
