// SPDX-License-Identifier: Apache-2.0
//
// material.cpp — material mapping and bilinear texture sampling (material.h).
#include "scene/material.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <optional>

namespace tessera::scene {

float specularExponent(float roughness) {
    const float alpha = roughness * roughness;
    const float alpha2 = alpha * alpha;
    if (!(alpha2 > 0.0f)) return 10000.0f;
    return std::clamp(2.0f / alpha2 - 2.0f, 1.0f, 10000.0f);
}

SurfaceReflectance mapMetallicRoughness(const glm::vec3& base, float metallic, float roughness,
                                        const glm::vec3& emitted) {
    SurfaceReflectance r;
    r.diffuse = base * (1.0f - metallic);
    r.ambient = base;
    r.specular = glm::mix(glm::vec3(0.04f), base, metallic);
    r.exponent = specularExponent(roughness);
    r.emitted = emitted;
    return r;
}

namespace {

// Texel index along one axis for the sampler's wrap mode.
int wrapIndex(int i, int size, WrapMode mode) {
    switch (mode) {
        case WrapMode::ClampToEdge: return std::clamp(i, 0, size - 1);
        case WrapMode::MirroredRepeat: {
            const int period = 2 * size;
            int m = i % period;
            if (m < 0) m += period;
            return m < size ? m : period - 1 - m;
        }
        default: {
            int m = i % size;
            return m < 0 ? m + size : m;
        }
    }
}

}  // namespace

// A byte's float value: v[0] as stored, scaled to [0, 1]; v[1] sRGB-decoded. Rounded once
// from double: the values the loader stored per texel before images kept their bytes.
// Built before main (nothing samples a texture during static initialisation), so a
// texel read pays no guard of a function-local static.
struct ByteValues {
    float v[2][256];
};
static const ByteValues kByteValues = [] {
    ByteValues t{};
    for (int b = 0; b < 256; ++b) {
        t.v[0][b] = float(b / 255.0);
        t.v[1][b] = float(srgbToLinear(b / 255.0));
    }
    return t;
}();

const float* byteValueTable(bool srgb) { return kByteValues.v[srgb ? 1 : 0]; }

glm::vec4 Image::texel(size_t i) const {
    if (rgba8.empty()) return texels[i];
    const float* colour = kByteValues.v[srgb ? 1 : 0];
    const uint8_t* t = rgba8.data() + 4 * i;
    return {colour[t[0]], colour[t[1]], colour[t[2]], kByteValues.v[0][t[3]]};
}

glm::vec4 sampleTexture(const Image& image, const TextureRef& ref, glm::vec2 uv) {
    if (image.width <= 0 || image.height <= 0) return glm::vec4(1.0f);
    const glm::vec3 t = ref.uvTransform * glm::vec3(uv, 1.0f);
    // Texel centres at (i + 0.5) / size: the sample sits between texels i0 and i0 + 1.
    float sx = t.x * float(image.width) - 0.5f;
    float sy = t.y * float(image.height) - 0.5f;
    if (!std::isfinite(sx) || !std::isfinite(sy)) sx = sy = 0.0f;
    // Keep the integer part representable; repeat-style wraps are periodic anyway.
    sx = std::clamp(sx, -1e8f, 1e8f);
    sy = std::clamp(sy, -1e8f, 1e8f);
    const float fx0 = std::floor(sx), fy0 = std::floor(sy);
    const float fx = sx - fx0, fy = sy - fy0;
    const int x0 = int(fx0), y0 = int(fy0);
    const int xa = wrapIndex(x0, image.width, ref.wrapS), xb = wrapIndex(x0 + 1, image.width, ref.wrapS);
    const int ya = wrapIndex(y0, image.height, ref.wrapT), yb = wrapIndex(y0 + 1, image.height, ref.wrapT);
    auto texel = [&](int x, int y) { return image.texel(size_t(y) * size_t(image.width) + size_t(x)); };
    const glm::vec4 top = glm::mix(texel(xa, ya), texel(xb, ya), fx);
    const glm::vec4 bottom = glm::mix(texel(xa, yb), texel(xb, yb), fx);
    return glm::mix(top, bottom, fy);
}

const Image* sampledImage(const Scene& scene, const TextureRef& ref) {
    if (!ref.present() || size_t(ref.image) >= scene.images.size()) return nullptr;
    const Image& image = scene.images[size_t(ref.image)];
    return image.width > 0 && image.height > 0 ? &image : nullptr;
}

static glm::vec4 sampleRef(const Scene& scene, const TextureRef& ref, const SurfaceAttributes& a) {
    const Image* image = sampledImage(scene, ref);
    return image ? sampleTexture(*image, ref, a.uv[ref.texCoord ? 1 : 0]) : glm::vec4(1.0f);
}

SurfaceReflectance evaluateMaterial(const Scene& scene, const Material& m,
                                    const SurfaceAttributes& a) {
    const glm::vec4 base = m.baseColorFactor * sampleRef(scene, m.baseColorTexture, a) * a.color;
    float metallic = m.metallicFactor, roughness = m.roughnessFactor;
    if (m.metallicRoughnessTexture.present()) {
        const glm::vec4 mr = sampleRef(scene, m.metallicRoughnessTexture, a);
        metallic *= mr.b;
        roughness *= mr.g;
    }
    metallic = std::clamp(metallic, 0.0f, 1.0f);
    roughness = std::clamp(roughness, 0.0f, 1.0f);
    glm::vec3 emitted = m.emissiveFactor * m.emissiveStrength;
    if (m.emissiveTexture.present()) emitted *= glm::vec3(sampleRef(scene, m.emissiveTexture, a));
    return mapMetallicRoughness(glm::vec3(base), metallic, roughness, emitted);
}

uint32_t uniformChannels(const Image& image, uint32_t wanted) {
    const size_t n = image.texelCount();
    if (image.width <= 0 || image.height <= 0 || n == 0) return 0xFu;
    const uint32_t unwanted = ~wanted & 0xFu;  // the scan ends once (differ | unwanted) is all four
    if (!image.rgba8.empty()) {
        // Word by word: a channel's byte differs from texel 0's where its bits of the XOR are set.
        const uint8_t* t = image.rgba8.data();
        uint32_t first;
        std::memcpy(&first, t, 4);
        uint32_t differ = 0;
        for (size_t i = 1; i < n && (differ | unwanted) != 0xFu; ++i) {
            uint32_t w;
            std::memcpy(&w, t + 4 * i, 4);
            const uint32_t x = w ^ first;
            for (uint32_t c = 0; c < 4; ++c) differ |= ((x >> (8 * c)) & 0xFFu) != 0 ? 1u << c : 0u;
        }
        return 0xFu & ~differ;
    }
    uint32_t differ = 0;
    for (size_t i = 1; i < n && (differ | unwanted) != 0xFu; ++i)
        for (int c = 0; c < 4; ++c)
            differ |= std::bit_cast<uint32_t>(image.texels[i][c]) != std::bit_cast<uint32_t>(image.texels[0][c])
                          ? 1u << c
                          : 0u;
    return 0xFu & ~differ;
}

Material withUniformTexturesFolded(const Scene& scene, const Material& m) {
    Material folded = m;
    // The one value a reference samples (sampleRef's, with sampleTexture's texels), or
    // nothing where its image varies in `channels`.
    const auto uniformSample = [&](const TextureRef& ref, uint32_t channels) -> std::optional<glm::vec4> {
        const Image* image = sampledImage(scene, ref);
        if (!image) return glm::vec4(1.0f);
        if ((uniformChannels(*image, channels) & channels) != channels) return std::nullopt;
        return image->texel(0);
    };
    constexpr uint32_t kRgb = 0x7u, kGb = 0x6u;
    if (m.baseColorTexture.present())
        if (const auto t = uniformSample(m.baseColorTexture, kRgb)) {
            for (int c = 0; c < 3; ++c) folded.baseColorFactor[c] = m.baseColorFactor[c] * (*t)[c];
            folded.baseColorTexture = TextureRef{};
        }
    if (m.metallicRoughnessTexture.present())
        if (const auto t = uniformSample(m.metallicRoughnessTexture, kGb)) {
            folded.metallicFactor = m.metallicFactor * t->b;
            folded.roughnessFactor = m.roughnessFactor * t->g;
            folded.metallicRoughnessTexture = TextureRef{};
        }
    if (m.emissiveTexture.present())
        if (const auto t = uniformSample(m.emissiveTexture, kRgb)) {
            const glm::vec3 emitted = (m.emissiveFactor * m.emissiveStrength) * glm::vec3(*t);
            folded.emissiveFactor = emitted;
            folded.emissiveStrength = 1.0f;
            folded.emissiveTexture = TextureRef{};
        }
    return folded;
}

bool materialUsesUv(const Material& m, int set) {
    auto uses = [&](const TextureRef& r) { return r.present() && int(r.texCoord) == set; };
    return uses(m.baseColorTexture) || uses(m.metallicRoughnessTexture) || uses(m.emissiveTexture);
}

}  // namespace tessera::scene
