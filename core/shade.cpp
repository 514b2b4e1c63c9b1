// SPDX-License-Identifier: Apache-2.0
//
// shade.cpp — stage 6: deferred Blinn-Phong per pixel (shade.h). Scalar reference path.
// Per worker thread on its own bin, or on the main thread for the ray-cast reference.
#include "core/shade.h"

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "core/barycentrics.h"
#include "core/blinn_phong.h"
#include "core/facing.h"
#include "scene/material.h"

namespace tessera {

float depthFromKey(double key, bool perspective) {
    if (key == kBackgroundDepthKey) return std::numeric_limits<float>::infinity();
    return float(perspective ? 1.0 / key : -key);
}

double keyFromDepth(float z, bool perspective) {
    if (!(z < std::numeric_limits<float>::infinity())) return kBackgroundDepthKey;
    return perspective ? 1.0 / double(z) : -double(z);
}

namespace {

bool usable(const glm::vec3& v) {
    return std::isfinite(v.x) && std::isfinite(v.y) && std::isfinite(v.z) &&
           (v.x != 0.0f || v.y != 0.0f || v.z != 0.0f);
}

// No NaN or infinity may reach a colour channel: NaN -> 0, +-inf -> +-FLT_MAX.
float finiteOrClamped(float v) {
    if (v != v) return 0.0f;
    return std::fmax(-FLT_MAX, std::fmin(FLT_MAX, v));
}

// One light's contribution at eye-relative point p with shading normal n.
glm::vec3 lightContribution(const FrameLight& light, const glm::vec3& p, const glm::vec3& n,
                            const glm::vec3& toEye, const scene::SurfaceReflectance& r) {
    if (light.type == scene::LightType::Directional)
        return blinnPhongLight(n, -light.direction, toEye, light.radiance, r);
    const glm::vec3 toLight = light.positionRel - p;
    const float d = glm::length(toLight);
    if (!(d > 0.0f)) return glm::vec3(0.0f);  // a light at the point contributes nothing
    float scale = 1.0f / std::max(d * d, 1e-8f);
    if (light.range > 0.0f) {
        const float q = d / light.range;
        scale *= std::clamp(1.0f - q * q * q * q, 0.0f, 1.0f);
    }
    if (light.type == scene::LightType::Spot) {
        const float cosTheta = glm::dot(light.direction, -toLight / d);
        const float t = std::clamp((cosTheta - light.cosOuter) /
                                       std::max(1e-3f, light.cosInner - light.cosOuter),
                                   0.0f, 1.0f);
        scale *= t * t;
    }
    if (scale == 0.0f) return glm::vec3(0.0f);
    // Clamp: an infinite radiance times a zero cosine would be NaN, and the pixel black.
    return blinnPhongLight(n, toLight, toEye, glm::min(light.radiance * scale, glm::vec3(FLT_MAX)), r);
}

// Vertex i's unit world normal, (0,0,0) where unusable (zero, NaN, infinite, or past the
// primitive's normals): the normal matrix and the normalisation in double, rounded once, so
// that normals of length 1e-30 or 1e30, whose float length under- or overflows, count.
glm::vec3 worldNormal(const glm::dmat3& toWorld, const std::vector<glm::vec3>& normals, uint32_t i) {
    if (i >= normals.size()) return glm::vec3(0.0f);
    const glm::dvec3 n = toWorld * glm::dvec3(normals[i]);
    const double len = glm::length(n);
    return std::isfinite(len) && len > 0.0 ? glm::vec3(n / len) : glm::vec3(0.0f);
}

}  // namespace

ShadedSample shadeSample(const scene::Scene& scene, const FrameGeometry& g, uint32_t instId,
                         uint32_t primId, int x, int y) {
    ShadedSample out;
    if (instId >= g.drawOfInstance.size() || g.drawOfInstance[instId] == kNoId) return out;
    const uint32_t d = g.drawOfInstance[instId];
    const scene::Draw& draw = scene.draws[d];
    const scene::Primitive& prim = scene.primitives[draw.primitive];
    if (size_t(primId) * 3 + 2 >= prim.indices.size()) return out;
    const uint32_t i0 = prim.indices[primId * 3], i1 = prim.indices[primId * 3 + 1],
                   i2 = prim.indices[primId * 3 + 2];
    const std::span<const glm::vec4> clip = g.posClip[d];

    // Perspective-correct barycentrics at the pixel centre (shared with every backend).
    const glm::dvec2 uv = barycentricsAt(clip[i0], clip[i1], clip[i2],
                                         pixelCentreNdc(x, y, g.camera.width, g.camera.height));
    const float b1 = float(uv.x), b2 = float(uv.y), b0 = 1.0f - b1 - b2;

    // Eye-relative world position of the point and of the triangle's vertices.
    const glm::vec3 p0 = eyeRelativeFromClip(g.eyeFromClip, clip[i0]),
                    p1 = eyeRelativeFromClip(g.eyeFromClip, clip[i1]),
                    p2 = eyeRelativeFromClip(g.eyeFromClip, clip[i2]);
    const glm::vec3 p = b0 * p0 + b1 * p1 + b2 * p2;

    // Shading normal: interpolated unit vertex normals, else the face normal; the face
    // normal points to the front side, so a mirrored node (clockwise fronts) negates it.
    glm::vec3 n(0.0f);
    bool haveNormal = false;
    if (!prim.normals.empty()) {
        const glm::dmat3& toWorld = g.draws[d].normalToWorldExact;
        const glm::vec3 n0 = worldNormal(toWorld, prim.normals, i0), n1 = worldNormal(toWorld, prim.normals, i1),
                        n2 = worldNormal(toWorld, prim.normals, i2);
        if (usable(n0) && usable(n1) && usable(n2)) {
            n = b0 * n0 + b1 * n1 + b2 * n2;
            haveNormal = usable(n);
        }
    }
    if (!haveNormal) {
        n = glm::cross(p1 - p0, p2 - p0);
        if (draw.mirrored) n = -n;
        if (!usable(n)) n = -g.forward;  // degenerate in float: face the viewer
    }
    n = glm::normalize(n);

    const scene::Material& material = scene.materialOf(draw);
    if (material.doubleSided && Facing(g.facing[d][primId]) == Facing::Back) n = -n;

    // The attributes the material reads.
    scene::SurfaceAttributes attributes;
    for (int set = 0; set < 2; ++set) {
        const std::vector<glm::vec2>& uvs = set == 0 ? prim.uv0 : prim.uv1;
        if (!uvs.empty() && scene::materialUsesUv(material, set))
            attributes.uv[set] = b0 * uvs[i0] + b1 * uvs[i1] + b2 * uvs[i2];
    }
    if (!prim.colors.empty())
        attributes.color = b0 * prim.colors[i0] + b1 * prim.colors[i1] + b2 * prim.colors[i2];
    const scene::SurfaceReflectance r = scene::evaluateMaterial(scene, material, attributes);

    const bool perspective = g.camera.projection == scene::Projection::Perspective;
    const glm::vec3 toEye = perspective ? -p : -g.forward;
    glm::vec3 rgb = ambientAndEmitted(r);
    for (const FrameLight& light : g.lights) rgb += lightContribution(light, p, n, toEye, r);

    out.rgb = {finiteOrClamped(rgb.x), finiteOrClamped(rgb.y), finiteOrClamped(rgb.z)};
    out.normal = n;
    out.albedo = r.diffuse;
    return out;
}

void shadeRectKernel(const KernelTable& kernels, const ShadeFrame& frame, const VisibilityBuffer& vb,
                     const RectPx& rect, FrameTargets& targets, const RasterScratch* tiles) {
    ShadeBinJob job;
    job.frame = &frame;
    job.x0 = rect.x0;
    job.y0 = rect.y0;
    job.x1 = rect.x1;
    job.y1 = rect.y1;
    job.depthKey = vb.depthKey.data();
    job.instId = vb.instId.data();
    job.primId = vb.primId.data();
    if (tiles) {
        job.tileDepthKey = tiles->depth.data();
        job.tileInstId = tiles->inst.data();
        job.tilePrimId = tiles->prim.data();
        job.tilesX = (rect.x1 - rect.x0 + kTileSize - 1) / kTileSize;
    }
    job.rgba = targets.rgba.data();
    job.z = targets.z.data();
    job.normal = targets.normal.empty() ? nullptr : targets.normal.data();
    job.albedo = targets.albedo.empty() ? nullptr : targets.albedo.data();
    kernels.shadeBin(job);
}

void shadeRect(const scene::Scene& scene, const FrameGeometry& g, const VisibilityBuffer& vb,
               const RectPx& rect, FrameTargets& targets) {
    if (vb.depthKey.size() != vb.instId.size())
        throw std::invalid_argument("shadeRect: the visibility buffer has no depth keys (keepDepthKey was off)");
    const bool perspective = g.camera.projection == scene::Projection::Perspective;
    const bool wantNormal = !targets.normal.empty(), wantAlbedo = !targets.albedo.empty();
    for (int y = rect.y0; y < rect.y1; ++y) {
        for (int x = rect.x0; x < rect.x1; ++x) {
            const size_t i = vb.index(x, y);
            float* rgba = &targets.rgba[i * 4];
            if (!vb.covered(i)) {
                rgba[0] = rgba[1] = rgba[2] = rgba[3] = 0.0f;
                targets.z[i] = std::numeric_limits<float>::infinity();
                if (wantNormal) std::fill_n(&targets.normal[i * 3], 3, 0.0f);
                if (wantAlbedo) std::fill_n(&targets.albedo[i * 3], 3, 0.0f);
                continue;
            }
            const ShadedSample s = shadeSample(scene, g, vb.instId[i], vb.primId[i], x, y);
            rgba[0] = s.rgb.x;
            rgba[1] = s.rgb.y;
            rgba[2] = s.rgb.z;
            rgba[3] = 1.0f;
            targets.z[i] = depthFromKey(vb.depthKey[i], perspective);
            if (wantNormal) {
                targets.normal[i * 3] = s.normal.x;
                targets.normal[i * 3 + 1] = s.normal.y;
                targets.normal[i * 3 + 2] = s.normal.z;
            }
            if (wantAlbedo) {
                targets.albedo[i * 3] = s.albedo.x;
                targets.albedo[i * 3 + 1] = s.albedo.y;
                targets.albedo[i * 3 + 2] = s.albedo.z;
            }
        }
    }
}

}  // namespace tessera
