// SPDX-License-Identifier: Apache-2.0
//
// fuzz_regressions_test.cpp — hostile input (issue #4 item 3) in the ordinary test suite:
// every file under tests/fuzz/regressions/ loads or is refused with a one-line LoadError
// naming the file (refuse-* must be refused, loads-* must load), and image sizes of 0 or
// 100,000 pixels are refused with a message by the renderer and by `tessera render`. The
// same files are replayed under the fuzzer's sanitizers by tests/fuzz/run_fuzzer.sh; here
// they also run in the ASan + UBSan job. Part of tessera_golden_tests.
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <stdexcept>
#include <string>

#include <gtest/gtest.h>

#include "core/renderer.h"
#include "scene/gltf_loader.h"
#include "scene/procedural.h"

namespace tessera {
namespace {

const std::filesystem::path kRegressions = std::filesystem::path(TESSERA_TEST_DATA_DIR) / ".." / "fuzz" / "regressions";

TEST(FuzzRegressions, EveryFileLoadsOrIsRefusedWithALoadError) {
    int files = 0, refused = 0;
    for (const auto& entry : std::filesystem::directory_iterator(kRegressions)) {
        const std::string name = entry.path().filename().string();
        if (!entry.is_regular_file() || entry.path().extension() == ".md") continue;
        ++files;
        const std::string path = entry.path().string();
        std::string error;
        try {
            const scene::Scene s = scene::loadGltf(path);
            for (const scene::Primitive& p : s.primitives)
                for (uint32_t i : p.indices) ASSERT_LT(i, p.positions.size()) << name;
        } catch (const scene::LoadError& e) {
            error = e.what();
            ++refused;
        }
        if (name.rfind("refuse-", 0) == 0) {
            EXPECT_FALSE(error.empty()) << name << " must be refused";
            EXPECT_EQ(error.rfind(path, 0), 0u) << "the message names the file: " << error;
            EXPECT_EQ(error.find('\n'), std::string::npos) << "one line: " << error;
        }
        if (name.rfind("loads-", 0) == 0) {
            EXPECT_TRUE(error.empty()) << name << ": " << error;
        }
        std::printf("[fuzz-regression] %-40s %s\n", name.c_str(), error.empty() ? "loaded" : error.c_str() + path.size());
    }
    EXPECT_GE(files, 19) << kRegressions;
    EXPECT_GE(refused, 17);
}

TEST(Limits, ImageSizesOfZeroAndHundredThousandPixelsAreRefusedWithAMessage) {
    const scene::Scene s = scene::makeBuiltinScene("cube");
    Renderer r(s, RenderOptions{});
    VisibilityBuffer vb;
    for (const auto& [w, h] : {std::pair{0, 100}, std::pair{100, 0}, std::pair{-5, 10}, std::pair{100000, 10},
                               std::pair{10, 100000}}) {
        CameraSetup cam;
        cam.width = w;
        cam.height = h;
        try {
            r.rasterize(cam, vb);
            ADD_FAILURE() << w << "x" << h << " was accepted";
        } catch (const std::invalid_argument& e) {
            EXPECT_NE(std::string(e.what()).find("65536"), std::string::npos) << e.what();
        }
    }
    // The largest accepted side renders (a 65536 x 1 strip).
    CameraSetup strip = resolveCamera(s, {}, kMaxImageSize, 1);
    r.rasterize(strip, vb);
    EXPECT_EQ(vb.width, kMaxImageSize);
    // The command line refuses them before rendering: exit status 2 and a message.
    for (const char* size : {"--width 0", "--width 100000", "--height 100000"}) {
        const std::string cmd = std::string(TESSERA_BINARY) + " render builtin:cube " + size + " -o /dev/null 2>&1";
        FILE* p = ::popen(cmd.c_str(), "r");
        ASSERT_NE(p, nullptr);
        std::string out;
        char buf[256];
        while (std::fgets(buf, sizeof buf, p)) out += buf;
        const int status = ::pclose(p);
        EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << cmd << "\n" << out;
        EXPECT_NE(out.find(std::string(size).substr(0, std::string(size).find(' '))), std::string::npos) << out;
    }
}

}  // namespace
}  // namespace tessera
