// SPDX-License-Identifier: Apache-2.0
//
// triangle_order.h — the order in which the front end walks a primitive's triangles: where
// the stored order is incoherent, along a Morton curve through their centroids, so that
// consecutive triangles are neighbours on the surface. Scanned meshes are stored in scan
// order (the Stanford dragon's 64-triangle clusters are strips across the model, whose
// normals spread too far for cluster_cull.h: it drops 192 of the 871k triangles at 1080p,
// 8,960 along the curve); along the curve a cluster is a compact patch, and a chunk's
// records, a bin's list and the vertex rows they read stay close in memory. Meshes stored
// row by row keep their order (kMinSpreadGain says why). Triangles keep their primIds (the
// contract's identity): the front end writes primIdOf[position] into every record,
// fragment and facing entry, and raster's depth test breaks ties by (instId, primId), not
// by arrival (raster.h), so the visibility buffer is bit for bit the one of the scene's
// own order (tests/core/triangle_order_test.cpp). Built once per scene, on the pool; read
// by the front end every frame.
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
/// or less, nothing to gain. Also the run length runSpread measures (a cluster's).
inline constexpr uint32_t kMinOrderedTriangles = 64;

/// How far runs of kMinOrderedTriangles consecutive triangles of `indices` (3 per
/// triangle, into prim's positions) spread: the mean diagonal of their position boxes.
double runSpread(const scene::Primitive& prim, const uint32_t* indices);

/// Where a primitive's stored order is already coherent (grids and UV spheres stored row
/// by row, whose runs are strips a few times longer than the curve's patches), walking it
/// as stored is as fast or faster: its vertex rows stream in order, which the hardware
/// prefetchers follow. So the curve is taken only where the stored runs spread at least
/// this many times wider than the curve's: measured (README, `--spatial-order`), the
/// Stanford dragon (16x) and bunny (9.5x) gain 4-5% and 3-4% a frame, the 4M height field
/// (3.6x) and MetalRough's UV spheres (2.9x) lose 6% and 2%, the 1M sphere (1.6x) neither.
inline constexpr double kMinSpreadGain = 5.0;

/// The Morton order of the primitive's triangle centroids (21 bits an axis over the box of
/// its finite positions; a non-finite centroid sorts as the box's low corner), ties in
/// primId order. Empty at kMinOrderedTriangles triangles or fewer.
TriangleOrder spatialOrderOf(const scene::Primitive& prim);
/// Every primitive's spatial order, built on the pool; unless `always`, only those that
/// narrow the runs kMinSpreadGain times (the others empty: walked as stored).
TriangleOrders spatialOrders(const scene::Scene& scene, bool always = false);

/// Renumbers the vertices of every primitive that spatialOrders walks along its curve (the
/// default choice) in the order that walk first reaches them; vertices no triangle uses
/// follow, in their own order. Every per-vertex array moves with its vertex and the
/// indices are rewritten, so each triangle keeps its primId, its vertices in their order
/// and all their values: the images are the same bit for bit. A mesh stored in scan order
/// keeps its vertices in that order too, so along the curve every group of triangles read
/// rows from a few strips far apart in memory: the front end's and the shading's vertex
/// reads were a chain of cache misses (on the Stanford dragon, cachegrind with a 1 MiB
/// last level: the classifier's, records kernel's and shading's read misses 1.84M -> 1.34M).
/// Once per scene, before a Renderer and any reference take it (tools::loadSceneArgument);
/// a primitive with an index out of range, or an attribute array not one a vertex, is
/// left alone.
void orderVerticesAlongWalks(scene::Scene& scene);

}  // namespace tessera
