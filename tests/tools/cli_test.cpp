// SPDX-License-Identifier: Apache-2.0
//
// cli_test.cpp — tests tools/cli.cpp's scene loading: the scenes of the commands that draw
// many frames (bench, peer_compare) come with their vertices along the front end's walk
// (core/triangle_order.h orderVerticesAlongWalks), the others as stored.
#include "tools/cli.h"

#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/triangle_order.h"
#include "scene/gltf_loader.h"

namespace tessera::tools {
namespace {

TEST(Cli, ScenesForManyFramesComeWithTheirVerticesAlongTheWalk) {
    const std::string bunny = std::string(TESSERA_SHARED_DIR) + "/scenes/StanfordBunny/stanford-bunny.glb";
    const scene::Scene stored = scene::loadGltf(bunny);
    const scene::Scene asStored = loadSceneArgument(bunny);
    const scene::Scene walked = loadSceneArgument(bunny, true);
    EXPECT_EQ(asStored.primitives[0].indices, stored.primitives[0].indices);
    EXPECT_EQ(asStored.primitives[0].positions, stored.primitives[0].positions);
    ASSERT_EQ(walked.primitives[0].indices.size(), stored.primitives[0].indices.size());
    EXPECT_NE(walked.primitives[0].indices, stored.primitives[0].indices);
    // Along the walk each vertex number is at most one past the highest reached before it.
    const TriangleOrders orders = spatialOrders(walked);
    ASSERT_NE(orders.of(0), nullptr);
    int64_t reached = -1;
    for (const uint32_t v : orders.of(0)->indices) {
        ASSERT_LE(int64_t(v), reached + 1);
        if (int64_t(v) > reached) reached = v;
    }
    // Procedural scenes stored row by row keep their vertices.
    EXPECT_EQ(loadSceneArgument("builtin:sphere:20000", true).primitives[0].indices,
              loadSceneArgument("builtin:sphere:20000").primitives[0].indices);
}

}  // namespace
}  // namespace tessera::tools
