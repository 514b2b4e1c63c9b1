// SPDX-License-Identifier: Apache-2.0
//
// vertex_stage.cpp — stage 1: per-draw matrices, lights, clip-space vertices.
// Main thread drives it; the per-draw vertex loops run on the TBB pool.
#include "core/vertex_stage.h"

#include <algorithm>
#include <cmath>

#include "core/scheduler.h"

#include "core/clip.h"
#include "core/facing.h"
#include "core/snap.h"

namespace tessera {

static std::vector<FrameLight> frameLights(const scene::Scene& scene, const glm::dvec3& eye,
                                           const glm::dvec3& forward) {
    std::vector<FrameLight> out;
    for (const scene::Light& l : scene.lights) {
        FrameLight f;
        f.type = l.type;
        f.radiance = l.color * l.intensity;
        f.positionRel = glm::vec3(l.positionWorld - eye);
        f.direction = glm::vec3(glm::normalize(l.directionWorld));
        f.range = l.range > 0.0f ? l.range : 0.0f;
        f.cosOuter = std::cos(l.outerConeAngle);
        f.cosInner = std::cos(l.innerConeAngle);
        out.push_back(f);
    }
    if (out.empty()) {
        // conventions.md: one white directional light travelling along the camera forward.
        FrameLight f;
        f.direction = glm::vec3(forward);
        out.push_back(f);
    }
    return out;
}

FrameGeometry transformVertices(const scene::Scene& scene, const CameraSetup& camera) {
    FrameGeometry g;
    transformVertices(scene, camera, g);
    return g;
}

void transformVertices(const scene::Scene& scene, const CameraSetup& camera, FrameGeometry& g) {
    g.camera = camera;
    g.matrices = cameraMatrices(camera);
    g.forward = glm::vec3(g.matrices.forward);
    g.lights = frameLights(scene, camera.eye, g.matrices.forward);
    g.draws.resize(scene.draws.size());
    uint32_t ids = scene.instanceCount;
    for (const scene::Draw& d : scene.draws) ids = std::max(ids, d.instId + 1);
    g.drawOfInstance.assign(ids, kNoId);
    for (size_t d = 0; d < scene.draws.size(); ++d) g.drawOfInstance[scene.draws[d].instId] = uint32_t(d);
    g.posClip.resize(scene.draws.size());
    g.posEye.resize(scene.draws.size());
    g.normalWorld.resize(scene.draws.size());
    g.facing.resize(scene.draws.size());
    g.snapped.resize(scene.draws.size());
    g.outcode.resize(scene.draws.size());
    const ClipPlanes planes = makeClipPlanes(camera.znear, camera.infiniteFar() ? 0.0 : camera.zfar,
                                             camera.width, camera.height);

    parallelFor(size_t(0), scene.draws.size(), [&](size_t d) {
        const scene::Draw& draw = scene.draws[d];
        DrawTransforms& t = g.draws[d];
        t.objectToClip = glm::mat4(g.matrices.worldToClip * draw.world);
        glm::dmat4 rel = draw.world;
        rel[3] = glm::dvec4(glm::dvec3(draw.world[3]) - camera.eye, 1.0);
        t.objectToEyeWorld = glm::mat4(rel);
        t.normalToWorld = glm::mat3(glm::transpose(glm::inverse(glm::dmat3(draw.world))));
        t.mirrored = draw.mirrored;

        const scene::Primitive& prim = scene.primitives[draw.primitive];
        std::vector<glm::vec4>& out = g.posClip[d];
        out.resize(prim.positions.size());
        // In double, then rounded once: a float matrix on float positions 1e6 m from the
        // origin loses ~0.6 px; this keeps every clip coordinate within one rounding.
        const glm::dmat4 objectToClip = g.matrices.worldToClip * draw.world;
        for (size_t i = 0; i < prim.positions.size(); ++i)
            out[i] = glm::vec4(objectToClip * glm::dvec4(glm::dvec3(prim.positions[i]), 1.0));

        std::vector<glm::vec3>& eyeRel = g.posEye[d];
        eyeRel.resize(prim.positions.size());
        for (size_t i = 0; i < prim.positions.size(); ++i)
            eyeRel[i] = glm::vec3(t.objectToEyeWorld * glm::vec4(prim.positions[i], 1.0f));
        std::vector<glm::vec3>& normals = g.normalWorld[d];
        normals.resize(prim.normals.size());
        const glm::dmat3 normalToWorld = glm::transpose(glm::inverse(glm::dmat3(draw.world)));
        for (size_t i = 0; i < prim.normals.size(); ++i) {
            // In double: normals of length 1e-30 or 1e30 are valid directions, but their
            // float length under- or overflows.
            const glm::dvec3 n = normalToWorld * glm::dvec3(prim.normals[i]);
            const double len = glm::length(n);
            normals[i] = std::isfinite(len) && len > 0.0 ? glm::vec3(n / len) : glm::vec3(0.0f);
        }
        // Snap and classify each vertex once; triangles share vertices ~2:1.
        std::vector<SubpixelXY>& snapped = g.snapped[d];
        std::vector<uint32_t>& outcode = g.outcode[d];
        snapped.resize(out.size());
        outcode.resize(out.size());
        for (size_t i = 0; i < out.size(); ++i) {
            outcode[i] = clipOutcode(out[i], planes);
            const glm::vec4& c = out[i];
            if (!(outcode[i] & kOutUnsnappable) &&
                !snapToSubpixel(clipToWindow(c.x, c.y, c.w, camera.width, camera.height), snapped[i]))
                outcode[i] |= kOutUnsnappable;
        }
        // The facing of every triangle, shared by culling (front end) and shading: the
        // snapped area where all three vertices snap, else facing.h's homogeneous rule.
        std::vector<uint8_t>& facing = g.facing[d];
        facing.resize(prim.triangleCount());
        for (uint32_t tri = 0; tri < prim.triangleCount(); ++tri) {
            const uint32_t* idx = &prim.indices[size_t(tri) * 3];
            if (!((outcode[idx[0]] | outcode[idx[1]] | outcode[idx[2]]) & kOutUnsnappable)) {
                const int64_t area2 = snappedArea2(snapped[idx[0]], snapped[idx[1]], snapped[idx[2]]);
                const bool front = (area2 < 0) != draw.mirrored;
                facing[tri] = uint8_t(area2 == 0 ? Facing::Degenerate : front ? Facing::Front : Facing::Back);
            } else {
                facing[tri] = uint8_t(triangleFacing(out[idx[0]], out[idx[1]], out[idx[2]], camera.width,
                                                     camera.height, draw.mirrored));
            }
        }
    });
}

}  // namespace tessera
