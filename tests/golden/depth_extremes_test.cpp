// SPDX-License-Identifier: Apache-2.0
//
// depth_extremes_test.cpp — depth precision at deep ranges (issue #4): near 1e-3, far 1e6 or
// infinite, surfaces 1e-6 apart. Reference: per pixel, the nearest (double Z) of the set-up
// triangles covering the centre; a disagreement beyond 1e-7 relative is a fault. The same
// candidates are resolved with other depth keys to measure which one separates the
// surfaces, and Embree is held to the same rule. Part of tessera_golden_tests.
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/renderer.h"
#include "extremes_support.h"
#include "scene/extreme_scenes.h"
#include "tools/agreement.h"

namespace tessera {
namespace {

namespace ex = scene::extreme;
using test::FrontEndFrame;

constexpr double kStrictRel = 1e-7;  // issue #4: a disagreement beyond this is a fault

// The depth keys compared; larger is nearer for every one of them.
enum class Key {
    Kernel,           // what raster does: double 1/w, per 8x8 tile, double steps
    FloatStepped,     // the float kernel before issue #4: float(tile base) + float steps
    FloatInvW,        // float 1/w, evaluated in double per pixel and rounded once (float's best)
    DoubleInvW,       // 1/w in double per pixel
    FloatZ,           // linear view depth Z in float
    FloatGltfZ,       // glTF's z/w in float (its perspective matrix, near n, far f or infinite)
    FloatReversedZ,   // reversed Z: n / Z in float
    FloatTileRelative // float(1/w - per-tile double reference), stepped like the kernel
};
constexpr Key kKeys[] = {Key::Kernel,     Key::FloatStepped,   Key::FloatInvW,        Key::DoubleInvW,
                         Key::FloatZ,     Key::FloatGltfZ,     Key::FloatReversedZ, Key::FloatTileRelative};
const char* keyName(Key k) {
    switch (k) {
        case Key::Kernel: return "raster (double 1/w, per-tile)";
        case Key::FloatStepped: return "float 1/w, per-tile steps";
        case Key::FloatInvW: return "float 1/w, rounded once";
        case Key::DoubleInvW: return "double 1/w";
        case Key::FloatZ: return "float Z";
        case Key::FloatGltfZ: return "float glTF z/w";
        case Key::FloatReversedZ: return "float reversed Z (n/Z)";
        case Key::FloatTileRelative: return "float 1/w - tile ref";
    }
    return "?";
}

constexpr int kMaxLayers = 4;
struct Candidates {
    std::array<uint32_t, kMaxLayers> setup{};  // indices into the setup array, ascending
    int count = 0;
};

struct DepthStudy {
    uint64_t pixelsWithChoice = 0;          // centres covered by two or more triangles
    uint64_t faults[std::size(kKeys)] = {};  // strict faults per key
    uint64_t vbFaults = 0;                  // the renderer's visibility buffer
    uint64_t vbDiffersFromKernelModel = 0;  // sanity: the model of the kernel is the kernel
    uint64_t embreeFaults = 0;              // Embree vs the double reference, strict rule
    uint64_t embreeVsRasterFaults = 0;      // Embree vs raster, strict rule, edges excluded
    double smallestFaultGap = INFINITY;     // kernel: the smallest relative gap it got wrong
    double largestFaultGap = 0.0;           // kernel: the largest
};

DepthStudy studyDepth(const scene::Scene& s, int W, int H) {
    DepthStudy out;
    const FrontEndFrame f = test::runFront(s, W, H);
    const double n = f.camera.znear, far = f.camera.infiniteFar() ? INFINITY : f.camera.zfar;
    std::vector<Candidates> cand(size_t(W) * size_t(H));
    for (uint32_t i = 0; i < f.setup.size(); ++i)
        EXPECT_TRUE(test::forEachCovered(f.setup[i], [&](int x, int y) {
            Candidates& c = cand[size_t(y) * size_t(W) + size_t(x)];
            if (c.count < kMaxLayers) c.setup[size_t(c.count++)] = i;
        }));
    // Per tile, the reference of the tile-relative key: the plane of the first triangle
    // (in submission order) that covers any centre of the tile, at the tile's origin.
    const int tilesX = (W + kTileSize - 1) / kTileSize, tilesY = (H + kTileSize - 1) / kTileSize;
    std::vector<double> tileRef(size_t(tilesX) * size_t(tilesY), 0.0);
    std::vector<uint32_t> tileFirst(tileRef.size(), kNoId);
    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const Candidates& c = cand[size_t(y) * size_t(W) + size_t(x)];
            uint32_t& first = tileFirst[size_t(y / kTileSize) * size_t(tilesX) + size_t(x / kTileSize)];
            if (c.count && c.setup[0] < first) first = c.setup[0];
        }
    for (size_t t = 0; t < tileRef.size(); ++t)
        if (tileFirst[t] != kNoId)
            tileRef[t] = f.setup[tileFirst[t]].depth.at(double(t % size_t(tilesX)) * kTileSize + 0.5,
                                                         double(t / size_t(tilesX)) * kTileSize + 0.5);

    auto zOf = [&](const SetupTriangle& t, int x, int y) {
        return tools::triangleDepthAt(s, f.geometry, t.instId, t.primId, x, y);
    };
    auto key = [&](Key k, const SetupTriangle& t, int x, int y) -> double {
        const int tx = x - x % kTileSize, ty = y - y % kTileSize;
        const double w = t.depth.at(x + 0.5, y + 0.5);  // 1/w in double
        const double z = 1.0 / w;
        switch (k) {
            case Key::Kernel: return depthKeyAt(t, tx, ty, x, y);
            case Key::FloatStepped: {
                const float base = float(t.depth.at(tx + 0.5, ty + 0.5));
                return double(base + float(t.depth.kx) * float(x - tx) + float(t.depth.ky) * float(y - ty));
            }
            case Key::FloatInvW: return float(w);
            case Key::DoubleInvW: return w;
            case Key::FloatZ: return -double(float(z));
            case Key::FloatGltfZ: {
                const double zndc = std::isinf(far) ? 1.0 - 2.0 * n / z : (far + n) / (far - n) - 2.0 * far * n / ((far - n) * z);
                return -double(float(zndc));
            }
            case Key::FloatReversedZ: return float(n * w);
            case Key::FloatTileRelative: {
                const double ref = tileRef[size_t(y / kTileSize) * size_t(tilesX) + size_t(x / kTileSize)];
                const float base = float(t.depth.at(tx + 0.5, ty + 0.5) - ref);
                return double(base + float(t.depth.kx) * float(x - tx) + float(t.depth.ky) * float(y - ty));
            }
        }
        return 0.0;
    };
    auto isFault = [&](uint32_t a, uint32_t b, int x, int y, double* gap) {
        if (a == b) return false;
        const double za = zOf(f.setup[a], x, y), zb = zOf(f.setup[b], x, y);
        const double g = std::fabs(za - zb) / std::max(std::fabs(za), std::fabs(zb));
        if (gap) *gap = g;
        return g > kStrictRel;
    };

    Renderer renderer(s, RenderOptions{});
    VisibilityBuffer vb;
    renderer.rasterize(f.camera, vb);
    const tools::ValidationRun run = tools::runValidation(s, f.camera, RenderOptions{});

    for (int y = 0; y < H; ++y)
        for (int x = 0; x < W; ++x) {
            const size_t i = size_t(y) * size_t(W) + size_t(x);
            const Candidates& c = cand[i];
            if (c.count == 0) continue;
            // The double reference: smallest Z, earlier submission on an exact tie.
            uint32_t ref = c.setup[0];
            double refZ = zOf(f.setup[ref], x, y);
            for (int k = 1; k < c.count; ++k) {
                const double z = zOf(f.setup[c.setup[size_t(k)]], x, y);
                if (z < refZ) {
                    refZ = z;
                    ref = c.setup[size_t(k)];
                }
            }
            if (c.count > 1) ++out.pixelsWithChoice;
            uint32_t kernelWinner = kNoId;
            for (size_t ki = 0; ki < std::size(kKeys); ++ki) {
                uint32_t win = c.setup[0];
                double best = key(kKeys[ki], f.setup[win], x, y);
                for (int k = 1; k < c.count; ++k) {
                    const double v = key(kKeys[ki], f.setup[c.setup[size_t(k)]], x, y);
                    if (v > best) {  // strictly nearer replaces (the contract's tie rule)
                        best = v;
                        win = c.setup[size_t(k)];
                    }
                }
                double gap = 0.0;
                if (isFault(win, ref, x, y, &gap)) {
                    ++out.faults[ki];
                    if (kKeys[ki] == Key::Kernel) {
                        out.smallestFaultGap = std::min(out.smallestFaultGap, gap);
                        out.largestFaultGap = std::max(out.largestFaultGap, gap);
                    }
                }
                if (kKeys[ki] == Key::Kernel) kernelWinner = win;
            }
            const SetupTriangle& kw = f.setup[kernelWinner];
            out.vbDiffersFromKernelModel += vb.instId[i] != kw.instId || vb.primId[i] != kw.primId;
            const SetupTriangle& rt = f.setup[ref];
            if (vb.instId[i] != rt.instId || vb.primId[i] != rt.primId) {
                const double za = tools::triangleDepthAt(s, f.geometry, vb.instId[i], vb.primId[i], x, y);
                out.vbFaults += std::fabs(za - refZ) > kStrictRel * std::max(std::fabs(za), std::fabs(refZ));
            }
            // Embree against the double reference and against raster: centres near an
            // edge of either triangle are the contract's coverage ambiguity, not depth.
            const uint32_t ei = run.vbReference.instId[i], ep = run.vbReference.primId[i];
            if (ei == kNoId) continue;
            double dist;
            bool nearE = false, nearR = false, nearV = false;
            tools::edgeDistance(s, f.geometry, ei, ep, x, y, dist, nearE);
            tools::edgeDistance(s, f.geometry, rt.instId, rt.primId, x, y, dist, nearR);
            tools::edgeDistance(s, f.geometry, vb.instId[i], vb.primId[i], x, y, dist, nearV);
            const double ze = tools::triangleDepthAt(s, f.geometry, ei, ep, x, y);
            if ((ei != rt.instId || ep != rt.primId) && !nearE && !nearR &&
                std::fabs(ze - refZ) > kStrictRel * std::max(std::fabs(ze), std::fabs(refZ)))
                ++out.embreeFaults;
            if ((ei != vb.instId[i] || ep != vb.primId[i]) && !nearE && !nearV) {
                const double zv = tools::triangleDepthAt(s, f.geometry, vb.instId[i], vb.primId[i], x, y);
                out.embreeVsRasterFaults += std::fabs(ze - zv) > kStrictRel * std::max(std::fabs(ze), std::fabs(zv));
            }
        }
    return out;
}

void print(const char* label, const DepthStudy& d) {
    std::printf("[depth] %s: %llu centres with a choice; faults (> %.0e relative): raster VB %llu, Embree %llu, "
                "Embree vs raster %llu; kernel fault gaps %.3g..%.3g\n",
                label, (unsigned long long)d.pixelsWithChoice, kStrictRel, (unsigned long long)d.vbFaults,
                (unsigned long long)d.embreeFaults, (unsigned long long)d.embreeVsRasterFaults,
                d.smallestFaultGap, d.largestFaultGap);
    for (size_t k = 0; k < std::size(kKeys); ++k)
        std::printf("[depth]   %-30s faults %llu\n", keyName(kKeys[k]), (unsigned long long)d.faults[k]);
}

// The test: surfaces 1e-6 of their distance apart, from 1 m to 500 km, near 1e-3,
// far 1e6 and infinite, each order of submission. The nearer surface must win everywhere.
TEST(DeepDepth, SurfacesOneMillionthApartNearerWinsEverywhere) {
    const auto t0 = std::chrono::steady_clock::now();
    constexpr int W = 1400, H = 700;
    const std::vector<double> distances = {1.0, 10.0, 100.0, 1e3, 1e4, 1e5, 5e5};
    for (const double far : {1e6, 0.0}) {
        const scene::Scene s = ex::makeDepthPairsScene(distances, 1e-6, 1e-3, far);
        const DepthStudy d = studyDepth(s, W, H);
        char label[64];
        std::snprintf(label, sizeof label, "pairs 1e-6 apart, near 1e-3, far %s", far > 0 ? "1e6" : "inf");
        print(label, d);
        EXPECT_GT(d.pixelsWithChoice, uint64_t(W) * H * 8 / 10);
        EXPECT_EQ(d.vbDiffersFromKernelModel, 0u);
        EXPECT_EQ(d.vbFaults, 0u) << label;
        EXPECT_EQ(d.embreeFaults, 0u) << label;
        EXPECT_EQ(d.embreeVsRasterFaults, 0u) << label;
        EXPECT_EQ(d.faults[size_t(Key::DoubleInvW)], 0u);
    }
    std::printf("[depth] pairs: %.2f s\n", test::secondsSince(t0));
}

// Two planes crossing at a shallow angle: every relative gap from 0 to 2e-5 occurs, so
// this measures each key's resolution against the 1e-7 criterion.
TEST(DeepDepth, CrossingPlanesMeasureTheDepthKeysResolution) {
    const auto t0 = std::chrono::steady_clock::now();
    constexpr int W = 1400, H = 700;
    for (const double distance : {1.0, 1e3, 1e5}) {
        const scene::Scene s = ex::makeCrossingPlanesScene(distance, 1e-3, 0.0);
        const DepthStudy d = studyDepth(s, W, H);
        char label[64];
        std::snprintf(label, sizeof label, "crossing planes at %g, near 1e-3, far inf", distance);
        print(label, d);
        EXPECT_EQ(d.vbDiffersFromKernelModel, 0u);
        // The chosen representation (double 1/w): no fault at any gap beyond 1e-7.
        EXPECT_EQ(d.faults[size_t(Key::Kernel)], 0u) << label;
        EXPECT_EQ(d.vbFaults, 0u) << label;
        EXPECT_EQ(d.faults[size_t(Key::DoubleInvW)], 0u);
    }
    std::printf("[depth] crossing planes: %.2f s\n", test::secondsSince(t0));
}

}  // namespace
}  // namespace tessera
