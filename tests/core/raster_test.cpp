// SPDX-License-Identifier: Apache-2.0
//
// raster_test.cpp — stage 3 + 5 against outside answers: the contract's fill-rule vectors
// (shared/spec/vectors/fill_rule.json, computed outside the project), analytic coverage of
// single triangles, shared edges and fans covering every pixel exactly once, the coarse
// tile classification agreeing with per-pixel coverage, and deferred triangles leaving the
// image of an in-order pass.
#include <cstring>
#include <fstream>
#include <random>
#include <set>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>
#include <nlohmann/json.hpp>

#include "core/facing.h"
#include "core/raster.h"
#include "core/renderer.h"
#include "core/triangle_setup.h"
#include "simd/cpu_features.h"
#include "scene/extreme_scenes.h"
#include "scene/gltf_loader.h"
#include "scene/procedural.h"
#include "support/camera_support.h"
#include "support/raster_support.h"

namespace tessera {
namespace {

nlohmann::json loadVectors(const char* name) {
    std::ifstream in(std::string(TESSERA_SHARED_DIR) + "/spec/vectors/" + name);
    EXPECT_TRUE(in.good()) << "missing vectors " << name;
    return nlohmann::json::parse(in);
}

bool setupFromSubpixel(const nlohmann::json& v, int width, int height, uint32_t primId, SetupTriangle& out) {
    SubpixelXY s[3];
    for (int i = 0; i < 3; ++i) s[i] = {v[i][0].get<int32_t>(), v[i][1].get<int32_t>()};
    return setupSnappedTriangle(s, test::flatDepth(1.0), width, height, 0, primId, out);
}

TEST(FillRuleVectors, SingleTrianglesCoverExactlyTheListedPixels) {
    const nlohmann::json doc = loadVectors("fill_rule.json");
    ASSERT_EQ(doc["subpixel_bits"].get<int>(), kSubpixelBits);
    int checked = 0;
    for (const auto& c : doc["cases"]) {
        if (!c.contains("vertices_subpixel")) continue;
        const int w = c["width"], h = c["height"];
        std::set<std::pair<int, int>> expected;
        for (const auto& p : c["covered"]) expected.insert({p[0].get<int>(), p[1].get<int>()});
        std::vector<SetupTriangle> tris(1);
        std::set<std::pair<int, int>> got;
        if (setupFromSubpixel(c["vertices_subpixel"], w, h, 0, tris[0])) {
            const std::vector<int> count = test::coverageCount(tris, w, h);
            ASSERT_FALSE(count.empty()) << c["name"] << ": tile accepted but not fully covered";
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    if (count[size_t(y) * w + x]) got.insert({x, y});
            // The full bin/raster path must agree with the tile functions.
            const VisibilityBuffer vb = test::rasterizeAll(tris, w, h);
            for (int y = 0; y < h; ++y)
                for (int x = 0; x < w; ++x)
                    EXPECT_EQ(vb.covered(vb.index(x, y)), got.count({x, y}) == 1) << c["name"] << " " << x << "," << y;
        }
        EXPECT_EQ(got, expected) << "case " << c["name"];
        ++checked;
    }
    EXPECT_GE(checked, 200);
}

TEST(FillRuleVectors, MeshesCoverEveryPixelExactlyOnce) {
    const nlohmann::json doc = loadVectors("fill_rule.json");
    int meshes = 0;
    for (const auto& c : doc["cases"]) {
        if (!c.contains("triangles_subpixel")) continue;
        const int w = c["width"], h = c["height"];
        std::vector<SetupTriangle> tris;
        uint32_t prim = 0;
        for (const auto& t : c["triangles_subpixel"]) {
            SetupTriangle st;
            if (setupFromSubpixel(t, w, h, prim++, st)) tris.push_back(st);
        }
        const std::vector<int> count = test::coverageCount(tris, w, h);
        ASSERT_EQ(count.size(), size_t(w) * h) << c["name"];
        const bool once = c["covered_exactly_once"].get<bool>();
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x)
                if (once) {
                    EXPECT_EQ(count[size_t(y) * w + x], 1) << c["name"] << " pixel " << x << "," << y;
                }
        ++meshes;
    }
    EXPECT_GE(meshes, 20);
}

// Brute-force reference: the contract's rule evaluated per pixel in plain integers.
bool referenceCovers(const SubpixelXY v[3], int x, int y) {
    int64_t area = int64_t(v[1].x - v[0].x) * (v[2].y - v[0].y) - int64_t(v[1].y - v[0].y) * (v[2].x - v[0].x);
    if (area == 0) return false;
    SubpixelXY p[3] = {v[0], v[1], v[2]};
    if (area < 0) std::swap(p[1], p[2]);
    const int64_t px = int64_t(x) * 256 + 128, py = int64_t(y) * 256 + 128;
    for (int i = 0; i < 3; ++i) {
        const SubpixelXY a = p[i], b = p[(i + 1) % 3];
        const int64_t e = int64_t(b.x - a.x) * (py - a.y) - int64_t(b.y - a.y) * (px - a.x);
        const bool topLeft = (a.y == b.y && b.x > a.x) || b.y < a.y;
        if (e < 0 || (e == 0 && !topLeft)) return false;
    }
    return true;
}

TEST(Raster, RandomTrianglesMatchBruteForceAndTileClassesAreConsistent) {
    std::mt19937 rng(1234);
    const int w = 50, h = 37;  // not multiples of the tile size
    std::uniform_int_distribution<int32_t> cx(-600, w * 256 + 600), cy(-600, h * 256 + 600);
    std::uniform_int_distribution<int32_t> snapGrid(0, 3);
    int nonEmpty = 0;
    for (int iter = 0; iter < 3000; ++iter) {
        SubpixelXY v[3];
        for (SubpixelXY& p : v) {
            p = {cx(rng), cy(rng)};
            // Put many vertices and edges exactly on pixel centres to exercise the tie rule.
            if (snapGrid(rng) == 0) p = {p.x / 256 * 256 + 128, p.y / 256 * 256 + 128};
        }
        if (iter % 3 == 0) v[1].y = v[0].y;  // horizontal edges
        if (iter % 5 == 0) v[2].x = v[1].x;  // vertical edges
        std::vector<SetupTriangle> tris(1);
        const bool ok = setupSnappedTriangle(v, test::flatDepth(1.0), w, h, 0, 0, tris[0]);
        std::vector<int> count = ok ? test::coverageCount(tris, w, h) : std::vector<int>(size_t(w) * h, 0);
        ASSERT_EQ(count.size(), size_t(w) * h) << "accept without full coverage, iteration " << iter;
        for (int y = 0; y < h; ++y)
            for (int x = 0; x < w; ++x) {
                const bool expect = referenceCovers(v, x, y);
                ASSERT_EQ(count[size_t(y) * w + x], expect ? 1 : 0) << "iteration " << iter << " pixel " << x << "," << y;
                nonEmpty += expect;
            }
    }
    EXPECT_GT(nonEmpty, 10000);
}

TEST(Raster, SharedEdgeAndFanCoverEachPixelExactlyOnce) {
    const int w = 64, h = 64;
    const DepthPlane keys = test::flatDepth(1.0);
    // A fan of 37 triangles around a vertex on a pixel centre, and one around a vertex
    // between centres, both reaching past the image (clipped by the bbox).
    for (const SubpixelXY centre : {SubpixelXY{32 * 256 + 128, 32 * 256 + 128}, SubpixelXY{8000, 8100}}) {
        std::vector<SetupTriangle> tris;
        const int n = 37;
        std::vector<SubpixelXY> rim;
        for (int i = 0; i < n; ++i) {
            const double a = 2 * M_PI * i / n + 0.1;
            rim.push_back({int32_t(centre.x + std::lround(std::cos(a) * 40000)),
                           int32_t(centre.y + std::lround(std::sin(a) * 40000))});
        }
        for (int i = 0; i < n; ++i) {
            const SubpixelXY v[3] = {centre, rim[i], rim[(i + 1) % n]};
            SetupTriangle st;
            if (setupSnappedTriangle(v, keys, w, h, 0, uint32_t(i), st)) tris.push_back(st);
        }
        const std::vector<int> count = test::coverageCount(tris, w, h);
        ASSERT_EQ(count.size(), size_t(w) * h);
        for (int i = 0; i < w * h; ++i) ASSERT_EQ(count[size_t(i)], 1) << "pixel " << i % w << "," << i / w;
    }
}

TEST(Raster, DepthTestKeepsNearestAndEarlierOnTies) {
    const int w = 16, h = 16;
    const SubpixelXY big[3] = {{-1000, -1000}, {5000, -1000}, {-1000, 5000}};
    std::vector<SetupTriangle> tris(3);
    const DepthPlane far = test::flatDepth(0.5), near = test::flatDepth(0.75);
    ASSERT_TRUE(setupSnappedTriangle(big, far, w, h, 0, 0, tris[0]));
    ASSERT_TRUE(setupSnappedTriangle(big, near, w, h, 1, 0, tris[1]));
    ASSERT_TRUE(setupSnappedTriangle(big, near, w, h, 2, 0, tris[2]));  // ties with 1: loses
    const VisibilityBuffer vb = test::rasterizeAll(tris, w, h);
    EXPECT_EQ(vb.instId[vb.index(2, 2)], 1u);
    EXPECT_FLOAT_EQ(vb.depthKey[vb.index(2, 2)], 0.75f);
    EXPECT_EQ(vb.instId[vb.index(15, 15)], kNoId);  // outside the hypotenuse
}

TEST(Raster, BinSizeDoesNotChangeTheImage) {
    std::mt19937 rng(7);
    std::uniform_int_distribution<int32_t> c(-2000, 300 * 256);
    std::uniform_real_distribution<double> k(0.1, 1.0);
    std::vector<SetupTriangle> tris;
    for (uint32_t i = 0; i < 400; ++i) {
        const SubpixelXY v[3] = {{c(rng), c(rng)}, {c(rng), c(rng)}, {c(rng), c(rng)}};
        DepthPlane keys = test::flatDepth(k(rng));
        keys.kx = 1e-3 * (k(rng) - 0.5);  // sloped planes, bounded well inside [0.05, 1.05]
        keys.ky = 1e-3 * (k(rng) - 0.5);
        keys.keyMin = 0.0f;
        keys.keyMax = 2.0f;
        SetupTriangle st;
        if (setupSnappedTriangle(v, keys, 300, 300, 0, i, st)) tris.push_back(st);
    }
    const VisibilityBuffer a = test::rasterizeAll(tris, 300, 300, 64);
    for (int size : {8, 16, 40, 128, 512}) {
        const VisibilityBuffer b = test::rasterizeAll(tris, 300, 300, size);
        EXPECT_EQ(a.primId, b.primId) << "bin size " << size;
        EXPECT_EQ(a.depthKey, b.depthKey) << "bin size " << size;
    }
}

// The per-pixel model of the rules: exact edge test at the centre, the key of depthKeyAt (the
// tile's double base, then the steps, then the clamp); nearer replaces, and at equal depth
// the triangle earlier in (instId, primId) order, the contract's submission order, whatever
// the list order. `ties`, where given, counts the covered centres whose key equals the
// stored one.
VisibilityBuffer contractModel(const std::vector<SetupTriangle>& tris, int w, int h, size_t* ties = nullptr) {
    VisibilityBuffer want;
    want.resize(w, h);
    want.clear();
    for (const SetupTriangle& t : tris)
        for (int y = t.bbox.y0; y < t.bbox.y1; ++y)
            for (int x = t.bbox.x0; x < t.bbox.x1; ++x) {
                const int64_t px = pixelCentreFx(x), py = pixelCentreFx(y);
                if (t.edge[0].at(px, py) < 0 || t.edge[1].at(px, py) < 0 || t.edge[2].at(px, py) < 0) continue;
                const double key = depthKeyAt(t, x - x % kTileSize, y - y % kTileSize, x, y);
                const size_t i = want.index(x, y);
                if (ties) *ties += key == want.depthKey[i];
                const bool earlier = want.instId[i] != kNoId &&
                                     (t.instId < want.instId[i] || (t.instId == want.instId[i] && t.primId < want.primId[i]));
                if (key > want.depthKey[i] || (key == want.depthKey[i] && earlier)) {
                    want.depthKey[i] = key;
                    want.instId[i] = t.instId;
                    want.primId[i] = t.primId;
                }
            }
    return want;
}

// Dense meshes are mostly triangles of a pixel or two, which raster takes pixel by pixel,
// next to the 8x8 tile path for the rest. Both must give, on every ISA and bin size, what
// a per-pixel model of the rules gives: exact edge test at the centre, the key of
// depthKeyAt (the tile's double base, then the steps, then the clamp), nearer replaces,
// ties to the earlier in (instId, primId) order: here instIds do not rise along the list
// (i % 7), so list order alone would give some ties to the wrong triangle.
TEST(Raster, SmallAndLargeTrianglesMatchAPerPixelModelOnEveryIsa) {
    std::mt19937 rng(99);
    const int w = 100, h = 72;
    std::uniform_int_distribution<int32_t> cx(-300, w * 256 + 300), cy(-300, h * 256 + 300), small(-400, 400);
    std::uniform_real_distribution<double> k(0.2, 0.8), slope(-2e-3, 2e-3);
    std::vector<SetupTriangle> tris;
    int smallCount = 0;
    for (uint32_t i = 0; i < 6000; ++i) {
        SubpixelXY v[3];
        const bool tiny = i % 4 != 0;  // three in four of a pixel or two
        v[0] = {cx(rng), cy(rng)};
        for (int j = 1; j < 3; ++j)
            v[j] = tiny ? SubpixelXY{v[0].x + small(rng), v[0].y + small(rng)} : SubpixelXY{cx(rng), cy(rng)};
        DepthPlane keys = test::flatDepth(k(rng));
        keys.kx = slope(rng);
        keys.ky = slope(rng);
        keys.keyMin = 0.25;
        keys.keyMax = 0.75;  // the clamp matters for some pixels
        SetupTriangle st;
        if (!setupSnappedTriangle(v, keys, w, h, i % 7, i, st)) continue;
        smallCount += (st.bbox.x1 - st.bbox.x0) * (st.bbox.y1 - st.bbox.y0) <= 4;
        tris.push_back(st);
    }
    ASSERT_GT(smallCount, 1000);
    // The model.
    const VisibilityBuffer want = contractModel(tris, w, h);
    size_t covered = 0;
    for (uint32_t id : want.instId) covered += id != kNoId;
    ASSERT_GT(covered, size_t(w * h / 2));
    for (const Isa isa : compiledIsas()) {
        if (!isSupported(isa)) continue;
        for (const int bin : {8, 64, 128}) {
            const VisibilityBuffer got = test::rasterizeAll(tris, w, h, bin, isa);
            EXPECT_EQ(got.instId, want.instId) << isaName(isa) << " bin " << bin;
            EXPECT_EQ(got.primId, want.primId) << isaName(isa) << " bin " << bin;
            EXPECT_EQ(std::memcmp(got.depthKey.data(), want.depthKey.data(), want.depthKey.size() * sizeof(double)), 0)
                << isaName(isa) << " bin " << bin;
        }
    }
}

// Triangles deferred to after a bin's others (binner.h, raster.h) must leave every pixel to
// the triangle an in-order pass gives it: the per-pixel model of the test above, on every
// ISA and bin size, with a random half of the triangles deferred. Ids rise in submission
// order, as the front end guarantees where it defers; most depth planes are flat at one of
// three keys, so that many fragments tie and the deferred ones must lose to earlier
// triangles and win against later ones. Triangles stacked in depth order, some far behind
// the rest, make the deferred pass leave most of its pixels out before coverage. The same
// again with the triangles of one or two centres as pixel fragments (front_end.h), which
// raster draws between the two passes with the deferred pass's tie rule.
TEST(Raster, DeferredTrianglesGiveTheInOrderImageOnEveryIsa) {
    std::mt19937 rng(2024);
    const int w = 90, h = 70;
    std::uniform_int_distribution<int32_t> cx(-300, w * 256 + 300), cy(-300, h * 256 + 300), small(-500, 500);
    std::uniform_int_distribution<int> tie(0, 2), side(0, 2);
    std::uniform_real_distribution<double> k(0.2, 0.8), slope(-2e-3, 2e-3);
    std::vector<SetupTriangle> tris;
    std::vector<uint8_t> facing;
    for (uint32_t i = 0; i < 5000; ++i) {
        SubpixelXY v[3];
        const bool tiny = i % 3 != 0;
        v[0] = {cx(rng), cy(rng)};
        for (int j = 1; j < 3; ++j)
            v[j] = tiny ? SubpixelXY{v[0].x + small(rng), v[0].y + small(rng)} : SubpixelXY{cx(rng), cy(rng)};
        DepthPlane keys = test::flatDepth(0.3 + 0.2 * tie(rng));
        if (i % 4 == 0) {  // a sloped plane, clamped for some pixels
            keys = test::flatDepth(k(rng));
            keys.kx = slope(rng);
            keys.ky = slope(rng);
            keys.keyMin = 0.25;
            keys.keyMax = 0.75;
        } else if (i % 4 == 1) {  // behind everything: hidden where anything nearer is drawn
            keys = test::flatDepth(0.1);
        }
        SetupTriangle st;
        if (!setupSnappedTriangle(v, keys, w, h, i / 700, i, st)) continue;
        tris.push_back(st);
        facing.resize(i + 1, uint8_t(Facing::Front));
        facing[i] = uint8_t(side(rng) == 0 ? Facing::Front : side(rng) == 0 ? Facing::Degenerate : Facing::Back);
    }
    // The model: the contract's rule, which here (ids rise along the list) is an in-order
    // pass where strictly nearer replaces.
    size_t ties = 0;
    const VisibilityBuffer want = contractModel(tris, w, h, &ties);
    ASSERT_GT(ties, size_t(2000));
    size_t deferred = 0, asFragments = 0;
    for (const SetupTriangle& t : tris) {
        deferred += facing[t.primId] == uint8_t(Facing::Back);
        PixelFragment f[kMaxPixelFragments];
        asFragments += pixelFragmentsOf(t, f) > 0;
    }
    ASSERT_GT(deferred, tris.size() / 4);
    ASSERT_GT(asFragments, tris.size() / 4);
    for (const Isa isa : compiledIsas()) {
        if (!isSupported(isa)) continue;
        for (const int bin : {8, 64, 128})
            for (const bool fragments : {false, true}) {
                const VisibilityBuffer got = test::rasterizeAll(tris, w, h, bin, isa, facing.data(), fragments);
                const std::string what = std::string(isaName(isa)) + " bin " + std::to_string(bin) +
                                         (fragments ? " with fragments" : "");
                EXPECT_EQ(got.instId, want.instId) << what;
                EXPECT_EQ(got.primId, want.primId) << what;
                EXPECT_EQ(
                    std::memcmp(got.depthKey.data(), want.depthKey.data(), want.depthKey.size() * sizeof(double)), 0)
                    << what;
            }
    }
}

struct DeferralRun {
    VisibilityBuffer vb;
    FrameStats stats;
};

DeferralRun rasterizeWith(const scene::Scene& s, const CameraSetup& camera, bool defer, int threads = 0,
                          bool fragments = true, bool candidates = true, std::optional<Isa> isa = std::nullopt,
                          int binSize = kDefaultBinSize) {
    RenderOptions o;
    o.deferBackFaces = defer;
    o.pixelFragments = fragments;
    o.backFaceCandidates = candidates;
    o.threads = threads;
    o.isa = isa;
    o.binSize = binSize;
    DeferralRun r;
    Renderer(s, o).rasterize(camera, r.vb, &r.stats);
    return r;
}

// Cameras at each distance (in bounding radii) from the scene's centre, from directions and
// image widths that change with each, looking at the centre.
std::vector<std::pair<double, CameraSetup>> camerasAround(const scene::Scene& s, std::initializer_list<double> radii) {
    const scene::Bounds b = scene::sceneBounds(s);
    const glm::dvec3 lo(b.min), hi(b.max), centre = (lo + hi) * 0.5;
    const double radius = std::max(glm::length(hi - lo) * 0.5, 1e-6);
    std::vector<std::pair<double, CameraSetup>> out;
    int i = 0;
    for (const double d : radii) {
        const glm::dvec3 dir = glm::normalize(glm::dvec3(0.4 - 0.3 * i, 0.3, 1.0));
        out.emplace_back(d, test::lookingAt(centre + dir * d * radius, centre, 517 - 100 * i, 301, 1e-3 * radius));
        ++i;
    }
    return out;
}

// Through the whole renderer: double-sided scenes give the same visibility buffer with the
// back faces deferred and without, from cameras outside their closed meshes (the back faces
// hidden), inside them (every visible pixel a back face) and at mid distance, on 1 and 2
// threads; and deferral does defer entries there.
TEST(RasterDeferral, RendererGivesTheSameVisibilityBufferWithAndWithout) {
    std::vector<scene::Scene> scenes;
    scenes.push_back(scene::extreme::makeConvexSolidsScene(true));
    scenes.push_back(scene::loadGltf(std::string(TESSERA_SHARED_DIR) +
                                     "/scenes/MetalRoughSpheresNoTextures/MetalRoughSpheresNoTextures.glb"));
    for (const scene::Scene& s : scenes) {
        size_t deferred = 0;
        for (const auto& [d, camera] : camerasAround(s, {0.05, 0.4, 1.3, 3.0})) {
            const DeferralRun with = rasterizeWith(s, camera, true),
                              without = rasterizeWith(s, camera, false, 0, false);
            const std::string what = s.sourcePath + " at " + std::to_string(d) + " radii";
            test::expectSameBuffers(with.vb, without.vb, what);
            test::expectSameBuffers(rasterizeWith(s, camera, true, 1).vb, without.vb, what + ", 1 thread");
            EXPECT_EQ(without.stats.frontEnd.deferredEntries, 0u);
            EXPECT_EQ(rasterizeWith(s, camera, true, 0, false).stats.frontEnd.binEntries,
                      without.stats.frontEnd.binEntries)
                << what;
            deferred += with.stats.frontEnd.deferredEntries;
        }
        EXPECT_GT(deferred, 0u) << s.sourcePath;
    }
}

// The back-face candidates (raster.h): small double-sided back faces set up in raster only
// where the keys under their box do not hide them. The visibility buffer is the same with
// and without them on every ISA, thread count and bin size (8 and 128 take them, 136 is not
// a power of two and goes without), from outside the closed meshes (the candidates hidden,
// so most are never set up), from inside (every visible pixel a back face: they are set
// up) and at mid distance, in perspective and orthographic; and they do occur.
TEST(RasterDeferral, BackFaceCandidatesChangeNoBit) {
    std::vector<scene::Scene> scenes;
    scenes.push_back(scene::extreme::makeConvexSolidsScene(true));
    scenes.push_back(scene::loadGltf(std::string(TESSERA_SHARED_DIR) +
                                     "/scenes/MetalRoughSpheresNoTextures/MetalRoughSpheresNoTextures.glb"));
    for (const scene::Scene& s : scenes) {
        // Every ISA on the small scene; the best one (and the scalar reference, at bin 128 by
        // 1 thread) on MetalRough's million triangles.
        const bool small = s.draws.size() < 10;
        uint64_t outsideCandidates = 0, outsideSetUp = 0, insideSetUp = 0;
        std::vector<std::pair<double, CameraSetup>> cameras = camerasAround(s, {0.05, 0.4, 1.3, 3.0});
        CameraSetup ortho = cameras[2].second;
        ortho.projection = scene::Projection::Orthographic;
        ortho.ymag = glm::length(glm::dvec3(scene::sceneBounds(s).max - scene::sceneBounds(s).min)) * 0.3;
        ortho.znear = 0.0;
        cameras.emplace_back(-1.0, ortho);
        for (const auto& [d, camera] : cameras) {
            const DeferralRun without = rasterizeWith(s, camera, true, 0, true, false);
            const std::string what = s.sourcePath + " at " + std::to_string(d) + " radii";
            EXPECT_EQ(without.stats.frontEnd.backFaceCandidates, 0u) << what;
            for (const Isa isa : supportedIsas())
                for (const int bin : {8, 128, 136})
                    for (const int threads : {1, 3}) {
                        if (bin != 128 && threads != 3) continue;  // every ISA at each bin size once
                        if (!small && isa != supportedIsas().back() && (bin != 128 || threads != 1)) continue;
                        const DeferralRun with = rasterizeWith(s, camera, true, threads, true, true, isa, bin);
                        const std::string how = what + " " + isaName(isa) + " bin " + std::to_string(bin) + ", " +
                                                std::to_string(threads) + " threads";
                        test::expectSameBuffers(with.vb, without.vb, how);
                        if (bin == 136) {
                            EXPECT_EQ(with.stats.frontEnd.backFaceCandidates, 0u) << how;
                        }
                        EXPECT_LE(with.stats.frontEnd.candidatesSetUp, with.stats.frontEnd.backFaceCandidates) << how;
                        if (bin != 128 || threads != 3 || isa != supportedIsas().back()) continue;
                        if (d == 0.05) {
                            insideSetUp += with.stats.frontEnd.candidatesSetUp;
                        } else if (d > 1.0) {
                            outsideCandidates += with.stats.frontEnd.backFaceCandidates;
                            outsideSetUp += with.stats.frontEnd.candidatesSetUp;
                        }
                    }
        }
        EXPECT_GT(outsideCandidates, 0u) << s.sourcePath;
        EXPECT_LT(outsideSetUp * 4, outsideCandidates) << s.sourcePath;  // most hidden
        EXPECT_GT(insideSetUp, 0u) << s.sourcePath;
    }
}

// Two draws of one double-sided grid at exactly the same place, the second mirrored in z
// (which leaves z = 0 where it is but turns its winding): every pixel is a depth tie of a
// front and a back face. The contract gives it to the first draw from either side, so
// seen from behind, where the first draw's faces are the deferred back faces, they must
// still win every tie against the second draw's front faces drawn before them.
TEST(RasterDeferral, DeferredBackFacesWinTiesAgainstLaterTriangles) {
    scene::Scene s;
    scene::Material m;
    m.doubleSided = true;
    s.materials.push_back(m);
    scene::Primitive grid = scene::makeGrid(7, 5, 0.3f, 3);
    grid.material = 0;
    const uint32_t first = scene::addMesh(s, grid, glm::translate(glm::dmat4(1.0), glm::dvec3(-0.5, -0.5, 0.0)));
    scene::addMesh(s, grid, glm::scale(glm::translate(glm::dmat4(1.0), glm::dvec3(-0.5, -0.5, 0.0)),
                                       glm::dvec3(1.0, 1.0, -1.0)));
    ASSERT_TRUE(s.draws[1].mirrored);
    for (const double z : {2.0, -2.0}) {
        const CameraSetup camera = test::lookingAt({0.1, 0.05, z}, {0.0, 0.0, 0.0}, 160, 120, 0.01);
        const DeferralRun with = rasterizeWith(s, camera, true), without = rasterizeWith(s, camera, false);
        test::expectSameBuffers(with.vb, without.vb, "z = " + std::to_string(z));
        size_t covered = 0;
        for (const uint32_t id : with.vb.instId) {
            if (id == kNoId) continue;
            ++covered;
            ASSERT_EQ(id, first) << "z = " << z;
        }
        EXPECT_GT(covered, size_t(160 * 120 / 4));
        // From either side, one of the two draws' triangles is all back faces.
        EXPECT_GE(with.stats.frontEnd.deferredEntries, with.stats.frontEnd.binEntries / 2 - 1);
    }
    // Draws out of instId order: the contract's submission order is still (instId, primId),
    // so the draw of the lower instId keeps the ties, deferred or not.
    std::swap(s.draws[0], s.draws[1]);
    const CameraSetup camera = test::lookingAt({0.1, 0.05, -2.0}, {0.0, 0.0, 0.0}, 160, 120, 0.01);
    const DeferralRun swapped = rasterizeWith(s, camera, true);
    EXPECT_GT(swapped.stats.frontEnd.deferredEntries, 0u);
    test::expectSameBuffers(swapped.vb, rasterizeWith(s, camera, false).vb, "draws out of instId order");
    for (const uint32_t id : swapped.vb.instId) {
        if (id != kNoId) {
            ASSERT_EQ(id, first) << "draws out of instId order";
        }
    }
}

// Through the whole renderer: the same visibility buffer with the triangles of one or two
// centres resolved as pixel fragments (front_end.h) and without, on single- and
// double-sided meshes whose triangles are about a pixel, from near and far, on 1 and 2
// threads (the fragments of a bin then come from several chunks); and fragments are made.
TEST(RasterFragments, RendererGivesTheSameVisibilityBufferWithAndWithout) {
    std::vector<scene::Scene> scenes;
    scenes.push_back(scene::makeBuiltinScene("sphere:200000"));
    scenes.push_back(scene::extreme::makeConvexSolidsScene(false));
    scenes.push_back(scene::extreme::makeConvexSolidsScene(true));
    scenes.push_back(scene::loadGltf(std::string(TESSERA_SHARED_DIR) +
                                     "/scenes/MetalRoughSpheresNoTextures/MetalRoughSpheresNoTextures.glb"));
    for (const scene::Scene& s : scenes) {
        size_t fragments = 0;
        for (const auto& [d, camera] : camerasAround(s, {0.4, 1.3, 3.0, 9.0})) {
            const DeferralRun with = rasterizeWith(s, camera, true), without = rasterizeWith(s, camera, true, 0, false);
            const std::string what = s.sourcePath + " at " + std::to_string(d) + " radii";
            test::expectSameBuffers(with.vb, without.vb, what);
            test::expectSameBuffers(rasterizeWith(s, camera, true, 1).vb, without.vb, what + ", 1 thread");
            test::expectSameBuffers(rasterizeWith(s, camera, false).vb, without.vb, what + ", not deferred");
            EXPECT_EQ(without.stats.frontEnd.pixelFragments, 0u);
            EXPECT_LE(with.stats.frontEnd.setupTriangles, without.stats.frontEnd.setupTriangles) << what;
            fragments += with.stats.frontEnd.pixelFragments;
        }
        EXPECT_GT(fragments, 100u) << s.sourcePath;
    }
}

// Two grids in one plane at exactly the same place, seen straight on: every vertex has the
// same w, so every key is clamped to the same 1 / w and every covered pixel is a depth tie,
// which the contract gives to the first draw. Its triangles are about a pixel, so most are
// pixel fragments; the second's are large, records drawn in the bins' first pass. The
// first draw's fragments then come after the second draw's pixels and must win the ties
// by the tie rule; and so they must with the draws out of instId order (the contract's
// submission order is (instId, primId), not the order of the scene's draw list).
TEST(RasterFragments, FragmentsTieAsTheirTrianglesWould) {
    scene::Scene s;
    s.materials.push_back(scene::Material{});
    scene::Primitive fine = scene::makeGrid(150, 110, 0.3f, 5), coarse = scene::makeGrid(3, 2, 0.2f, 9);
    fine.material = coarse.material = 0;
    const glm::dmat4 place = glm::translate(glm::dmat4(1.0), glm::dvec3(-0.5, -0.5, 0.0));
    const uint32_t first = scene::addMesh(s, fine, place);
    scene::addMesh(s, coarse, place);
    const CameraSetup camera = test::lookingAt({0.0, 0.0, 1.2}, {0.0, 0.0, 0.0}, 160, 120, 0.01);
    const DeferralRun with = rasterizeWith(s, camera, true), without = rasterizeWith(s, camera, true, 0, false);
    test::expectSameBuffers(with.vb, without.vb, "coincident grids");
    EXPECT_GT(with.stats.frontEnd.pixelFragments, uint64_t(160 * 120 / 2));
    size_t covered = 0;
    for (const uint32_t id : with.vb.instId) {
        if (id == kNoId) continue;
        ++covered;
        ASSERT_EQ(id, first);
    }
    EXPECT_GT(covered, size_t(160 * 120 / 2));
    std::swap(s.draws[0], s.draws[1]);
    const DeferralRun swapped = rasterizeWith(s, camera, true);
    EXPECT_EQ(swapped.stats.frontEnd.pixelFragments, with.stats.frontEnd.pixelFragments);
    test::expectSameBuffers(swapped.vb, rasterizeWith(s, camera, true, 0, false).vb, "draws out of instId order");
    test::expectSameBuffers(swapped.vb, with.vb, "draws out of instId order");
}

}  // namespace
}  // namespace tessera
