// SPDX-License-Identifier: Apache-2.0
//
// triangle_order_test.cpp — tests core/triangle_order.cpp and what rests on it. The order
// must be a permutation that keeps every triangle's vertices and primId; it must turn a
// mesh stored in no spatial order into compact clusters (what the cluster test and the
// caches want); and the images must not depend on it: raster's tie rule gives an exact
// depth tie to the lower (instId, primId) whatever order the triangles arrive in, checked
// here on identical triangles walked backwards and shuffled, on every ISA, and through the
// whole renderer on real and procedural scenes against the renderer without the order.
// The vertices renumbered along the walk (orderVerticesAlongWalks) must keep every
// triangle's values and give the same images.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>
#include <random>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "core/cluster_cull.h"
#include "core/front_end.h"
#include "core/raster.h"
#include "core/renderer.h"
#include "core/triangle_order.h"
#include "scene/gltf_loader.h"
#include "scene/procedural.h"
#include "support/camera_support.h"
#include "support/isa_support.h"
#include "support/raster_support.h"

namespace tessera {
namespace {

// The primitive's triangles in a random order (deterministic in `seed`): a mesh whose
// storage order says nothing about where its triangles are.
scene::Primitive shuffled(scene::Primitive p, uint32_t seed) {
    std::vector<uint32_t> perm(p.triangleCount());
    std::iota(perm.begin(), perm.end(), 0u);
    std::shuffle(perm.begin(), perm.end(), std::mt19937(seed));
    std::vector<uint32_t> indices(p.indices.size());
    for (size_t i = 0; i < perm.size(); ++i)
        for (int k = 0; k < 3; ++k) indices[i * 3 + size_t(k)] = p.indices[size_t(perm[i]) * 3 + size_t(k)];
    p.indices = std::move(indices);
    return p;
}

// Every triangle twice in a row (primIds 2k and 2k + 1, the same index triple): each
// covered pixel is an exact depth tie between the two.
scene::Primitive doubled(scene::Primitive p) {
    std::vector<uint32_t> indices;
    indices.reserve(p.indices.size() * 2);
    for (size_t t = 0; t < p.triangleCount(); ++t)
        for (int copy = 0; copy < 2; ++copy)
            indices.insert(indices.end(), p.indices.begin() + std::ptrdiff_t(t * 3),
                           p.indices.begin() + std::ptrdiff_t(t * 3 + 3));
    p.indices = std::move(indices);
    return p;
}

// An empty scene with one material (index 0), single- or double-sided.
scene::Scene sceneWithMaterial(bool doubleSided, const std::string& name) {
    scene::Scene s;
    s.sourcePath = name;
    scene::Material m;
    m.doubleSided = doubleSided;
    s.materials.push_back(m);
    return s;
}

scene::Scene sceneOf(scene::Primitive p, bool doubleSided) {
    scene::Scene s = sceneWithMaterial(doubleSided, "test");
    p.material = 0;
    scene::addMesh(s, std::move(p));
    return s;
}

// A TriangleOrder from a permutation (position i -> primId perm[i]).
TriangleOrder orderOf(const scene::Primitive& p, const std::vector<uint32_t>& perm) {
    TriangleOrder o;
    o.primIdOf = perm;
    for (const uint32_t t : perm)
        for (int k = 0; k < 3; ++k) o.indices.push_back(p.indices[size_t(t) * 3 + size_t(k)]);
    return o;
}

// Mean distance between consecutive triangles' centroids along the order (or the
// primitive's own order where `order` is null).
double meanStep(const scene::Primitive& p, const TriangleOrder* order) {
    const uint32_t* idx = order ? order->indices.data() : p.indices.data();
    auto centroid = [&](size_t i) {
        return (glm::dvec3(p.positions[idx[i * 3]]) + glm::dvec3(p.positions[idx[i * 3 + 1]]) +
                glm::dvec3(p.positions[idx[i * 3 + 2]])) /
               3.0;
    };
    double sum = 0.0;
    for (size_t i = 1; i < p.triangleCount(); ++i) sum += glm::length(centroid(i) - centroid(i - 1));
    return sum / double(p.triangleCount() - 1);
}

// The share of clusters the cone test can use (normals within 90 degrees of their mean).
double cullableShare(const std::vector<ClusterBounds>& clusters) {
    size_t n = 0;
    for (const ClusterBounds& c : clusters) n += c.cullable;
    return double(n) / double(clusters.size());
}

TEST(TriangleOrder, IsAPermutationThatKeepsEveryTriangle) {
    std::vector<scene::Primitive> prims;
    prims.push_back(scene::makeSphere(120, 160));
    prims.push_back(shuffled(scene::makeHeightField(90, 70), 3));
    scene::Primitive broken = scene::makeGrid(30, 20);  // non-finite positions sort, not crash
    broken.positions[5] = glm::vec3(NAN, 0.0f, 0.0f);
    broken.positions[40] = glm::vec3(0.0f, INFINITY, 0.0f);
    broken.positions[41] = glm::vec3(-INFINITY, NAN, 1e38f);
    prims.push_back(broken);
    prims.push_back(scene::makeFan(100));  // all in one plane: no extent in z
    for (const scene::Primitive& p : prims) {
        const TriangleOrder o = spatialOrderOf(p);
        const uint32_t n = p.triangleCount();
        ASSERT_EQ(o.primIdOf.size(), n);
        ASSERT_EQ(o.indices.size(), p.indices.size());
        std::vector<uint32_t> sorted = o.primIdOf;
        std::sort(sorted.begin(), sorted.end());
        for (uint32_t i = 0; i < n; ++i) ASSERT_EQ(sorted[i], i);
        for (uint32_t i = 0; i < n; ++i)
            for (int k = 0; k < 3; ++k)
                ASSERT_EQ(o.indices[size_t(i) * 3 + size_t(k)], p.indices[size_t(o.primIdOf[i]) * 3 + size_t(k)]);
        // One order for any schedule (the pool builds the keys): the same again.
        EXPECT_EQ(spatialOrderOf(p).primIdOf, o.primIdOf);
    }
    // Small primitives keep their own order (at most one cluster: nothing to gain).
    scene::Primitive small = scene::makeGrid(8, 4);  // 64 triangles
    EXPECT_TRUE(spatialOrderOf(small).empty());
    small = scene::makeGrid(11, 3);  // 66
    EXPECT_FALSE(spatialOrderOf(small).empty());
    scene::Scene s = sceneOf(scene::makeCube(), false);
    scene::addMesh(s, scene::makeSphere(20, 20));
    const TriangleOrders all = spatialOrders(s, true);
    ASSERT_EQ(all.perPrimitive.size(), 2u);
    EXPECT_EQ(all.of(0), nullptr);
    ASSERT_NE(all.of(1), nullptr);
    EXPECT_EQ(all.of(1)->primIdOf.size(), s.primitives[1].triangleCount());
    EXPECT_EQ(all.of(7), nullptr);
}

// A mesh stored in random order: along the curve, consecutive triangles are neighbours and
// clusters are small patches, where in storage order they span the whole sphere; so the
// cluster test drops most of the far side with the order and almost nothing without it.
TEST(TriangleOrder, TurnsAShuffledMeshIntoCompactClusters) {
    const scene::Primitive sphere = shuffled(scene::makeSphere(250, 400), 11);  // 200k triangles
    const TriangleOrder o = spatialOrderOf(sphere);
    const double stepShuffled = meanStep(sphere, nullptr), stepOrdered = meanStep(sphere, &o);
    // A 200k-triangle unit sphere: neighbours about 0.01 apart, random pairs about 1.3.
    EXPECT_GT(stepShuffled, 1.0);
    EXPECT_LT(stepOrdered, 0.05);
    const double shareShuffled = cullableShare(clusterBoundsOf(sphere)),
                 shareOrdered = cullableShare(clusterBoundsOf(sphere, &o));
    EXPECT_LT(shareShuffled, 0.01);
    EXPECT_GT(shareOrdered, 0.95);

    const scene::Scene s = sceneOf(sphere, false);
    const CameraSetup camera = test::lookingAt({0.0, 0.4, 3.0}, {0.0, 0.0, 0.0}, 1920, 1080);
    RenderOptions options;
    VisibilityBuffer with, without;
    FrameStats ordered, plain;
    Renderer(s, options).rasterize(camera, with, &ordered);
    options.spatialOrder = false;
    Renderer(s, options).rasterize(camera, without, &plain);
    ASSERT_NE(spatialOrders(s).of(0), nullptr);  // the default takes the curve here
    test::expectSameBuffers(with, without, "shuffled sphere");
    const double n = double(plain.frontEnd.trianglesIn);
    EXPECT_GT(double(ordered.frontEnd.clusterCulled), 0.4 * n);
    EXPECT_LT(double(plain.frontEnd.clusterCulled), 0.01 * n);
    // Culled whole or one by one, the same triangles reach setup.
    EXPECT_EQ(ordered.frontEnd.setupTriangles, plain.frontEnd.setupTriangles);
    EXPECT_EQ(ordered.frontEnd.pixelFragments, plain.frontEnd.pixelFragments);
}

// The default takes the curve only where it narrows the runs of 64 triangles (clusters)
// kMinSpreadGain times: on a scanned mesh and a shuffled one, not on meshes stored row by
// row; `always` takes it everywhere.
TEST(TriangleOrder, TakesTheCurveWhereTheStoredOrderIsIncoherent) {
    const scene::Scene bunny =
        scene::loadGltf(std::string(TESSERA_SHARED_DIR) + "/scenes/StanfordBunny/stanford-bunny.glb");
    const scene::Scene rows = scene::makeBuiltinScene("heightfield:200000");
    const scene::Scene sphere = sceneOf(scene::makeSphere(100, 150), false);
    const scene::Scene mixed = sceneOf(shuffled(scene::makeSphere(100, 150), 2), false);
    auto gain = [](const scene::Scene& s) {
        const scene::Primitive& p = s.primitives[0];
        return runSpread(p, p.indices.data()) / runSpread(p, spatialOrderOf(p).indices.data());
    };
    EXPECT_GT(gain(bunny), kMinSpreadGain);
    EXPECT_GT(gain(mixed), kMinSpreadGain);
    EXPECT_LT(gain(rows), kMinSpreadGain);
    EXPECT_GT(gain(rows), 1.0);  // the curve is still tighter, just not enough
    EXPECT_LT(gain(sphere), kMinSpreadGain);
    EXPECT_NE(spatialOrders(bunny).of(0), nullptr);
    EXPECT_NE(spatialOrders(mixed).of(0), nullptr);
    EXPECT_EQ(spatialOrders(rows).of(0), nullptr);
    EXPECT_EQ(spatialOrders(sphere).of(0), nullptr);
    EXPECT_NE(spatialOrders(rows, true).of(0), nullptr);
    // The spread itself: one run of a unit right triangle's 64 copies spans the diagonal.
    scene::Primitive one;
    one.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
    for (int i = 0; i < 64; ++i) one.indices.insert(one.indices.end(), {0u, 1u, 2u});
    EXPECT_DOUBLE_EQ(runSpread(one, one.indices.data()), std::sqrt(2.0));
}

// Front end and raster of one scene with the given order (null: the scene's own), every
// bin rasterized with `kernels`.
VisibilityBuffer rasterizeInOrder(const scene::Scene& s, const CameraSetup& camera, const KernelTable& kernels,
                                  const TriangleOrders* order, FrontEndStats* stats) {
    const FrameGeometry g = transformVertices(s, camera, &kernels);
    FrontEndScratch scratch;
    BinGrid grid;
    FrontEndOptions options;
    options.order = order;
    runFrontEnd(s, g, kDefaultBinSize, scratch, grid, stats, &kernels, nullptr, options);
    VisibilityBuffer vb;
    vb.resize(camera.width, camera.height);
    vb.clear();
    RasterScratch rs;
    for (size_t b = 0; b < grid.binCount(); ++b) rasterBin(kernels, grid, b, vb, rs);
    return vb;
}

// Three grids side by side, of large, middling and sub-pixel triangles (tile path, small-
// triangle path, pixel fragments), every triangle twice: each covered pixel is an exact tie
// of copies 2k and 2k + 1, which the contract gives to 2k. Walked backwards (2k + 1 first:
// a rule that kept the first arrival would give every pixel to the odd copy) and shuffled,
// single-sided from the front and double-sided from either side (back faces deferred), on
// every ISA: the buffer of the scene's own order, and even primIds only.
TEST(TriangleOrder, ExactTiesGoToTheLowerPrimIdInAnyWalkOrder) {
    for (const bool doubleSided : {false, true}) {
        scene::Scene s = sceneWithMaterial(doubleSided, doubleSided ? "double-sided grids" : "single-sided grids");
        const int cells[] = {4, 50, 400};
        for (int i = 0; i < 3; ++i) {
            scene::Primitive p = doubled(scene::makeGrid(cells[i], cells[i], 0.3f, uint32_t(7 + i)));
            p.material = 0;
            scene::addMesh(s, std::move(p), glm::translate(glm::dmat4(1.0), glm::dvec3(1.1 * i, 0.0, 0.0)));
        }
        TriangleOrders backwards, mixed;
        for (const scene::Primitive& p : s.primitives) {
            std::vector<uint32_t> perm(p.triangleCount());
            std::iota(perm.rbegin(), perm.rend(), 0u);
            backwards.perPrimitive.push_back(orderOf(p, perm));
            std::shuffle(perm.begin(), perm.end(), std::mt19937(perm.size()));
            mixed.perPrimitive.push_back(orderOf(p, perm));
        }
        std::vector<double> sides = {2.6};
        if (doubleSided) sides.push_back(-2.6);
        for (const double z : sides) {
            const CameraSetup camera = test::lookingAt({1.6, 0.55, z}, {1.6, 0.5, 0.0}, 400, 200);
            for (const Isa isa : test::runnableIsas()) {
                const KernelTable& kernels = selectKernels(isa);
                const std::string what = s.sourcePath + " z " + std::to_string(z) + " " + isaName(isa);
                FrontEndStats own, back;
                const VisibilityBuffer want = rasterizeInOrder(s, camera, kernels, nullptr, &own);
                const VisibilityBuffer gotBack = rasterizeInOrder(s, camera, kernels, &backwards, &back);
                test::expectSameBuffers(gotBack, want, what + " backwards");
                test::expectSameBuffers(rasterizeInOrder(s, camera, kernels, &mixed, nullptr), want, what + " shuffled");
                size_t covered = 0, odd = 0;
                for (size_t i = 0; i < want.instId.size(); ++i) {
                    if (want.instId[i] == kNoId) continue;
                    ++covered;
                    odd += want.primId[i] & 1u;
                }
                EXPECT_EQ(odd, 0u) << what;
                EXPECT_GT(covered, size_t(400 * 200 / 5)) << what;
                // Every path was taken: records, fragments and (from behind) deferred back faces.
                EXPECT_GT(back.setupTriangles, 0u) << what;
                EXPECT_GT(back.pixelFragments, 0u) << what;
                if (z < 0.0) {
                    EXPECT_GT(back.deferredEntries, 0u) << what;
                }
                EXPECT_EQ(back.setupTriangles, own.setupTriangles) << what;
            }
        }
    }
}

// Cameras at a few distances (in bounding radii) and directions around the scene.
std::vector<CameraSetup> camerasAround(const scene::Scene& s, int width, int height) {
    const scene::Bounds b = scene::sceneBounds(s);
    const glm::dvec3 lo(b.min), hi(b.max), centre = (lo + hi) * 0.5;
    const double radius = std::max(glm::length(hi - lo) * 0.5, 1e-6);
    std::vector<CameraSetup> out;
    const double distances[] = {0.3, 1.4, 4.0, 60.0};
    for (int i = 0; i < 4; ++i) {
        const glm::dvec3 dir = glm::normalize(glm::dvec3(0.5 - 0.4 * i, 0.35, i % 2 ? -1.0 : 1.0));
        out.push_back(test::lookingAt(centre + dir * distances[i] * radius, centre, width, height, 1e-3 * radius));
    }
    return out;
}

// The whole renderer, with the order forced on and off: the same visibility buffer (ids
// and depth bits) on every ISA, from inside the bounds (near-plane clipping) to far away
// (triangles far below a pixel), on 1 and 2 threads, on the Stanford bunny, MetalRough's
// double-sided spheres, a shuffled sphere and the height field.
TEST(TriangleOrder, RendererGivesTheSameVisibilityBufferWithAndWithout) {
    std::vector<scene::Scene> scenes;
    scenes.push_back(scene::loadGltf(std::string(TESSERA_SHARED_DIR) + "/scenes/StanfordBunny/stanford-bunny.glb"));
    scenes.push_back(scene::loadGltf(std::string(TESSERA_SHARED_DIR) +
                                     "/scenes/MetalRoughSpheresNoTextures/MetalRoughSpheresNoTextures.glb"));
    scenes.push_back(sceneOf(shuffled(scene::makeSphere(100, 150), 5), true));
    scenes.push_back(scene::makeBuiltinScene("heightfield:200000"));
    for (const scene::Scene& s : scenes) {
        const std::vector<CameraSetup> cameras = camerasAround(s, 320, 180);
        for (const Isa isa : test::runnableIsas()) {
            RenderOptions options;
            options.isa = isa;
            options.spatialOrder = false;
            std::vector<VisibilityBuffer> want(cameras.size());
            Renderer plain(s, options);
            for (size_t c = 0; c < cameras.size(); ++c) plain.rasterize(cameras[c], want[c]);
            options.spatialOrder = true;
            for (const int threads : {1, 2}) {
                options.threads = threads;
                Renderer ordered(s, options);
                for (size_t c = 0; c < cameras.size(); ++c) {
                    VisibilityBuffer got;
                    ordered.rasterize(cameras[c], got);
                    test::expectSameBuffers(got, want[c], s.sourcePath + " camera " + std::to_string(c) + " " +
                                                        isaName(isa) + " threads " + std::to_string(threads));
                }
            }
        }
    }
}

// A shuffled sphere (walked along the curve) with every attribute array, each vertex's
// values its own, and a vertex no triangle uses.
scene::Scene sceneWithEveryAttribute() {
    scene::Primitive p = shuffled(scene::makeSphere(100, 150), 2);
    const size_t n = p.positions.size();
    p.normals.resize(n);
    p.uv0.resize(n);
    p.uv1.resize(n);
    p.colors.resize(n);
    for (size_t v = 0; v < n; ++v) {
        const float f = float(v);
        p.normals[v] = {f, -f, 0.5f * f};
        p.uv0[v] = {f, 1.0f / (f + 1.0f)};
        p.uv1[v] = {-f, f * f};
        p.colors[v] = {f, 2.0f * f, 3.0f * f, 1.0f};
    }
    p.positions.push_back({0.0f, 0.0f, 0.0f});  // unused
    p.normals.push_back({1.0f, 0.0f, 0.0f});
    p.uv0.push_back({0.25f, 0.5f});
    p.uv1.push_back({0.75f, 0.5f});
    p.colors.push_back({1.0f, 0.0f, 1.0f, 1.0f});
    return sceneOf(std::move(p), false);
}

TEST(TriangleOrder, VerticesAlongTheWalkKeepEveryTrianglesValues) {
    const scene::Scene before = sceneWithEveryAttribute();
    ASSERT_NE(spatialOrders(before).of(0), nullptr);
    scene::Scene after = before;
    orderVerticesAlongWalks(after);
    const scene::Primitive &a = before.primitives[0], &b = after.primitives[0];
    ASSERT_EQ(b.positions.size(), a.positions.size());
    ASSERT_EQ(b.indices.size(), a.indices.size());
    EXPECT_NE(b.indices, a.indices);  // renumbered
    // Each triangle (primId) keeps its vertices, in their order, with all their values.
    const auto same = [](const auto& x, const auto& y) { return std::memcmp(&x, &y, sizeof(x)) == 0; };
    for (size_t i = 0; i < a.indices.size(); ++i) {
        const uint32_t va = a.indices[i], vb = b.indices[i];
        ASSERT_TRUE(same(a.positions[va], b.positions[vb])) << i;
        ASSERT_TRUE(same(a.normals[va], b.normals[vb])) << i;
        ASSERT_TRUE(same(a.uv0[va], b.uv0[vb])) << i;
        ASSERT_TRUE(same(a.uv1[va], b.uv1[vb])) << i;
        ASSERT_TRUE(same(a.colors[va], b.colors[vb])) << i;
    }
    // The walk (the same triangles in the same order) now reaches vertices 0, 1, 2, ... in
    // turn; the unused vertex comes last, its values kept.
    const TriangleOrders walk = spatialOrders(after);
    ASSERT_NE(walk.of(0), nullptr);
    EXPECT_EQ(walk.of(0)->primIdOf, spatialOrders(before).of(0)->primIdOf);
    uint32_t next = 0;
    std::vector<bool> seen(b.positions.size(), false);
    for (const uint32_t v : walk.of(0)->indices) {
        if (seen[v]) continue;
        ASSERT_EQ(v, next) << "the walk's vertex " << next << " is numbered " << v;
        seen[v] = true;
        ++next;
    }
    EXPECT_EQ(next, b.positions.size() - 1);
    EXPECT_TRUE(same(b.positions.back(), a.positions.back()));
    EXPECT_TRUE(same(b.colors.back(), a.colors.back()));
}

TEST(TriangleOrder, VerticesStayWhereTheStoredOrderIsWalkedOrTheMeshIsBroken) {
    // Walked as stored: no renumbering.
    for (const scene::Scene& s : {sceneOf(scene::makeSphere(100, 150), false), scene::makeBuiltinScene("heightfield:20000")}) {
        scene::Scene after = s;
        orderVerticesAlongWalks(after);
        EXPECT_EQ(after.primitives[0].indices, s.primitives[0].indices) << s.sourcePath;
        EXPECT_EQ(after.primitives[0].positions, s.primitives[0].positions) << s.sourcePath;
    }
    // An index out of range, or an attribute array not one a vertex: left alone, no crash.
    scene::Scene outOfRange = sceneWithEveryAttribute();
    outOfRange.primitives[0].indices[4] = uint32_t(outOfRange.primitives[0].positions.size());
    scene::Scene shortArray = sceneWithEveryAttribute();
    shortArray.primitives[0].uv1.pop_back();
    for (const scene::Scene& s : {outOfRange, shortArray}) {
        scene::Scene after = s;
        orderVerticesAlongWalks(after);
        EXPECT_EQ(after.primitives[0].indices, s.primitives[0].indices);
        EXPECT_EQ(after.primitives[0].uv1, s.primitives[0].uv1);
    }
}

// The renderer's buffer and shaded targets, bit for bit, with the vertices as stored and
// renumbered along the walk: the bunny (a scan) and the shuffled sphere with colours and uv.
TEST(TriangleOrder, VerticesAlongTheWalkGiveTheSameImages) {
    std::vector<scene::Scene> scenes;
    scenes.push_back(scene::loadGltf(std::string(TESSERA_SHARED_DIR) + "/scenes/StanfordBunny/stanford-bunny.glb"));
    scenes.push_back(sceneWithEveryAttribute());
    for (const scene::Scene& s : scenes) {
        scene::Scene renumbered = s;
        orderVerticesAlongWalks(renumbered);
        ASSERT_NE(renumbered.primitives[0].indices, s.primitives[0].indices) << s.sourcePath;
        for (const CameraSetup& camera : camerasAround(s, 320, 180)) {
            for (const Isa isa : test::runnableIsas()) {
                RenderOptions options;
                options.isa = isa;
                VisibilityBuffer want, got;
                FrameTargets wantTargets, gotTargets;
                Renderer(s, options).render(camera, want, wantTargets);
                Renderer(renumbered, options).render(camera, got, gotTargets);
                const std::string what = s.sourcePath + " " + isaName(isa);
                test::expectSameBuffers(got, want, what);
                ASSERT_EQ(gotTargets.rgba.size(), wantTargets.rgba.size());
                EXPECT_EQ(std::memcmp(gotTargets.rgba.data(), wantTargets.rgba.data(),
                                      wantTargets.rgba.size() * sizeof(float)),
                          0)
                    << what;
            }
        }
    }
}

}  // namespace
}  // namespace tessera
