// SPDX-License-Identifier: Apache-2.0
//
// embree_visibility_test.cpp — tests tools/embree_visibility.cpp against analytic answers:
// which triangle a pixel-centre ray hits (inside, outside, culled back faces, mirrored
// nodes, near and far planes, instId gaps, degenerate triangles, image edges that are not
// a multiple of the packet size), its Z against ray-plane intersection in double, and
// Embree's own (u, v) against the shared barycentric function. Part of tessera_tools_tests.
#include "tools/embree_visibility.h"

#include <cmath>
#include <limits>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "core/barycentrics.h"
#include "core/camera.h"
#include "core/shade.h"
#include "core/vertex_stage.h"
#include "scene/procedural.h"

namespace tessera::tools {
namespace {

using scene::Primitive;
using scene::Scene;

// A primitive from world-space triangles (3 vertices each), no normals.
Primitive triangles(const std::vector<glm::vec3>& corners) {
    Primitive p;
    p.positions = corners;
    for (uint32_t i = 0; i < corners.size(); ++i) p.indices.push_back(i);
    return p;
}

// Camera at the origin looking down -Z, +Y up (view space = world space).
CameraSetup lookDownMinusZ(int width, int height, double yfovDeg = 60.0, double znear = 0.1,
                           double zfar = 0.0) {
    CameraSetup c;
    c.eye = {0.0, 0.0, 0.0};
    c.target = {0.0, 0.0, -1.0};
    c.up = {0.0, 1.0, 0.0};
    c.yfov = yfovDeg * M_PI / 180.0;
    c.znear = znear;
    c.zfar = zfar;
    c.width = width;
    c.height = height;
    return c;
}

struct Traced {
    FrameGeometry geometry;
    VisibilityBuffer vb;
    std::vector<glm::vec2> uv;
};

Traced traceScene(const Scene& scene, const CameraSetup& camera) {
    Traced t;
    t.geometry = transformVertices(scene, camera);
    EmbreeReference reference(scene, t.geometry);
    reference.trace(t.vb, &t.uv);
    return t;
}

// Independent ray of pixel (x, y) for a camera at the origin looking down -Z: the
// direction through the pixel centre on the plane z = -1, from the yfov and the aspect.
glm::dvec3 rayDirection(const CameraSetup& c, int x, int y) {
    const double t = std::tan(c.yfov / 2.0);
    const double sx = ((x + 0.5) / c.width * 2.0 - 1.0) * t * c.width / c.height;
    const double sy = (1.0 - (y + 0.5) / c.height * 2.0) * t;
    return {sx, sy, -1.0};
}

uint32_t instAt(const Traced& t, int x, int y) { return t.vb.instId[t.vb.index(x, y)]; }
uint32_t primAt(const Traced& t, int x, int y) { return t.vb.primId[t.vb.index(x, y)]; }
float zAt(const Traced& t, int x, int y) { return depthFromKey(t.vb.depthKey[t.vb.index(x, y)], true); }

// A big front-facing (counter-clockwise seen from the camera) triangle at Z = 5.
const std::vector<glm::vec3> kFrontAt5 = {{-2.0f, -2.0f, -5.0f}, {2.0f, -2.0f, -5.0f}, {0.0f, 2.0f, -5.0f}};
const std::vector<glm::vec3> kBackAt5 = {{-2.0f, -2.0f, -5.0f}, {0.0f, 2.0f, -5.0f}, {2.0f, -2.0f, -5.0f}};

TEST(EmbreeVisibility, HitsInsideAndMissesOutside) {
    Scene s;
    scene::addMesh(s, triangles(kFrontAt5));
    const CameraSetup cam = lookDownMinusZ(64, 48);
    const Traced t = traceScene(s, cam);
    // The image centre looks straight at (0, 0, -5), well inside.
    EXPECT_EQ(instAt(t, 32, 24), 0u);
    EXPECT_EQ(primAt(t, 32, 24), 0u);
    // The corners look at |x| > 2 at Z = 5 (half width 5 tan 30 * 4/3 = 3.85): background.
    for (auto [x, y] : {std::pair{0, 0}, std::pair{63, 0}, std::pair{0, 47}, std::pair{63, 47}}) {
        EXPECT_EQ(instAt(t, x, y), kNoId) << x << "," << y;
        EXPECT_EQ(primAt(t, x, y), kNoId);
        EXPECT_EQ(t.vb.depthKey[t.vb.index(x, y)], kBackgroundDepthKey);
    }
    // Every pixel: hit exactly when the analytic ray meets the triangle away from its edges.
    int checked = 0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const glm::dvec3 d = rayDirection(cam, x, y);
            const glm::dvec2 p = glm::dvec2(d) * 5.0;  // hit point on the plane z = -5
            // Inside (-2,-2), (2,-2), (0,2): y >= -2, and both slanted edges y <= 2 - 2|x|.
            const double margin = std::min(p.y + 2.0, 2.0 - 2.0 * std::fabs(p.x) - p.y);
            if (std::fabs(margin) < 1e-3) continue;  // too close to call
            ++checked;
            EXPECT_EQ(instAt(t, x, y), margin > 0 ? 0u : kNoId) << x << "," << y;
        }
    EXPECT_GT(checked, 3000);
}

TEST(EmbreeVisibility, DepthOfAPlaneFacingTheCamera) {
    Scene s;
    scene::addMesh(s, triangles(kFrontAt5));
    const Traced t = traceScene(s, lookDownMinusZ(64, 48));
    // Z is the distance along the forward axis: 5 at every pixel of the plane z = -5.
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x)
            if (instAt(t, x, y) != kNoId) {
                EXPECT_NEAR(zAt(t, x, y), 5.0f, 5e-6f) << x << "," << y;
            }
}

TEST(EmbreeVisibility, DepthOfATiltedPlaneMatchesRayPlaneIntersection) {
    // Plane through (0, 0, -6) with normal n = normalize(1, 0.5, 2): n . p = n . p0.
    const glm::dvec3 n = glm::normalize(glm::dvec3(1.0, 0.5, 2.0));
    const glm::dvec3 p0(0.0, 0.0, -6.0);
    const glm::dvec3 e1 = glm::normalize(glm::cross(n, glm::dvec3(0.0, 1.0, 0.0)));
    const glm::dvec3 e2 = glm::cross(n, e1);
    const std::vector<glm::vec3> corners = {glm::vec3(p0 - 8.0 * e1 - 8.0 * e2),
                                            glm::vec3(p0 + 8.0 * e1 - 8.0 * e2),
                                            glm::vec3(p0 + 8.0 * e2)};
    Scene s;
    const uint32_t mat = 0;
    s.materials.push_back({});
    s.materials[mat].doubleSided = true;  // the winding does not matter here
    Primitive prim = triangles(corners);
    prim.material = int32_t(mat);
    scene::addMesh(s, prim);
    const CameraSetup cam = lookDownMinusZ(80, 60);
    const Traced t = traceScene(s, cam);
    int hits = 0;
    double worst = 0.0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            if (instAt(t, x, y) == kNoId) continue;
            ++hits;
            const glm::dvec3 d = rayDirection(cam, x, y);  // d.z = -1, so Z = t
            // The float vertices define the plane Embree sees: use them for the answer.
            const glm::dvec3 a(corners[0]), b(corners[1]), c(corners[2]);
            const glm::dvec3 nf = glm::cross(b - a, c - a);
            const double z = glm::dot(nf, a) / glm::dot(nf, d);
            worst = std::max(worst, std::fabs(double(zAt(t, x, y)) - z) / z);
        }
    EXPECT_GT(hits, 2000);
    EXPECT_LT(worst, 1e-6);
}

TEST(EmbreeVisibility, SingleSidedBackFaceIsCulledDoubleSidedIsNot) {
    const CameraSetup cam = lookDownMinusZ(64, 48);
    {
        Scene s;
        scene::addMesh(s, triangles(kBackAt5));
        const Traced t = traceScene(s, cam);
        EXPECT_EQ(instAt(t, 32, 24), kNoId);
    }
    {
        Scene s;
        s.materials.push_back({});
        s.materials[0].doubleSided = true;
        Primitive p = triangles(kBackAt5);
        p.material = 0;
        scene::addMesh(s, p);
        const Traced t = traceScene(s, cam);
        EXPECT_EQ(instAt(t, 32, 24), 0u);
    }
    {
        // A culled back face in front does not hide the front face behind it.
        Scene s;
        scene::addMesh(s, triangles(kFrontAt5));
        std::vector<glm::vec3> nearer = kBackAt5;
        for (glm::vec3& v : nearer) v.z = -3.0f;
        scene::addMesh(s, triangles(nearer));
        const Traced t = traceScene(s, cam);
        EXPECT_EQ(instAt(t, 32, 24), 0u);
        EXPECT_NEAR(zAt(t, 32, 24), 5.0f, 5e-6f);
    }
}

TEST(EmbreeVisibility, MirroredNodeReversesTheFacing) {
    // Mirrored in x, kFrontAt5 appears clockwise on screen, and a mirrored node's front
    // faces are the clockwise ones (glTF): it stays visible. kBackAt5 appears
    // counter-clockwise, which is a back face of a mirrored node: culled.
    const CameraSetup cam = lookDownMinusZ(64, 48);
    const glm::dmat4 mirror = glm::scale(glm::dmat4(1.0), glm::dvec3(-1.0, 1.0, 1.0));
    Scene s;
    scene::addMesh(s, triangles(kFrontAt5), mirror);
    ASSERT_TRUE(s.draws[0].mirrored);
    EXPECT_EQ(instAt(traceScene(s, cam), 32, 24), 0u);
    Scene s2;
    scene::addMesh(s2, triangles(kBackAt5), mirror);
    EXPECT_EQ(instAt(traceScene(s2, cam), 32, 24), kNoId);
}

TEST(EmbreeVisibility, GeometryNearerThanZnearIsInvisible) {
    std::vector<glm::vec3> close = kFrontAt5;
    for (glm::vec3& v : close) v *= 0.01f;  // the same triangle at Z = 0.05
    Scene s;
    scene::addMesh(s, triangles(close));
    EXPECT_EQ(instAt(traceScene(s, lookDownMinusZ(64, 48, 60.0, 0.1)), 32, 24), kNoId);
    EXPECT_EQ(instAt(traceScene(s, lookDownMinusZ(64, 48, 60.0, 0.01)), 32, 24), 0u);
}

TEST(EmbreeVisibility, NearAndFarPlanesAreInclusive) {
    // A plane exactly at Z = znear or Z = zfar is visible (znear <= Z <= zfar); 1e-5
    // relative beyond either plane it is not.
    auto planeAt = [](float z) {
        Scene s;
        std::vector<glm::vec3> corners = kFrontAt5;
        for (glm::vec3& v : corners) v *= z / 5.0f;
        for (glm::vec3& v : corners) v.z = -z;
        scene::addMesh(s, triangles(corners));
        return s;
    };
    for (float z : {1.0f, 0.37f, 12.5f}) {
        EXPECT_EQ(instAt(traceScene(planeAt(z), lookDownMinusZ(64, 48, 60.0, z)), 32, 24), 0u) << z;
        EXPECT_EQ(instAt(traceScene(planeAt(z * (1.0f - 1e-5f)), lookDownMinusZ(64, 48, 60.0, z)), 32, 24), kNoId) << z;
        EXPECT_EQ(instAt(traceScene(planeAt(z), lookDownMinusZ(64, 48, 60.0, 0.1, z)), 32, 24), 0u) << z;
        EXPECT_EQ(instAt(traceScene(planeAt(z * (1.0f + 1e-5f)), lookDownMinusZ(64, 48, 60.0, 0.1, z)), 32, 24), kNoId) << z;
    }
}

TEST(EmbreeVisibility, TriangleCrossingTheNearPlaneIsCutAtZnear) {
    // A floor y = -1 reaching from Z = 0.2 to Z = 20: with znear = 2, pixels whose ray
    // meets the floor nearer than Z = 2 see nothing; farther ones see the floor.
    Scene s;
    s.materials.push_back({});
    s.materials[0].doubleSided = true;
    Primitive p = triangles({{-40.0f, -1.0f, -0.2f}, {40.0f, -1.0f, -0.2f}, {0.0f, -1.0f, -20.0f}});
    p.material = 0;
    scene::addMesh(s, p);
    const CameraSetup cam = lookDownMinusZ(64, 48, 90.0, 2.0);
    const Traced t = traceScene(s, cam);
    int near = 0, far = 0;
    for (int y = 24; y < 48; ++y) {
        const glm::dvec3 d = rayDirection(cam, 32, y);
        const double z = 1.0 / -d.y;  // the floor y = -1 along (d.x, d.y, -1)
        if (z < 0.2 || z > 20.0) continue;
        if (std::fabs(z - 2.0) < 1e-3) continue;
        if (z < 2.0) {
            ++near;
            EXPECT_EQ(instAt(t, 32, y), kNoId) << "row " << y << " Z " << z;
        } else if (z < 15.0) {  // well inside the triangle's far half
            ++far;
            EXPECT_EQ(instAt(t, 32, y), 0u) << "row " << y << " Z " << z;
            EXPECT_NEAR(zAt(t, 32, y), z, 1e-6 * z);
        }
    }
    EXPECT_GT(near, 3);
    EXPECT_GT(far, 3);
}

TEST(EmbreeVisibility, GeomIdIsInstIdAcrossGapsAndDegenerateTrianglesKeepPrimIds) {
    Scene s;
    s.instanceCount = 3;  // instIds 0..2 were taken by skipped primitives
    // Triangle 0 is degenerate (repeated index), triangle 1 is the real one.
    Primitive p;
    p.positions = kFrontAt5;
    p.indices = {0, 0, 1, 0, 1, 2};
    scene::addMesh(s, p);
    ASSERT_EQ(s.draws[0].instId, 3u);
    const Traced t = traceScene(s, lookDownMinusZ(64, 48));
    EXPECT_EQ(instAt(t, 32, 24), 3u);
    EXPECT_EQ(primAt(t, 32, 24), 1u);
}

TEST(EmbreeVisibility, NearestOfSeveralSurfacesWins) {
    Scene s;
    scene::addMesh(s, scene::makeCube(), glm::translate(glm::dmat4(1.0), glm::dvec3(0.0, 0.0, -4.0)));
    scene::addMesh(s, triangles(kFrontAt5));
    const Traced t = traceScene(s, lookDownMinusZ(64, 48));
    // The cube's front face z = -3.5 hides the triangle at z = -5.
    EXPECT_EQ(instAt(t, 32, 24), 0u);
    EXPECT_NEAR(zAt(t, 32, 24), 3.5f, 4e-6f);
    // Its front face (normal +Z) is triangles 8 and 9 of makeCube (+X, -X, +Y, -Y, +Z, -Z).
    EXPECT_TRUE(primAt(t, 32, 24) == 8u || primAt(t, 32, 24) == 9u) << primAt(t, 32, 24);
}

TEST(EmbreeVisibility, EmbreeUvMatchesTheSharedBarycentrics) {
    Scene s;
    scene::addMesh(s, scene::makeSphere(24, 48), glm::translate(glm::dmat4(1.0), glm::dvec3(0.2, -0.1, -3.0)));
    const CameraSetup cam = lookDownMinusZ(160, 120);
    const Traced t = traceScene(s, cam);
    const scene::Primitive& prim = s.primitives[0];
    int hits = 0, grazing = 0;
    double worstFacing = 0.0, worstAll = 0.0;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const size_t i = t.vb.index(x, y);
            if (t.vb.instId[i] == kNoId) continue;
            ++hits;
            const uint32_t* idx = &prim.indices[size_t(t.vb.primId[i]) * 3];
            const auto& c = t.geometry.posClip[0];
            const glm::dvec2 uv = barycentricsAt(c[idx[0]], c[idx[1]], c[idx[2]], pixelCentreNdc(x, y, cam.width, cam.height));
            const double e = std::max(std::fabs(uv.x - t.uv[i].x), std::fabs(uv.y - t.uv[i].y));
            worstAll = std::max(worstAll, e);
            // Near the silhouette a ray grazes its triangle and (u, v) is ill-conditioned:
            // both sides' float rounding is magnified there. Hold the tight bound where
            // the triangle faces the ray (cosine above 0.2).
            const glm::dvec3 p0(prim.positions[idx[0]]), p1(prim.positions[idx[1]]), p2(prim.positions[idx[2]]);
            const glm::dvec3 n = glm::normalize(glm::cross(p1 - p0, p2 - p0));
            const double cosine = std::fabs(glm::dot(n, glm::normalize(rayDirection(cam, x, y))));
            if (cosine > 0.2) worstFacing = std::max(worstFacing, e);
            else ++grazing;
        }
    EXPECT_GT(hits, 3000);
    EXPECT_LT(grazing, hits / 10);
    EXPECT_LT(worstFacing, 1e-4);
    EXPECT_LT(worstAll, 1e-3);
}

TEST(EmbreeVisibility, OrthographicRaysStartOnTheEyePlane) {
    // A small square at x in [1, 1.5], y in [-0.25, 0.25], at two distances: orthographic
    // rays are parallel, so both show it at the same pixels, and Z is the distance.
    for (float dist : {3.0f, 30.0f}) {
        Scene s;
        Primitive p = triangles({{1.0f, -0.25f, -dist}, {1.5f, -0.25f, -dist}, {1.5f, 0.25f, -dist},
                                 {1.0f, -0.25f, -dist}, {1.5f, 0.25f, -dist}, {1.0f, 0.25f, -dist}});
        scene::addMesh(s, p);
        CameraSetup cam = lookDownMinusZ(64, 32);
        cam.projection = scene::Projection::Orthographic;
        cam.ymag = 2.0;  // xmag = 4: x = 1.25 is at window x = (1.25/4 + 1)/2 * 64 = 42
        const Traced t = traceScene(s, cam);
        EXPECT_EQ(instAt(t, 42, 16), 0u) << dist;
        EXPECT_EQ(instAt(t, 37, 16), kNoId) << dist;  // x = 0.656
        EXPECT_EQ(instAt(t, 42, 20), kNoId) << dist;  // y = -0.56
        EXPECT_NEAR(depthFromKey(t.vb.depthKey[t.vb.index(42, 16)], false), dist, 1e-6 * dist);
    }
}

TEST(EmbreeVisibility, ImageSizesThatAreNotMultiplesOfThePacket) {
    // A quad far bigger than the view: every pixel, including the partial packets at the
    // right and bottom edges, must be hit, and nothing written outside the image.
    Scene s;
    scene::addMesh(s, triangles({{-50.0f, -50.0f, -5.0f}, {50.0f, -50.0f, -5.0f}, {50.0f, 50.0f, -5.0f},
                                 {-50.0f, -50.0f, -5.0f}, {50.0f, 50.0f, -5.0f}, {-50.0f, 50.0f, -5.0f}}));
    for (auto [w, h] : {std::pair{37, 23}, std::pair{1, 1}, std::pair{5, 3}}) {
        const Traced t = traceScene(s, lookDownMinusZ(w, h));
        ASSERT_EQ(t.vb.width, w);
        ASSERT_EQ(t.vb.instId.size(), size_t(w) * size_t(h));
        for (size_t i = 0; i < t.vb.instId.size(); ++i) {
            EXPECT_EQ(t.vb.instId[i], 0u) << w << "x" << h << " pixel " << i;
            EXPECT_NEAR(depthFromKey(t.vb.depthKey[i], true), 5.0f, 5e-6f);
        }
    }
}

TEST(EmbreeVisibility, EmptySceneIsBackground) {
    Scene s;
    const Traced t = traceScene(s, lookDownMinusZ(8, 8));
    for (size_t i = 0; i < 64; ++i) {
        EXPECT_EQ(t.vb.instId[i], kNoId);
        EXPECT_EQ(t.vb.depthKey[i], kBackgroundDepthKey);
    }
}

}  // namespace
}  // namespace tessera::tools
