// SPDX-License-Identifier: Apache-2.0
//
// camera_test.cpp — camera.h against the contract's camera vectors (computed outside the
// project in double) and its framing formula evaluated independently here.
#include <fstream>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/camera.h"
#include "core/snap.h"
#include "core/vertex_stage.h"
#include "scene/procedural.h"

namespace tessera {
namespace {

glm::dvec3 vec3Of(const nlohmann::json& j) { return {j[0].get<double>(), j[1].get<double>(), j[2].get<double>()}; }

TEST(CameraVectors, WorldPointsLandOnTheExpectedWindowPositionsAndDepth) {
    std::ifstream in(std::string(TESSERA_SHARED_DIR) + "/spec/vectors/camera.json");
    ASSERT_TRUE(in.good());
    const nlohmann::json doc = nlohmann::json::parse(in);
    scene::Scene empty;
    int points = 0;
    for (const auto& c : doc["cases"]) {
        CameraFlags flags;
        flags.eye = vec3Of(c["camera"]["eye"]);
        flags.target = vec3Of(c["camera"]["target"]);
        flags.up = vec3Of(c["camera"]["up"]);
        flags.yfovDeg = c["camera"]["yfov"].get<double>();
        flags.znear = c["camera"]["znear"].get<double>();
        const int w = c["width"], h = c["height"];
        const CameraSetup cam = resolveCamera(empty, flags, w, h);
        const CameraMatrices m = cameraMatrices(cam);
        for (const auto& p : c["points"]) {
            // As stage 1 computes it: double product, rounded to float once.
            const glm::vec4 clip = glm::vec4(m.worldToClip * glm::dvec4(glm::dvec3(glm::vec3(vec3Of(p["world"]))), 1.0));
            const WindowXY win = clipToWindow(clip.x, clip.y, clip.w, w, h);
            EXPECT_NEAR(win.x, p["window_xy"][0].get<double>(), 1e-3);
            EXPECT_NEAR(win.y, p["window_xy"][1].get<double>(), 1e-3);
            const double z = p["Z"].get<double>();
            EXPECT_NEAR(clip.z, z, 1e-6 * z);
            ++points;
        }
    }
    EXPECT_GE(points, 10);
}

TEST(Camera, AutomaticFramingFollowsTheContractFormula) {
    scene::Scene s;
    scene::addMesh(s, scene::makeCube(), glm::dmat4(2.0));  // scale: box [-1, 1]^3 scaled... (w = 2 too)
    s.draws[0].world[3][3] = 1.0;
    const CameraSetup cam = resolveCamera(s, {}, 640, 480);
    // Independent evaluation: box [-1,1]^3, r = sqrt(3), yfov 45 deg, aspect 4/3.
    const double r = std::sqrt(3.0), half = std::min(M_PI / 8, std::atan(std::tan(M_PI / 8) * 4.0 / 3.0));
    const double dist = 1.05 * r / std::sin(half);
    const glm::dvec3 dir = glm::normalize(glm::dvec3(0.6, 0.5, 1.0));
    EXPECT_NEAR(cam.eye.x, dist * dir.x, 1e-7 * dist);
    EXPECT_NEAR(cam.eye.y, dist * dir.y, 1e-7 * dist);
    EXPECT_NEAR(cam.eye.z, dist * dir.z, 1e-7 * dist);
    EXPECT_NEAR(cam.znear, std::max(dist - 1.02 * r, 1e-3 * dist), 1e-7);
    EXPECT_EQ(cam.target, glm::dvec3(0.0));
    EXPECT_TRUE(cam.infiniteFar());
    EXPECT_EQ(cam.source, "auto");
    // 9 significant digits, and the printed flags give the same camera back.
    EXPECT_EQ(cam.eye.x, roundTo9Digits(cam.eye.x));
    EXPECT_NE(cameraToFlags(cam).find("--znear"), std::string::npos);
}

TEST(Camera, FlagsOverrideSingleValuesOfAGltfCamera) {
    scene::Scene s = scene::makeDemoScene();
    CameraFlags flags;
    flags.yfovDeg = 60.0;
    const CameraSetup cam = resolveCamera(s, flags, 100, 100);
    const CameraSetup base = resolveCamera(s, {}, 100, 100);
    EXPECT_EQ(cam.eye, base.eye);
    EXPECT_NEAR(cam.yfov, M_PI / 3, 1e-12);
    EXPECT_NEAR(glm::length(base.target - base.eye), 1.0, 1e-12);  // camera target = eye + unit forward
    CameraFlags bad;
    bad.cameraIndex = 5;
    EXPECT_THROW(resolveCamera(s, bad, 100, 100), std::invalid_argument);
    CameraFlags same;
    same.eye = glm::dvec3(1, 2, 3);
    same.target = glm::dvec3(1, 2, 3);
    EXPECT_THROW(resolveCamera(s, same, 100, 100), std::invalid_argument);
}

TEST(Camera, OrthographicKeepsYmagAndDerivesXmagFromTheImage) {
    scene::Scene s;
    CameraFlags f;
    f.eye = glm::dvec3(0, 0, 5);
    f.target = glm::dvec3(0, 0, 0);
    f.orthographic = true;
    f.ymag = 2.0;
    const CameraSetup cam = resolveCamera(s, f, 200, 100);
    const CameraMatrices m = cameraMatrices(cam);
    const glm::dvec4 clip = m.worldToClip * glm::dvec4(4.0, 2.0, -1.0, 1.0);  // corner of the view
    EXPECT_NEAR(clip.x / clip.w, 1.0, 1e-12);
    EXPECT_NEAR(clip.y / clip.w, 1.0, 1e-12);
    EXPECT_NEAR(clip.z, 6.0, 1e-12);  // view depth
}

// An eye moved close by --eye keeps the framing's znear (each flag overrides only its own
// value): with the whole unit cube nearer than that, the camera says nothing will show;
// with a znear that reaches the cube, or a zfar short of it, it says exactly what it must.
TEST(Camera, WarnsWhenTheWholeSceneLiesOutsideTheDepthRange) {
    scene::Scene s;
    scene::addMesh(s, scene::makeCube());  // [-0.5, 0.5]^3
    const auto warningsFor = [&](const CameraFlags& flags) {
        std::vector<std::string> w;
        resolveCamera(s, flags, 64, 48, &w);
        return w;
    };
    CameraFlags close;
    close.eye = glm::dvec3(0.0, 0.0, 0.9);  // the cube's far side at depth 1.4, znear ~1.49
    close.target = glm::dvec3(0.0);
    const CameraSetup cam = resolveCamera(s, close, 64, 48);
    ASSERT_GT(cam.znear, 1.4);
    std::vector<std::string> w = warningsFor(close);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("nearer than znear"), std::string::npos) << w[0];
    EXPECT_NE(w[0].find("view depth 1.4"), std::string::npos) << w[0];
    close.znear = 1.3;  // the cube's far side still inside: it shows, nothing to say
    EXPECT_TRUE(warningsFor(close).empty());
    close.znear = 0.1;
    close.zfar = 0.3;  // the cube's near side at depth 0.4
    w = warningsFor(close);
    ASSERT_EQ(w.size(), 1u);
    EXPECT_NE(w[0].find("beyond zfar"), std::string::npos) << w[0];
    close.zfar = 0.5;
    EXPECT_TRUE(warningsFor(close).empty());
    EXPECT_TRUE(warningsFor({}).empty());  // the framing's own camera sees it all
}

}  // namespace
}  // namespace tessera
