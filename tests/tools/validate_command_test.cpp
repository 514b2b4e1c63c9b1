// SPDX-License-Identifier: Apache-2.0
//
// validate_command_test.cpp — tests tools/validate_command.cpp and compare_command.cpp
// through the built binary (TESSERA_BINARY): `validate builtin:demo --json` passes with
// sensible numbers; `compare` of the raster and raycast EXRs of `render` passes; a doctored
// EXR with a planted block of wrong ids fails with exit code 1. Part of tessera_tools_tests.
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "scene/image_io.h"

namespace {

struct Result {
    int exitCode = -1;
    std::string out;
};

// Runs `TESSERA_BINARY args`, capturing stdout (stderr goes to the test log).
Result runTessera(const std::string& args) {
    const std::string command = std::string("'") + TESSERA_BINARY + "' " + args;
    Result r;
    FILE* pipe = popen(command.c_str(), "r");
    if (!pipe) return r;
    std::array<char, 4096> buffer;
    size_t n;
    while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
    const int status = pclose(pipe);
    r.exitCode = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    return r;
}

std::string tempPath(const std::string& name) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    return ::testing::TempDir() + "tessera_validate_" + info->name() + "_" + name;
}

class ValidateCommand : public ::testing::Test {
protected:
    void SetUp() override {
        if (!std::filesystem::exists(TESSERA_BINARY)) GTEST_SKIP() << TESSERA_BINARY << " is not built";
    }
};

TEST_F(ValidateCommand, DemoSceneValidatesAsJson) {
    const std::string diff = tempPath("diff.png");
    const Result r = runTessera("validate builtin:demo --width 320 --height 180 --json --diff '" + diff + "'");
    ASSERT_EQ(r.exitCode, 0) << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["mode"], "geometry");
    EXPECT_EQ(j["pixels"].get<uint64_t>(), 320u * 180u);
    EXPECT_EQ(j["width"].get<int>(), 320);
    EXPECT_EQ(j["unexplained"].get<uint64_t>(), 0u);
    EXPECT_EQ(j["colourMismatches"].get<uint64_t>(), 0u);
    EXPECT_TRUE(j["passed"].get<bool>());
    EXPECT_GE(j["agreementOfCovered"].get<double>(), 0.995);
    EXPECT_LE(j["agreementOfCovered"].get<double>(), 1.0);
    // The demo camera sees the floor across the whole lower image: much is covered.
    EXPECT_GT(j["coveredEither"].get<uint64_t>(), 320u * 180u / 3);
    EXPECT_EQ(j["agree"].get<uint64_t>() + j["coverageOnly"].get<uint64_t>() +
                  j["differentTriangle"].get<uint64_t>(),
              j["pixels"].get<uint64_t>());
    EXPECT_LT(j["maxUvError"].get<double>(), 1e-3);
    EXPECT_LT(j["maxDepthRelError"].get<double>(), 1e-3);
    EXPECT_NE(j["camera"].get<std::string>().find("--eye "), std::string::npos);
    EXPECT_TRUE(std::filesystem::exists(diff));
}

TEST_F(ValidateCommand, TextReportAndUsageErrors) {
    const Result r = runTessera("validate builtin:cube --width 64 --height 48");
    EXPECT_EQ(r.exitCode, 0) << r.out;
    EXPECT_NE(r.out.find("unexplained mismatches"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("PASSED"), std::string::npos) << r.out;
    EXPECT_EQ(runTessera("validate 2>/dev/null").exitCode, 2);
    EXPECT_EQ(runTessera("compare only-one.exr 2>/dev/null").exitCode, 2);
    EXPECT_EQ(runTessera("bench builtin:cube --shade-prefetch maybe 2>/dev/null").exitCode, 2);
    EXPECT_EQ(runTessera("bench builtin:cube --width 64 --height 48 --frames 1 --shade-prefetch on -q").exitCode, 0);
    EXPECT_EQ(runTessera("bench builtin:cube --spatial-order always 2>/dev/null").exitCode, 2);
    EXPECT_EQ(runTessera("bench builtin:sphere:2000 --width 64 --height 48 --frames 1 --spatial-order on -q").exitCode, 0);
    EXPECT_EQ(runTessera("bench builtin:cube --cluster-culling sometimes 2>/dev/null").exitCode, 2);
    EXPECT_EQ(runTessera("render builtin:cube -o never.exr --exr-zip-level 10 2>/dev/null").exitCode, 2);
    EXPECT_FALSE(std::filesystem::exists("never.exr"));
    EXPECT_EQ(runTessera("bench builtin:sphere:2000 --width 64 --height 48 --frames 1 --cluster-culling off -q").exitCode, 0);
}

// `validate ARGS --json`, which must pass by the contract (exit 0, no unexplained mismatch,
// no colour difference on an agreeing pixel): its report, or null after a failure.
nlohmann::json validatedReport(const std::string& args) {
    const Result r = runTessera("validate " + args + " --json");
    EXPECT_EQ(r.exitCode, 0) << args << "\n" << r.out;
    if (r.exitCode != 0) return nullptr;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["unexplained"].get<uint64_t>(), 0u) << args;
    EXPECT_EQ(j["colourMismatches"].get<uint64_t>(), 0u) << args;
    return j;
}

// The debug views, shading models and wireframe (core/shade_view.h) through the command line: the
// ray caster shades through the same scalar reference, so each still validates with no
// colour difference on an agreeing pixel; and a bad name is a usage error.
TEST_F(ValidateCommand, EveryViewAndModelValidates) {
    for (const char* flags : {"--view lambert", "--view pixel", "--view barycentric", "--shading gouraud",
                              "--view lambert --shading gouraud", "--interpolation affine", "--wireframe 1.5",
                              "--view barycentric --wireframe 3"}) {
        const nlohmann::json j = validatedReport(std::string("builtin:demo --width 160 --height 90 ") + flags);
        if (j.is_null()) continue;
        EXPECT_GT(j["agreeCovered"].get<uint64_t>(), 160u * 90u / 3) << flags;
    }
    EXPECT_EQ(runTessera("render builtin:cube -o never.png --view normals 2>/dev/null").exitCode, 2);
    EXPECT_EQ(runTessera("render builtin:cube -o never.png --shading flat 2>/dev/null").exitCode, 2);
    EXPECT_EQ(runTessera("render builtin:cube -o never.png --interpolation linear 2>/dev/null").exitCode, 2);
    EXPECT_EQ(runTessera("render builtin:cube -o never.png --wireframe 0 2>/dev/null").exitCode, 2);
    EXPECT_FALSE(std::filesystem::exists("never.png"));
    // The pixel view of a file: R and G are the pixel centre over the image size.
    const std::string out = tempPath("pixel.exr");
    ASSERT_EQ(runTessera("render builtin:cube --width 64 --height 48 -q --view pixel -o '" + out + "'").exitCode, 0);
    const tessera::scene::ExrImage image = tessera::scene::readExr(out);
    int covered = 0;
    for (int y = 0; y < 48; ++y)
        for (int x = 0; x < 64; ++x) {
            const size_t i = size_t(y) * 64 + size_t(x);
            if (image.instId[i] == 0xFFFFFFFFu) continue;
            ++covered;
            EXPECT_NEAR(image.rgba[i * 4], (x + 0.5) / 64, 1e-7);
            EXPECT_NEAR(image.rgba[i * 4 + 1], (y + 0.5) / 48, 1e-7);
        }
    EXPECT_GT(covered, 100);
}

// Line primitives (builtin:axes: three coloured segments and a cube): the Embree reference
// builds its own line quads from its double-precision transform (line_quad.h), and the two
// agree by the contract, head-on, orthographic, thin, and with the eye among the lines so
// that a segment crosses the near plane.
TEST_F(ValidateCommand, LinesValidateAgainstTheRayCaster) {
    for (const char* flags : {"--line-width 3", "--line-width 0.5", "--line-width 6 --ortho --ymag 1.5",
                              "--line-width 3 --eye -0.5,0.3,0.4 --target 1,0,0 --znear 0.05",
                              "--line-width 4 --eye 0.3,0.2,1.5 --target 0.2,0.1,-1 --znear 0.05"}) {
        const nlohmann::json j = validatedReport(std::string("builtin:axes --width 200 --height 150 ") + flags);
        if (j.is_null()) continue;
        EXPECT_GT(j["agreeCovered"].get<uint64_t>(), 0u) << flags;
    }
    EXPECT_EQ(runTessera("render builtin:axes -o never.png --line-width 0 2>/dev/null").exitCode, 2);
    EXPECT_FALSE(std::filesystem::exists("never.png"));
}

TEST_F(ValidateCommand, CompareOfTheTwoBackendsPasses) {
    const std::string a = tempPath("raster.exr"), b = tempPath("raycast.exr");
    ASSERT_EQ(runTessera("render builtin:demo --width 240 --height 136 -q -o '" + a + "'").exitCode, 0);
    ASSERT_EQ(runTessera("render builtin:demo --width 240 --height 136 -q --backend raycast -o '" + b + "'").exitCode, 0);
    const Result r = runTessera("compare '" + a + "' '" + b + "' --json");
    ASSERT_EQ(r.exitCode, 0) << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["mode"], "files");
    EXPECT_EQ(j["pixels"].get<uint64_t>(), 240u * 136u);
    EXPECT_EQ(j["unexplained"].get<uint64_t>(), 0u);
    EXPECT_EQ(j["colourMismatches"].get<uint64_t>(), 0u);  // same shading on the same ids
    EXPECT_GE(j["agreementOfCovered"].get<double>(), 0.99);
    // A file compared with itself agrees everywhere.
    const Result self = runTessera("compare '" + a + "' '" + a + "' --json");
    ASSERT_EQ(self.exitCode, 0);
    EXPECT_EQ(nlohmann::json::parse(self.out)["agree"].get<uint64_t>(), 240u * 136u);
}

TEST_F(ValidateCommand, CompareFailsOnAPlantedBlockOfWrongIds) {
    const std::string a = tempPath("a.exr"), b = tempPath("b.exr");
    ASSERT_EQ(runTessera("render builtin:cube --width 120 --height 68 -q -o '" + a + "'").exitCode, 0);
    tessera::scene::ExrImage img = tessera::scene::readExr(a);
    ASSERT_EQ(img.instId[0], 0xFFFFFFFFu);  // the framed cube leaves the corners empty
    // 5x5 block of a made-up id in the background near the corner: its inner 3x3 has no
    // other id among its neighbours in either image.
    for (int y = 2; y < 7; ++y)
        for (int x = 2; x < 7; ++x) {
            img.instId[size_t(y) * 120 + size_t(x)] = 77;
            img.primId[size_t(y) * 120 + size_t(x)] = 7;
        }
    tessera::scene::ImageLayers layers;
    layers.width = img.width;
    layers.height = img.height;
    layers.rgba = img.rgba.data();
    layers.z = img.z.data();
    layers.instId = img.instId.data();
    layers.primId = img.primId.data();
    tessera::scene::writeExr(b, layers);
    const Result r = runTessera("compare '" + a + "' '" + b + "' --json");
    EXPECT_EQ(r.exitCode, 1) << r.out;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    EXPECT_EQ(j["unexplained"].get<uint64_t>(), 9u);
    EXPECT_FALSE(j["passed"].get<bool>());
}

}  // namespace

// `bench --json` reports the keys, the kernel ISA actually used (forced here) and
// the front end's counters, which must add up for a frame of small triangles and a closed
// solid.
namespace {

// `tessera bench builtin:sphere:20000 --width 160 --height 90 --threads 2 -q ARGS`, its JSON
// written to a file and read back: the one scene's result, or null on failure.
nlohmann::json benchSphere(const std::string& args) {
    const std::string json = tempPath("bench.json");
    const Result r = runTessera("bench builtin:sphere:20000 --width 160 --height 90 --threads 2 -q " + args +
                                " --json '" + json + "'");
    EXPECT_EQ(r.exitCode, 0) << r.out;
    if (r.exitCode != 0) return nullptr;
    std::ifstream in(json);
    const nlohmann::json all = nlohmann::json::parse(in);
    std::filesystem::remove(json);
    EXPECT_TRUE(all.is_array() && all.size() == 1u) << all.dump();
    return all.is_array() && all.size() == 1u ? all[0] : nlohmann::json(nullptr);
}

}  // namespace

TEST_F(ValidateCommand, BenchReportsTheIsaItRanAndTheFrontEndCounters) {
    const nlohmann::json j = benchSphere("--frames 3 --isa scalar");
    ASSERT_FALSE(j.is_null());
    EXPECT_EQ(j["isa"], "scalar");
    EXPECT_EQ(j["threads"].get<int>(), 2);
    EXPECT_GT(j["frame_ms_median"].get<double>(), 0.0);
    EXPECT_LE(j["frame_ms_min"].get<double>(), j["frame_ms_median"].get<double>());
    // 20,000 triangles over 160x90 pixels: most are smaller than a pixel and cover no centre.
    EXPECT_GT(j["cover_no_centre"].get<uint64_t>(), 1000u);
    EXPECT_LT(j["setup_triangles"].get<uint64_t>(), 10000u);
    // A closed sphere framed whole from outside: nothing to clip or refuse, and the back
    // faces (per triangle or by whole clusters) are over half of it, since a finite eye
    // sees less than a hemisphere, and well under three quarters at the framing distance.
    EXPECT_EQ(j["clipped"].get<uint64_t>(), 0u);
    EXPECT_EQ(j["refused_beyond_limit"].get<uint64_t>(), 0u);
    const double back = double(j["culled_back_face"].get<uint64_t>() + j["cluster_culled"].get<uint64_t>());
    const double triangles = double(j["triangles"].get<uint64_t>());
    EXPECT_GT(back, 0.5 * triangles);
    EXPECT_LT(back, 0.75 * triangles);
}

// A double-sided scene (MetalRough's spheres, seen whole from outside): bench reports the
// back-face candidates and how few of them raster set up, and --no-back-face-candidates
// leaves none.
TEST_F(ValidateCommand, BenchCountsBackFaceCandidatesAndTheSwitchTurnsThemOff) {
    const std::string scene =
        std::string(TESSERA_SHARED_DIR) + "/scenes/MetalRoughSpheresNoTextures/MetalRoughSpheresNoTextures.glb";
    for (const bool off : {false, true}) {
        const std::string json = tempPath("bench.json");
        const Result r = runTessera("bench '" + scene + "' --width 320 --height 180 --frames 1 -q" +
                                    (off ? " --no-back-face-candidates" : "") + " --json '" + json + "'");
        ASSERT_EQ(r.exitCode, 0) << r.out;
        std::ifstream in(json);
        const nlohmann::json j = nlohmann::json::parse(in)[0];
        std::filesystem::remove(json);
        const uint64_t candidates = j["back_face_candidates"].get<uint64_t>();
        const uint64_t setUp = j["candidates_set_up"].get<uint64_t>();
        if (off) {
            EXPECT_EQ(candidates, 0u);
            EXPECT_EQ(setUp, 0u);
        } else {
            EXPECT_GT(candidates, 1000u);
            EXPECT_LT(setUp * 10, candidates);
        }
    }
}

// `bench --versus FLAGS` times a second renderer with FLAGS' options in turn with the first:
// its own medians and the B/A ratio under "versus", its options its own (here another ISA
// and no pixel fragments, which the counters of A still show); anything but render options
// in FLAGS is a usage error.
TEST_F(ValidateCommand, BenchVersusTimesTheSecondOptionsInTurn) {
    const nlohmann::json j = benchSphere("--frames 4 --isa sse41 --versus '--isa scalar --no-pixel-fragments'");
    ASSERT_FALSE(j.is_null());
    EXPECT_EQ(j["isa"], "sse41");
    EXPECT_GT(j["pixel_fragments"].get<uint64_t>(), 0u);
    ASSERT_TRUE(j.contains("versus")) << j.dump();
    const nlohmann::json& v = j["versus"];
    EXPECT_EQ(v["flags"], "--isa scalar --no-pixel-fragments");
    EXPECT_EQ(v["isa"], "scalar");
    EXPECT_GT(v["frame_ms_median"].get<double>(), 0.0);
    EXPECT_GT(v["ratio_median"].get<double>(), 0.0);
    EXPECT_EQ(v["pairs"].get<size_t>(), 4u);  // frame by frame
    EXPECT_EQ(runTessera("bench builtin:cube --versus '--width 5' 2>/dev/null").exitCode, 2);
    EXPECT_EQ(runTessera("bench builtin:cube --versus 'builtin:demo' 2>/dev/null").exitCode, 2);
}

// `--versus-block K`: A and B take turns K timed frames at a time; the frames round up to
// whole blocks, and the ratio is one per pair of blocks.
TEST_F(ValidateCommand, BenchVersusBlockTakesTurnsInWholeBlocks) {
    const nlohmann::json j = benchSphere("--frames 5 --versus '--threads 1' --versus-block 2");
    ASSERT_FALSE(j.is_null());
    EXPECT_EQ(j["frames"].get<size_t>(), 6u);
    const nlohmann::json& v = j["versus"];
    EXPECT_EQ(v["block"].get<int>(), 2);
    EXPECT_EQ(v["pairs"].get<size_t>(), 3u);
    EXPECT_GT(v["ratio_median"].get<double>(), 0.0);
    EXPECT_EQ(runTessera("bench builtin:cube --versus '--threads 1' --versus-block 0 2>/dev/null").exitCode, 2);
}
