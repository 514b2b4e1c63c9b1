// SPDX-License-Identifier: Apache-2.0
//
// setup_test.cpp — the stage 3 classifier (core/setup_isa.cpp) of every ISA the CPU
// supports against the scalar setup it stands in for: a triangle is dropped only when
// setupSnappedTriangle refuses it (DropEmpty) or mayCoverACentre finds no centre
// (DropNoCentre), and every small triangle within the kernel's 32-bit bounds is decided.
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "core/kernels.h"
#include "core/triangle_setup.h"
#include "simd/cpu_features.h"

namespace tessera {
namespace {

constexpr int kWidth = 97, kHeight = 61;  // not multiples of a tile: clipped boxes too

SetupVerdict scalarVerdict(const SubpixelXY* s) {
    SetupTriangle t;
    if (!setupSnappedTriangle(s, DepthPlane{}, kWidth, kHeight, 0, 0, t)) return SetupVerdict::DropEmpty;
    return mayCoverACentre(t) ? SetupVerdict::Setup : SetupVerdict::DropNoCentre;
}

// Tiny triangles around the viewport (the dense-mesh case, edges through centres and on
// the viewport border), medium ones, and some with coordinates at the snap limit.
std::vector<SubpixelXY> randomVertices(uint32_t seed, size_t triangles) {
    std::mt19937 rng(seed);
    std::vector<SubpixelXY> v;
    for (size_t i = 0; i < triangles; ++i) {
        const int kind = int(rng() % 8);
        const int32_t span = kind < 5 ? 2 << (rng() % 10) : kind < 7 ? 5000 : 1 << 30;
        const int32_t cx = int32_t(rng() % uint32_t((kWidth + 4) * kSubpixelScale)) - 2 * kSubpixelScale;
        const int32_t cy = int32_t(rng() % uint32_t((kHeight + 4) * kSubpixelScale)) - 2 * kSubpixelScale;
        for (int k = 0; k < 3; ++k) {
            auto coord = [&](int32_t c) {
                int64_t x = c + int64_t(rng() % uint32_t(span)) - span / 2;
                if (rng() % 4 == 0) x = (x & ~int64_t(255)) + 128;  // exactly on a centre
                return int32_t(std::max<int64_t>(-(1 << 30), std::min<int64_t>(1 << 30, x)));
            };
            v.push_back({coord(cx), coord(cy)});
        }
        if (kind == 0) v[v.size() - 1] = v[v.size() - 2];  // zero area
    }
    return v;
}

TEST(SetupClassify, EveryIsaDropsExactlyWhatScalarSetupDrops) {
    constexpr size_t kTriangles = 200000;
    const std::vector<SubpixelXY> snapped = randomVertices(20240917, kTriangles);
    std::vector<uint32_t> vertex[3];
    for (int k = 0; k < 3; ++k) {
        vertex[k].resize(kTriangles + 16);
        for (size_t i = 0; i < kTriangles + 16; ++i) vertex[k][i] = uint32_t(i < kTriangles ? i * 3 + size_t(k) : 0);
    }
    std::vector<SetupVerdict> expected(kTriangles);
    for (size_t i = 0; i < kTriangles; ++i) expected[i] = scalarVerdict(&snapped[i * 3]);

    for (Isa isa : supportedIsas()) {
        const KernelTable& kernels = selectKernels(isa);
        std::vector<uint8_t> verdict(kTriangles + 16, 0xFF);
        SetupClassifyJob job;
        job.snapped = snapped.data();
        for (int k = 0; k < 3; ++k) job.vertex[k] = vertex[k].data();
        job.count = uint32_t(kTriangles);
        job.width = kWidth;
        job.height = kHeight;
        job.verdict = verdict.data();
        kernels.classifySetup(job);
        size_t decided = 0, smallInRange = 0, smallDecided = 0;
        for (size_t i = 0; i < kTriangles; ++i) {
            const SetupVerdict got = SetupVerdict(verdict[i]);
            // Setup is always safe (scalar decides again); a drop must be scalar's own.
            if (got != SetupVerdict::Setup) {
                ASSERT_EQ(got, expected[i]) << isaName(isa) << " triangle " << i;
                ++decided;
            }
            const SubpixelXY* s = &snapped[i * 3];
            const int64_t spanX = std::max({s[0].x, s[1].x, s[2].x}) - int64_t(std::min({s[0].x, s[1].x, s[2].x}));
            const int64_t spanY = std::max({s[0].y, s[1].y, s[2].y}) - int64_t(std::min({s[0].y, s[1].y, s[2].y}));
            if (spanX < 1024 && spanY < 1024 && expected[i] != SetupVerdict::Setup) {
                ++smallInRange;
                smallDecided += got == expected[i];
            }
        }
        EXPECT_EQ(smallDecided, smallInRange) << isaName(isa) << ": small triangles left undecided";
        EXPECT_GT(decided, kTriangles / 4) << isaName(isa);
    }
}

}  // namespace
}  // namespace tessera
