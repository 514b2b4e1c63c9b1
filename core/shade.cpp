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
#include "core/line_quad.h"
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

// The unit-free direction from eye-relative point p to `light` and the light's radiance
// there; false where it adds nothing (a light at the point, outside its range or cone).
bool incidentLight(const FrameLight& light, const glm::vec3& p, glm::vec3& toLight, glm::vec3& radiance) {
    if (light.type == scene::LightType::Directional) {
        toLight = -light.direction;
        radiance = light.radiance;
        return true;
    }
    toLight = light.positionRel - p;
    const float d = glm::length(toLight);
    if (!(d > 0.0f)) return false;  // a light at the point contributes nothing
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
    if (scale == 0.0f) return false;
    // Clamp: an infinite radiance times a zero cosine would be NaN, and the pixel black.
    radiance = glm::min(light.radiance * scale, glm::vec3(FLT_MAX));
    return true;
}

// The lit colour at eye-relative point p with shading normal n: every light's specular +
// diffuse, then ambient + emitted (conventions.md "Shading"); the Lambert view keeps the
// diffuse terms alone.
glm::vec3 litColour(const FrameGeometry& g, const glm::vec3& p, const glm::vec3& n, const glm::vec3& toEye,
                    const scene::SurfaceReflectance& r, bool diffuseOnly) {
    glm::vec3 rgb = diffuseOnly ? glm::vec3(0.0f) : ambientAndEmitted(r);
    for (const FrameLight& light : g.lights) {
        glm::vec3 toLight, radiance;
        if (!incidentLight(light, p, toLight, radiance)) continue;
        rgb += diffuseOnly ? lambertLight(n, toLight, radiance, r) : blinnPhongLight(n, toLight, toEye, radiance, r);
    }
    return rgb;
}

// The window-space image of a clip-space vertex, as a clip vertex with w = 1: the shared
// solver then finds barycentrics linear in window coordinates (affine interpolation).
glm::vec4 projected(const glm::vec4& c) { return {c.x / c.w, c.y / c.w, c.z / c.w, 1.0f}; }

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
                         uint32_t primId, int x, int y, const ShadeOptions& options) {
    ShadedSample out;
    if (instId >= g.drawOfInstance.size() || g.drawOfInstance[instId] == kNoId) return out;
    const uint32_t d = g.drawOfInstance[instId];
    const scene::Draw& draw = scene.draws[d];
    const scene::Primitive& prim = scene.primitives[draw.primitive];
    if (size_t(primId) * 3 + 2 >= prim.indices.size()) return out;
    const uint32_t i[3] = {prim.indices[primId * 3], prim.indices[primId * 3 + 1], prim.indices[primId * 3 + 2]};
    const std::span<const glm::vec4> clip = g.posClip[d];

    // Barycentrics at the pixel centre: perspective-correct with the function every
    // backend shares, or (a view) affine where the triangle has a window image.
    const glm::dvec2 ndc = pixelCentreNdc(x, y, g.camera.width, g.camera.height);
    const bool affine = options.interpolation == Interpolation::Affine && clip[i[0]].w > 0.0f &&
                        clip[i[1]].w > 0.0f && clip[i[2]].w > 0.0f;
    const glm::dvec2 uv = affine ? barycentricsAt(projected(clip[i[0]]), projected(clip[i[1]]), projected(clip[i[2]]), ndc)
                                 : barycentricsAt(clip[i[0]], clip[i[1]], clip[i[2]], ndc);
    const float b1 = float(uv.x), b2 = float(uv.y), b0 = 1.0f - b1 - b2;

    // Eye-relative world position of the point and of the triangle's vertices.
    const glm::vec3 pv[3] = {eyeRelativeFromClip(g.eyeFromClip, clip[i[0]]),
                             eyeRelativeFromClip(g.eyeFromClip, clip[i[1]]),
                             eyeRelativeFromClip(g.eyeFromClip, clip[i[2]])};
    const glm::vec3 p = b0 * pv[0] + b1 * pv[1] + b2 * pv[2];

    const scene::Material& material = scene.materialOf(draw);
    // The attributes the material reads, at weights b (the pixel's, or a vertex's).
    const auto reflectance = [&](float w0, float w1, float w2) {
        scene::SurfaceAttributes attributes;
        for (int set = 0; set < 2; ++set) {
            const std::vector<glm::vec2>& uvs = set == 0 ? prim.uv0 : prim.uv1;
            if (!uvs.empty() && scene::materialUsesUv(material, set))
                attributes.uv[set] = w0 * uvs[i[0]] + w1 * uvs[i[1]] + w2 * uvs[i[2]];
        }
        if (!prim.colors.empty())
            attributes.color = w0 * prim.colors[i[0]] + w1 * prim.colors[i[1]] + w2 * prim.colors[i[2]];
        return scene::evaluateMaterial(scene, material, attributes);
    };
    // The debug views that show where the pixel is, not what it shows.
    const auto debugView = [&](glm::vec3& rgb) {
        if (options.view == ShadeView::Pixel)
            rgb = {(float(x) + 0.5f) / float(g.camera.width), (float(y) + 0.5f) / float(g.camera.height), 0.0f};
        else if (options.view == ShadeView::Barycentric)
            rgb = {b0, b1, b2};
        else
            return false;
        return true;
    };

    if (prim.lineSegments) {
        // A line is unlit (it has no normal): its base colour, COLOR_0 (and the texture
        // coordinates) interpolated along it at the pixel's place (line_quad.h: the lecture
        // notes' line of interpolated colour), plus its emitted colour. Its quad faces the
        // eye, and so does the normal of its layers. Both of segment k's triangles have
        // vertex 4k (its first end) first and one of 4k + 2, 4k + 3 (its second) last.
        const uint32_t ea = i[0], eb = i[2];
        const glm::dmat4 objectToClip = g.matrices.worldToClip * draw.world;
        const auto clipOf = [&](uint32_t v) { return objectToClip * glm::dvec4(glm::dvec3(prim.positions[v]), 1.0); };
        const float sb = float(lineParameterAt(clipOf(ea), clipOf(eb), g.camera.znear, g.camera.width,
                                               g.camera.height, glm::dvec2(x + 0.5, y + 0.5)));
        const scene::SurfaceReflectance line = reflectance(1.0f - sb, 0.0f, sb);
        out.normal = -g.forward;
        out.albedo = line.ambient;
        glm::vec3 rgb = line.ambient + line.emitted;  // r_ambient is the base colour
        debugView(rgb);
        out.rgb = {finiteOrClamped(rgb.x), finiteOrClamped(rgb.y), finiteOrClamped(rgb.z)};
        return out;
    }

    // Shading normal: interpolated unit vertex normals when all three are usable,
    // else the face normal; the face normal points to the front side, so a mirrored node
    // (clockwise fronts) negates it.
    glm::vec3 nv[3];
    bool vertexNormals = false;
    if (!prim.normals.empty()) {
        const glm::dmat3& toWorld = g.draws[d].normalToWorldExact;
        for (int k = 0; k < 3; ++k) nv[k] = worldNormal(toWorld, prim.normals, i[k]);
        vertexNormals = usable(nv[0]) && usable(nv[1]) && usable(nv[2]);
    }
    const auto faceNormal = [&] {
        glm::vec3 f = glm::cross(pv[1] - pv[0], pv[2] - pv[0]);
        if (draw.mirrored) f = -f;
        return usable(f) ? f : -g.forward;  // degenerate in float: face the viewer
    };
    glm::vec3 n(0.0f);
    bool haveNormal = false;
    if (vertexNormals) {
        n = b0 * nv[0] + b1 * nv[1] + b2 * nv[2];
        haveNormal = usable(n);
    }
    if (!haveNormal) n = faceNormal();
    n = glm::normalize(n);

    const bool flip = material.doubleSided && Facing(g.facing[d][primId]) == Facing::Back;
    if (flip) n = -n;

    const scene::SurfaceReflectance r = reflectance(b0, b1, b2);

    const bool perspective = g.camera.projection == scene::Projection::Perspective;
    glm::vec3 rgb(0.0f);
    if (!debugView(rgb)) {
        const bool diffuseOnly = options.view == ShadeView::Lambert;
        if (options.model == ShadingModel::Phong) {
            rgb = litColour(g, p, n, perspective ? -p : -g.forward, r, diffuseOnly);
        } else {
            // Gouraud: the lighting at each vertex, from its own normal (the face normal
            // where the three are not all usable, as per pixel) and its own attributes,
            // then the three colours interpolated like any attribute.
            glm::vec3 c[3];
            for (int k = 0; k < 3; ++k) {
                glm::vec3 nk = glm::normalize(vertexNormals ? nv[k] : faceNormal());
                if (flip) nk = -nk;
                const scene::SurfaceReflectance rk = reflectance(k == 0 ? 1.0f : 0.0f, k == 1 ? 1.0f : 0.0f,
                                                                 k == 2 ? 1.0f : 0.0f);
                c[k] = litColour(g, pv[k], nk, perspective ? -pv[k] : -g.forward, rk, diffuseOnly);
            }
            rgb = b0 * c[0] + b1 * c[1] + b2 * c[2];
        }
    }

    if (options.wireframe > 0.0f && clip[i[0]].w > 0.0f && clip[i[1]].w > 0.0f && clip[i[2]].w > 0.0f) {
        // The line quads of the triangle's edges (shade_view.h), in window space in double:
        // the nearest edge whose quad holds the pixel centre gives its colour.
        glm::dvec2 win[3];
        for (int k = 0; k < 3; ++k) win[k] = windowOf(glm::dvec4(clip[i[k]]), g.camera.width, g.camera.height);
        const glm::dvec2 centre(x + 0.5, y + 0.5);
        const double half = 0.5 * double(options.wireframe);
        double nearest = half;
        for (int e = 0; e < 3; ++e) {
            const int a = e, b = (e + 1) % 3;
            const glm::dvec2 v = win[b] - win[a];
            const double length2 = glm::dot(v, v);
            if (!(length2 > 0.0)) continue;  // an edge of no length has no quad
            const double t = glm::dot(centre - win[a], v) / length2;
            const double distance = std::abs(v.x * (centre.y - win[a].y) - v.y * (centre.x - win[a].x)) /
                                    std::sqrt(length2);
            if (!(t >= 0.0 && t <= 1.0 && distance < nearest)) continue;
            nearest = distance;
            // Window-space t to the edge's own parameter: hyperbolic, through 1 / w.
            const double ta = (1.0 - t) / double(clip[i[a]].w), tb = t / double(clip[i[b]].w);
            const float s = float(tb / (ta + tb));
            const auto colour = [&](int k) {
                if (!prim.colors.empty()) return glm::vec3(prim.colors[i[k]]);
                glm::vec3 corner(0.0f);
                corner[k] = 1.0f;
                return corner;
            };
            rgb = (1.0f - s) * colour(a) + s * colour(b);
        }
    }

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
               const RectPx& rect, FrameTargets& targets, const ShadeOptions& options) {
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
            const ShadedSample s = shadeSample(scene, g, vb.instId[i], vb.primId[i], x, y, options);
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
