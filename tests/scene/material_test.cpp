// SPDX-License-Identifier: Apache-2.0
//
// Tests for scene/material.h's uniform textures: uniformChannels finds the channels of one
// value (bytes and 16-bit files' floats, a difference in the last texel too), and
// withUniformTexturesFolded folds exactly the textures whose read channels are uniform,
// with evaluateMaterial's products, so that the folded material maps like the textured one
// everywhere, checked against sampleTexture at many texture coordinates.
#include <cstdint>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "scene/material.h"

namespace tessera::scene {
namespace {

// w x h texels of one RGBA byte value, `last` in the final texel.
Image byteImage(int w, int h, const uint8_t texel[4], const uint8_t last[4], bool srgb) {
    Image im;
    im.width = w;
    im.height = h;
    im.srgb = srgb;
    for (int i = 0; i < w * h; ++i)
        for (int c = 0; c < 4; ++c) im.rgba8.push_back(i == w * h - 1 ? last[c] : texel[c]);
    return im;
}

TEST(Material, UniformChannelsAreTheChannelsOfOneValue) {
    const uint8_t t[4] = {0, 20, 0, 255}, redDiffers[4] = {1, 20, 0, 255}, allDiffer[4] = {1, 21, 1, 254};
    EXPECT_EQ(uniformChannels(byteImage(512, 512, t, t, false)), 0xFu);
    EXPECT_EQ(uniformChannels(byteImage(7, 3, t, redDiffers, false)), 0xEu);  // the last texel alone
    EXPECT_EQ(uniformChannels(byteImage(7, 3, t, allDiffer, false)), 0x0u);
    EXPECT_EQ(uniformChannels(byteImage(1, 1, allDiffer, allDiffer, false)), 0xFu);
    // Asked for G and B only, the answer for them is exact whatever R does.
    EXPECT_EQ(uniformChannels(byteImage(7, 3, t, redDiffers, false), 0x6u) & 0x6u, 0x6u);
    EXPECT_EQ(uniformChannels(byteImage(7, 3, t, allDiffer, false), 0x6u) & 0x6u, 0x0u);
    EXPECT_EQ(uniformChannels(Image{}), 0xFu);  // no texels: sampleTexture's sample of 1

    Image wide;  // a 16-bit file's floats, compared by their bits (0 and -0 differ)
    wide.width = 3;
    wide.height = 2;
    wide.texels.assign(6, glm::vec4(0.25f, 0.0f, 0.5f, 1.0f));
    EXPECT_EQ(uniformChannels(wide), 0xFu);
    wide.texels[5].g = -0.0f;
    EXPECT_EQ(uniformChannels(wide), 0xDu);
}

// The Cube's case: a varied base colour, metallic-roughness one texel repeated (R, which
// the mapping does not read, varying), a uniform emissive image; and the variants that
// must not fold.
Scene texturedScene() {
    Scene s;
    const uint8_t mr[4] = {0, 20, 0, 255}, mrOcclusion[4] = {9, 20, 0, 255};
    const uint8_t glow[4] = {200, 100, 30, 77}, glowAlpha[4] = {200, 100, 30, 78};
    const uint8_t a[4] = {10, 200, 90, 255}, b[4] = {250, 3, 40, 255};
    s.images.push_back(byteImage(5, 4, a, b, true));               // 0: base, varied
    s.images.push_back(byteImage(6, 3, mr, mrOcclusion, false));  // 1: G and B uniform
    s.images.push_back(byteImage(4, 4, glow, glowAlpha, true));    // 2: R, G and B uniform
    const uint8_t roughDiffers[4] = {0, 21, 0, 255};
    s.images.push_back(byteImage(6, 3, mr, roughDiffers, false));  // 3: G varies, last texel
    Material m;
    m.baseColorFactor = {0.9f, 0.7f, 0.3f, 0.5f};
    m.metallicFactor = 0.8f;
    m.roughnessFactor = 0.6f;
    m.emissiveFactor = {0.3f, 0.2f, 0.1f};
    m.emissiveStrength = 3.0f;
    m.baseColorTexture.image = 0;
    m.metallicRoughnessTexture.image = 1;
    m.metallicRoughnessTexture.wrapS = WrapMode::MirroredRepeat;
    m.metallicRoughnessTexture.texCoord = 1;
    m.emissiveTexture.image = 2;
    m.emissiveTexture.wrapT = WrapMode::ClampToEdge;
    s.materials.push_back(m);
    m.metallicRoughnessTexture.image = 3;
    m.emissiveTexture.image = 0;
    s.materials.push_back(m);  // nothing to fold
    m.baseColorTexture.image = 99;  // out of range: a sample of 1
    s.materials.push_back(m);
    return s;
}

TEST(Material, UniformTexturesFoldIntoTheirFactorsAlone) {
    const Scene s = texturedScene();
    const float* linear = byteValueTable(false);
    const float* srgb = byteValueTable(true);

    const Material f = withUniformTexturesFolded(s, s.materials[0]);
    EXPECT_EQ(f.baseColorTexture.image, 0);  // varied: kept, its factor as it was
    EXPECT_EQ(f.baseColorFactor, s.materials[0].baseColorFactor);
    EXPECT_FALSE(f.metallicRoughnessTexture.present());
    EXPECT_EQ(f.metallicFactor, 0.8f * linear[0]);
    EXPECT_EQ(f.roughnessFactor, 0.6f * linear[20]);
    EXPECT_FALSE(f.emissiveTexture.present());
    EXPECT_EQ(f.emissiveStrength, 1.0f);
    EXPECT_EQ(f.emissiveFactor, (glm::vec3(0.3f, 0.2f, 0.1f) * 3.0f) * glm::vec3(srgb[200], srgb[100], srgb[30]));

    const Material kept = withUniformTexturesFolded(s, s.materials[1]);
    EXPECT_EQ(kept.metallicRoughnessTexture.image, 3);
    EXPECT_EQ(kept.emissiveTexture.image, 0);
    EXPECT_EQ(kept.metallicFactor, 0.8f);
    EXPECT_EQ(kept.emissiveStrength, 3.0f);

    const Material missing = withUniformTexturesFolded(s, s.materials[2]);
    EXPECT_FALSE(missing.baseColorTexture.present());
    EXPECT_EQ(missing.baseColorFactor, s.materials[2].baseColorFactor);
}

// The folded material against the textured one through evaluateMaterial, at texture
// coordinates on texel centres, between them, past the edges and far outside [0, 1]: the
// same reflectances within the bilinear weights' rounding (a few ulps).
TEST(Material, FoldedMaterialsMapAsTheirTexturesSample) {
    const Scene s = texturedScene();
    const Material& m = s.materials[0];
    const Material f = withUniformTexturesFolded(s, m);
    const auto near = [](float a, float b) { return std::abs(a - b) <= 4e-7f * std::max(1.0f, std::abs(b)); };
    int checked = 0;
    for (float u = -3.1f; u < 3.2f; u += 0.173f)
        for (float v = -2.3f; v < 2.4f; v += 0.219f) {
            SurfaceAttributes a;
            a.uv[0] = {u, v};
            a.uv[1] = {v * 1.7f, u - 0.4f};
            a.color = {0.8f, 0.9f, 1.0f, 1.0f};
            const SurfaceReflectance want = evaluateMaterial(s, m, a), got = evaluateMaterial(s, f, a);
            for (int c = 0; c < 3; ++c) {
                EXPECT_TRUE(near(got.diffuse[c], want.diffuse[c])) << u << " " << v;
                EXPECT_TRUE(near(got.specular[c], want.specular[c])) << u << " " << v;
                EXPECT_TRUE(near(got.emitted[c], want.emitted[c])) << u << " " << v;
            }
            EXPECT_TRUE(near(got.exponent, want.exponent)) << u << " " << v;
            ++checked;
        }
    EXPECT_GT(checked, 500);
}

}  // namespace
}  // namespace tessera::scene
