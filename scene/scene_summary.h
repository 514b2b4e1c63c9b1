// SPDX-License-Identifier: Apache-2.0
//
// scene_summary.h — the text `tessera info SCENE` prints: counts, materials, images,
// lights, cameras, the world-space bounding box and the loader's warnings, one line per
// item. Called by tools/ (the info command) and tests, on the main thread; reads only.
#pragma once

#include <string>

#include "scene/scene.h"

namespace tessera::scene {

/// A readable, multi-line description of a loaded scene, ending in '\n'. Counts follow
/// shared/scenes/README.md: triangles and vertices are summed over the draws (every
/// instance counts), so they match MANIFEST.tsv. The bounding box is the contract's
/// (conventions.md "Camera"): float32 of the double world matrix times each position, over
/// every vertex of every draw that has triangles; "none" when there is no such draw.
std::string describeScene(const Scene& scene);

}  // namespace tessera::scene
