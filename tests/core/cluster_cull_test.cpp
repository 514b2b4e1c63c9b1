// SPDX-License-Identifier: Apache-2.0
//
// cluster_cull_test.cpp — tests core/cluster_cull.cpp. The reference is the per-triangle
// facing rule on the snapped vertices (facing.h, exact in int64): over many cameras, from
// inside the near plane to a million metres away, on meshes under mirroring, non-uniform
// scale and large offsets, every triangle of every cluster the test drops must be one the
// rule drops too. The front end must give the same records and bins with and without the
// clusters, the renderer the same visibility buffer, and the test must drop the clusters it
// is there for (most of a sphere's far side at 1080p) while refusing those that snapping could
// turn (triangles far below a pixel).
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>
#include <glm/gtc/matrix_transform.hpp>

#include "core/clip.h"
#include "core/cluster_cull.h"
#include "core/facing.h"
#include "core/front_end.h"
#include "core/renderer.h"
#include "scene/extreme_scenes.h"
#include "scene/gltf_loader.h"
#include "scene/procedural.h"
#include "support/camera_support.h"
#include "support/raster_support.h"

namespace tessera {
namespace {

// Cameras around the scene's bounds: directions on a spiral, distances from inside the
// bounds (the near plane crosses the mesh) to 1e5 radii (triangles far below a subpixel).
std::vector<CameraSetup> orbit(const scene::Scene& s, int count) {
    const scene::Bounds b = scene::sceneBounds(s);
    const glm::dvec3 lo(b.min), hi(b.max);
    const glm::dvec3 centre = (lo + hi) * 0.5;
    const double radius = std::max(glm::length(hi - lo) * 0.5, 1e-6);
    const double distances[] = {0.3, 1.05, 1.6, 3.0, 12.0, 200.0, 1e5};
    const int sizes[][2] = {{1920, 1080}, {517, 301}, {64, 48}};
    std::vector<CameraSetup> out;
    for (int i = 0; i < count; ++i) {
        const double t = (i + 0.5) / count, phi = std::acos(1.0 - 2.0 * t), theta = 2.399963 * i;
        const glm::dvec3 dir(std::sin(phi) * std::cos(theta), std::cos(phi), std::sin(phi) * std::sin(theta));
        const double d = distances[i % 7] * radius;
        const int* wh = sizes[i % 3];
        // Look a little off centre, so that the mesh also crosses the screen's edges.
        const glm::dvec3 target = centre + glm::dvec3(0.3, -0.2, 0.1) * radius * double(i % 2);
        out.push_back(test::lookingAt(centre + dir * d, target, wh[0], wh[1], std::min(0.01, d * 0.01)));
    }
    return out;
}

struct CullCount {
    size_t clusters = 0, culled = 0, trianglesChecked = 0;
    size_t allDropped = 0;  // clusters whose every triangle the rule drops (culled or not)
};

// For every cluster the test drops: every triangle has a repeated vertex, lies beyond one
// frustum plane, or faces back (or is degenerate) after snapping. Returns the counts.
CullCount checkCulledClustersAreDropped(const scene::Scene& s, const CameraSetup& camera) {
    const FrameGeometry g = transformVertices(s, camera);
    const ClusterCulling culling = buildClusterCulling(s);
    CullCount n;
    for (size_t d = 0; d < s.draws.size(); ++d) {
        const scene::Draw& draw = s.draws[d];
        const scene::Primitive& prim = s.primitives[draw.primitive];
        const auto& clusters = culling.perPrimitive[draw.primitive];
        const ClusterCullFrame frame = clusterCullFrame(camera, g.matrices, draw, s.materialOf(draw).doubleSided);
        for (size_t c = 0; c < clusters.size(); ++c) {
            ++n.clusters;
            const bool culled = clusterIsBackFacing(clusters[c], frame);
            n.culled += culled;
            const uint32_t first = uint32_t(c) * kClusterTriangles;
            const uint32_t end = std::min(prim.triangleCount(), first + kClusterTriangles);
            bool allDropped = true;
            for (uint32_t t = first; t < end; ++t) {
                const uint32_t* idx = &prim.indices[size_t(t) * 3];
                if (idx[0] == idx[1] || idx[1] == idx[2] || idx[0] == idx[2]) continue;
                const uint32_t* oc = g.outcode[d].data();
                if (oc[idx[0]] & oc[idx[1]] & oc[idx[2]] & kRejectMask) continue;
                n.trianglesChecked += culled;
                const Facing f = vertexFacing(idx, g.posClip[d].data(), g.snapped[d].data(), oc, camera.width,
                                              camera.height, draw.mirrored);
                if (f != Facing::Front) continue;
                allDropped = false;
                if (culled)
                    ADD_FAILURE() << s.sourcePath << " draw " << d << " triangle " << t << " culled but front-facing, eye "
                                  << camera.eye.x << "," << camera.eye.y << "," << camera.eye.z << " " << camera.width
                                  << "x" << camera.height;
            }
            n.allDropped += allDropped;
        }
    }
    return n;
}

// The sphere, with its draw's world matrix replaced (mirrored where det < 0).
scene::Scene sphereUnder(const glm::dmat4& world, int triangles) {
    scene::Scene s = scene::makeBuiltinScene("sphere:" + std::to_string(triangles));
    for (scene::Draw& d : s.draws) {
        d.world = world * d.world;
        d.mirrored = glm::determinant(glm::dmat3(d.world)) < 0.0;
    }
    return s;
}

std::vector<scene::Scene> cullScenes() {
    std::vector<scene::Scene> scenes;
    scenes.push_back(scene::makeBuiltinScene("sphere:200000"));
    scenes.push_back(sphereUnder(glm::scale(glm::dmat4(1.0), glm::dvec3(-1.0, 1.0, 1.0)), 20000));
    scenes.push_back(sphereUnder(glm::rotate(glm::scale(glm::dmat4(1.0), glm::dvec3(3.0, 0.2, 1.0)), 0.7,
                                             glm::dvec3(0.3, 1.0, -0.2)),
                                 20000));
    scenes.push_back(sphereUnder(glm::translate(glm::dmat4(1.0), glm::dvec3(1e6, -2e5, 3e5)), 20000));
    scenes.push_back(scene::loadGltf(std::string(TESSERA_SHARED_DIR) + "/scenes/StanfordBunny/stanford-bunny.glb"));
    std::vector<bool> insideOut;
    scenes.push_back(scene::extreme::makeMirroredInstancesScene(&insideOut));
    scenes.push_back(scene::extreme::makeOffsetScene(1e6, false));
    scenes.push_back(scene::extreme::makeOffsetScene(1e6, true));
    return scenes;
}

TEST(ClusterCull, EveryTriangleOfADroppedClusterIsDroppedByTheFacingRule) {
    size_t culled = 0, checked = 0;
    for (const scene::Scene& s : cullScenes())
        for (const CameraSetup& camera : orbit(s, 42)) {
            const CullCount n = checkCulledClustersAreDropped(s, camera);
            culled += n.culled;
            checked += n.trianglesChecked;
        }
    // Not vacuous: the test dropped clusters, and the rule was asked about their triangles.
    EXPECT_GT(culled, 1000u);
    EXPECT_GT(checked, 50000u);
}

// The sphere's far side at 1080p (triangles of a few pixels) is dropped, most of it; the
// same sphere 1e5 radii away (every triangle far below a subpixel, so snapping decides its
// facing) is never dropped.
TEST(ClusterCull, DropsTheFarSideOfADenseSphereButNothingSnappingCouldTurn) {
    const scene::Scene s = scene::makeBuiltinScene("sphere:200000");
    const CameraSetup close = test::lookingAt({0.0, 0.4, 3.0}, {0.0, 0.0, 0.0}, 1920, 1080);
    const CullCount near = checkCulledClustersAreDropped(s, close);
    // About two thirds of the sphere faces away from 3 radii; the cone test gives up only
    // near the silhouette, where a cluster's normals straddle it.
    EXPECT_GT(double(near.allDropped), 0.5 * double(near.clusters));
    EXPECT_LE(near.culled, near.allDropped);
    EXPECT_GT(double(near.culled), 0.9 * double(near.allDropped));
    const CameraSetup far = test::lookingAt({0.0, 0.4e5, 3e5}, {0.0, 0.0, 0.0}, 1920, 1080, 1.0);
    EXPECT_EQ(checkCulledClustersAreDropped(s, far).culled, 0u);
}

// A cluster with a zero-area triangle of three distinct vertices is never dropped (it may
// snap to either facing); nor are double-sided draws or orthographic cameras tested.
TEST(ClusterCull, RefusesWhatItCannotBound) {
    scene::Primitive p;
    p.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {2, 0, 0}};
    p.indices = {0, 1, 2, 0, 1, 3};  // the second is collinear
    const std::vector<ClusterBounds> b = clusterBoundsOf(p);
    ASSERT_EQ(b.size(), 1u);
    EXPECT_FALSE(b[0].cullable);
    p.indices = {0, 1, 2, 0, 0, 3};  // a repeated vertex is always dropped: no obstacle
    EXPECT_TRUE(clusterBoundsOf(p)[0].cullable);

    const scene::Scene s = scene::makeBuiltinScene("sphere:2000");
    CameraSetup camera = test::lookingAt({0.0, 0.0, 3.0}, {0.0, 0.0, 0.0}, 640, 480);
    const CameraMatrices m = cameraMatrices(camera);
    EXPECT_TRUE(clusterCullFrame(camera, m, s.draws[0], false).enabled);
    EXPECT_FALSE(clusterCullFrame(camera, m, s.draws[0], true).enabled);
    camera.projection = scene::Projection::Orthographic;
    EXPECT_FALSE(clusterCullFrame(camera, cameraMatrices(camera), s.draws[0], false).enabled);
}

TEST(ClusterCull, FrontEndGivesTheSameRecordsAndBinsWithAndWithoutClusters) {
    uint64_t fragmentsSeen = 0;
    for (const scene::Scene& s : cullScenes()) {
        const ClusterCulling culling = buildClusterCulling(s);
        for (const CameraSetup& camera : orbit(s, 7)) {
            const FrameGeometry g = transformVertices(s, camera);
            FrontEndScratch plainScratch, clusterScratch;
            BinGrid plainGrid, clusterGrid;
            FrontEndStats plain, clustered;
            runFrontEnd(s, g, kDefaultBinSize, plainScratch, plainGrid, &plain);
            runFrontEnd(s, g, kDefaultBinSize, clusterScratch, clusterGrid, &clustered, nullptr, &culling);
            EXPECT_EQ(plain.clusterCulled, 0u);
            EXPECT_EQ(clustered.setupTriangles, plain.setupTriangles) << s.sourcePath;
            EXPECT_EQ(clustered.binEntries, plain.binEntries) << s.sourcePath;
            EXPECT_EQ(clustered.pixelFragments, plain.pixelFragments) << s.sourcePath;
            fragmentsSeen += plain.pixelFragments;
            // Every dropped triangle is accounted for: the cluster counter takes over back faces
            // (and the few repeated, outside or refused ones among them).
            EXPECT_LE(clustered.culledBackFace + clustered.clusterCulled,
                      plain.culledBackFace + plain.refusedBeyondLimit + plain.trianglesIn);
            ASSERT_EQ(clusterScratch.setup.size(), plainScratch.setup.size());
            for (size_t c = 0; c < plainScratch.setup.size(); ++c) {
                const SetupRecords &a = plainScratch.setup[c], &b = clusterScratch.setup[c];
                ASSERT_EQ(a.size(), b.size()) << s.sourcePath << " chunk " << c;
                if (!a.empty()) {  // (memcmp of null pointers is undefined, even for 0 bytes)
                    EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(SetupTriangle)), 0)
                        << s.sourcePath << " chunk " << c;
                }
                const PixelFragments &fa = plainScratch.fragments[c], &fb = clusterScratch.fragments[c];
                ASSERT_EQ(fa.size(), fb.size()) << s.sourcePath << " chunk " << c;
                if (!fa.empty()) {
                    EXPECT_EQ(std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(PixelFragment)), 0)
                        << s.sourcePath << " chunk " << c;
                }
            }
            ASSERT_EQ(plainGrid.lists.size(), clusterGrid.lists.size());
            for (size_t bin = 0; bin < plainGrid.lists.size(); ++bin) {
                const auto &a = plainGrid.lists[bin], &b = clusterGrid.lists[bin];
                ASSERT_EQ(a.size(), b.size()) << s.sourcePath << " bin " << bin;
                for (size_t k = 0; k < a.size(); ++k) {
                    EXPECT_EQ(a[k]->instId, b[k]->instId);
                    EXPECT_EQ(a[k]->primId, b[k]->primId);
                }
                const std::vector<PixelFragment> fa = test::binFragments(plainGrid, bin),
                                                 fb = test::binFragments(clusterGrid, bin);
                ASSERT_EQ(fa.size(), fb.size()) << s.sourcePath << " bin " << bin;
                if (!fa.empty()) {
                    EXPECT_EQ(std::memcmp(fa.data(), fb.data(), fa.size() * sizeof(PixelFragment)), 0);
                }
            }
        }
    }
    EXPECT_GT(fragmentsSeen, 0u);  // the comparison above covered fragments too
}

TEST(ClusterCull, RendererGivesTheSameVisibilityBufferWithAndWithout) {
    for (const scene::Scene& s : cullScenes()) {
        for (const CameraSetup& camera : orbit(s, 3)) {
            VisibilityBuffer with, without;
            RenderOptions o;
            Renderer(s, o).rasterize(camera, with);
            o.clusterCulling = false;
            Renderer(s, o).rasterize(camera, without);
            EXPECT_EQ(with.instId, without.instId) << s.sourcePath;
            EXPECT_EQ(with.primId, without.primId) << s.sourcePath;
            EXPECT_EQ(std::memcmp(with.depthKey.data(), without.depthKey.data(), with.depthKey.size() * sizeof(double)), 0)
                << s.sourcePath;
        }
    }
}

}  // namespace
}  // namespace tessera
