// SPDX-License-Identifier: Apache-2.0
//
// triangle_order.h — the order in which the front end walks a primitive's triangles: along
// a Morton curve through their centroids, so that consecutive triangles are neighbours on
// the surface. Scanned meshes are stored in scan order (the Stanford dragon's 64-triangle
// clusters are strips across the model, whose normals spread too far for cluster_cull.h to
// drop more than 1.4% of them); along the curve a cluster is a compact patch, a back-facing
// one is dropped whole, and a chunk's records, a bin's list and the vertex rows they read
// stay close in memory. Triangles keep their primIds (the contract's identity): the front
// end writes primIdOf[position] into every record and fragment, and raster's depth test
// breaks ties by (instId, primId), not by arrival (raster.h), so the visibility buffer is
// bit for bit the one of the scene's own order (tests/core/triangle_order_test.cpp).
// Built once per scene, on the pool; read by the front end every frame.
#pragma once

#include <cstdint>
#include <vector>

#include "scene/scene.h"

namespace tessera {

/// One primitive's triangles in front-end order: position i is triangle primIdOf[i], whose
/// three vertex indices are indices[3i .. 3i + 2]. Empty: the primitive's own order.
struct TriangleOrder {
    std::vector<uint32_t> indices;
    std::vector<uint32_t> primIdOf;
    bool empty() const { return primIdOf.empty(); }
};

/// Every primitive's order, indexed like Scene::primitives.
struct TriangleOrders {
    std::vector<TriangleOrder> perPrimitive;
    /// Primitive p's order, or null where it keeps its own.
    const TriangleOrder* of(size_t p) const {
        return p < perPrimitive.size() && !perPrimitive[p].empty() ? &perPrimitive[p] : nullptr;
    }
};

/// Primitives of at most this many triangles keep their order: one cluster (cluster_cull.h)
/// or less, nothing to gain.
inline constexpr uint32_t kMinOrderedTriangles = 64;

/// The Morton order of the primitive's triangle centroids (21 bits an axis over the box of
/// its finite positions; a non-finite centroid sorts as the box's low corner), ties in
/// primId order. Empty at kMinOrderedTriangles triangles or fewer.
TriangleOrder spatialOrderOf(const scene::Primitive& prim);
/// Every primitive's spatial order, built on the pool.
TriangleOrders spatialOrders(const scene::Scene& scene);

}  // namespace tessera
