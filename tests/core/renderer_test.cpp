// SPDX-License-Identifier: Apache-2.0
//
// renderer_test.cpp — what a Renderer builds once per scene (renderer.h RenderOptions):
// a one-frame renderer (tessera render) skips the spatial order and the cluster bounds
// unless forced, and draws the same image, bit for bit, as a renderer of many frames.
#include <cstring>
#include <string>
#include <utility>

#include <gtest/gtest.h>

#include "core/renderer.h"
#include "scene/gltf_loader.h"
#include "scene/procedural.h"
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

// Fills every element of the buffer and targets with one bit pattern (a NaN's, for floats):
// what a reused allocation may hold, now that resize() does not zero (frame_memory.h).
template <class V>
void fillWithSentinel(V& v) {
    static_assert(sizeof(v[0]) == 4 || sizeof(v[0]) == 8);
    std::memset(v.data(), 0x7F, v.size() * sizeof(v[0]));
}

template <class V>
bool holdsSentinel(const V& v) {
    auto pattern = v[0];
    std::memset(&pattern, 0x7F, sizeof pattern);
    for (const auto& e : v)
        if (std::memcmp(&e, &pattern, sizeof e) == 0) return true;
    return false;
}

// Every frame writes every element of the visibility buffer and of every target, AOVs too,
// on empty bins, partial bins at odd sizes and covered ones: rendered into buffers full of
// a sentinel, the frame holds none of it and is bit for bit the frame rendered into fresh
// ones; so is a ray-cast buffer's shading (shadeFrame).
TEST(Renderer, EveryFrameWritesEveryElementOfItsTargets) {
    const scene::Scene bunny =
        scene::loadGltf(std::string(TESSERA_SHARED_DIR) + "/scenes/StanfordBunny/stanford-bunny.glb");
    const scene::Scene demo = scene::makeBuiltinScene("demo");
    RenderOptions options;
    options.normalLayer = options.albedoLayer = true;
    for (const scene::Scene* s : {&bunny, &demo})
        for (const auto& [w, h] : {std::pair{517, 301}, std::pair{640, 360}}) {
            const CameraSetup camera = resolveCamera(*s, CameraFlags{}, w, h);
            Renderer renderer(*s, options);
            VisibilityBuffer fresh;
            fresh.keepDepthKey = true;
            FrameTargets freshTargets;
            renderer.render(camera, fresh, freshTargets);

            VisibilityBuffer vb;
            vb.keepDepthKey = true;
            vb.resize(w, h, true);
            FrameTargets targets;
            targets.resize(w, h, true, true);
            fillWithSentinel(vb.depthKey);
            fillWithSentinel(vb.instId);
            fillWithSentinel(vb.primId);
            fillWithSentinel(targets.rgba);
            fillWithSentinel(targets.z);
            fillWithSentinel(targets.normal);
            fillWithSentinel(targets.albedo);
            renderer.render(camera, vb, targets);
            const std::string what = s->sourcePath + " " + std::to_string(w) + "x" + std::to_string(h);
            EXPECT_FALSE(holdsSentinel(vb.depthKey) || holdsSentinel(vb.instId) || holdsSentinel(vb.primId)) << what;
            EXPECT_FALSE(holdsSentinel(targets.rgba) || holdsSentinel(targets.z) || holdsSentinel(targets.normal) ||
                         holdsSentinel(targets.albedo))
                << what;
            test::expectSameBuffers(vb, fresh, what);
            EXPECT_EQ(std::memcmp(targets.rgba.data(), freshTargets.rgba.data(), targets.rgba.size() * 4), 0) << what;
            EXPECT_EQ(std::memcmp(targets.normal.data(), freshTargets.normal.data(), targets.normal.size() * 4), 0)
                << what;

            // Shading alone, over the buffer just drawn.
            FrameTargets shaded;
            shaded.resize(w, h, true, true);
            fillWithSentinel(shaded.rgba);
            fillWithSentinel(shaded.z);
            fillWithSentinel(shaded.normal);
            fillWithSentinel(shaded.albedo);
            shadeFrame(*s, renderer.geometry(), vb, shaded);
            EXPECT_FALSE(holdsSentinel(shaded.rgba) || holdsSentinel(shaded.z) || holdsSentinel(shaded.normal) ||
                         holdsSentinel(shaded.albedo))
                << what;
            EXPECT_EQ(std::memcmp(shaded.albedo.data(), freshTargets.albedo.data(), shaded.albedo.size() * 4), 0)
                << what;
        }
}

}  // namespace
}  // namespace tessera
