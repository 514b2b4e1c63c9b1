// SPDX-License-Identifier: Apache-2.0
//
// transform_test.cpp — tests core/transform_isa.cpp (stage 1's kernel) and the vertex
// stage around it: on every ISA the CPU supports, clip positions equal glm's own expression
// (double matrix times double point, rounded once) bit for bit, and outcodes and snapped
// positions equal clip.cpp's
// clipOutcode and snap.h's scalar functions, for random points from 1e-4 to 1e6 in size,
// random matrices (w <= 0, beyond the guard band, beyond the coordinate limit, infinite
// and w = 0 included) and counts that leave a scalar tail; and transformVertices splits a
// big mesh into ranges without changing a bit, on any thread count; the eye-relative
// positions shading derives from clip rows (EyeFromClip) are the double world position
// minus the eye within float rounding. (World normals are shading's:
// tests/core/shading_extremes_test.cpp.)
#include <cmath>
#include <algorithm>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "core/clip.h"
#include "core/kernels.h"
#include "core/snap.h"
#include "core/scheduler.h"
#include "core/vertex_stage.h"
#include "scene/procedural.h"
#include "simd/cpu_features.h"
#include "support/isa_support.h"

namespace tessera {
namespace {

template <typename T>
bool sameBits(const T* a, const T* b, size_t n) {
    return std::memcmp(a, b, n * sizeof(T)) == 0;
}

TEST(TransformKernel, EveryIsaGivesGlmsBitsForRandomPointsAndMatrices) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    std::uniform_int_distribution<int> exponent(-4, 6);
    const int W = 1920, H = 1080;
    const ClipPlanes planes = makeClipPlanes(0.01, 500.0, W, H);
    size_t flagsSeen = 0;
    for (int trial = 0; trial < 24; ++trial) {
        const size_t count = 1000 + size_t(trial) * 37;  // every tail length of 4, 8 and 16 lanes
        std::vector<glm::vec3> p(count);
        for (glm::vec3& v : p)
            for (int k = 0; k < 3; ++k) v[k] = float(unit(rng) * std::pow(10.0, exponent(rng)));
        glm::dmat4 m;
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) m[c][r] = unit(rng) * std::pow(10.0, exponent(rng) / 2);
        if (trial == 20) m *= 1e40;                               // clip coordinates overflow float
        if (trial == 21) m[0][3] = m[1][3] = m[2][3] = m[3][3] = 0;  // w = 0 everywhere
        if (trial == 22) {                                        // w = 1e-20: beyond every limit
            m[0][3] = m[1][3] = m[2][3] = 0;
            m[3][3] = 1e-20;
        }
        if (trial == 23) m = glm::dmat4(1.0);                     // on screen, w = 1: all snap
        std::vector<glm::vec4> wantClip(count);
        std::vector<uint32_t> wantCode(count);
        std::vector<SubpixelXY> wantSnap(count);
        for (size_t i = 0; i < count; ++i) {
            wantClip[i] = glm::vec4(m * glm::dvec4(glm::dvec3(p[i]), 1.0));
            const glm::vec4& c = wantClip[i];
            wantCode[i] = clipOutcode(c, planes);
            if (!(wantCode[i] & kOutUnsnappable) && !snapToSubpixel(clipToWindow(c.x, c.y, c.w, W, H), wantSnap[i]))
                wantCode[i] |= kOutUnsnappable;
            if (wantCode[i] & kOutUnsnappable) wantSnap[i] = SubpixelXY{};
            flagsSeen |= wantCode[i];
        }
        for (const Isa isa : test::runnableIsas()) {
            std::vector<glm::vec4> clip(count, glm::vec4(-1.0f));
            std::vector<uint32_t> code(count, 12345);
            std::vector<SubpixelXY> snap(count, SubpixelXY{-7, -7});
            TransformJob job{&p[0].x, count, &m[0][0], &planes, W, H, &clip[0].x, code.data(), &snap[0].x};
            // The outcode union, written in the same pass.
            uint32_t codeUnion = 0xDEAD;
            job.outcodeUnion = &codeUnion;
            selectKernels(isa).transformPositions(job);
            EXPECT_TRUE(sameBits(&clip[0].x, &wantClip[0].x, count * 4)) << isaName(isa) << " trial " << trial;
            EXPECT_TRUE(code == wantCode) << isaName(isa) << " trial " << trial;
            uint32_t wantUnion = 0;
            for (const uint32_t c : wantCode) wantUnion |= c;
            EXPECT_EQ(codeUnion, wantUnion) << isaName(isa) << " trial " << trial;
            EXPECT_TRUE(sameBits(&snap[0].x, &wantSnap[0].x, count * 2)) << isaName(isa) << " trial " << trial;
        }
    }
    // Every outcode bit occurred somewhere, so each decision was compared.
    for (const uint32_t bit : {kOutRight, kOutLeft, kOutTop, kOutBottom, kOutNear, kOutFar, kOutGuard,
                               kOutUnsnappable, kOutBeyondLimit})
        EXPECT_TRUE(flagsSeen & bit) << "outcode bit " << bit << " never occurred";
}

TEST(TransformKernel, RangesAndThreadsChangeNoBit) {
    // One draw of ~200k vertices (13 ranges) plus the demo's draws.
    scene::Scene s = scene::makeBuiltinScene("sphere:400000");
    CameraSetup camera = resolveCamera(s, CameraFlags{}, 640, 360);
    FrameGeometry ref;
    {
        ThreadCap cap(1);
        transformVertices(s, camera, ref, &selectKernels(Isa::Scalar));
    }
    ASSERT_EQ(ref.posClip.size(), 1u);
    ASSERT_GT(ref.posClip[0].size(), 100000u);
    const scene::Primitive& prim = s.primitives[s.draws[0].primitive];
    const glm::dmat4 m = ref.matrices.worldToClip * s.draws[0].world;
    for (size_t i = 0; i < prim.positions.size(); i += 997) {
        const glm::vec4 want(m * glm::dvec4(glm::dvec3(prim.positions[i]), 1.0));
        ASSERT_EQ(std::memcmp(&ref.posClip[0][i], &want, sizeof want), 0) << "vertex " << i;
    }
    for (const Isa isa : test::runnableIsas())
        for (const int threads : {2, 3, 8}) {
            ThreadCap cap(threads);
            FrameGeometry g;
            transformVertices(s, camera, g, &selectKernels(isa));
            EXPECT_TRUE(sameBits(&g.posClip[0][0].x, &ref.posClip[0][0].x, ref.posClip[0].size() * 4));
            EXPECT_TRUE(g.outcode == ref.outcode);
            EXPECT_TRUE(g.facingBytes == ref.facingBytes && g.triangleBase == ref.triangleBase) << isaName(isa) << " " << threads << " threads";
            EXPECT_TRUE(sameBits(g.snapped[0].data(), ref.snapped[0].data(), ref.snapped[0].size()));
        }
}

// Stage 1's flat vertex streams (FrameGeometry): each draw's span at its vertexBase, a
// spare element at the end; and a copy's spans point
// into the copy's own arrays (the validation tool keeps a copy past the renderer's life).
TEST(VertexStage, FlatStreamsLayOutEveryDrawAndCopiesOwnTheirArrays) {
    scene::Scene s;
    scene::Primitive withoutNormals = scene::makeCube();
    withoutNormals.normals.clear();
    scene::addMesh(s, scene::makeSphere(12, 16));
    scene::addMesh(s, withoutNormals, glm::translate(glm::dmat4(1.0), glm::dvec3(0.5, 0.0, 0.0)));
    scene::addMesh(s, scene::makeCube(), glm::translate(glm::dmat4(1.0), glm::dvec3(-0.5, 0.0, 0.0)));
    const CameraSetup camera = resolveCamera(s, CameraFlags{}, 64, 48);
    FrameGeometry g;
    transformVertices(s, camera, g);

    size_t base = 0;
    for (size_t d = 0; d < s.draws.size(); ++d) {
        const scene::Primitive& prim = s.primitives[s.draws[d].primitive];
        ASSERT_EQ(g.vertexBase[d], base);
        EXPECT_EQ(g.posClip[d].data(), g.clipRows.data() + base);
        EXPECT_EQ(g.posClip[d].size(), prim.positions.size());
        base += prim.positions.size();
    }
    EXPECT_EQ(g.clipRows.size(), base + 1);  // the spare element

    FrameGeometry copy = g;
    FrameGeometry assigned;
    assigned = g;
    const UnwrittenVector<glm::vec4> clipBefore = g.clipRows;
    std::fill(g.clipRows.begin(), g.clipRows.end(), glm::vec4(-1.0f));  // the original changes
    for (const FrameGeometry* c : {&copy, &assigned})
        for (size_t d = 0; d < s.draws.size(); ++d) {
            EXPECT_EQ(c->posClip[d].data(), c->clipRows.data() + c->vertexBase[d]);
            EXPECT_EQ(c->posClip[d][0], clipBefore[c->vertexBase[d]]) << "draw " << d;
        }
    const glm::vec4* arrays = copy.clipRows.data();
    const FrameGeometry moved = std::move(copy);  // a move keeps the buffers and the spans
    EXPECT_EQ(moved.clipRows.data(), arrays);
    EXPECT_EQ(moved.posClip[1].data(), arrays + moved.vertexBase[1]);
}

// Shading's eye-relative positions (vertex_stage.h eyeRelativeFromClip) against the exact
// world position minus the eye in double: within a few float roundings of the distance to
// the eye, for perspective and orthographic cameras, eyes from the origin to 1e6 m away,
// points on and off screen, in front of the eye and behind it.
TEST(VertexStage, EyeFromClipIsTheWorldPositionMinusTheEye) {
    std::mt19937_64 rng(11);
    std::uniform_real_distribution<double> unit(-1.0, 1.0);
    double worst = 0.0;
    for (int trial = 0; trial < 40; ++trial) {
        CameraSetup c;
        const double offset = trial % 4 == 3 ? 1e6 : trial % 4 == 2 ? 1e3 : 1.0;
        c.eye = glm::dvec3(unit(rng), unit(rng), unit(rng)) * offset;
        c.target = c.eye + glm::dvec3(unit(rng), unit(rng), unit(rng));
        c.up = glm::dvec3(unit(rng), 1.0, unit(rng));
        c.yfov = 0.2 + 2.5 * (unit(rng) + 1.0) / 2.0;
        c.ymag = 0.5 + 40.0 * (unit(rng) + 1.0);
        c.width = 640 + trial * 17;
        c.height = 360 + trial * 5;
        if (trial % 5 == 4) c.projection = scene::Projection::Orthographic;
        const CameraMatrices m = cameraMatrices(c);
        const EyeFromClip e = eyeFromClipOf(m);
        for (int i = 0; i < 200; ++i) {
            const glm::dvec3 rel = glm::dvec3(unit(rng), unit(rng), unit(rng)) * std::pow(10.0, 3.0 * unit(rng));
            const glm::dvec3 world = c.eye + rel;
            const glm::vec4 clip(m.worldToClip * glm::dvec4(world, 1.0));
            const glm::vec3 got = eyeRelativeFromClip(e, clip);
            const glm::dvec3 want = world - c.eye;  // as exact as the double eye allows
            const double err = glm::length(glm::dvec3(got) - want) / glm::length(want);
            worst = std::max(worst, err);
            ASSERT_LT(err, 2e-6) << "trial " << trial << " point " << i;
        }
    }
    EXPECT_GT(worst, 0.0);  // float rounding happened somewhere: the comparison is real
}

}  // namespace
}  // namespace tessera
