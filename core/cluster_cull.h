// SPDX-License-Identifier: Apache-2.0
//
// cluster_cull.h — stage 2's first decision, made for 64 triangles at once: a cluster of a
// single-sided draw whose triangles all face away from the eye by more than snapping can
// turn them is dropped before its indices and vertices are read. Exact: every triangle of a
// dropped cluster is one the per-triangle classifier would drop too (a back face after
// snapping, or one dropped before facing), so the visibility buffer is bit for bit the same
// with and without it (tests/core/cluster_cull_test.cpp). Bounds built once per scene, on
// the pool; the test per cluster on the front end's worker, per frame.
#pragma once

#include <cstdint>
#include <vector>

#include <glm/glm.hpp>

#include "core/camera.h"
#include "core/triangle_order.h"
#include "scene/scene.h"

namespace tessera {

/// Triangles per cluster: consecutive primIds, clusters aligned to multiples of this.
inline constexpr uint32_t kClusterTriangles = 64;

/// Object-space bounds of one cluster: its vertices within `radius` of `centre`, every
/// triangle's unit normal within the cone (axis, cosAngle), every doubled area at least
/// `minArea2` and every edge at most `maxEdge`. `cullable` is false where no facing can
/// be promised: a triangle of zero area with three distinct vertices (snapping may give it
/// either facing), or normals spread over a half-space or more.
struct ClusterBounds {
    glm::dvec3 centre{0.0}, axis{0.0};
    double radius = 0.0, cosAngle = 0.0, sinAngle = 1.0, minArea2 = 0.0, maxEdge = 0.0;
    bool cullable = false;
};

/// The bounds of every cluster of every primitive a single-sided draw shows (empty for the
/// others: no work for what culling never reads). Indexed [primitive][cluster].
/// Clusters are 64 consecutive triangles of the front end's order: the primitive's own, or
/// `order`'s (triangle_order.h), which the front end then must walk too.
struct ClusterCulling {
    std::vector<std::vector<ClusterBounds>> perPrimitive;
    const TriangleOrders* order = nullptr;  // the order the bounds were built for
};
ClusterCulling buildClusterCulling(const scene::Scene& scene, const TriangleOrders* order = nullptr);
/// One primitive's clusters, of its own order or of `order` (exposed for tests).
std::vector<ClusterBounds> clusterBoundsOf(const scene::Primitive& prim, const TriangleOrder* order = nullptr);

/// One draw's constants for the test below in one frame: the double object-to-clip matrix
/// stage 1 transforms with, the eye in object space, and the screen scale. `enabled` is false
/// where the test does not apply (an orthographic camera, a double-sided material).
struct ClusterCullFrame {
    glm::dmat4 objectToClip{1.0};
    glm::dvec3 eye{0.0};
    double areaScale = 0.0;  // |doubled area| in subpixels^2 = areaScale * |D| / (w0 w1 w2)
    double halfWidthSub = 0.0, halfHeightSub = 0.0;  // W/2, H/2 in subpixels
    double rowNormX = 0.0, rowNormY = 0.0, rowNormW = 0.0;  // |linear part| of rows x, y, w
    double eyeError = 0.0;   // how far `eye` may be from the exact null point of the matrix
    bool enabled = false;
};
ClusterCullFrame clusterCullFrame(const CameraSetup& camera, const CameraMatrices& matrices,
                                  const scene::Draw& draw, bool doubleSided);

/// True when every triangle of the cluster is certainly dropped by stage 2 this frame.
bool clusterIsBackFacing(const ClusterBounds& cluster, const ClusterCullFrame& frame);

}  // namespace tessera
