// SPDX-License-Identifier: Apache-2.0
//
// vertex_stage.h — stage 1 of 6. Object space -> our clip space for every vertex of every
// draw, plus the per-draw matrices shading needs. In: scene::Scene, CameraSetup.
// Out: FrameGeometry, read by clip/setup (stages 2-3), by shade (stage 6) and by the
// Embree reference, so that every backend sees the same float clip-space vertices.
#pragma once

#include <span>
#include <vector>

#include <glm/glm.hpp>

#include "core/camera.h"
#include "core/frame_memory.h"
#include "core/inside_view.h"
#include "core/types.h"
#include "core/kernels.h"
#include "scene/scene.h"

namespace tessera {

/// Per-draw transforms, all float32 rounded from double-precision products.
struct DrawTransforms {
    glm::mat4 objectToClip{1.0f};      // camera projection * view * world
    glm::mat4 objectToEyeWorld{1.0f};  // world, translated so the eye is the origin
    glm::mat3 normalToWorld{1.0f};     // inverse transpose of world's 3x3
    glm::dmat3 normalToWorldExact{1.0};  // the same in double (shading's world normals)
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

/// The eye-relative world position of a point from its clip coordinates, the inverse of the
/// camera's view and projection (camera.cpp: clip x = scaleX x_view, y = scaleY y_view,
/// z = the view depth Z): p = x A + y B + z C with A = right / scaleX, B = up / scaleY,
/// C = forward, in float, in that order. Shading derives its positions this way from the
/// clip rows it reads anyway, instead of stage 1 writing a second row per vertex
/// (every backend and the reference shade through it, so all see the same bits).
struct EyeFromClip {
    float a[3] = {1.0f, 0.0f, 0.0f}, b[3] = {0.0f, 1.0f, 0.0f}, c[3] = {0.0f, 0.0f, -1.0f};
};
inline glm::vec3 eyeRelativeFromClip(const EyeFromClip& m, const glm::vec4& clip) {
    glm::vec3 p;
    for (int r = 0; r < 3; ++r) p[r] = (m.a[r] * clip.x + m.b[r] * clip.y) + m.c[r] * clip.z;
    return p;
}
EyeFromClip eyeFromClipOf(const CameraMatrices& matrices);

/// Everything per frame that depends on the camera but not on pixels (FrameGeometry below).
struct FrameGeometryFields {
    CameraSetup camera;
    CameraMatrices matrices;
    std::vector<DrawTransforms> draws;              // parallel to Scene::draws
    // Per vertex of every draw, each stream in one flat array: draw d's vertex i is element
    // vertexBase[d] + i, so the shading kernel reads the streams in place through one pointer
    // each (shade_data.h ShadeFrame) and stage 1 writes every value once. The spans are each
    // draw's part. The arrays end in one spare element (simd gatherRows4 reads a row of
    // three floats as four).
    std::vector<uint32_t> vertexBase;                 // per draw
    std::vector<std::span<glm::vec4>> posClip;        // per draw, per vertex
    // (Eye-relative positions and world normals are not here: shading derives the first
    // from the clip rows, eyeFromClip, and turns the object normals of just the triangles
    // it shows, through DrawTransforms::normalToWorldExact; shade_data.h says why.)
    UnwrittenVector<glm::vec4> clipRows;              // the array behind the spans
    EyeFromClip eyeFromClip;
    // Per triangle of a double-sided draw (else an empty span), a Facing (facing.h); see
    // FacingTable for which are set. One flat array, like the vertex streams: draw d's
    // triangle t is facingBytes[triangleBase[d] + t] (single-sided draws keep their unused
    // part), so shading reads the entries in place with no copy per frame. It ends in one
    // spare entry (shading's masked lanes read entry 0 of an empty frame).
    std::vector<uint32_t> triangleBase;               // per draw
    std::vector<std::span<uint8_t>> facing;           // per draw, per triangle
    std::vector<uint8_t> facingBytes;                 // the array behind the spans
    // Per vertex, for the front end: snapped window position (valid when the outcode has
    // no kOutUnsnappable bit) and the clip outcode (clip.h).
    // Stage 1 writes every element each frame; resizing leaves them unwritten (the first
    // frame of the 4M height field spent ~40 ms of its transform zeroing them).
    std::vector<UnwrittenVector<SubpixelXY>> snapped;
    std::vector<UnwrittenVector<uint32_t>> outcode;
    std::vector<uint32_t> outcodeUnion;             // per draw: the OR of its vertices' outcodes
    std::vector<uint8_t> insideView;                // per draw: its box passed boxInsideView, so
                                                    // stage 1 skipped the outcode tests (all 0)
    std::vector<uint32_t> drawOfInstance;           // instId -> index in Scene::draws, or kNoId
    std::vector<FrameLight> lights;                 // the default light when the scene has none
    glm::vec3 forward{0.0f, 0.0f, -1.0f};           // camera forward, world
};

/// The fields, with copies whose spans point into the copy's own arrays (a move keeps the
/// arrays' buffers, so the spans stay right).
struct FrameGeometry : FrameGeometryFields {
    FrameGeometry() = default;
    FrameGeometry(FrameGeometry&&) = default;
    FrameGeometry& operator=(FrameGeometry&&) = default;
    FrameGeometry(const FrameGeometry& o) : FrameGeometryFields(o) { rebindSpans(o); }
    FrameGeometry& operator=(const FrameGeometry& o) {
        if (this != &o) {
            FrameGeometryFields::operator=(o);
            rebindSpans(o);
        }
        return *this;
    }

private:
    void rebindSpans(const FrameGeometry& from);
};

/// Computes the camera matrices, per-draw transforms, lights and every clip-space vertex:
/// clip = (projection * view * world) * (p, 1) in double, rounded to float once, so that
/// every ISA and backend gets the same bits. Main thread; parallel over ranges of
/// vertices (and then of triangles) of every draw, so one big mesh uses every worker.
/// `kernels` picks the transform kernel (null: selectKernels()).
FrameGeometry transformVertices(const scene::Scene& scene, const CameraSetup& camera,
                                const KernelTable* kernels = nullptr);

/// Which entries of FrameGeometry::facing stage 1 sets.
enum class FacingTable {
    Every,      // every triangle's: what ray casting and the scalar references read
    FrontEnd,   // none, only sized: the rasterizer's front end sets those of the triangles
                // it sets up (FrontEndOptions::facing), the only ones its frame bins as back
                // faces or shades; the rest hold older values until fillFacing
};

/// The same into `g`, reusing its buffers from the last frame (no page faults per frame).
/// `boxes` (positionBoxes of this scene, or null): draws whose box passes boxInsideView are
/// transformed without the per-vertex outcode tests, every outcode 0 (inside_view.h); the
/// outputs are the same bits either way.
void transformVertices(const scene::Scene& scene, const CameraSetup& camera, FrameGeometry& g,
                       const KernelTable* kernels = nullptr, FacingTable facing = FacingTable::Every,
                       const std::vector<PositionBox>* boxes = nullptr);

/// Sets every entry of g.facing (facing.h vertexFacing of stage 1's outputs in g), as
/// transformVertices with FacingTable::Every does. Main thread; parallel over ranges.
void fillFacing(const scene::Scene& scene, FrameGeometry& g, const KernelTable* kernels = nullptr);

}  // namespace tessera
