// SPDX-License-Identifier: Apache-2.0
//
// kernels_test.cpp — the dispatch table and the per-ISA kernels against the scalar build:
// every table records its ISA; on real and procedural scenes the visibility buffer (ids
// and depth bits) of every ISA the CPU supports is identical to the scalar kernel's, and
// colours agree within the contract's tolerance; the frame is identical for 1, 2, 3 and 8
// threads and for every bin size.
#include <cstring>
#include <functional>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "core/kernels.h"
#include "core/renderer.h"
#include "core/shade.h"
#include "core/shade_data_build.h"
#include "scene/gltf_loader.h"
#include "scene/material.h"
#include "scene/procedural.h"
#include "simd/cpu_features.h"
#include "support/camera_support.h"

namespace tessera {
namespace {

TEST(Kernels, EachTableRecordsItsIsa) {
    EXPECT_EQ(scalar::kernelTable().isa, Isa::Scalar);
#if TESSERA_BUILD_sse41
    EXPECT_EQ(sse41::kernelTable().isa, Isa::Sse41);
#endif
#if TESSERA_BUILD_avx2
    EXPECT_EQ(avx2::kernelTable().isa, Isa::Avx2);
#endif
#if TESSERA_BUILD_avx512
    EXPECT_EQ(avx512::kernelTable().isa, Isa::Avx512);
#endif
    EXPECT_EQ(selectKernels(Isa::Scalar).isa, Isa::Scalar);
    EXPECT_LE(selectKernels().isa, bestSupportedIsa());
}

struct Frame {
    VisibilityBuffer vb;
    FrameTargets targets;
};

Frame renderWith(const scene::Scene& s, Isa isa, int threads, int binSize, int w, int h) {
    RenderOptions o;
    o.isa = isa;
    o.threads = threads;
    o.binSize = binSize;
    o.normalLayer = o.albedoLayer = true;
    Renderer r(s, o);
    Frame f;
    r.render(resolveCamera(s, {}, w, h), f.vb, f.targets);
    return f;
}

template <typename V>
bool sameBits(const V& a, const V& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0;
}

// Overlapping grids of textured materials under a point light, and an untextured one:
// every wrap mode, both uv sets, KHR_texture_transform, sRGB and linear images of odd
// sizes (1 and 2 texels wide too) and of powers of two, uvs far outside [0, 1], vertex
// colours, metallic and roughness from a texture.
scene::Scene texturedPlanes() {
    scene::Scene s;
    uint32_t seed = 12345;
    const auto byte = [&] {
        seed = seed * 1664525u + 1013904223u;
        return uint8_t(seed >> 24);
    };
    const auto image = [&](int w, int h, bool srgb) {
        scene::Image im;
        im.width = w;
        im.height = h;
        im.srgb = srgb;
        for (int i = 0; i < 4 * w * h; ++i) im.rgba8.push_back(byte());
        s.images.push_back(im);
        return int32_t(s.images.size() - 1);
    };
    const auto ref = [](int32_t img, scene::WrapMode ws, scene::WrapMode wt, int set, float angle) {
        scene::TextureRef r;
        r.image = img;
        r.wrapS = ws;
        r.wrapT = wt;
        r.texCoord = uint8_t(set);
        // KHR_texture_transform: translate * rotate * scale, as the loader folds it.
        const glm::mat3 t(1, 0, 0, 0, 1, 0, 0.3f, -0.7f, 1), c(std::cos(angle), std::sin(angle), 0,
                                                                 -std::sin(angle), std::cos(angle), 0, 0, 0, 1);
        r.uvTransform = t * c * glm::mat3(1.7f, 0, 0, 0, 0.6f, 0, 0, 0, 1);
        return r;
    };
    using W = scene::WrapMode;
    scene::Material a;
    a.baseColorFactor = {0.9f, 0.8f, 0.7f, 1.0f};
    a.baseColorTexture = ref(image(5, 3, true), W::Repeat, W::MirroredRepeat, 0, 0.4f);
    a.metallicFactor = 0.8f;
    a.roughnessFactor = 0.9f;
    a.metallicRoughnessTexture = ref(image(7, 2, false), W::MirroredRepeat, W::ClampToEdge, 1, -1.1f);
    a.emissiveFactor = {0.2f, 0.1f, 0.05f};
    // The base colour's footprint (size, wraps, uv set, transform), so sampled at its texels.
    a.emissiveTexture = ref(image(5, 3, false), W::Repeat, W::MirroredRepeat, 0, 0.4f);
    a.emissiveStrength = 1.5f;
    scene::Material b;  // on the second uv set, textures 1 and 2 texels wide among them
    b.baseColorTexture = ref(image(3, 1, true), W::ClampToEdge, W::ClampToEdge, 1, 2.0f);
    b.metallicRoughnessTexture = ref(image(2, 5, false), W::Repeat, W::MirroredRepeat, 1, 0.7f);
    b.emissiveTexture = ref(image(1, 6, false), W::Repeat, W::Repeat, 1, -0.3f);
    b.roughnessFactor = 0.3f;
    b.metallicFactor = 0.1f;
    scene::Material plain;
    plain.baseColorFactor = {0.2f, 0.5f, 0.3f, 1.0f};
    // Sizes of powers of two, whose repeat and mirrored wraps take the texel number's low
    // bits (shade_isa.cpp wrapTexels), on a smaller fourth grid in front of the others.
    scene::Material c;
    c.baseColorTexture = ref(image(8, 4, true), W::Repeat, W::MirroredRepeat, 0, 0.9f);
    c.metallicRoughnessTexture = ref(image(2, 16, false), W::MirroredRepeat, W::Repeat, 1, -0.5f);
    c.roughnessFactor = 0.6f;
    s.materials = {a, b, plain, c};
    for (int m = 0; m < 4; ++m) {
        scene::Primitive grid = scene::makeGrid(12, 9, 0.3f, uint32_t(m + 1));
        grid.uv0.clear();
        grid.uv1.clear();
        for (glm::vec3& p : grid.positions) {
            grid.uv0.push_back({p.x * 9.0f - 2.3f, p.y * -5.0f + 1.1f});
            grid.uv1.push_back({p.y * 3.0f + 0.2f, p.x * 4.0f - 6.5f});
            grid.colors.push_back({0.5f + 0.5f * p.x, 0.7f, 1.0f - 0.4f * p.y, 1.0f});
            p = m < 3 ? p * 4.0f - glm::vec3(2.0f, 2.0f, 0.0f) : p * 1.5f;
        }
        grid.material = m;
        const glm::dmat4 place = glm::translate(
            glm::dmat4(1.0), m < 3 ? glm::dvec3(0.9 * m - 0.9, 0.5 * m, 0.01 * m) : glm::dvec3(-0.6, -0.7, 0.05));
        scene::addMesh(s, grid, glm::rotate(place, 0.3 * m, glm::dvec3(0, 0, 1)));
    }
    scene::Light light;
    light.type = scene::LightType::Point;
    light.intensity = 4.0f;
    light.positionWorld = {0.3, -0.2, 1.5};
    s.lights.push_back(light);
    return s;
}

// texturedPlanes seen at a slant from close by, so that they fill the view.
CameraSetup planesCamera(int w, int h) { return test::lookingAt({0.3, -2.2, 2.6}, {0.3, 0.2, 0.0}, w, h, 0.1, 1.0); }

std::vector<scene::Scene> testScenes() {
    std::vector<scene::Scene> scenes;
    scenes.push_back(scene::makeDemoScene());
    scenes.push_back(scene::makeBuiltinScene("sphere:60000"));
    scenes.push_back(scene::loadGltf(std::string(TESSERA_SHARED_DIR) + "/scenes/StanfordBunny/stanford-bunny.glb"));
    scenes.push_back(scene::loadGltf(std::string(TESSERA_SHARED_DIR) + "/scenes/BoxVertexColors/BoxVertexColors.glb"));
    scenes.push_back(texturedPlanes());
    return scenes;
}

TEST(Kernels, EveryIsaGivesTheScalarVisibilityBufferBitForBit) {
    for (const scene::Scene& s : testScenes()) {
        const Frame ref = renderWith(s, Isa::Scalar, 0, kDefaultBinSize, 517, 301);
        size_t covered = 0;
        for (uint32_t id : ref.vb.instId) covered += id != kNoId;
        EXPECT_GT(covered, 1000u) << s.sourcePath;
        for (Isa isa : supportedIsas()) {
            if (isa == Isa::Scalar) continue;
            const Frame f = renderWith(s, isa, 0, kDefaultBinSize, 517, 301);
            EXPECT_EQ(f.vb.instId, ref.vb.instId) << s.sourcePath << " " << isaName(isa);
            EXPECT_EQ(f.vb.primId, ref.vb.primId) << s.sourcePath << " " << isaName(isa);
            EXPECT_TRUE(sameBits(f.vb.depthKey, ref.vb.depthKey)) << s.sourcePath << " " << isaName(isa);
            // Colour: within the contract's tolerance (shading may use FMA per ISA).
            double worst = 0;
            for (size_t i = 0; i < f.targets.rgba.size(); ++i) {
                const double a = f.targets.rgba[i], b = ref.targets.rgba[i];
                worst = std::max(worst, std::abs(a - b) / std::max(1.0, std::abs(b)));
            }
            EXPECT_LT(worst, 1e-4) << s.sourcePath << " " << isaName(isa);
        }
    }
}

TEST(Kernels, ThreadCountsAndBinSizesGiveIdenticalFrames) {
    const scene::Scene s = scene::makeDemoScene();
    const Frame ref = renderWith(s, bestSupportedIsa(), 1, kDefaultBinSize, 400, 250);
    for (int threads : {2, 3, 8}) {
        const Frame f = renderWith(s, bestSupportedIsa(), threads, kDefaultBinSize, 400, 250);
        EXPECT_EQ(f.vb.primId, ref.vb.primId) << threads << " threads";
        EXPECT_TRUE(sameBits(f.vb.depthKey, ref.vb.depthKey)) << threads << " threads";
        EXPECT_TRUE(sameBits(f.targets.rgba, ref.targets.rgba)) << threads << " threads";
        EXPECT_TRUE(sameBits(f.targets.normal, ref.targets.normal)) << threads << " threads";
    }
    for (int bin : {8, 16, 32, 128, 256}) {
        const Frame f = renderWith(s, bestSupportedIsa(), 0, bin, 400, 250);
        EXPECT_EQ(f.vb.instId, ref.vb.instId) << "bin " << bin;
        EXPECT_TRUE(sameBits(f.vb.depthKey, ref.vb.depthKey)) << "bin " << bin;
        EXPECT_TRUE(sameBits(f.targets.rgba, ref.targets.rgba)) << "bin " << bin;
    }
}

// Renderer::render shades each bin from its raster scratch (tile-major, still in cache),
// streams the VB out, and reads vertex planes that stage 1 wrote in its own pass. Shading
// the finished VB row-major (shadeRectKernel without tiles) over planes that buildShadeData
// copied from FrameGeometry must give the same targets bit for bit, on every ISA, for
// widths that are not multiples of a tile or a vector and bins from one tile to several
// pieces of a row.
TEST(Kernels, ShadingFromTheRasterScratchEqualsShadingTheVisibilityBuffer) {
    const std::vector<scene::Scene> scenes = testScenes();
    for (const scene::Scene& s : scenes)
        for (Isa isa : supportedIsas())
            for (const int bin : {8, 64, 136}) {
                const Frame f = renderWith(s, isa, 0, bin, 517, 301);
                ShadeData data;
                FrameGeometry g = transformVertices(s, resolveCamera(s, {}, 517, 301), &selectKernels(isa));
                buildShadeData(s, g, data, true, /*prefetch=*/true);  // these scenes' default is off
                FrameTargets t;
                t.resize(517, 301, true, true);
                BinGrid grid;
                grid.reset(517, 301, bin);
                for (size_t b = 0; b < grid.binCount(); ++b)
                    shadeRectKernel(selectKernels(isa), data.frame, f.vb,
                                    grid.binRect(int(b % size_t(grid.binsX)), int(b / size_t(grid.binsX))), t);
                const std::string what = s.sourcePath + " " + isaName(isa) + " bin " + std::to_string(bin);
                EXPECT_TRUE(sameBits(f.targets.rgba, t.rgba)) << what;
                EXPECT_TRUE(sameBits(f.targets.z, t.z)) << what;
                EXPECT_TRUE(sameBits(f.targets.normal, t.normal)) << what;
                EXPECT_TRUE(sameBits(f.targets.albedo, t.albedo)) << what;
            }
}

// Shading's prefetches (ShadeFrame::prefetch) read ids and index triples of the groups
// ahead, into the next row of the bin where its rows are whole vectors: forced on and off,
// every ISA gives the same targets bit for bit, for bins that are whole vectors (8, 64, 136)
// or, at the right edge of a 517-pixel frame, not. The default follows the streams' size:
// off for these small scenes, on for a million triangles, in one draw or many.
TEST(Kernels, ShadingPrefetchesChangeNoBit) {
    const std::vector<scene::Scene> scenes = testScenes();
    for (const scene::Scene& s : scenes)
        for (Isa isa : supportedIsas())
            for (const int bin : {8, 64, 136}) {
                Frame f[2];
                for (int on = 0; on < 2; ++on) {
                    RenderOptions o;
                    o.isa = isa;
                    o.binSize = bin;
                    o.normalLayer = o.albedoLayer = true;
                    o.shadePrefetch = on == 1;
                    Renderer(s, o).render(resolveCamera(s, {}, 517, 301), f[on].vb, f[on].targets);
                }
                const std::string what = s.sourcePath + " " + isaName(isa) + " bin " + std::to_string(bin);
                EXPECT_EQ(f[1].vb.primId, f[0].vb.primId) << what;
                EXPECT_TRUE(sameBits(f[1].targets.rgba, f[0].targets.rgba)) << what;
                EXPECT_TRUE(sameBits(f[1].targets.z, f[0].targets.z)) << what;
                EXPECT_TRUE(sameBits(f[1].targets.normal, f[0].targets.normal)) << what;
                EXPECT_TRUE(sameBits(f[1].targets.albedo, f[0].targets.albedo)) << what;
            }
    for (const scene::Scene& s : scenes) {
        ShadeData data;
        buildShadeData(s, transformVertices(s, resolveCamera(s, {}, 64, 48)), data);
        EXPECT_FALSE(data.frame.prefetch) << s.sourcePath;
    }
    const scene::Scene big = scene::makeBuiltinScene("sphere:1000000");
    ShadeData data;
    buildShadeData(big, transformVertices(big, resolveCamera(big, {}, 64, 48)), data);
    EXPECT_TRUE(data.frame.prefetch);
    // The rule is per frame: 200 draws of a 20k-triangle sphere (each about 0.5 MB of
    // streams, 100 MB together, as MetalRoughSpheresNoTextures' spheres) prefetch, and 20
    // of them (10 MB) do not.
    scene::Scene many = scene::makeBuiltinScene("sphere:20000");
    ASSERT_EQ(many.draws.size(), 1u);
    for (uint32_t i = 1; i < 200; ++i) {
        scene::Draw d = many.draws[0];
        d.instId = i;
        d.world[3].x += 2.5 * i;
        many.draws.push_back(d);
    }
    ShadeData manyData;
    buildShadeData(many, transformVertices(many, resolveCamera(many, {}, 64, 48)), manyData);
    EXPECT_TRUE(manyData.frame.prefetch);
    many.draws.resize(20);
    ShadeData fewData;
    buildShadeData(many, transformVertices(many, resolveCamera(many, {}, 64, 48)), fewData);
    EXPECT_FALSE(fewData.frame.prefetch);
}

// A draw whose normal matrix is 2^k I (kDrawObjectNormals: no rotation or scale, as the
// Stanford scans and MetalRough's spheres) is shaded from its object normals as stored,
// without the turn. Against the turn (the same frame with the flag cleared), on every ISA:
// the same colour and albedo bits and the same normals (to the sign of a zero component),
// for a scene of only such draws and for one whose groups mix them with rotated and scaled
// draws (the lanes of one group then take different paths).
TEST(Kernels, ObjectNormalsShadeAsTheTurnedOnes) {
    std::vector<scene::Scene> scenes;
    scenes.push_back(scene::loadGltf(std::string(TESSERA_SHARED_DIR) + "/scenes/StanfordBunny/stanford-bunny.glb"));
    scene::Scene mixed = scene::makeBuiltinScene("sphere:20000");
    ASSERT_EQ(mixed.draws.size(), 1u);
    for (uint32_t i = 1; i < 4; ++i) {  // overlapping spheres, every other one rotated
        scene::Draw d = mixed.draws[0];
        d.instId = i;
        d.world = glm::translate(glm::dmat4(1.0), glm::dvec3(0.9 * i, 0.2 * i, -0.5 * i));
        if (i % 2) d.world = glm::rotate(d.world, 0.7 * i, glm::dvec3(0.3, 1.0, 0.2));
        mixed.draws.push_back(d);
    }
    // Uniform scales: by 2 the normal matrix is 0.5 I, a power of two (flagged); by 1/3 it
    // is 3 I, whose turn rounds (not flagged: the object normals would give other bits).
    for (const double scale : {2.0, 1.0 / 3.0}) {
        scene::Draw d = mixed.draws[0];
        d.instId = uint32_t(mixed.draws.size());
        const glm::dvec3 at = scale > 1.0 ? glm::dvec3(-3.2, -1.5, -2.0) : glm::dvec3(-1.1, 1.2, 1.0);
        d.world = glm::scale(glm::translate(glm::dmat4(1.0), at), glm::dvec3(scale));
        mixed.draws.push_back(d);
    }
    scenes.push_back(std::move(mixed));
    for (const scene::Scene& s : scenes)
        for (Isa isa : supportedIsas()) {
            const CameraSetup cam = resolveCamera(s, {}, 517, 301);
            const Frame f = renderWith(s, isa, 0, kDefaultBinSize, 517, 301);
            const FrameGeometry g = transformVertices(s, cam, &selectKernels(isa));
            ShadeData object, turned;
            buildShadeData(s, g, object);
            buildShadeData(s, g, turned);
            size_t flagged = 0;
            for (ShadeDraw& d : turned.draws) {
                flagged += (d.flags & kDrawObjectNormals) != 0;
                d.flags &= ~uint32_t(kDrawObjectNormals);
            }
            EXPECT_EQ(flagged, s.draws.size() == 1 ? 1u : 3u) << s.sourcePath;
            FrameTargets a, b;
            a.resize(517, 301, true, true);
            b.resize(517, 301, true, true);
            shadeRectKernel(selectKernels(isa), object.frame, f.vb, {0, 0, 517, 301}, a);
            shadeRectKernel(selectKernels(isa), turned.frame, f.vb, {0, 0, 517, 301}, b);
            const std::string what = s.sourcePath + " " + isaName(isa);
            EXPECT_TRUE(sameBits(a.rgba, b.rgba)) << what;
            EXPECT_TRUE(sameBits(a.albedo, b.albedo)) << what;
            EXPECT_EQ(a.normal, b.normal) << what;  // == : +0 and -0 alike
            // And the object path is what the renderer ran.
            EXPECT_TRUE(sameBits(a.rgba, f.targets.rgba)) << what;
        }
}

// The render and bench commands leave the depth keys out of the visibility buffer
// (VisibilityBuffer::keepDepthKey): shading takes depth from the raster scratch. Without
// them the targets and ids must be those of a frame that keeps them, bit for bit, on every
// ISA and with bins that leave some of the image empty (the background path) or not; a
// later frame that asks for them again gets them; rasterize() keeps them regardless, and
// shading a buffer without them is refused, not read out of bounds.
TEST(Kernels, FramesWithoutDepthKeysHaveTheSameTargetsAndIds) {
    const std::vector<scene::Scene> scenes = testScenes();
    for (const scene::Scene& s : scenes)
        for (Isa isa : supportedIsas())
            for (const int bin : {8, 64}) {
                RenderOptions o;
                o.isa = isa;
                o.binSize = bin;
                o.normalLayer = o.albedoLayer = true;
                Renderer r(s, o);
                const CameraSetup cam = resolveCamera(s, {}, 517, 301);
                Frame with, without;
                r.render(cam, with.vb, with.targets);
                without.vb.keepDepthKey = false;
                r.render(cam, without.vb, without.targets);
                const std::string what = s.sourcePath + " " + isaName(isa) + " bin " + std::to_string(bin);
                EXPECT_EQ(with.vb.depthKey.size(), size_t(517 * 301)) << what;
                EXPECT_TRUE(without.vb.depthKey.empty()) << what;
                EXPECT_EQ(without.vb.instId, with.vb.instId) << what;
                EXPECT_EQ(without.vb.primId, with.vb.primId) << what;
                EXPECT_TRUE(sameBits(without.targets.rgba, with.targets.rgba)) << what;
                EXPECT_TRUE(sameBits(without.targets.z, with.targets.z)) << what;
                EXPECT_TRUE(sameBits(without.targets.normal, with.targets.normal)) << what;
                EXPECT_TRUE(sameBits(without.targets.albedo, with.targets.albedo)) << what;
                EXPECT_THROW(shadeFrame(s, r.geometry(), without.vb, without.targets, bin, isa),
                             std::invalid_argument) << what;
                without.vb.keepDepthKey = true;  // asked for again: there again
                r.render(cam, without.vb, without.targets);
                EXPECT_TRUE(sameBits(without.vb.depthKey, with.vb.depthKey)) << what;
            }
    VisibilityBuffer vb;
    vb.keepDepthKey = false;
    Renderer(scenes[0], RenderOptions{}).rasterize(resolveCamera(scenes[0], {}, 64, 48), vb);
    EXPECT_EQ(vb.depthKey.size(), size_t(64 * 48));  // rasterize's output is the depth
}

// A Renderer keeps its buffers between frames and copies camera-independent shading data
// (indices, colours) only once: its later frames, from other cameras and sizes, must equal
// those of a fresh Renderer bit for bit (vertex colours and double-sided faces included).
TEST(Kernels, LaterFramesOfARendererEqualFreshOnes) {
    std::vector<scene::Scene> scenes = testScenes();
    scenes.push_back(scene::loadGltf(std::string(TESSERA_SHARED_DIR) + "/scenes/VertexColorTest/VertexColorTest.glb"));
    for (scene::Scene& s : scenes) {
        for (scene::Material& m : s.materials) m.doubleSided = !m.doubleSided;  // both paths
        RenderOptions o;
        o.normalLayer = o.albedoLayer = true;
        Renderer reused(s, o);
        Frame first;
        reused.render(resolveCamera(s, {}, 300, 200), first.vb, first.targets);
        CameraFlags other;
        other.yfovDeg = 35.0;
        const CameraSetup second = resolveCamera(s, other, 410, 230);
        Frame again, fresh;
        reused.render(second, again.vb, again.targets);
        Renderer(s, o).render(second, fresh.vb, fresh.targets);
        EXPECT_EQ(again.vb.instId, fresh.vb.instId) << s.sourcePath;
        EXPECT_TRUE(sameBits(again.vb.depthKey, fresh.vb.depthKey)) << s.sourcePath;
        EXPECT_TRUE(sameBits(again.targets.rgba, fresh.targets.rgba)) << s.sourcePath;
        EXPECT_TRUE(sameBits(again.targets.normal, fresh.targets.normal)) << s.sourcePath;
        EXPECT_TRUE(sameBits(again.targets.albedo, fresh.targets.albedo)) << s.sourcePath;
    }
}

// The shading kernel against the double-precision scalar reference (shade.cpp).
TEST(Kernels, ShadingKernelMatchesTheScalarReference) {
    for (const scene::Scene& s : testScenes()) {
        RenderOptions o;
        o.normalLayer = true;
        Renderer r(s, o);
        VisibilityBuffer vb;
        FrameTargets kernel, reference;
        const CameraSetup cam = resolveCamera(s, {}, 320, 200);
        r.render(cam, vb, kernel);
        reference.resize(320, 200, true, false);
        shadeRect(s, r.geometry(), vb, {0, 0, 320, 200}, reference);
        double worst = 0;
        for (size_t i = 0; i < kernel.rgba.size(); ++i)
            worst = std::max(worst, std::abs(double(kernel.rgba[i]) - reference.rgba[i]) /
                                        std::max(1.0, std::abs(double(reference.rgba[i]))));
        EXPECT_LT(worst, 2e-3) << s.sourcePath;
        EXPECT_EQ(kernel.z, reference.z) << s.sourcePath;
    }
}

// Renders each scene at 300x220 with each supported ISA's kernels (the planes through their
// own camera, the shared scenes through the default), shades the same VB with the scalar
// reference, and hands both to `check`.
template <class Check>
void renderTexturedOnEveryIsa(const std::vector<scene::Scene>& scenes, Check check) {
    const int w = 300, h = 220;
    for (const scene::Scene& s : scenes) {
        const CameraSetup cam = s.sourcePath.empty() ? planesCamera(w, h) : resolveCamera(s, {}, w, h);
        for (Isa isa : supportedIsas()) {
            RenderOptions o;
            o.isa = isa;
            Renderer r(s, o);
            VisibilityBuffer vb;
            FrameTargets kernel, reference;
            r.render(cam, vb, kernel);
            reference.resize(w, h, false, false);
            shadeRect(s, r.geometry(), vb, {0, 0, w, h}, reference);
            check(s, isa, r, vb, kernel, reference);
        }
    }
}

// The largest difference of two colour targets, relative where a value exceeds 1.
double worstRelativeError(const FrameTargets& a, const FrameTargets& reference) {
    double worst = 0;
    for (size_t i = 0; i < a.rgba.size(); ++i)
        worst = std::max(worst, std::abs(double(a.rgba[i]) - reference.rgba[i]) /
                                    std::max(1.0, std::abs(double(reference.rgba[i]))));
    return worst;
}

scene::Scene sharedScene(const char* path) {
    return scene::loadGltf(std::string(TESSERA_SHARED_DIR) + "/scenes/" + path);
}

// Textured materials shade in the kernel, sampling per lane: on every ISA within the
// contract's tolerance of the scalar reference (material.cpp's sampleTexture through
// shade.cpp), on the planes above and on the shared textured scenes. Then again with
// ShadeData::decodedTexelLimit at 0: sRGB images past the limit keep their bytes, which
// the kernels look up in the decode table (no shared scene's image is that large now), and
// the colours are the decoded path's, bit for bit: decoding moves the table's values,
// nothing else. One render per scene and ISA serves both (each decodes DamagedHelmet's and
// WaterBottle's 2048x2048 images, most of this test's time under the sanitizers).
TEST(Kernels, TexturedShadingMatchesTheScalarReferenceOnEveryIsa) {
    std::vector<scene::Scene> scenes;
    scenes.push_back(texturedPlanes());
    for (const char* path : {"Duck/Duck.glb", "WaterBottle/WaterBottle.gltf", "TextureCoordinateTest/TextureCoordinateTest.glb",
                             "BoxTextured/BoxTextured.glb", "DamagedHelmet/DamagedHelmet.glb"})
        scenes.push_back(sharedScene(path));
    size_t undecodedScenes = 0;
    renderTexturedOnEveryIsa(scenes, [&](const scene::Scene& s, Isa isa, Renderer& r, const VisibilityBuffer& vb,
                                         const FrameTargets& kernel, const FrameTargets& reference) {
        size_t covered = 0;
        std::vector<size_t> perInstance(s.instanceCount);
        for (uint32_t id : vb.instId) {
            covered += id != kNoId;
            if (id < perInstance.size()) ++perInstance[id];
        }
        EXPECT_GT(covered, vb.instId.size() / 20) << s.sourcePath;
        if (s.sourcePath.empty()) {  // the planes: every grid in view, the fourth too
            for (size_t i = 0; i < perInstance.size(); ++i) EXPECT_GT(perInstance[i], 2000u) << i;
        }
        EXPECT_LT(worstRelativeError(kernel, reference), 2e-3) << s.sourcePath << " " << isaName(isa);

        ShadeData data;
        data.decodedTexelLimit = 0;
        buildShadeData(s, r.geometry(), data);
        size_t srgb = 0;
        for (const ShadeTexture& x : data.textures) {
            EXPECT_EQ(x.rgb, nullptr);
            srgb += x.srgb;
        }
        if (srgb == 0) return;
        undecodedScenes += isa == Isa::Scalar;
        FrameTargets bytes;
        bytes.resize(vb.width, vb.height, false, false);
        shadeRectKernel(selectKernels(isa), data.frame, vb, {0, 0, vb.width, vb.height}, bytes);
        EXPECT_LT(worstRelativeError(bytes, reference), 2e-3) << s.sourcePath << " undecoded " << isaName(isa);
        EXPECT_EQ(std::memcmp(bytes.rgba.data(), kernel.rgba.data(), bytes.rgba.size() * sizeof(float)), 0)
            << s.sourcePath << " undecoded " << isaName(isa);
    });
    EXPECT_EQ(undecodedScenes, scenes.size());  // every one of them has sRGB textures
}

// A texture of one value everywhere is shaded as its factor (scene::withUniformTexturesFolded
// through buildShadeData): the shared Cube's metallic-roughness image, one texel repeated,
// is not sampled, its base colour is; the planes with material a's three images made
// uniform lose the textured path (kDrawTextured) altogether. Either way, on every ISA, the
// colours are the scalar reference's, which samples every texture, within the contract's
// tolerance, and the generic kernel's (specialise off: sampling in the kernel) within the
// bilinear weights' rounding. Nothing folds with specialise off.
TEST(Kernels, UniformTexturesShadeAsTheirFactors) {
    const scene::Scene cube = sharedScene("Cube/Cube.gltf");
    scene::Scene planes = texturedPlanes();
    const scene::Material& a = planes.materials[0];
    for (const int32_t image : {a.baseColorTexture.image, a.metallicRoughnessTexture.image, a.emissiveTexture.image}) {
        scene::Image& im = planes.images[size_t(image)];
        for (size_t i = 4; i < im.rgba8.size(); ++i) im.rgba8[i] = im.rgba8[i % 4];
    }
    for (const bool specialise : {true, false}) {
        ShadeData data;
        buildShadeData(cube, transformVertices(cube, resolveCamera(cube, {}, 64, 48)), data, specialise);
        ASSERT_EQ(data.texturedMaterials.size(), 2u);
        EXPECT_GE(data.texturedMaterials[0].baseTexture, 0);
        EXPECT_EQ(data.texturedMaterials[0].metallicRoughnessTexture >= 0, !specialise);
        EXPECT_TRUE(data.draws[0].flags & kDrawTextured);
        ShadeData planesData;
        buildShadeData(planes, transformVertices(planes, planesCamera(64, 48)), planesData, specialise);
        EXPECT_EQ((planesData.draws[0].flags & kDrawTextured) != 0, !specialise);
        EXPECT_TRUE(planesData.draws[1].flags & kDrawTextured);  // material b, varied
    }
    renderTexturedOnEveryIsa({cube, planes}, [&](const scene::Scene& s, Isa isa, Renderer&, const VisibilityBuffer& vb,
                                                 const FrameTargets& kernel, const FrameTargets& reference) {
        EXPECT_LT(worstRelativeError(kernel, reference), 2e-3) << s.sourcePath << " " << isaName(isa);
        RenderOptions o;
        o.isa = isa;
        o.specialise = false;
        const CameraSetup cam = s.sourcePath.empty() ? planesCamera(vb.width, vb.height)
                                                     : resolveCamera(s, {}, vb.width, vb.height);
        Renderer generic(s, o);
        VisibilityBuffer gvb;
        FrameTargets sampled;
        generic.render(cam, gvb, sampled);
        EXPECT_EQ(gvb.primId, vb.primId);
        EXPECT_LT(worstRelativeError(kernel, sampled), 1e-5) << s.sourcePath << " " << isaName(isa);
    });
}

// An emissive image mostly black: its ShadeTexture::zeroBlocks mark exactly the blocks of
// 8x8 texels whose texels and the ring around them (wrapped at the image's edges) are
// black, checked texel by texel; the kernels skip the emissive sample of a group whose
// lanes all sample such blocks, and give the bits of the same frame shaded without the
// map (zeroBlocks null) on every ISA, and the scalar reference's colours within the
// contract's tolerance. The planes' material a with a 40x28 emissive image, black but for
// texels at a block's corner, at the image's edges (seen through the wrap by the blocks
// on the other side) and in a block's middle; sampled under repeat and mirrored repeat,
// at uvs far outside [0, 1]. An image with under a quarter of its blocks black gets no map.
TEST(Kernels, BlackEmissiveTexelsAreSkippedExactly) {
    scene::Scene planes = texturedPlanes();
    const int w = 40, h = 28;
    scene::Image& im = planes.images[size_t(planes.materials[0].emissiveTexture.image)];
    im.width = w;
    im.height = h;
    im.rgba8.assign(4 * size_t(w * h), 0);
    for (size_t i = 3; i < im.rgba8.size(); i += 4) im.rgba8[i] = 255;  // alpha is not read
    const auto light = [&](int x, int y, uint8_t r, uint8_t g, uint8_t b) {
        uint8_t* t = &im.rgba8[4 * size_t(y * w + x)];
        t[0] = r, t[1] = g, t[2] = b;
    };
    light(8, 8, 200, 0, 0);
    light(w - 1, 13, 0, 90, 0);
    light(21, 0, 0, 0, 7);
    light(28, 19, 255, 255, 255);
    ShadeData data;
    buildShadeData(planes, transformVertices(planes, planesCamera(64, 48)), data);
    const ShadeTexture& x = data.textures[size_t(data.texturedMaterials[0].emissiveTexture)];
    ASSERT_NE(x.zeroBlocks, nullptr);
    ASSERT_EQ(x.zeroBlocksX, 5);
    const auto black = [&](int tx, int ty) {
        tx = (tx + w) % w;
        ty = (ty + h) % h;
        const uint8_t* t = &im.rgba8[4 * size_t(ty * w + tx)];
        return t[0] == 0 && t[1] == 0 && t[2] == 0;
    };
    size_t zero = 0;
    for (int by = 0; by < 4; ++by)
        for (int bx = 0; bx < 5; ++bx) {
            bool want = true;
            for (int ty = by * 8 - 1; ty <= std::min(by * 8 + 8, h); ++ty)
                for (int tx = bx * 8 - 1; tx <= std::min(bx * 8 + 8, w); ++tx) want = want && black(tx, ty);
            EXPECT_EQ(x.zeroBlocks[by * 5 + bx] != 0, want) << "block " << bx << ", " << by;
            zero += want;
        }
    EXPECT_GT(zero, 5u);
    EXPECT_LT(zero, 18u);
    const ShadeTexture& b = data.textures[size_t(data.texturedMaterials[1].emissiveTexture)];
    EXPECT_EQ(b.zeroBlocks, nullptr);  // material b's 1x6 random texels

    renderTexturedOnEveryIsa({planes}, [&](const scene::Scene& s, Isa isa, Renderer& r, const VisibilityBuffer& vb,
                                           const FrameTargets& kernel, const FrameTargets& reference) {
        EXPECT_LT(worstRelativeError(kernel, reference), 2e-3) << isaName(isa);
        ShadeData without;
        buildShadeData(s, r.geometry(), without);
        for (ShadeTexture& t : without.textures) t.zeroBlocks = nullptr;
        FrameTargets sampled;
        sampled.resize(vb.width, vb.height, false, false);
        shadeRectKernel(selectKernels(isa), without.frame, vb, {0, 0, vb.width, vb.height}, sampled);
        EXPECT_TRUE(sameBits(sampled.rgba, kernel.rgba)) << isaName(isa);
    });
}

// The textures that sample where the base colour texture does are found (the kernels then
// reuse its texels and weights, and the test above compares their colours), and no other.
TEST(Kernels, TexturesSharingTheBaseColoursFootprintAreFound) {
    const scene::Scene s = texturedPlanes();
    ShadeData data;
    buildShadeData(s, transformVertices(s, planesCamera(64, 48)), data);
    ASSERT_GE(data.texturedMaterials.size(), size_t(2));
    EXPECT_EQ(data.texturedMaterials[0].sharedFootprints, kSharedEmissive);  // a: same as its base
    EXPECT_EQ(data.texturedMaterials[1].sharedFootprints, 0u);                // b: sizes differ
}

// The kernels prefetch texels (shade_isa.cpp prefetchTexelsAt) for the materials with an
// image of 4 MiB or more, past a few cores' L2 caches, as the kernels hold it
// (shade_data_build.cpp): 12 bytes a texel for a decoded sRGB image, 4 for an undecoded or
// a linear one. On the planes, whose images are a few texels, with one image grown to
// either side of the line; on BoxTextured, 256x256 (768 KiB decoded), and the Cube, 512x512
// (3 MiB decoded), which stay in cache; and on Suzanne, 1024x1024 (12 MiB decoded). The
// prefetches change no value: the textured test above shades WaterBottle's 2048x2048 images
// with them.
TEST(Kernels, TexelsArePrefetchedForImagesPastTheCacheAlone) {
    const auto prefetching = [](const scene::Scene& s, size_t decodedTexelLimit = kDecodedTexelLimit) {
        ShadeData data;
        data.decodedTexelLimit = decodedTexelLimit;
        buildShadeData(s, transformVertices(s, resolveCamera(s, {}, 64, 48)), data);
        std::vector<uint32_t> flags;
        for (const ShadeTexturedMaterial& m : data.texturedMaterials)
            if (m.baseTexture >= 0) flags.push_back(m.prefetchTexels);
        return flags;
    };
    const std::vector<uint32_t> none{0u, 0u, 0u}, first{1u, 0u, 0u};  // the planes' textured materials a, b, c
    EXPECT_EQ(prefetching(texturedPlanes()), none);
    // The planes with material a's base colour (sRGB) or metallic-roughness (linear) image
    // replaced by a row of `texels` texels.
    const auto grown = [](bool srgb, int texels) {
        scene::Scene s = texturedPlanes();
        const scene::Material& a = s.materials[0];
        scene::Image& im = s.images[size_t(srgb ? a.baseColorTexture.image : a.metallicRoughnessTexture.image)];
        EXPECT_EQ(im.srgb, srgb);
        im.width = texels;
        im.height = 1;
        im.rgba8.resize(4 * size_t(texels));
        for (size_t i = 0; i < im.rgba8.size(); ++i) im.rgba8[i] = uint8_t((i * 2654435761u) >> 24);
        return s;
    };
    const int decodedLine = ((1 << 22) + 11) / 12, byteLine = (1 << 22) / 4;  // the fewest texels of 4 MiB
    EXPECT_EQ(prefetching(grown(true, decodedLine - 1)), none);
    EXPECT_EQ(prefetching(grown(true, decodedLine)), first);
    EXPECT_EQ(prefetching(grown(true, byteLine - 1), 0), none);
    EXPECT_EQ(prefetching(grown(true, byteLine), 0), first);
    EXPECT_EQ(prefetching(grown(false, byteLine - 1)), none);
    EXPECT_EQ(prefetching(grown(false, byteLine)), first);
    EXPECT_EQ(prefetching(sharedScene("BoxTextured/BoxTextured.glb")), std::vector<uint32_t>{0u});
    EXPECT_EQ(prefetching(sharedScene("Cube/Cube.gltf")), std::vector<uint32_t>{0u});
    EXPECT_EQ(prefetching(sharedScene("Suzanne/Suzanne.gltf")), std::vector<uint32_t>{1u});
}

// The kernels decode a linear texture's byte b as float(b) / 255 (shade_isa.cpp's
// sampleAt), no table lookup: the same float as the scalar reference's table, every byte.
TEST(Kernels, LinearTexelBytesDivideToTheReferencesValues) {
    const float* table = scene::byteValueTable(false);
    for (int b = 0; b < 256; ++b) EXPECT_EQ(float(b) / 255.0f, table[b]) << "byte " << b;
}

// A pixel's colour depends on its own ids alone (shade_isa.cpp), whichever path its row
// group takes: with textured and untextured draws meeting in groups, the textured path's
// groups and the others', shading the VB with some pixels cleared to background (the
// textured draws', the untextured one's, every other pixel) leaves every kept pixel's
// colour bits as they were, on every ISA.
TEST(Kernels, APixelsColourDependsOnItsOwnIdsAlone) {
    const scene::Scene s = texturedPlanes();
    const int w = 301, h = 203;
    for (Isa isa : supportedIsas()) {
        RenderOptions o;
        o.isa = isa;
        Frame f;
        Renderer(s, o).render(planesCamera(w, h), f.vb, f.targets);
        FrameGeometry g = transformVertices(s, planesCamera(w, h), &selectKernels(isa));
        ShadeData data;
        buildShadeData(s, g, data);
        const uint32_t untextured = 2;  // texturedPlanes' third draw
        const std::function<bool(size_t)> keeps[3] = {[&](size_t i) { return f.vb.instId[i] != untextured; },
                                                      [&](size_t i) { return f.vb.instId[i] == untextured; },
                                                      [&](size_t i) { return (i + i / size_t(w)) % 2 == 0; }};
        for (int k = 0; k < 3; ++k) {
            VisibilityBuffer vb = f.vb;
            size_t kept = 0;
            for (size_t i = 0; i < vb.instId.size(); ++i) {
                if (keeps[k](i)) {
                    kept += vb.instId[i] != kNoId;
                    continue;
                }
                vb.instId[i] = vb.primId[i] = kNoId;
                vb.depthKey[i] = kBackgroundDepthKey;
            }
            EXPECT_GT(kept, size_t(w * h / 5)) << k;
            FrameTargets t;
            t.resize(w, h, false, false);
            shadeRectKernel(selectKernels(isa), data.frame, vb, {0, 0, w, h}, t);
            size_t differ = 0;
            for (size_t i = 0; i < vb.instId.size(); ++i)
                if (vb.instId[i] != kNoId) differ += std::memcmp(&t.rgba[4 * i], &f.targets.rgba[4 * i], 16) != 0;
            EXPECT_EQ(differ, 0u) << isaName(isa) << " subset " << k;
        }
    }
}

}  // namespace
}  // namespace tessera
