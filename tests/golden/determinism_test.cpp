// SPDX-License-Identifier: Apache-2.0
//
// determinism_test.cpp — issue #4 point 5 through the product itself: `tessera render` to
// EXR (every layer: RGBA, Z, ids, N, albedo) gives the same file, byte for byte, for 1, 2, 3
// and 8 threads and for bin sizes 16 to 256; across ISAs the visibility buffer (the EXR's
// Z, instId and primId channels) is identical (colour may differ within the contract's
// tolerance: shading may use FMA). Part of tessera_golden_tests.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <ostream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "scene/image_io.h"
#include "simd/cpu_features.h"

namespace tessera {
namespace {

std::string tempPath(const std::string& tag) {
    return ::testing::TempDir() + "tessera_det_" + std::to_string(::getpid()) + "_" + tag + ".exr";
}

std::vector<char> readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// Renders `scene` with extra CLI flags; returns the EXR's path ("" on failure).
std::string render(const std::string& scene, const std::string& flags, const std::string& tag) {
    const std::string out = tempPath(tag);
    const std::string cmd = std::string(TESSERA_BINARY) + " render " + scene +
                            " --width 480 --height 270 --aovs -q " + flags + " -o " + out;
    if (std::system(cmd.c_str()) != 0) {
        ADD_FAILURE() << "failed: " << cmd;
        return "";
    }
    return out;
}

struct Case {
    const char* name;
    std::string scene;
};
void PrintTo(const Case& c, std::ostream* os) { *os << c.name; }

std::vector<Case> cases() {
    const std::string dir = std::string(TESSERA_SHARED_DIR) + "/scenes/";
    return {
        {"BoxTextured", dir + "BoxTextured/BoxTextured.glb"},          // texture path (scalar lanes)
        {"LightsPunctualLamp", dir + "LightsPunctualLamp/LightsPunctualLamp.gltf"},  // lights
        {"StanfordBunny", dir + "StanfordBunny/stanford-bunny.glb"},   // many small triangles
        {"sphere", "builtin:sphere:200000"},                            // several front-end chunks
    };
}

class Determinism : public ::testing::TestWithParam<Case> {};

TEST_P(Determinism, ExrBytesIdenticalAcrossThreadsAndBinSizes) {
    const Case& c = GetParam();
    const std::string ref = render(c.scene, "--threads 1 --bin-size 64", std::string(c.name) + "_ref");
    ASSERT_FALSE(ref.empty());
    const std::vector<char> want = readBytes(ref);
    ASSERT_GT(want.size(), 1000u);
    struct Variant {
        int threads, bin;
    };
    for (const Variant v : {Variant{2, 64}, Variant{3, 64}, Variant{8, 64}, Variant{1, 16}, Variant{3, 24},
                            Variant{2, 128}, Variant{8, 256}}) {
        const std::string tag = std::string(c.name) + "_t" + std::to_string(v.threads) + "_b" + std::to_string(v.bin);
        const std::string path = render(c.scene, "--threads " + std::to_string(v.threads) + " --bin-size " +
                                                     std::to_string(v.bin), tag);
        ASSERT_FALSE(path.empty());
        EXPECT_TRUE(readBytes(path) == want) << c.name << ": EXR bytes differ with " << v.threads << " threads, bin "
                                             << v.bin;
        std::remove(path.c_str());
    }
    // Across ISAs: the visibility buffer (Z, instId, primId) is identical.
    const scene::ExrImage a = scene::readExr(ref);
    for (const Isa isa : compiledIsas()) {
        if (!isSupported(isa)) continue;
        const std::string path = render(c.scene, std::string("--threads 2 --isa ") + isaName(isa),
                                        std::string(c.name) + "_" + isaName(isa));
        ASSERT_FALSE(path.empty());
        const scene::ExrImage b = scene::readExr(path);
        ASSERT_EQ(a.z.size(), b.z.size());
        EXPECT_EQ(std::memcmp(a.z.data(), b.z.data(), a.z.size() * sizeof(float)), 0) << c.name << " " << isaName(isa);
        EXPECT_TRUE(a.instId == b.instId) << c.name << " " << isaName(isa);
        EXPECT_TRUE(a.primId == b.primId) << c.name << " " << isaName(isa);
        std::remove(path.c_str());
    }
    std::remove(ref.c_str());
}

INSTANTIATE_TEST_SUITE_P(Scenes, Determinism, ::testing::ValuesIn(cases()),
                         [](const ::testing::TestParamInfo<Case>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace tessera
