// SPDX-License-Identifier: Apache-2.0
//
// gltf_loader.h — glTF 2.0 in: a .gltf or .glb file -> scene::Scene, following
// conventions.md ("Scene", "Triangles, their identity and facing", "What of glTF is
// honoured"). Called once per run on the main thread by tools/ (render, validate, info),
// benches and tests. gltf_loader.cpp is the only translation unit that includes tinygltf.
#pragma once

#include <stdexcept>
#include <string>

#include "scene/scene.h"

namespace tessera::scene {

/// Why a file could not be loaded. what() is always one line, "PATH: what is wrong", e.g.
/// "foo.glb: accessor 3 (POSITION of mesh 0 primitive 1) reads bytes 0..4800 but
/// bufferView 2 has 1200 bytes".
struct LoadError : std::runtime_error {
    using runtime_error::runtime_error;
};

/// Loads the default scene of a glTF 2.0 file: `.glb` when the file starts with the GLB
/// magic (or is named *.glb), JSON `.gltf` otherwise, with external or embedded (data:
/// URI) buffers and images. Returns the flat render scene: draws in instId order (every
/// mesh primitive consumes an instId, also the skipped ones), shared Primitives per mesh
/// primitive, the materials and decoded images those draws use, lights and cameras of the
/// default scene in traversal order. Ignored features (alphaMode, normal and occlusion
/// textures, skins, morph targets, animations, points and lines, unknown extensions) leave
/// one entry each in Scene::warnings, as do tinygltf's own warnings.
///
/// Throws LoadError for anything it cannot load faithfully: a missing or unreadable file,
/// a malformed container or JSON, out-of-range indices or byte ranges, non-finite
/// positions, cyclic node graphs, a required extension it does not implement, or sizes
/// beyond its sanity caps (which keep memory bounded on hostile input). It never reads
/// out of bounds and never blocks on devices or FIFOs named by a URI.
/// Main thread or any thread; calls on different files may run concurrently.
Scene loadGltf(const std::string& path);

}  // namespace tessera::scene
