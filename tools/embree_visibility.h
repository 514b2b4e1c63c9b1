// SPDX-License-Identifier: Apache-2.0
//
// embree_visibility.h — the independent visibility reference: Embree 3 casts one primary
// ray through each pixel centre (RTC_SCENE_FLAG_ROBUST) and fills the same visibility
// buffer raster does (instId = geomID, primId, depth key from t), which shade.cpp then
// shades with the same function. Used by `tessera render --backend raycast`, `validate`,
// tests and benches. The only code besides tests and benches that links Embree.
#pragma once

#include <memory>
#include <vector>

#include <glm/glm.hpp>

#include "core/frame_targets.h"
#include "core/vertex_stage.h"
#include "scene/scene.h"

namespace tessera::tools {

/// The Embree scene of one frame's geometry. Geometry is built in view space (double
/// world-to-view, rounded to float) so that rays start at the origin; back faces of
/// single-sided materials are rejected by an intersection filter that applies the shared
/// facing rule (facing.h), and only hits with znear <= Z <= zfar count.
///
/// Triangles the facing rule calls Degenerate (zero snapped area, or an edge-on plane
/// through the eye) are rejected too, for every material: raster draws nothing for them
/// (conventions.md "Degenerate triangles ... draw nothing"), and a pixel centre inside such
/// a sliver is always within the Agreement rule's edge distance anyway.
///
/// Keeps pointers into `scene` and `geometry`: both must outlive the object and stay
/// unchanged.
class EmbreeReference {
public:
    /// Builds the BVH (medium quality, robust). Main thread; Embree uses its own threads
    /// (oneTBB, so a tbb::global_control of the caller caps them). Throws
    /// std::runtime_error when Embree reports an error.
    EmbreeReference(const scene::Scene& scene, const FrameGeometry& geometry);
    ~EmbreeReference();
    EmbreeReference(const EmbreeReference&) = delete;
    EmbreeReference& operator=(const EmbreeReference&) = delete;

    /// One ray per pixel centre (rtcIntersect16 over 4x4-pixel packets, rows of packets in
    /// parallel on the oneTBB pool), filling `vb` (resized to the camera's image). When
    /// `hitUv` is given it receives Embree's own (u, v) per pixel ((0, 0) on background),
    /// for cross-checking the shared barycentric function. Main thread; read-only on the
    /// Embree scene, so several traces may run one after another on the same object.
    void trace(VisibilityBuffer& vb, std::vector<glm::vec2>* hitUv = nullptr) const;

    double buildMs() const { return buildMs_; }

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
    double buildMs_ = 0.0;
};

}  // namespace tessera::tools
