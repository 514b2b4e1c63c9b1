// SPDX-License-Identifier: Apache-2.0
//
// barycentrics_test.cpp — the shared (u, v) function against an analytic answer: a point
// built from known barycentrics, projected with the camera, must give them back.
#include <random>

#include <gtest/gtest.h>

#include "core/barycentrics.h"
#include "core/camera.h"
#include "core/vertex_stage.h"

namespace tessera {
namespace {

TEST(Barycentrics, RecoverKnownWeightsUnderPerspectiveAndOrtho) {
    std::mt19937 rng(11);
    std::uniform_real_distribution<double> u01(0.0, 1.0), pos(-2.0, 2.0);
    scene::Scene empty;
    for (bool ortho : {false, true}) {
        CameraFlags f;
        f.eye = glm::dvec3(0.3, 0.2, 6.0);
        f.target = glm::dvec3(0, 0, 0);
        f.orthographic = ortho;
        f.ymag = 3.0;
        const CameraSetup cam = resolveCamera(empty, f, 800, 600);
        const glm::dmat4 toClip = cameraMatrices(cam).worldToClip;
        for (int iter = 0; iter < 1000; ++iter) {
            glm::dvec3 v[3];
            for (glm::dvec3& p : v) p = {pos(rng), pos(rng), pos(rng)};
            double bu = u01(rng), bv = u01(rng);
            if (bu + bv > 1) { bu = 1 - bu; bv = 1 - bv; }
            const glm::dvec3 p = (1 - bu - bv) * v[0] + bu * v[1] + bv * v[2];
            const glm::dvec4 pc = toClip * glm::dvec4(p, 1);
            const glm::dvec2 ndc(pc.x / pc.w, pc.y / pc.w);
            glm::vec4 c[3];
            for (int i = 0; i < 3; ++i) c[i] = glm::vec4(toClip * glm::dvec4(v[i], 1));
            glm::dvec2 uv;
            if (!solveBarycentrics(c[0], c[1], c[2], ndc, uv)) continue;
            // Float clip vertices limit the accuracy; well-shaped triangles give ~1e-6.
            const double area = glm::length(glm::cross(v[1] - v[0], v[2] - v[0]));
            if (area < 0.5) continue;
            EXPECT_NEAR(uv.x, bu, 1e-4) << "iteration " << iter;
            EXPECT_NEAR(uv.y, bv, 1e-4) << "iteration " << iter;
        }
    }
}

TEST(Barycentrics, ClampedToTheTriangleAndFiniteWhenSingular) {
    const glm::vec4 a(0, 0, 1, 1), b(1, 0, 1, 1), c(0, 1, 1, 1);
    glm::dvec2 uv = barycentricsAt(a, b, c, {2.0, 2.0});
    EXPECT_GE(uv.x, 0.0);
    EXPECT_GE(uv.y, 0.0);
    EXPECT_LE(uv.x + uv.y, 1.0 + 1e-12);
    uv = barycentricsAt(a, a, a, {0.5, 0.5});  // degenerate: finite fallback
    EXPECT_TRUE(std::isfinite(uv.x) && std::isfinite(uv.y));
}

}  // namespace
}  // namespace tessera
