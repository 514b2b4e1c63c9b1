// SPDX-License-Identifier: Apache-2.0
//
// vertex_stage.h — stage 1 of 6. Object space -> our clip space for every vertex of every
// draw, plus the per-draw matrices shading needs. In: scene::Scene, CameraSetup.
// Out: FrameGeometry, read by clip/setup (stages 2-3), by shade (stage 6) and by the
// Embree reference, so that every backend sees the same float clip-space vertices.
#pragma once

#include <vector>

#include <glm/glm.hpp>

#include "core/camera.h"
#include "core/types.h"
#include "core/kernels.h"
#include "scene/scene.h"

namespace tessera {

/// Per-draw transforms, all float32 rounded from double-precision products.
struct DrawTransforms {
    glm::mat4 objectToClip{1.0f};      // camera projection * view * world
    glm::mat4 objectToEyeWorld{1.0f};  // world, translated so the eye is the origin
    glm::mat3 normalToWorld{1.0f};     // inverse transpose of world's 3x3
    bool mirrored = false;             // det(world) < 0
};

/// A light in the eye-relative world space shading works in.
struct FrameLight {
    scene::LightType type = scene::LightType::Directional;
    glm::vec3 radiance{1.0f};     // colour * intensity (l_diffuse = l_specular)
    glm::vec3 positionRel{0.0f};  // light position minus eye
    glm::vec3 direction{0.0f, 0.0f, -1.0f};  // unit, the way the light travels
    float range = 0.0f;           // 0 = no window
    float cosOuter = 0.0f, cosInner = 1.0f;
};

/// Everything per frame that depends on the camera but not on pixels.
struct FrameGeometry {
    CameraSetup camera;
    CameraMatrices matrices;
    std::vector<DrawTransforms> draws;              // parallel to Scene::draws
    std::vector<std::vector<glm::vec4>> posClip;    // per draw, per vertex
    // Shading inputs per vertex, computed once per frame instead of once per pixel:
    std::vector<std::vector<glm::vec3>> posEye;     // world position minus the eye
    std::vector<std::vector<glm::vec3>> normalWorld;  // unit world normal; (0,0,0) = unusable
    std::vector<std::vector<uint8_t>> facing;       // per triangle of a double-sided draw
                                                    // (else empty), a Facing (facing.h)
    // Per vertex, for the front end: snapped window position (valid when the outcode has
    // no kOutUnsnappable bit) and the clip outcode (clip.h).
    std::vector<std::vector<SubpixelXY>> snapped;
    std::vector<std::vector<uint32_t>> outcode;
    std::vector<uint32_t> outcodeUnion;             // per draw: the OR of its vertices' outcodes
    std::vector<uint32_t> drawOfInstance;           // instId -> index in Scene::draws, or kNoId
    std::vector<FrameLight> lights;                 // the default light when the scene has none
    glm::vec3 forward{0.0f, 0.0f, -1.0f};           // camera forward, world
};

/// Where stage 1 also writes the shading kernel's flat vertex planes (shade_data.h), in the
/// same pass as the AoS outputs: draw d's vertex i at index base[d] + i. A null plane (or
/// null normal planes, when no draw has normals) is not written.
struct ShadeVertexPlanes {
    const uint32_t* base = nullptr;  // per draw
    // Rows of four floats per vertex (shade_data.h ShadeFrame), the fourth written 0.
    float* clip = nullptr;    // x, y, w
    float* eye = nullptr;     // x, y, z
    float* normal = nullptr;  // x, y, z
};

/// Computes the camera matrices, per-draw transforms, lights and every clip-space vertex:
/// clip = (projection * view * world) * (p, 1) in double, rounded to float once, so that
/// every ISA and backend gets the same bits. Main thread; parallel over ranges of
/// vertices (and then of triangles) of every draw, so one big mesh uses every worker.
/// `kernels` picks the transform kernel (null: selectKernels()).
FrameGeometry transformVertices(const scene::Scene& scene, const CameraSetup& camera,
                                const KernelTable* kernels = nullptr);
/// The same into `g`, reusing its buffers from the last frame (no page faults per frame),
/// and into `planes` where given.
void transformVertices(const scene::Scene& scene, const CameraSetup& camera, FrameGeometry& g,
                       const KernelTable* kernels = nullptr, const ShadeVertexPlanes* planes = nullptr);

}  // namespace tessera
