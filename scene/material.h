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

/// The image a texture reference samples, or null where sampleTexture reads no texel (no
/// texture, an image index out of range, an empty image): a sample of 1.
const Image* sampledImage(const Scene& scene, const TextureRef& ref);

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

/// The channels of `image` that hold one value in every texel, as bits (R = 1, G = 2,
/// B = 4, A = 8), compared as stored (bytes, or float bits for 16-bit files). The scan
/// stops at the first texel where every channel of `wanted` has differed, so a varied
/// image costs a few texels. All bits for an image without texels.
uint32_t uniformChannels(const Image& image, uint32_t wanted = 0xFu);

/// `m` with every texture whose sample is one value wherever it is taken folded into its
/// factor, and the texture dropped: an image uniform in the channels evaluateMaterial reads
/// of it (base colour and emissive R, G, B; metallic-roughness G and B), or one that reads
/// no texel (an index out of range, an empty image: a sample of 1). The products are
/// evaluateMaterial's, in its order (base factor * texel; metallic factor * B, roughness
/// factor * G; emissive factor * strength * texel, the strength then 1), so the folded
/// material maps to the bits a sample of exactly the texel gives; the bilinear sample's
/// weights sum to it within an ulp or two. The base colour's alpha factor is kept (the
/// contract draws alphaMode MASK and BLEND opaque: conventions.md). The shading kernels read the folded materials
/// (shade_data_build.cpp): no texel loads, filtering or texture coordinates for them.
Material withUniformTexturesFolded(const Scene& scene, const Material& m);

/// Whether any texture of the material reads texture coordinate set `set`.
bool materialUsesUv(const Material& material, int set);

}  // namespace tessera::scene
