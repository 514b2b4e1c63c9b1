// SPDX-License-Identifier: Apache-2.0
//
// inside_view_test.cpp — tests core/inside_view.cpp (stage 1's whole-draw test) through
// transformVertices: on every ISA the CPU supports, stage 1 with the test gives the clip rows,
// outcodes and snapped positions of stage 1 without it, bit for bit, over cameras from
// inside a mesh (near-plane crossings) to far away, orthographic ones, scaled, mirrored and
// offset meshes and small viewports; a flat grid whose edge sits within a few ulps of a
// side of the frustum (on either side of it) is never claimed inside when one of its
// vertices is not, and is claimed inside once it is clearly within; a box with a NaN or
// no positions is never claimed inside.
#include <cmath>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "core/inside_view.h"
#include "core/kernels.h"
#include "core/vertex_stage.h"
#include "scene/bounds.h"
#include "scene/extreme_scenes.h"
#include "scene/procedural.h"
#include "simd/cpu_features.h"
#include "support/isa_support.h"
#include "support/camera_support.h"

namespace tessera {
namespace {

template <class A, class B>
bool sameBits(const A& a, const B& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])) == 0);
}

// Stage 1 of `s` with and without the whole-draw test: the same bits (reported through
// gtest), and how many draws the test passed.
size_t compareStageOne(const scene::Scene& s, const CameraSetup& camera, const KernelTable& kernels,
                       const std::vector<PositionBox>& boxes) {
    FrameGeometry plain, tested;
    transformVertices(s, camera, plain, &kernels, FacingTable::Every, nullptr);
    transformVertices(s, camera, tested, &kernels, FacingTable::Every, &boxes);
    EXPECT_TRUE(sameBits(plain.clipRows, tested.clipRows)) << s.sourcePath;
    EXPECT_EQ(plain.outcodeUnion, tested.outcodeUnion) << s.sourcePath;
    size_t inside = 0;
    for (size_t d = 0; d < s.draws.size(); ++d) {
        EXPECT_TRUE(sameBits(plain.outcode[d], tested.outcode[d])) << s.sourcePath << " draw " << d;
        EXPECT_TRUE(sameBits(plain.snapped[d], tested.snapped[d])) << s.sourcePath << " draw " << d;
        EXPECT_EQ(plain.insideView[d], 0u);  // no boxes, no claims
        inside += tested.insideView[d];
        if (tested.insideView[d]) {
            EXPECT_EQ(tested.outcodeUnion[d], 0u) << s.sourcePath << " draw " << d;
        }
    }
    return inside;
}

scene::Scene meshUnder(scene::Primitive prim, const glm::dmat4& world, const std::string& name) {
    scene::Scene s;
    s.sourcePath = name;
    scene::addMesh(s, std::move(prim), world);
    return s;
}

TEST(InsideView, StageOneGivesTheSameBitsWithTheWholeDrawTest) {
    std::vector<scene::Scene> scenes;
    scenes.push_back(scene::makeBuiltinScene("sphere:20000"));
    scenes.push_back(scene::makeBuiltinScene("heightfield:20000"));
    scenes.push_back(scene::makeDemoScene());
    scenes.push_back(meshUnder(scene::makeSphere(60, 90),
                               glm::scale(glm::dmat4(1.0), glm::dvec3(-3.0, 0.2, 1.0)), "mirrored, squashed"));
    scenes.push_back(scene::extreme::makeOffsetScene(1e6, false));
    size_t inside = 0, notInside = 0;
    for (const Isa isa : test::runnableIsas()) {
        const KernelTable& kernels = selectKernels(isa);
        for (const scene::Scene& s : scenes) {
            const std::vector<PositionBox> boxes = positionBoxes(s);
            const scene::Bounds b = scene::sceneBounds(s);
            const glm::dvec3 lo(b.min), hi(b.max), centre = (lo + hi) * 0.5;
            const double radius = std::max(glm::length(hi - lo) * 0.5, 1e-6);
            const double distances[] = {0.4, 1.02, 1.5, 2.5, 6.0, 1e4};
            const int sizes[][2] = {{1920, 1080}, {517, 301}, {3, 2}};
            for (int i = 0; i < 18; ++i) {
                const double t = (i + 0.5) / 18.0, phi = std::acos(1.0 - 2.0 * t), theta = 2.399963 * i;
                const glm::dvec3 dir(std::sin(phi) * std::cos(theta), std::cos(phi), std::sin(phi) * std::sin(theta));
                const double d = distances[i % 6] * radius;
                const int* wh = sizes[i % 3];
                CameraSetup camera = test::lookingAt(centre + dir * d, centre, wh[0], wh[1], std::min(0.01, d * 0.01));
                if (i % 4 == 3) camera.zfar = d;  // a far plane through the mesh
                if (i % 5 == 4) {
                    camera.projection = scene::Projection::Orthographic;
                    camera.ymag = radius * (i % 2 ? 1.5 : 0.6);
                }
                const size_t n = compareStageOne(s, camera, kernels, boxes);
                inside += n;
                notInside += s.draws.size() - n;
            }
        }
    }
    // Both ways were taken: the comparison covered the skipped tests and the full ones.
    EXPECT_GT(inside, 0u);
    EXPECT_GT(notInside, 0u);
}

// A flat grid in front of a camera at the origin with one edge at s times the distance to
// one side of the view (right, left, top, bottom: at z = -1, from the centre to that side)
// or to the near plane (the grid then faces sideways, from depth (2 - s) znear to 2): s = 1
// puts its edge vertices on that plane, s > 1 beyond it.
scene::Scene edgeGrid(int side, double s, double halfW, double halfH, double znear) {
    scene::Primitive grid = scene::makeGrid(16, 12);  // [0, 1]^2 at z = 0
    for (glm::vec3& p : grid.positions) {
        const double u = p.x, v = 2.0 * p.y - 1.0;
        glm::dvec3 q;
        switch (side) {
            case 0: q = {u * s * halfW, 0.5 * v * halfH, -1.0}; break;
            case 1: q = {-u * s * halfW, 0.5 * v * halfH, -1.0}; break;
            case 2: q = {0.5 * v * halfW, u * s * halfH, -1.0}; break;
            case 3: q = {0.5 * v * halfW, -u * s * halfH, -1.0}; break;
            default: q = {0.1 * v, 0.0, -((2.0 - s) * znear + u * (2.0 - (2.0 - s) * znear))}; break;
        }
        p = glm::vec3(q);
    }
    scene::Scene sc;
    sc.sourcePath = "edge grid, side " + std::to_string(side);
    scene::addMesh(sc, std::move(grid), glm::dmat4(1.0));
    return sc;
}

TEST(InsideView, AGridAtTheEdgeOfTheViewIsClaimedOnlyWhereEveryVertexIsInside) {
    const int W = 640, H = 480;
    CameraSetup camera;
    camera.eye = glm::dvec3(0.0);
    camera.target = glm::dvec3(0.0, 0.0, -1.0);
    camera.width = W;
    camera.height = H;
    camera.znear = 0.5;
    const double halfH = std::tan(camera.yfov / 2.0), halfW = halfH * camera.aspect();
    const ClipPlanes planes = makeClipPlanes(camera.znear, 0.0, W, H);
    for (const Isa isa : test::runnableIsas()) {
        const KernelTable& kernels = selectKernels(isa);
        for (int side = 0; side < 5; ++side) {
            size_t claimed = 0, outside = 0;
            for (int k = -64; k <= 64; ++k) {
                // From 1 - 2^-16 to 1 + 2^-16, in steps of 2^-22 (a few float ulps) nearest 1,
                // and 0.99.
                const double s = k == 0 ? 0.99 : 1.0 + double(k) * 0x1p-22 * (std::abs(k) > 32 ? 64.0 : 1.0);
                const scene::Scene sc = edgeGrid(side, s, halfW, halfH, camera.znear);
                const std::vector<PositionBox> boxes = positionBoxes(sc);
                const size_t n = compareStageOne(sc, camera, kernels, boxes);
                claimed += n;
                if (s <= 0.99) {
                    EXPECT_EQ(n, 1u) << "side " << side << ": a grid well inside the view was not claimed";
                }
                // Claimed means every vertex is inside by clip.h's own rules.
                FrameGeometry g;
                transformVertices(sc, camera, g, &kernels, FacingTable::Every, nullptr);
                bool allInside = true;
                for (const glm::vec4& c : g.posClip[0]) allInside = allInside && clipOutcode(c, planes) == 0;
                outside += !allInside;
                if (n) {
                    EXPECT_TRUE(allInside) << "side " << side << ", s = 1 + " << (s - 1.0);
                }
            }
            // The sweep crossed the plane, and the test claimed the grid near it, not only at 0.99.
            EXPECT_GT(outside, 0u) << "side " << side;
            EXPECT_GT(claimed, 1u) << "side " << side;
        }
    }
}

TEST(InsideView, ABoxWithoutPositionsOrWithANaNIsNeverClaimed) {
    const glm::dmat4 m(1.0);  // clip = position: w = 1, inside for |x|, |y| < 1, z >= znear
    const ClipPlanes planes = makeClipPlanes(0.01, 0.0, 64, 64);
    scene::Primitive prim;
    EXPECT_FALSE(positionBoxOf(prim).usable);
    prim.positions = {{0.1f, 0.2f, 0.5f}, {-0.1f, 0.0f, 0.6f}};
    EXPECT_TRUE(boxInsideView(positionBoxOf(prim), m, planes, 64, 64));
    prim.positions.push_back({std::nanf(""), 0.0f, 0.5f});
    EXPECT_FALSE(positionBoxOf(prim).usable);
    EXPECT_FALSE(boxInsideView(positionBoxOf(prim), m, planes, 64, 64));
    prim.positions.back() = {0.0f, INFINITY, 0.5f};
    EXPECT_FALSE(boxInsideView(positionBoxOf(prim), m, planes, 64, 64));
    prim.positions.back() = {0.0f, 0.0f, 0.005f};  // before the near plane
    EXPECT_FALSE(boxInsideView(positionBoxOf(prim), m, planes, 64, 64));
}

}  // namespace
}  // namespace tessera
