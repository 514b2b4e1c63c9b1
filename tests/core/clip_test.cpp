// SPDX-License-Identifier: Apache-2.0
//
// clip_test.cpp — stage 2: near/far/guard-band clipping keeps the visible part exactly,
// shares bit-identical vertices along shared edges, and the whole pipeline draws
// geometry that crosses the near plane or passes behind the eye correctly (against an
// analytic ray-plane answer).
#include <random>

#include <gtest/gtest.h>

#include "core/clip.h"
#include "core/renderer.h"
#include "scene/procedural.h"
#include "support/raster_support.h"

namespace tessera {
namespace {

TEST(Clip, InsideOutsideAndClipped) {
    const ClipPlanes planes = makeClipPlanes(1.0, 0.0, 100, 100);
    ClipPolygon poly;
    // Our clip space: z = view depth, w = z for perspective.
    EXPECT_EQ(clipTriangle({0, 0, 2, 2}, {1, 0, 2, 2}, {0, 1, 2, 2}, planes, poly), ClipResult::Inside);
    EXPECT_EQ(clipTriangle({0, 0, 0.5f, 0.5f}, {0.1f, 0, 0.5f, 0.5f}, {0, 0.1f, 0.5f, 0.5f}, planes, poly),
              ClipResult::Outside);
    ASSERT_EQ(clipTriangle({0, 0, 0.5f, 0.5f}, {1, 0, 3, 3}, {0, 1, 3, 3}, planes, poly), ClipResult::Clipped);
    ASSERT_EQ(poly.count, 4);  // one corner cut off: a quad
    for (int i = 0; i < poly.count; ++i) EXPECT_GE(poly.v[i].z, 1.0f - 1e-6f);
    // A vertex behind the eye (w < 0).
    ASSERT_EQ(clipTriangle({0, 0, -4, -4}, {1, 0, 3, 3}, {0, 1, 3, 3}, planes, poly), ClipResult::Clipped);
    for (int i = 0; i < poly.count; ++i) EXPECT_GT(poly.v[i].w, 0.0f);
    // Non-finite input is dropped, not drawn.
    EXPECT_EQ(clipTriangle({NAN, 0, 2, 2}, {1, 0, 2, 2}, {0, 1, 2, 2}, planes, poly), ClipResult::Outside);
}

TEST(Clip, SharedEdgeGetsBitIdenticalVerticesInEitherOrder) {
    const ClipPlanes planes = makeClipPlanes(0.7, 0.0, 640, 480);
    std::mt19937 rng(3);
    std::uniform_real_distribution<float> u(-3, 3), z(-2, 4);
    for (int iter = 0; iter < 2000; ++iter) {
        auto vtx = [&]() { const float d = z(rng); return glm::vec4(u(rng), u(rng), d, d); };
        const glm::vec4 a = vtx(), b = vtx(), c = vtx(), d = vtx();
        ClipPolygon p1, p2;
        // Triangles (a, b, c) and (b, a, d) share edge a-b, walked in opposite directions.
        const ClipResult r1 = clipTriangle(a, b, c, planes, p1);
        const ClipResult r2 = clipTriangle(b, a, d, planes, p2);
        if (r1 != ClipResult::Clipped || r2 != ClipResult::Clipped) continue;
        // Every vertex of p1 on the near plane that lies on segment a-b must appear in p2.
        for (int i = 0; i < p1.count; ++i) {
            const glm::vec4 v = p1.v[i];
            if (v == a || v == b || v == c) continue;
            const glm::vec4 ab = b - a;
            const float t = (v.z - a.z) / ab.z;
            if (!(t > 0 && t < 1)) continue;
            if (glm::length(glm::vec2(a + t * ab) - glm::vec2(v)) > 1e-4f) continue;  // not on a-b
            bool found = false;
            for (int j = 0; j < p2.count; ++j) found = found || p2.v[j] == v;
            EXPECT_TRUE(found) << "iteration " << iter;
        }
    }
}

// A floor quad that reaches from behind the eye to far ahead: every covered pixel's depth
// must equal the analytic ray-plane distance, and pixels above the horizon stay empty.
TEST(Clip, FloorCrossingTheNearPlaneAndPassingBehindTheEye) {
    scene::Scene s;
    scene::Primitive quad;
    quad.positions = {{-50, 0, 50}, {50, 0, 50}, {50, 0, -50}, {-50, 0, -50}};
    quad.indices = {0, 1, 2, 0, 2, 3};  // counter-clockwise seen from above
    scene::addMesh(s, quad);
    CameraFlags f;
    f.eye = glm::dvec3(0, 1, 0);
    f.target = glm::dvec3(0, 0.6, -1);
    f.yfovDeg = 90;
    f.znear = 0.05;
    const CameraSetup cam = resolveCamera(s, f, 96, 64);
    Renderer r(s, {});
    VisibilityBuffer vb;
    FrameTargets t;
    r.render(cam, vb, t);
    const CameraMatrices m = cameraMatrices(cam);
    int covered = 0, empty = 0;
    for (int y = 0; y < 64; ++y)
        for (int x = 0; x < 96; ++x) {
            const glm::dvec2 ndc = pixelCentreNdc(x, y, 96, 64);
            const glm::dvec3 dir = m.forward + m.right * (ndc.x / m.scaleX) + m.upOrtho * (ndc.y / m.scaleY);
            const double tHit = dir.y < 0 ? -1.0 / dir.y : -1;  // eye at y = 1
            const glm::dvec3 hit = cam.eye + tHit * dir;
            const bool expectHit = tHit > 0 && std::abs(hit.x) < 50 && std::abs(hit.z) < 50;
            const size_t i = vb.index(x, y);
            if (expectHit && std::abs(std::abs(hit.x) - 50) > 0.5 && std::abs(std::abs(hit.z) - 50) > 0.5) {
                ASSERT_TRUE(vb.covered(i)) << x << "," << y;
                EXPECT_NEAR(t.z[i], tHit, 2e-4 * tHit) << x << "," << y;  // dir has unit forward part
                ++covered;
            } else if (!expectHit) {
                EXPECT_FALSE(vb.covered(i)) << x << "," << y;
                ++empty;
            }
        }
    EXPECT_GT(covered, 1000);
    EXPECT_GT(empty, 500);
}

TEST(Clip, HugeCoordinatesAreClippedNotRefused) {
    // A triangle with vertices 1e12 pixels away still covers the whole image.
    scene::Scene s;
    scene::Primitive tri;
    tri.positions = {{-1e9f, -1e9f, -1}, {1e9f, -1e9f, -1}, {0, 1e9f, -1}};
    tri.indices = {0, 1, 2};
    scene::addMesh(s, tri);
    CameraFlags f;
    f.eye = glm::dvec3(0, 0, 0);
    f.target = glm::dvec3(0, 0, -1);
    f.znear = 0.01;
    const CameraSetup cam = resolveCamera(s, f, 40, 30);
    Renderer r(s, {});
    VisibilityBuffer vb;
    r.rasterize(cam, vb);
    for (size_t i = 0; i < vb.instId.size(); ++i) ASSERT_TRUE(vb.covered(i)) << i;
}

}  // namespace
}  // namespace tessera
