// SPDX-License-Identifier: Apache-2.0
//
// shade_test.cpp — Blinn-Phong and the material mapping against the contract's vectors
// (shared/spec/vectors/blinn_phong.json, computed in double outside the project) and a lit
// plane rendered end to end against the formula evaluated by hand in double.
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/blinn_phong.h"
#include "core/renderer.h"
#include "core/shade.h"
#include "scene/material.h"
#include "scene/procedural.h"
#include "support/shade_support.h"

namespace tessera {
namespace {

glm::vec3 v3(const nlohmann::json& j) { return {j[0].get<float>(), j[1].get<float>(), j[2].get<float>()}; }

TEST(BlinnPhongVectors, MatchTheContractWithinItsTolerance) {
    std::ifstream in(std::string(TESSERA_SHARED_DIR) + "/spec/vectors/blinn_phong.json");
    ASSERT_TRUE(in.good());
    const nlohmann::json doc = nlohmann::json::parse(in);
    int cases = 0;
    for (const auto& c : doc["cases"]) {
        const auto& m = c["material"];
        const scene::SurfaceReflectance r = scene::mapMetallicRoughness(
            v3(m["baseColor"]), m["metallic"].get<float>(), m["roughness"].get<float>(), v3(m["emissive"]));
        const double h = c["h"].get<double>();
        ASSERT_NEAR(r.exponent, h, std::max(1e-6, 1e-6 * h)) << "case " << cases;
        ASSERT_FLOAT_EQ(kAmbientLight, c["ambient"][0].get<float>());
        const glm::vec3 radiance = v3(c["light"]["color"]) * c["light"]["intensity"].get<float>();
        const glm::vec3 rgb = blinnPhongLight(v3(c["normal"]), v3(c["to_light"]), v3(c["to_eye"]), radiance, r) +
                              ambientAndEmitted(r);
        const double tol = std::max(1e-5, 2.5e-7 * h);
        for (int k = 0; k < 3; ++k) {
            const double e = c["expected_rgb"][k].get<double>();
            EXPECT_NEAR(rgb[k], e, tol * std::max(1.0, std::abs(e))) << "case " << cases << " channel " << k;
        }
        ++cases;
    }
    EXPECT_GE(cases, 40);
}

TEST(MaterialMapping, ExponentBounds) {
    EXPECT_EQ(scene::specularExponent(0.0f), 10000.0f);  // alpha = 0
    EXPECT_EQ(scene::specularExponent(1.0f), 1.0f);      // 2/1 - 2 = 0, clamped to 1
    EXPECT_NEAR(scene::specularExponent(0.5f), 2.0 / std::pow(0.25, 2) - 2.0, 1e-3);
}

// A plane z = 0 facing +Z under one point light, seen from above: each pixel's colour is the
// lecture-notes formula evaluated in double from the analytic hit point (shade_support.h).
TEST(Shade, LitPlaneMatchesTheFormulaByHand) {
    const test::LitPlane plane;
    Renderer renderer(plane.s, {});
    VisibilityBuffer vb;
    FrameTargets targets;
    renderer.render(plane.cam, vb, targets);

    const CameraMatrices m = cameraMatrices(plane.cam);
    double maxRel = 0;
    int covered = 0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) {
            const size_t i = vb.index(x, y);
            ASSERT_TRUE(vb.covered(i));  // the plane fills the view
            const glm::dvec3 p = plane.hitAt(x, y), expect = plane.blinnPhong(p);
            for (int k = 0; k < 3; ++k)
                maxRel = std::max(maxRel, std::abs(targets.rgba[i * 4 + k] - expect[k]) / expect[k]);
            EXPECT_EQ(targets.rgba[i * 4 + 3], 1.0f);
            EXPECT_NEAR(targets.z[i], glm::dot(p - plane.cam.eye, m.forward), 1e-5);  // view depth
            ++covered;
        }
    EXPECT_EQ(covered, 64 * 48);
    EXPECT_LT(maxRel, 2e-5);
}

TEST(Shade, SpecularOnlyWhereNDotLPositiveAndHAtItsBounds) {
    scene::SurfaceReflectance r = scene::mapMetallicRoughness({1, 1, 1}, 1.0f, 0.0f, {0, 0, 0});
    ASSERT_EQ(r.exponent, 10000.0f);
    // Light exactly along the normal, eye too: cos = 1, specular = radiance * r_s exactly.
    glm::vec3 c = blinnPhongLight({0, 0, 2}, {0, 0, 5}, {0, 0, 1}, {2, 2, 2}, r);
    EXPECT_FLOAT_EQ(c.x, 2.0f);  // diffuse is 0 (metallic 1), specular 2 * 1 * 1^h
    // Light below the surface: nothing, even though the bisector could face the normal.
    c = blinnPhongLight({0, 0, 1}, {0, 0.1f, -1}, {0, 0, 1}, {2, 2, 2}, r);
    EXPECT_EQ(c, glm::vec3(0.0f));
    // h = 1: specular is the plain cosine of the half angle.
    r = scene::mapMetallicRoughness({0.5f, 0.5f, 0.5f}, 0.0f, 1.0f, {0, 0, 0});
    ASSERT_EQ(r.exponent, 1.0f);
    const glm::vec3 l = glm::normalize(glm::vec3(1, 0, 1)), e(0, 0, 1);
    c = blinnPhongLight({0, 0, 1}, l, e, {1, 1, 1}, r);
    const glm::vec3 b = (l + e) / 2.0f;
    EXPECT_NEAR(c.x, 0.5f * l.z + 0.04f * b.z / glm::length(b), 1e-6);
}

}  // namespace
}  // namespace tessera
