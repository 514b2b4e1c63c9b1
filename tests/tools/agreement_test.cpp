// SPDX-License-Identifier: Apache-2.0
//
// agreement_test.cpp — tests tools/agreement.cpp: synthetic visibility buffers with
// planted mismatches land in the right buckets; a centre exactly on an edge (also an edge
// made by near-plane clipping) is ambiguous, one beyond the contract's epsilon is not;
// equal Z makes a different-triangle mismatch ambiguous; colour bits are compared; the
// 8-neighbour rule of file mode. Part of tessera_tools_tests.
#include "tools/agreement.h"

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

#include <gtest/gtest.h>

#include "core/camera.h"
#include "core/vertex_stage.h"
#include "scene/procedural.h"

namespace tessera::tools {
namespace {

using scene::Primitive;
using scene::Scene;

constexpr int kSize = 16;

// Orthographic camera at z = 10 looking down -Z with ymag 8 on a 16x16 image: world x, y
// map to window (x + 8, 8 - y) exactly, and Z = 10 - z.
CameraSetup orthoCamera(double znear = 0.5, double eyeY = 0.0) {
    CameraSetup c;
    c.projection = scene::Projection::Orthographic;
    c.eye = {0.0, eyeY, 10.0};
    c.target = {0.0, eyeY, 0.0};
    c.up = {0.0, 1.0, 0.0};
    c.ymag = 8.0;
    c.znear = znear;
    c.width = c.height = kSize;
    return c;
}

// A triangle given in window coordinates of orthoCamera at world depth z.
std::vector<glm::vec3> windowTriangle(glm::vec2 a, glm::vec2 b, glm::vec2 c, float z) {
    auto world = [&](glm::vec2 w) { return glm::vec3(w.x - 8.0f, 8.0f - w.y, z); };
    return {world(a), world(b), world(c)};
}

// Scene: draw 0 = T0 (2.5,2.5) (10.5,2.5) (2.5,10.5) and T1 (10.5,2.5) (10.5,10.5)
// (2.5,10.5), a square split along x + y = 13, at z = 0; draw 1 = T2, a big triangle
// (0,0) (16,0) (0,16) behind it at z = -3. Window edges at .5 run through pixel centres.
Scene squareScene() {
    Scene s;
    Primitive square;
    for (const auto& v : windowTriangle({2.5f, 2.5f}, {10.5f, 2.5f}, {2.5f, 10.5f}, 0.0f)) square.positions.push_back(v);
    for (const auto& v : windowTriangle({10.5f, 2.5f}, {10.5f, 10.5f}, {2.5f, 10.5f}, 0.0f)) square.positions.push_back(v);
    square.indices = {0, 1, 2, 3, 4, 5};
    scene::addMesh(s, square);
    Primitive back;
    back.positions = windowTriangle({0.0f, 0.0f}, {16.0f, 0.0f}, {0.0f, 16.0f}, -3.0f);
    back.indices = {0, 1, 2};
    scene::addMesh(s, back);
    return s;
}

struct Frames {
    Scene scene;
    FrameGeometry geometry;
    VisibilityBuffer a, b;
    FrameTargets ta, tb;

    GeometryFrames view() const {
        GeometryFrames f;
        f.scene = &scene;
        f.geometry = &geometry;
        f.vbA = &a;
        f.vbB = &b;
        f.targetsA = &ta;
        f.targetsB = &tb;
        return f;
    }
    void set(VisibilityBuffer& vb, FrameTargets& t, int x, int y, uint32_t inst, uint32_t prim, float z) {
        const size_t i = vb.index(x, y);
        vb.instId[i] = inst;
        vb.primId[i] = prim;
        vb.depthKey[i] = inst == kNoId ? kBackgroundDepthKey : -z;
        t.z[i] = inst == kNoId ? std::numeric_limits<float>::infinity() : z;
        const float colour = inst == kNoId ? 0.0f : 0.25f + 0.01f * float(inst * 7 + prim);
        for (int k = 0; k < 3; ++k) t.rgba[i * 4 + size_t(k)] = colour;
        t.rgba[i * 4 + 3] = inst == kNoId ? 0.0f : 1.0f;
    }
};

// Both frames filled with the analytic answer (no pixel centre of the baseline lies on
// an edge that matters): T0 where x + y < 12 inside the square, T1 where x + y > 12, T2
// elsewhere inside x + y < 15, background beyond.
Frames baseline() {
    Frames f;
    f.scene = squareScene();
    f.geometry = transformVertices(f.scene, orthoCamera());
    for (VisibilityBuffer* vb : {&f.a, &f.b}) {
        vb->resize(kSize, kSize);
        vb->clear();
    }
    f.ta.resize(kSize, kSize, false, false);
    f.tb.resize(kSize, kSize, false, false);
    for (int y = 0; y < kSize; ++y)
        for (int x = 0; x < kSize; ++x) {
            const double cx = x + 0.5, cy = y + 0.5;
            uint32_t inst = kNoId, prim = kNoId;
            float z = 0.0f;
            if (cx > 2.5 && cy > 2.5 && cx < 10.5 && cy < 10.5) {
                inst = 0;
                prim = cx + cy < 13.0 ? 0 : 1;
                z = 10.0f;
            } else if (cx + cy < 16.0) {
                inst = 1;
                prim = 0;
                z = 13.0f;
            }
            f.set(f.a, f.ta, x, y, inst, prim, z);
            f.set(f.b, f.tb, x, y, inst, prim, z);
        }
    return f;
}

TEST(Agreement, IdenticalFramesAgreeEverywhere) {
    Frames f = baseline();
    const AgreementReport r = analyseFrames(f.view());
    EXPECT_EQ(r.pixels, uint64_t(kSize * kSize));
    EXPECT_EQ(r.agree, r.pixels);
    EXPECT_EQ(r.mismatches(), 0u);
    EXPECT_EQ(r.unexplained, 0u);
    EXPECT_EQ(r.colourMismatches, 0u);
    EXPECT_DOUBLE_EQ(r.agreementOfCovered, 1.0);
    EXPECT_EQ(r.agreeCovered, r.coveredEither);
    EXPECT_GT(r.coveredEither, 100u);
}

TEST(Agreement, PlantedMismatchesLandInTheirBuckets) {
    Frames f = baseline();
    // (a) centre (2.5, 5.5) lies exactly on T0's left edge x = 2.5: coverage-only, ambiguous.
    f.set(f.a, f.ta, 2, 5, 0, 0, 10.0f);
    f.set(f.b, f.tb, 2, 5, kNoId, kNoId, 0.0f);
    // (b) centre (4.5, 4.5), 2 px from T0's edges: coverage-only, unexplained.
    f.set(f.b, f.tb, 4, 4, kNoId, kNoId, 0.0f);
    // (c) centre (3.5, 4.5): T0 in A, T2 (3 units behind, edges > 2 px away) in B: unexplained.
    f.set(f.b, f.tb, 3, 4, 1, 0, 13.0f);
    // (d) centre (5.5, 3.5): T0 in A, T1 in B; T1's edges are > 2 px away but it is coplanar
    // with T0, so the two Z agree: ambiguous by the Z rule.
    f.set(f.b, f.tb, 5, 3, 0, 1, 10.0f);
    // (e) centre (6.5, 6.5) on the shared diagonal x + y = 13: T0 in A, T1 in B: ambiguous.
    f.set(f.a, f.ta, 6, 6, 0, 0, 10.0f);
    // (f) same ids, colour differs by one ulp in R: a colour mismatch, not an id mismatch.
    {
        const size_t i = f.b.index(7, 3);
        f.tb.rgba[i * 4] = std::nextafter(f.tb.rgba[i * 4], 1.0f);
    }
    // (g) same ids, Z differs by 1e-4 relative: depth error, not a mismatch.
    f.tb.z[f.b.index(8, 4)] = 10.0f * (1.0f + 1e-4f);

    std::vector<PixelClass> classes;
    const AgreementReport r = analyseFrames(f.view(), &classes);
    EXPECT_EQ(r.coverageOnly, 2u);
    EXPECT_EQ(r.ambiguousCoverageOnly, 1u);
    EXPECT_EQ(r.unexplainedCoverageOnly, 1u);
    EXPECT_EQ(r.differentTriangle, 3u);
    EXPECT_EQ(r.ambiguousDifferent, 2u);
    EXPECT_EQ(r.unexplainedDifferent, 1u);
    EXPECT_EQ(r.unexplained, 2u);
    EXPECT_EQ(r.ambiguousByDepthOnly, 1u);  // (d); (e) is on an edge as well
    EXPECT_EQ(r.colourMismatches, 1u);
    EXPECT_NEAR(r.maxDepthRelError, 1e-4, 1e-6);
    EXPECT_EQ(r.agree, r.pixels - 5);
    EXPECT_EQ(r.agreeCovered + 5, r.coveredEither);
    EXPECT_NEAR(r.agreementOfCovered, double(r.coveredEither - 5) / double(r.coveredEither), 1e-12);
    EXPECT_GT(r.maxColourAbsDiff, 0.0);
    EXPECT_LT(r.maxColourAbsDiff, 1e-6);

    auto cls = [&](int x, int y) { return classes[size_t(y) * kSize + size_t(x)]; };
    EXPECT_EQ(cls(2, 5), PixelClass::AmbiguousCoverageOnly);
    EXPECT_EQ(cls(4, 4), PixelClass::UnexplainedCoverageOnly);
    EXPECT_EQ(cls(3, 4), PixelClass::UnexplainedDifferent);
    EXPECT_EQ(cls(5, 3), PixelClass::AmbiguousDifferent);
    EXPECT_EQ(cls(6, 6), PixelClass::AmbiguousDifferent);
    EXPECT_EQ(cls(7, 3), PixelClass::ColourMismatch);
    EXPECT_EQ(cls(8, 4), PixelClass::Agree);
    EXPECT_EQ(cls(15, 15), PixelClass::Background);

    // The unexplained ones are listed, in row order, with both ids and depths.
    ASSERT_EQ(r.samples.size(), 2u);
    EXPECT_EQ(r.samples[0].x, 3);
    EXPECT_EQ(r.samples[0].y, 4);
    EXPECT_EQ(r.samples[0].instB, 1u);
    EXPECT_NEAR(r.samples[0].zTriA, 10.0, 1e-6);
    EXPECT_NEAR(r.samples[0].zTriB, 13.0, 1e-6);
    EXPECT_NEAR(r.samples[0].edgeDistancePx, 1.0, 1e-6);
    EXPECT_EQ(r.samples[1].x, 4);
    EXPECT_EQ(r.samples[1].y, 4);
    EXPECT_EQ(r.samples[1].instB, kNoId);
    EXPECT_NEAR(r.samples[1].edgeDistancePx, 2.0, 1e-6);

    // The report's two forms carry the same numbers.
    const nlohmann::json j = r.toJson();
    EXPECT_EQ(j["unexplained"].get<uint64_t>(), 2u);
    EXPECT_EQ(j["ambiguous"].get<uint64_t>(), 3u);
    EXPECT_EQ(j["colourMismatches"].get<uint64_t>(), 1u);
    EXPECT_EQ(j["unexplainedSamples"].size(), 2u);
    EXPECT_TRUE(j["unexplainedSamples"][1]["instB"].is_null());
    const std::string text = r.toText();
    EXPECT_NE(text.find("unexplained mismatches            2"), std::string::npos) << text;
    EXPECT_NE(text.find("unexplained at (4, 4)"), std::string::npos) << text;

    // The diff image marks them: red, yellow, magenta.
    const std::vector<uint8_t> rgb = diffImage(classes, f.ta.rgba.data(), kSize, kSize);
    auto px = [&](int x, int y) { return &rgb[(size_t(y) * kSize + size_t(x)) * 3]; };
    EXPECT_EQ(px(4, 4)[0], 255);
    EXPECT_EQ(px(4, 4)[1], 0);
    EXPECT_EQ(px(2, 5)[2], 0);
    EXPECT_GT(px(2, 5)[1], 128);
    EXPECT_EQ(px(7, 3)[2], 255);
    EXPECT_EQ(px(8, 4)[0], px(8, 4)[2]);  // grey
}

TEST(Agreement, EdgeDistanceHonoursTheContractEpsilon) {
    // A triangle whose left edge is at window x = 2.5 + d: within 2^-9 sqrt(2) of the centre
    // (2.5, 5.5) it is ambiguous, beyond not.
    for (const auto& [offset, expectNear] : {std::pair{0.0f, true}, std::pair{0.002f, true},
                                             std::pair{-0.0027f, true}, std::pair{0.0035f, false},
                                             std::pair{-0.004f, false}, std::pair{0.25f, false}}) {
        Scene s;
        Primitive p;
        p.positions = windowTriangle({2.5f + offset, 2.5f}, {10.5f, 2.5f}, {2.5f + offset, 10.5f}, 0.0f);
        p.indices = {0, 1, 2};
        scene::addMesh(s, p);
        const FrameGeometry g = transformVertices(s, orthoCamera());
        double d = 0.0;
        bool near = false;
        ASSERT_TRUE(edgeDistance(s, g, 0, 0, 2, 5, d, near));
        EXPECT_NEAR(d, std::fabs(offset), 1e-6) << offset;
        EXPECT_EQ(near, expectNear) << offset;
    }
}

TEST(Agreement, EdgeDistanceMeasuresToTheNearPlaneClippedPolygon) {
    // Triangle (-4,-4,0) (4,-4,0) (0,4,8), camera eye at y = 0.5: Z = 10 - z. With znear = 4
    // the part with z > 6 is clipped away along world y = 2, i.e. window y = 8.5 - 2 = 6.5,
    // which runs through the centre of pixel (8, 6). Unclipped, that centre is 0.45 px
    // from the nearest edge.
    Scene s;
    Primitive p;
    p.positions = {{-4.0f, -4.0f, 0.0f}, {4.0f, -4.0f, 0.0f}, {0.0f, 4.0f, 8.0f}};
    p.indices = {0, 1, 2};
    scene::addMesh(s, p);
    double d = 0.0;
    bool near = false;
    {
        const FrameGeometry g = transformVertices(s, orthoCamera(4.0, 0.5));
        ASSERT_TRUE(edgeDistance(s, g, 0, 0, 8, 6, d, near));
        EXPECT_NEAR(d, 0.0, 1e-5);
        EXPECT_TRUE(near);
        // One row lower the centre is 1 px inside the clipped polygon's top edge.
        ASSERT_TRUE(edgeDistance(s, g, 0, 0, 8, 7, d, near));
        EXPECT_FALSE(near);
    }
    {
        const FrameGeometry g = transformVertices(s, orthoCamera(1.0, 0.5));
        ASSERT_TRUE(edgeDistance(s, g, 0, 0, 8, 6, d, near));
        // Apex (8, 4.5), right base corner (12, 12.5): distance of (8.5, 6.5) to that line.
        const double expected = std::fabs(8.0 * (8.5 - 8.0) - 4.0 * (6.5 - 4.5)) / std::sqrt(80.0);
        EXPECT_NEAR(d, expected, 1e-5);
        EXPECT_FALSE(near);
    }
    // Ids that name no triangle give no distance.
    const FrameGeometry g = transformVertices(s, orthoCamera());
    EXPECT_FALSE(edgeDistance(s, g, 5, 0, 8, 6, d, near));
    EXPECT_FALSE(edgeDistance(s, g, 0, 9, 8, 6, d, near));
}

TEST(Agreement, TriangleDepthAtIsThePlaneDepth) {
    // The clipped triangle above, unclipped: Z = 10 - z with z rising from 0 (y = -4) to 8
    // (y = 4): at the centre of pixel (8, 6) (world y = 2) z = 6, so Z = 4.
    Scene s;
    Primitive p;
    p.positions = {{-4.0f, -4.0f, 0.0f}, {4.0f, -4.0f, 0.0f}, {0.0f, 4.0f, 8.0f}};
    p.indices = {0, 1, 2};
    scene::addMesh(s, p);
    const FrameGeometry g = transformVertices(s, orthoCamera(1.0, 0.5));
    EXPECT_NEAR(triangleDepthAt(s, g, 0, 0, 8, 6), 4.0, 1e-5);
    EXPECT_TRUE(std::isnan(triangleDepthAt(s, g, 3, 0, 8, 6)));
}

// --- File mode ---

scene::ExrImage uniformImage(int w, int h, uint32_t inst, uint32_t prim) {
    scene::ExrImage img;
    img.width = w;
    img.height = h;
    const size_t n = size_t(w) * size_t(h);
    img.instId.assign(n, inst);
    img.primId.assign(n, prim);
    img.z.assign(n, 2.0f);
    img.rgba.assign(n * 4, 0.5f);
    return img;
}

void setId(scene::ExrImage& img, int x, int y, uint32_t inst, uint32_t prim) {
    const size_t i = size_t(y) * size_t(img.width) + size_t(x);
    img.instId[i] = inst;
    img.primId[i] = prim;
}

TEST(Agreement, FileModeUsesTheEightNeighbourRule) {
    scene::ExrImage a = uniformImage(10, 10, 0, 0);
    scene::ExrImage b = a;
    // A 3x3 block of another triangle in B: its centre (2, 2) has no other id among its 8
    // neighbours in either image (unexplained); the 8 rim pixels see A's id in B.
    for (int y = 1; y <= 3; ++y)
        for (int x = 1; x <= 3; ++x) setId(b, x, y, 0, 1);
    // A 3x3 block of background in B: centre (7, 2) unexplained coverage-only, rim ambiguous.
    for (int y = 1; y <= 3; ++y)
        for (int x = 6; x <= 8; ++x) setId(b, x, y, kNoId, kNoId);
    // A single background pixel in B: its neighbours in B differ from it: ambiguous.
    setId(b, 8, 8, kNoId, kNoId);
    // Colour and depth differences on an agreeing pixel.
    b.rgba[(5 * 10 + 5) * 4 + 1] = 0.75f;
    b.z[5 * 10 + 5] = 2.002f;

    std::vector<PixelClass> classes;
    const AgreementReport r = analyseImages(a, b, &classes);
    EXPECT_EQ(r.mode, "files");
    EXPECT_EQ(r.pixels, 100u);
    EXPECT_EQ(r.differentTriangle, 9u);
    EXPECT_EQ(r.ambiguousDifferent, 8u);
    EXPECT_EQ(r.unexplainedDifferent, 1u);
    EXPECT_EQ(r.coverageOnly, 10u);
    EXPECT_EQ(r.ambiguousCoverageOnly, 9u);
    EXPECT_EQ(r.unexplainedCoverageOnly, 1u);
    EXPECT_EQ(r.unexplained, 2u);
    EXPECT_EQ(r.agree, 100u - 19u);
    EXPECT_EQ(r.colourMismatches, 1u);
    EXPECT_NEAR(r.maxColourAbsDiff, 0.25, 1e-9);
    EXPECT_NEAR(r.maxColourRelDiff, 0.25 / 0.75, 1e-9);
    EXPECT_NEAR(r.maxDepthRelError, 0.002 / 2.002, 1e-6);
    EXPECT_LT(r.maxUvError, 0.0);  // not measured in file mode
    ASSERT_EQ(r.samples.size(), 2u);
    EXPECT_EQ(r.samples[0].x, 2);
    EXPECT_EQ(r.samples[0].y, 2);
    EXPECT_EQ(r.samples[1].x, 7);
    EXPECT_EQ(r.samples[1].y, 2);
    EXPECT_EQ(classes[2 * 10 + 2], PixelClass::UnexplainedDifferent);
    EXPECT_EQ(classes[1 * 10 + 1], PixelClass::AmbiguousDifferent);
    EXPECT_EQ(classes[2 * 10 + 7], PixelClass::UnexplainedCoverageOnly);
    EXPECT_EQ(classes[3 * 10 + 8], PixelClass::AmbiguousCoverageOnly);
    EXPECT_EQ(classes[8 * 10 + 8], PixelClass::AmbiguousCoverageOnly);
    EXPECT_EQ(classes[5 * 10 + 5], PixelClass::ColourMismatch);
    EXPECT_EQ(classes[9 * 10 + 9], PixelClass::Agree);

    // Another id next to (2, 2) in A alone is enough to make it ambiguous; the pixel
    // planted for that is itself a mismatch, and an ambiguous one.
    setId(a, 1, 1, 5, 5);
    const AgreementReport r2 = analyseImages(a, b);
    EXPECT_EQ(r2.unexplained, 1u);
    EXPECT_EQ(r2.unexplainedCoverageOnly, 1u);
    EXPECT_EQ(r2.differentTriangle, 9u);
}

TEST(Agreement, SizeMismatchThrows) {
    EXPECT_THROW(analyseImages(uniformImage(4, 4, 0, 0), uniformImage(4, 5, 0, 0)), std::invalid_argument);
    Frames f = baseline();
    f.b.resize(8, 8);
    EXPECT_THROW(analyseFrames(f.view()), std::invalid_argument);
}

}  // namespace
}  // namespace tessera::tools
