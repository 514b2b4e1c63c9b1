// SPDX-License-Identifier: Apache-2.0
//
// line_quad_test.cpp — line primitives (scene.h Primitive::lineSegments) drawn as the
// lecture notes' line quads (line_quad.h), end to end through the renderer, against the
// definition evaluated here in double: a pixel is covered exactly where its centre lies
// inside the window-space rectangle of half-width w/2 around the segment's visible part,
// and its colour is the ends' colours mixed at its place along the segment, hyperbolically.
// Head-on (orthographic), receding (perspective), crossing the near plane (one end behind
// the eye), on a mirrored node, and with a single-sided material: no line is culled.
#include <algorithm>
#include <cmath>

#include <gtest/gtest.h>

#include "core/line_quad.h"
#include "core/renderer.h"
#include "scene/procedural.h"
#include "support/camera_support.h"

namespace tessera {
namespace {

struct LineCase {
    const char* name;
    glm::dvec3 a, b;  // world-space ends
    CameraSetup cam;
    double width;
    bool mirrored = false;  // drawn through a node that mirrors x (a negative determinant)
};

void expectTheLineQuad(const LineCase& c) {
    SCOPED_TRACE(c.name);
    scene::Scene s;
    scene::Primitive ends;
    const glm::dvec3 a = c.mirrored ? glm::dvec3(-c.a.x, c.a.y, c.a.z) : c.a;  // undone by the node
    const glm::dvec3 b = c.mirrored ? glm::dvec3(-c.b.x, c.b.y, c.b.z) : c.b;
    ends.positions = {glm::vec3(a), glm::vec3(b)};
    ends.colors = {{1, 0, 0, 1}, {0, 0, 1, 1}};
    scene::Material single;  // single-sided: the quad must face the camera
    single.baseColorFactor = {1, 1, 1, 1};
    s.materials.push_back(single);
    ends.material = 0;
    const glm::dmat4 world = c.mirrored ? glm::dmat4(glm::dvec4(-1, 0, 0, 0), glm::dvec4(0, 1, 0, 0),
                                                     glm::dvec4(0, 0, 1, 0), glm::dvec4(0, 0, 0, 1))
                                        : glm::dmat4(1.0);
    scene::addMesh(s, scene::makeLineQuads(ends, {{0, 1}}), world);
    ASSERT_EQ(s.draws[0].mirrored, c.mirrored);
    CameraSetup cam = c.cam;
    cam.lineWidth = c.width;
    Renderer renderer(s, {});
    VisibilityBuffer vb;
    FrameTargets targets;
    renderer.render(cam, vb, targets);

    // The definition, in double: view-space ends, the visible part from depth znear on.
    const CameraMatrices m = cameraMatrices(cam);
    const bool perspective = cam.projection == scene::Projection::Perspective;
    const auto depthOf = [&](const glm::dvec3& p) { return glm::dot(p - cam.eye, m.forward); };
    const auto window = [&](const glm::dvec3& p) {
        const glm::dvec3 d = p - cam.eye;
        const double z = perspective ? glm::dot(d, m.forward) : 1.0;
        return glm::dvec2((m.scaleX * glm::dot(d, m.right) / z + 1.0) * 0.5 * cam.width,
                          (1.0 - m.scaleY * glm::dot(d, m.upOrtho) / z) * 0.5 * cam.height);
    };
    const double za = depthOf(c.a), zb = depthOf(c.b);
    const double sCut = za < cam.znear ? (cam.znear - za) / (zb - za) : 0.0;  // a's part cut off
    const glm::dvec3 visibleA = c.a + (c.b - c.a) * sCut;
    const double wA = perspective ? depthOf(visibleA) : 1.0, wB = perspective ? zb : 1.0;
    const glm::dvec2 pa = window(visibleA), pb = window(c.b), d = pb - pa;
    const double length = glm::length(d), half = 0.5 * c.width;

    int covered = 0, expected = 0, wrong = 0;
    double worst = 0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const size_t i = vb.index(x, y);
            const glm::dvec2 centre(x + 0.5, y + 0.5);
            const double t = glm::dot(centre - pa, d) / (length * length);
            const double across = std::abs(d.x * (centre.y - pa.y) - d.y * (centre.x - pa.x)) / length;
            // Centres a rounding error from a side or an end: not this test's.
            if (std::abs(across - half) < 1e-3 || std::abs(t * length) < 1e-3 || std::abs((t - 1) * length) < 1e-3)
                continue;
            const bool inside = t > 0 && t < 1 && across < half;
            expected += inside;
            if (vb.covered(i) != inside) {
                ++wrong;
                ADD_FAILURE() << "pixel " << x << "," << y << " covered " << vb.covered(i) << ", t " << t
                              << ", " << across << " px from the line";
                continue;
            }
            if (!inside) continue;
            ++covered;
            EXPECT_EQ(vb.instId[i], 0u);
            EXPECT_LT(vb.primId[i], 2u);  // segment 0's two triangles
            // Hyperbolic from the visible part's window parameter, then along the whole
            // segment (red at a, blue at b).
            const double sVisible = (t / wB) / ((1 - t) / wA + t / wB);
            const double sAll = sCut + sVisible * (1 - sCut);
            const double r = targets.rgba[i * 4], g = targets.rgba[i * 4 + 1], bl = targets.rgba[i * 4 + 2];
            worst = std::max({worst, std::abs(r - (1 - sAll)), std::abs(g), std::abs(bl - sAll)});
        }
    EXPECT_EQ(wrong, 0);
    EXPECT_GT(expected, 60);
    EXPECT_EQ(covered, expected);
    EXPECT_LT(worst, 1e-4);
}

CameraSetup orthographicAbove(int w, int h) {
    CameraSetup cam = test::lookingAt({0.0, 0.0, 2.0}, {0.0, 0.0, 0.0}, w, h, 0.5);
    cam.projection = scene::Projection::Orthographic;
    cam.ymag = 1.0;
    return cam;
}

TEST(LineQuad, HeadOnTheQuadIsTheWindowRectangleAndTheColourLinear) {
    expectTheLineQuad({"orthographic, head-on", {-0.8, -0.5, 0.0}, {0.7, 0.6, 0.0}, orthographicAbove(96, 72), 3.0});
    expectTheLineQuad({"orthographic, 1.5 px", {-0.9, 0.4, 0.0}, {0.8, -0.2, 0.0}, orthographicAbove(96, 72), 1.5});
}

TEST(LineQuad, RecedingTheWidthStaysInPixelsAndTheColourHyperbolic) {
    const CameraSetup cam = test::lookingAt({0.0, 0.0, 3.0}, {0.0, 0.0, 0.0}, 128, 96, 0.5, 60.0 * M_PI / 180.0);
    expectTheLineQuad({"perspective, receding", {-1.0, -0.6, 0.5}, {1.2, 0.7, -6.0}, cam, 4.0});
    expectTheLineQuad({"perspective, mirrored node", {-1.0, -0.6, 0.5}, {1.2, 0.7, -6.0}, cam, 4.0, true});
}

TEST(LineQuad, AnEndBehindTheEyeIsCutAtTheNearPlane) {
    const CameraSetup cam = test::lookingAt({0.0, 0.0, 3.0}, {0.0, 0.0, 0.0}, 128, 96, 0.5, 60.0 * M_PI / 180.0);
    // a behind the eye (view depth -1), b at depth 5: what shows runs from depth 0.5 on,
    // its colour a quarter of the way from red to blue there (off the image, to the right).
    expectTheLineQuad({"through the near plane", {1.0, -0.5, 4.0}, {-1.0, 0.5, -2.0}, cam, 3.0});
}

// The rule itself: corners at half the width either side, facing front, nothing where the
// whole segment lies nearer than znear or its ends meet in the window.
TEST(LineQuad, CornersFaceTheCameraAndDegenerateSegmentsDrawNothing) {
    glm::dvec4 corners[4];
    // Clip space with w = 1 (orthographic): a window offset of 1 px is 2 / W in x.
    ASSERT_TRUE(lineQuadCorners({-0.5, 0.0, 1.0, 1.0}, {0.5, 0.0, 1.0, 1.0}, 0.1, 100, 50, 4.0, false, corners));
    EXPECT_NEAR(corners[0].y - corners[1].y, 2.0 * 4.0 / 50.0, 1e-12);  // 4 px apart in window y
    EXPECT_EQ(corners[0].x, -0.5);
    EXPECT_EQ(corners[2].x, 0.5);
    const auto area2 = [](const glm::dvec4 c[4]) {  // window y down: ndc y up, so negate
        return -((c[1].x - c[0].x) * (c[2].y - c[0].y) - (c[2].x - c[0].x) * (c[1].y - c[0].y));
    };
    EXPECT_LT(area2(corners), 0.0);  // front (facing.h)
    ASSERT_TRUE(lineQuadCorners({-0.5, 0.0, 1.0, 1.0}, {0.5, 0.0, 1.0, 1.0}, 0.1, 100, 50, 4.0, true, corners));
    EXPECT_GT(area2(corners), 0.0);  // mirrored: the other order is its front
    EXPECT_FALSE(lineQuadCorners({0, 0, 0.05, 1}, {1, 0, 0.08, 1}, 0.1, 100, 50, 1.0, false, corners));
    EXPECT_FALSE(lineQuadCorners({0.2, 0.1, 1, 1}, {0.4, 0.2, 2, 2}, 0.1, 100, 50, 1.0, false, corners));
    for (int k = 1; k < 4; ++k) EXPECT_EQ(corners[k], corners[0]);
}

}  // namespace
}  // namespace tessera
