// SPDX-License-Identifier: Apache-2.0
//
// renderer_test.cpp — what a Renderer builds once per scene (renderer.h RenderOptions):
// a one-frame renderer (tessera render) skips the spatial order and the cluster bounds
// unless forced, and draws the same image, bit for bit, as a renderer of many frames.
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "core/renderer.h"
#include "scene/gltf_loader.h"
#include "support/raster_support.h"

namespace tessera {
namespace {

TEST(Renderer, OneFrameBuildsOnlyWhatPaysInOneFrameAndDrawsTheSameImage) {
    // The bunny: a scanned mesh (the default walks it along the curve) and single-sided
    // (whole back-facing clusters are dropped), so both structures are in use by default.
    const scene::Scene bunny =
        scene::loadGltf(std::string(TESSERA_SHARED_DIR) + "/scenes/StanfordBunny/stanford-bunny.glb");
    const CameraSetup camera = resolveCamera(bunny, CameraFlags{}, 640, 360);  // the contract's default

    RenderOptions many;
    Renderer manyFrames(bunny, many);
    VisibilityBuffer vbMany;
    vbMany.keepDepthKey = true;
    FrameTargets targetsMany;
    FrameStats statsMany;
    manyFrames.render(camera, vbMany, targetsMany, &statsMany);
    ASSERT_NE(manyFrames.triangleOrders().of(0), nullptr);
    ASSERT_TRUE(manyFrames.culls());
    ASSERT_GT(statsMany.frontEnd.clusterCulled, 0u);

    RenderOptions one;
    one.oneFrame = true;
    Renderer oneFrame(bunny, one);
    EXPECT_EQ(oneFrame.triangleOrders().of(0), nullptr);
    EXPECT_FALSE(oneFrame.culls());
    VisibilityBuffer vbOne;
    vbOne.keepDepthKey = true;
    FrameTargets targetsOne;
    FrameStats statsOne;
    oneFrame.render(camera, vbOne, targetsOne, &statsOne);
    EXPECT_EQ(statsOne.frontEnd.clusterCulled, 0u);
    // Culled whole or one by one, walked in either order: the same triangles reach setup.
    EXPECT_EQ(statsOne.frontEnd.setupTriangles, statsMany.frontEnd.setupTriangles);
    test::expectSameBuffers(vbOne, vbMany, "bunny, one frame against many");
    ASSERT_EQ(targetsOne.rgba.size(), targetsMany.rgba.size());
    EXPECT_EQ(std::memcmp(targetsOne.rgba.data(), targetsMany.rgba.data(), targetsOne.rgba.size() * sizeof(float)),
              0);

    // Forced, a one-frame renderer builds them after all.
    one.spatialOrder = true;
    one.clusterCulling = true;
    const Renderer forced(bunny, one);
    EXPECT_NE(forced.triangleOrders().of(0), nullptr);
    EXPECT_TRUE(forced.culls());
}

}  // namespace
}  // namespace tessera
