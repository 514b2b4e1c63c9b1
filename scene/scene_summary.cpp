// SPDX-License-Identifier: Apache-2.0
//
// scene_summary.cpp — describeScene(): the `tessera info` text. Plain formatting of a
// Scene, nothing computed here feeds rendering. Main thread, called once per command.
#include "scene/scene_summary.h"

#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <numbers>

#include "scene/bounds.h"
#include "scene/material.h"

namespace tessera::scene {
namespace {

// Numbers at 6 significant digits for the listing; the bounding box uses 9, the digits
// the contract prints cameras with.
std::string num(double v, int digits = 6) {
    char text[48];
    std::snprintf(text, sizeof text, "%.*g", digits, v);
    return text;
}

// "(x, y, z)". Built by appending: GCC 12 at -O3 warns falsely (-Wrestrict) on
// "literal" + std::string chains here.
std::string tuple(std::initializer_list<double> values, int digits = 6) {
    std::string out(1, '(');
    for (double v : values) {
        if (out.size() > 1) out += ", ";
        out += num(v, digits);
    }
    out += ')';
    return out;
}

std::string vec(const glm::dvec3& v, int digits = 6) { return tuple({v.x, v.y, v.z}, digits); }

std::string vec4(const glm::vec4& v) { return tuple({v.x, v.y, v.z, v.w}); }

void textureFlag(std::string& out, const char* name, const TextureRef& t) {
    if (!t.present()) return;
    if (!out.empty()) out += ", ";
    out += name;
    out += " (image " + std::to_string(t.image) + ", uv" + std::to_string(t.texCoord) + ")";
}

const char* lightTypeName(LightType type) {
    switch (type) {
        case LightType::Point:
            return "point";
        case LightType::Spot:
            return "spot";
        default:
            return "directional";
    }
}

std::string quotedName(const std::string& name) { return name.empty() ? "" : " \"" + name + "\""; }

}  // namespace

std::string describeScene(const Scene& scene) {
    std::string out;
    auto line = [&](const std::string& text) { out += text + "\n"; };

    uint64_t vertices = 0;
    for (const Draw& draw : scene.draws) vertices += scene.primitives[draw.primitive].positions.size();
    const Bounds bounds = sceneBounds(scene);  // the box automatic framing uses
    const bool any = !bounds.empty;
    const glm::vec3 lo = bounds.min, hi = bounds.max;

    line("file: " + scene.sourcePath);
    line("draws: " + std::to_string(scene.draws.size()) +
         " (instIds handed out: " + std::to_string(scene.instanceCount) + ")");
    line("primitives: " + std::to_string(scene.primitives.size()));
    line("triangles: " + std::to_string(scene.triangleCount()));
    uint64_t segments = 0;
    for (const Draw& d : scene.draws) segments += scene.primitives[d.primitive].lineSegments;
    if (segments) line("line segments: " + std::to_string(segments) + " (2 of the triangles each, their line quads)");
    line("vertices: " + std::to_string(vertices));

    line("materials: " + std::to_string(scene.materials.size()));
    for (size_t i = 0; i < scene.materials.size(); ++i) {
        const Material& m = scene.materials[i];
        std::string textures;
        textureFlag(textures, "baseColor", m.baseColorTexture);
        textureFlag(textures, "metallicRoughness", m.metallicRoughnessTexture);
        textureFlag(textures, "emissive", m.emissiveTexture);
        line("  material " + std::to_string(i) + quotedName(m.name) + ": base " +
             vec4(m.baseColorFactor) + ", metallic " + num(m.metallicFactor) + ", roughness " +
             num(m.roughnessFactor) + ", emissive " + vec(glm::dvec3(m.emissiveFactor)) + " x " +
             num(m.emissiveStrength) + (m.doubleSided ? ", double-sided" : ", single-sided") +
             ", textures: " + (textures.empty() ? "none" : textures));
    }

    line("images: " + std::to_string(scene.images.size()));
    for (size_t i = 0; i < scene.images.size(); ++i) {
        // The colour channels of one value, which shading folds into the factors
        // (material.h; alpha, of one value in most images, is not shaded).
        const Image& image = scene.images[i];
        std::string uniform;
        if (image.texelCount() > 0) {
            const uint32_t bits = uniformChannels(image, 0x7u);
            for (int c = 0; c < 3; ++c)
                if (bits & (1u << c)) uniform += std::string(uniform.empty() ? "" : " ") + "RGBA"[c];
        }
        line("  image " + std::to_string(i) + ": " + std::to_string(image.width) + " x " +
             std::to_string(image.height) + (uniform.empty() ? "" : ", one value in every texel of " + uniform));
    }

    line("lights: " + std::to_string(scene.lights.size()));
    for (size_t i = 0; i < scene.lights.size(); ++i) {
        const Light& l = scene.lights[i];
        std::string text = "  light " + std::to_string(i) + ": " + lightTypeName(l.type) +
                           ", colour " + vec(glm::dvec3(l.color)) + ", intensity " +
                           num(l.intensity);
        if (l.type != LightType::Directional)
            text += ", range " + (l.range > 0.0f ? num(l.range) : std::string("none")) + ", at " +
                    vec(l.positionWorld);
        if (l.type != LightType::Point) text += ", direction " + vec(l.directionWorld);
        if (l.type == LightType::Spot)
            text += ", cone " + num(l.innerConeAngle * 180.0 / std::numbers::pi) + " to " +
                    num(l.outerConeAngle * 180.0 / std::numbers::pi) + " deg";
        line(text);
    }

    line("cameras: " + std::to_string(scene.cameras.size()));
    for (size_t i = 0; i < scene.cameras.size(); ++i) {
        const Camera& c = scene.cameras[i];
        std::string text = "  camera " + std::to_string(i) + quotedName(c.name) + ": ";
        text += c.projection == Projection::Perspective
                    ? "perspective, yfov " + num(c.yfov * 180.0 / std::numbers::pi) + " deg"
                    : "orthographic, ymag " + num(c.ymag);
        text += ", znear " + num(c.znear) + ", zfar " +
                (c.zfar > 0.0 ? num(c.zfar) : std::string("inf"));
        if (c.aspectRatio > 0.0) text += ", aspectRatio " + num(c.aspectRatio) + " (ignored)";
        text += ", eye " + vec(glm::dvec3(c.world * glm::dvec4(0.0, 0.0, 0.0, 1.0)));
        line(text);
    }

    line(any ? "bounds: min " + vec(glm::dvec3(lo), 9) + " max " + vec(glm::dvec3(hi), 9)
             : std::string("bounds: none (no triangles)"));

    line("warnings: " + std::to_string(scene.warnings.size()));
    for (const std::string& w : scene.warnings) line("  - " + w);
    return out;
}

}  // namespace tessera::scene
