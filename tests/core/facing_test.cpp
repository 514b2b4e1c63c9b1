// SPDX-License-Identifier: Apache-2.0
//
// facing_test.cpp — tests core/facing_isa.cpp, stage 1's facing table kernel, against the
// scalar rule it vectorises (facing.h vertexFacing, int64 areas and the clip-space
// fallback): on every ISA the CPU supports, every byte equals the rule's, for random
// triangles with small and huge spans (past the kernel's int32 range), unsnappable vertices,
// repeated vertices and zero areas, mirrored or not, ranges that leave partial vectors; and
// the table of a double-sided mesh crossing the near plane, built by transformVertices.
#include <cstring>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/facing.h"
#include "core/kernels.h"
#include "core/renderer.h"
#include "core/vertex_stage.h"
#include "scene/procedural.h"
#include "simd/cpu_features.h"

namespace tessera {
namespace {

TEST(FacingKernel, EveryIsaGivesTheScalarRuleForEveryTriangle) {
    std::mt19937 rng(5);
    constexpr int W = 1920, H = 1080;
    constexpr size_t kVertices = 4000;
    std::vector<SubpixelXY> snapped(kVertices);
    std::vector<uint32_t> outcode(kVertices);
    std::vector<glm::vec4> clip(kVertices);
    std::uniform_real_distribution<float> unit(-1.0f, 1.0f);
    for (size_t i = 0; i < kVertices; ++i) {
        // Spans: a few subpixels, a few pixels, up to 2^15 subpixels, and far beyond.
        const int scale = (int[]){4, 1024, 1 << 15, 1 << 29}[i % 4];
        const int cx = int(rng() % (W * 256)), cy = int(rng() % (H * 256));
        snapped[i] = {cx + int(unit(rng) * float(scale)), cy + int(unit(rng) * float(scale))};
        if (i % 7 == 0) snapped[i] = snapped[i - (i > 0 ? 1 : 0)];  // the same point twice: zero areas
        outcode[i] = i % 11 == 3 ? uint32_t(kOutUnsnappable | kOutNear) : (i % 5 == 0 ? uint32_t(kOutGuard) : 0u);
        clip[i] = {unit(rng) * 3.0f, unit(rng) * 3.0f, unit(rng) + 0.5f, unit(rng) * 2.0f};
        if (outcode[i] & kOutUnsnappable) snapped[i] = {0, 0};
    }
    constexpr uint32_t kTriangles = 3001;
    std::vector<uint32_t> indices(kTriangles * 3);
    for (uint32_t t = 0; t < kTriangles; ++t) {
        const uint32_t a = rng() % kVertices;
        // Mostly neighbours (similar spans), some repeated, some anywhere.
        for (int k = 0; k < 3; ++k) indices[t * 3 + k] = t % 13 == 0 && k == 2 ? a : uint32_t((a + (rng() % 9) * 4) % kVertices);
    }
    // The same vertices all inside the view (outcode 0), where the kernel may skip them.
    const std::vector<uint32_t> noOutcode(kVertices, 0);
    size_t kinds[3] = {0, 0, 0};
    for (const Isa isa : supportedIsas())
        for (const bool mirrored : {false, true})
            for (const uint32_t first : {0u, 5u, 17u})
                for (const bool inside : {false, true}) {
                    const std::vector<uint32_t>& codes = inside ? noOutcode : outcode;
                    const uint32_t count = kTriangles - first - (first == 17 ? 9 : 0);
                    std::vector<uint8_t> out(kTriangles, 0xEE);
                    FacingJob job{indices.data(), first, count, codes.data(), inside, snapped.data(), &clip[0].x, W, H,
                                  mirrored, out.data()};
                    selectKernels(isa).facingTriangles(job);
                    for (uint32_t t = 0; t < kTriangles; ++t) {
                        if (t < first || t >= first + count) {
                            ASSERT_EQ(out[t], 0xEE) << isaName(isa) << " wrote triangle " << t << " outside its range";
                            continue;
                        }
                        const Facing want = vertexFacing(&indices[t * 3], clip.data(), snapped.data(), codes.data(), W, H,
                                                         mirrored);
                        ASSERT_EQ(out[t], uint8_t(want)) << isaName(isa) << " triangle " << t << (mirrored ? " mirrored" : "");
                        ++kinds[int(want)];
                    }
                }
    // Every verdict occurred, so each was compared.
    EXPECT_GT(kinds[0], 1000u);
    EXPECT_GT(kinds[1], 1000u);
    EXPECT_GT(kinds[2], 100u);
}

// A double-sided sphere seen from inside its near part (the near plane cuts it): the table
// stage 1 builds is the scalar rule's on every ISA, and has back and front faces.
TEST(FacingKernel, StageOneTableOfADoubleSidedMeshIsTheScalarRules) {
    scene::Scene s = scene::makeBuiltinScene("sphere:20000");
    for (scene::Material& m : s.materials) m.doubleSided = true;
    if (s.materials.empty()) {
        s.materials.emplace_back().doubleSided = true;
        for (scene::Primitive& p : s.primitives) p.material = 0;
    }
    CameraSetup camera;
    camera.eye = {0.0, 0.3, 1.4};
    camera.target = {0.0, 0.0, 0.0};
    camera.znear = 0.5;
    camera.width = 640;
    camera.height = 360;
    for (const Isa isa : supportedIsas()) {
        const FrameGeometry g = transformVertices(s, camera, &selectKernels(isa));
        const scene::Primitive& prim = s.primitives[s.draws[0].primitive];
        ASSERT_EQ(g.facing[0].size(), prim.triangleCount());
        size_t back = 0;
        for (uint32_t t = 0; t < prim.triangleCount(); ++t) {
            const Facing want = vertexFacing(&prim.indices[t * 3], g.posClip[0].data(), g.snapped[0].data(),
                                             g.outcode[0].data(), camera.width, camera.height, s.draws[0].mirrored);
            ASSERT_EQ(g.facing[0][t], uint8_t(want)) << isaName(isa) << " triangle " << t;
            back += want == Facing::Back;
        }
        EXPECT_GT(back, 1000u);
        EXPECT_LT(back, prim.triangleCount() - 1000u);
    }
}

// A raster frame has stage 1 leave the table to the front end (FacingTable::FrontEnd),
// which sets the entries of the triangles it sets up. Double-sided spheres whose inside
// (back) faces show: a fine one cut by the near plane (the classifier's lanes), and a coarse
// one seen from within, near its wall (triangles of 128 px and more, and ones the near plane
// clips: the scalar path).
// The frame's targets are those of its visibility buffer shaded with the whole table, bit
// for bit, on every ISA with and without pixel fragments; and the renderer's geometry() is
// the whole table afterwards, though the front end set far fewer entries.
TEST(FacingKernel, RasterFramesSetTheFacingOfEveryTriangleTheyShade) {
    struct Case {
        const char* scene;
        glm::dvec3 eye, target;
        double znear;
    };
    for (const Case& c : {Case{"sphere:20000", {0.0, 0.3, 1.4}, {0.0, 0.0, 0.0}, 0.5},
                          Case{"sphere:500", {0.0, 0.05, 0.3}, {0.05, 0.05, 2.0}, 0.65}}) {
        scene::Scene s = scene::makeBuiltinScene(c.scene);
        for (scene::Material& m : s.materials) m.doubleSided = true;
        if (s.materials.empty()) {
            s.materials.emplace_back().doubleSided = true;
            for (scene::Primitive& p : s.primitives) p.material = 0;
        }
        CameraSetup camera;
        camera.eye = c.eye;
        camera.target = c.target;
        camera.znear = c.znear;
        camera.width = 640;
        camera.height = 360;
        for (const Isa isa : supportedIsas())
            for (const bool fragments : {true, false}) {
                RenderOptions o;
                o.isa = isa;
                o.pixelFragments = fragments;
                o.normalLayer = true;
                Renderer r(s, o);
                VisibilityBuffer vb;
                FrameTargets got, want;
                FrameStats stats;
                r.render(camera, vb, got, &stats);
                const FrameGeometry whole = transformVertices(s, camera, &selectKernels(isa));
                want.resize(camera.width, camera.height, true, false);
                shadeFrame(s, whole, vb, want, kDefaultBinSize, isa);
                size_t backPixels = 0;
                for (size_t i = 0; i < vb.primId.size(); ++i)
                    backPixels += vb.instId[i] != kNoId && whole.facing[0][vb.primId[i]] == uint8_t(Facing::Back);
                const std::string what = std::string(c.scene) + " " + isaName(isa) + (fragments ? " fragments" : "");
                EXPECT_GT(backPixels, 10000u) << what;
                if (c.eye.z < 1.0) {
                    EXPECT_GT(stats.frontEnd.clipped, 10u) << what;
                }
                EXPECT_EQ(std::memcmp(got.rgba.data(), want.rgba.data(), got.rgba.size() * sizeof(float)), 0) << what;
                EXPECT_EQ(std::memcmp(got.normal.data(), want.normal.data(), got.normal.size() * sizeof(float)), 0)
                    << what;
                EXPECT_EQ(r.geometry().facingBytes, whole.facingBytes) << what;
            }
    }
}

}  // namespace
}  // namespace tessera
