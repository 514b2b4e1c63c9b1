// SPDX-License-Identifier: Apache-2.0
//
// material.h — the contract's one material mapping (conventions.md "Shading"): glTF
// metallic-roughness factors and textures -> the lecture notes' Blinn-Phong reflectivities,
// and the texture sampling it needs (bilinear on level 0, texel centres at (i + 0.5)/size,
// the sampler's wrap mode). Used by every renderer's shading; any thread.
#pragma once

#include <cmath>

#include <glm/glm.hpp>

#include "scene/scene.h"

namespace tessera::scene {

/// Blinn-Phong inputs of one surface point.
struct SurfaceReflectance {
    glm::vec3 diffuse{0.0f};   // r_diffuse = base.rgb * (1 - metallic)
    glm::vec3 ambient{0.0f};   // r_ambient = base.rgb
    glm::vec3 specular{0.0f};  // r_specular = mix(0.04, base.rgb, metallic)
    float exponent = 1.0f;     // h = clamp(2 / alpha^2 - 2, 1, 10000), alpha = roughness^2
    glm::vec3 emitted{0.0f};   // l_emitted = emissive factor * texture * strength
};

/// Blinn-Phong exponent from roughness (alpha = roughness^2; h = 10000 at alpha = 0).
float specularExponent(float roughness);

/// Maps metallic-roughness values to reflectivities (no textures involved).
SurfaceReflectance mapMetallicRoughness(const glm::vec3& base, float metallic, float roughness,
                                        const glm::vec3& emitted);

/// The exact sRGB EOTF (IEC 61966-2-1), applied per texel before filtering (conventions.md).
inline double srgbToLinear(double c) {
    return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
}

/// Bilinear sample of level 0 at `uv` (after the reference's uvTransform), wrap per axis.
glm::vec4 sampleTexture(const Image& image, const TextureRef& ref, glm::vec2 uv);

/// The 256 float values of a texel byte that sampleTexture reads: b / 255 (srgb = false) or
/// its sRGB decoding (srgb = true), each rounded once from double. The shading kernels'
/// vector sampling looks texels up in the same tables, so it filters the same values.
const float* byteValueTable(bool srgb);

/// What the material needs from the surface point: texture coordinates and vertex colour.
struct SurfaceAttributes {
    glm::vec2 uv[2] = {glm::vec2(0.0f), glm::vec2(0.0f)};
    glm::vec4 color{1.0f};  // COLOR_0, 1 when absent
};

/// The full mapping: factors * textures * COLOR_0, then mapMetallicRoughness.
SurfaceReflectance evaluateMaterial(const Scene& scene, const Material& material,
                                    const SurfaceAttributes& attributes);

/// Whether any texture of the material reads texture coordinate set `set`.
bool materialUsesUv(const Material& material, int set);

}  // namespace tessera::scene
