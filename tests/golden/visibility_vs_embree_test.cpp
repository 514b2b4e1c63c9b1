// SPDX-License-Identifier: Apache-2.0
//
// visibility_vs_embree_test.cpp — the golden test of visibility: every scene of
// shared/scenes/MANIFEST.tsv and a few procedural ones (demo, a dense sphere, a jittered
// grid, cameras that cross the near plane, orthographic), rendered at 1920x1080 by the
// rasterizer and by the Embree reference through runValidation() (the code path of
// `tessera validate`). Per the contract: zero unexplained mismatches, bit-identical colour
// on agreeing pixels, >= 99.5% agreement of covered pixels, and the shared (u, v) against
// Embree's own (raw difference reported; its on-screen image must stay below 0.05 px).
// Prints each scene's numbers and times. Part of tessera_golden_tests.
#include <chrono>
#include <cstdio>
#include <fstream>
#include <ostream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/camera.h"
#include "scene/gltf_loader.h"
#include "scene/procedural.h"
#include "tools/agreement.h"

namespace tessera::tools {
namespace {

constexpr int kWidth = 1920, kHeight = 1080;
constexpr double kMaxUvErrorPx = 0.05;  // pixels, see AgreesByTheContract

struct GoldenCase {
    std::string name;
    std::function<scene::Scene()> load;
    CameraFlags camera;  // empty: the contract's default camera
};

std::vector<GoldenCase> manifestCases() {
    std::vector<GoldenCase> cases;
    const std::string dir = std::string(TESSERA_SHARED_DIR) + "/scenes/";
    std::ifstream in(dir + "MANIFEST.tsv");
    std::string line;
    bool header = true;
    while (std::getline(in, line)) {
        if (header) {  // name, relative_path, ...
            header = false;
            continue;
        }
        std::istringstream fields(line);
        std::string name, path;
        if (!std::getline(fields, name, '\t') || !std::getline(fields, path, '\t') || name.empty()) continue;
        cases.push_back({name, [p = dir + path] { return scene::loadGltf(p); }, {}});
    }
    return cases;
}

std::vector<GoldenCase> allCases() {
    std::vector<GoldenCase> cases = manifestCases();
    cases.push_back({"ProceduralDemo", [] { return scene::makeDemoScene(); }, {}});
    cases.push_back({"ProceduralSphere200k", [] { return scene::makeBuiltinScene("sphere:200000"); }, {}});
    cases.push_back({"ProceduralJitteredGrid200k", [] { return scene::makeBuiltinScene("grid:200000"); }, {}});
    {
        // Inside the demo scene, 8 cm from the red ball: the near plane cuts the ball.
        CameraFlags f;
        f.eye = glm::dvec3(-1.6, 0.7, 0.78);
        f.target = glm::dvec3(-1.6, 0.7, -1.0);
        f.up = glm::dvec3(0.0, 1.0, 0.0);
        f.znear = 0.1;
        cases.push_back({"DemoNearPlaneThroughBall", [] { return scene::makeDemoScene(); }, f});
    }
    {
        // Eye 25 cm above the floor, looking along it: floor triangles cross the near plane.
        CameraFlags f;
        f.eye = glm::dvec3(0.4, 0.25, 3.2);
        f.target = glm::dvec3(-0.5, 0.35, -1.0);
        f.up = glm::dvec3(0.0, 1.0, 0.0);
        f.znear = 0.5;
        f.yfovDeg = 70.0;
        cases.push_back({"DemoNearPlaneThroughFloor", [] { return scene::makeDemoScene(); }, f});
    }
    {
        CameraFlags f;
        f.orthographic = true;
        f.ymag = 2.5;
        cases.push_back({"DemoOrthographic", [] { return scene::makeDemoScene(); }, f});
    }
    return cases;
}

// gtest prints a parameter on failure: the case's name, not its bytes.
void PrintTo(const GoldenCase& c, std::ostream* os) { *os << c.name; }

class VisibilityVsEmbree : public ::testing::TestWithParam<GoldenCase> {};

TEST_P(VisibilityVsEmbree, AgreesByTheContract) {
    const GoldenCase& c = GetParam();
    const auto t0 = std::chrono::steady_clock::now();
    const scene::Scene scene = c.load();
    const double loadMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    const CameraSetup camera = resolveCamera(scene, c.camera, kWidth, kHeight);

    const auto t1 = std::chrono::steady_clock::now();
    const ValidationRun run = runValidation(scene, camera, RenderOptions{});
    const double validateMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
    const AgreementReport& r = run.report;

    char line[768];
    std::snprintf(line, sizeof line,
                  "[golden] %-28s tris %8llu | pixels %llu covered %llu | agree(covered) %.4f%% | "
                  "mismatch %llu (cov-only %llu, diff-tri %llu) ambiguous %llu (Z only %llu) unexplained %llu | "
                  "maxZerr %.3g maxUVerr %.3g (%.3g px) colourDiff %llu | load %.0f ms, raster %.0f, embree build %.0f "
                  "trace %.0f, shade %.0f, analyse %.0f, total %.0f ms\n",
                  c.name.c_str(), (unsigned long long)scene.triangleCount(), (unsigned long long)r.pixels,
                  (unsigned long long)r.coveredEither, 100.0 * r.agreementOfCovered,
                  (unsigned long long)r.mismatches(), (unsigned long long)r.coverageOnly,
                  (unsigned long long)r.differentTriangle,
                  (unsigned long long)(r.ambiguousCoverageOnly + r.ambiguousDifferent),
                  (unsigned long long)r.ambiguousByDepthOnly,
                  (unsigned long long)r.unexplained, r.maxDepthRelError, r.maxUvError, r.maxUvErrorPx,
                  (unsigned long long)r.colourMismatches, loadMs, run.rasterMs, run.embreeBuildMs,
                  run.embreeTraceMs, run.shadeMs, run.analyseMs, validateMs);
    std::fputs(line, stdout);
    std::printf("[golden] %-28s camera %s\n", c.name.c_str(), cameraToFlags(camera).c_str());
    RecordProperty("agreementOfCovered", std::to_string(r.agreementOfCovered));
    RecordProperty("unexplained", std::to_string(r.unexplained));

    EXPECT_EQ(r.pixels, uint64_t(kWidth) * kHeight);
    EXPECT_GT(r.coveredEither, 0u) << "the camera sees nothing: the test would prove nothing";
    EXPECT_EQ(r.unexplained, 0u) << r.toText();
    EXPECT_EQ(r.colourMismatches, 0u) << r.toText();
    EXPECT_GE(r.agreementOfCovered, 0.995) << r.toText();
    // The shared (u, v) against Embree's own. The raw difference reaches ~1e-2 on dense
    // meshes: Embree's float (u, v) is ill-conditioned on slivers, sub-pixel triangles and
    // grazing angles (measured: the shared function stays within 1e-4 px of an exact
    // double-precision solve there). Its image on screen is the well-conditioned check: a
    // wrong interpolation (affine instead of perspective, swapped vertices) is off by
    // pixels, Embree's rounding by at most 0.017 px in these scenes.
    EXPECT_GE(r.maxUvError, 0.0);
    EXPECT_LT(r.maxUvErrorPx, kMaxUvErrorPx) << r.toText();
}

INSTANTIATE_TEST_SUITE_P(Scenes, VisibilityVsEmbree, ::testing::ValuesIn(allCases()),
                         [](const ::testing::TestParamInfo<GoldenCase>& info) {
                             std::string n = info.param.name;
                             for (char& ch : n)
                                 if (!std::isalnum(static_cast<unsigned char>(ch))) ch = '_';
                             return n;
                         });

TEST(VisibilityVsEmbreeManifest, ListsEveryScene) {
    // A missing or unreadable manifest must not make the suite pass with zero scenes.
    EXPECT_EQ(manifestCases().size(), 22u) << TESSERA_SHARED_DIR "/scenes/MANIFEST.tsv";
}

}  // namespace
}  // namespace tessera::tools
