// SPDX-License-Identifier: Apache-2.0
//
// finite_outputs_test.cpp — issue #4's scan of every output: no NaN or infinity in R, G, B,
// A, N or albedo, Z finite where covered and +inf on background, for every scene the suite
// uses (raster and Embree + shared shading, both layers on), and for a glTF written here
// with zero/NaN/infinite normals and 1e6 lights, which also goes through EXR and back.
// Part of tessera_golden_tests.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/renderer.h"
#include "scene/extreme_scenes.h"
#include "scene/gltf_loader.h"
#include "scene/image_io.h"
#include "scene/procedural.h"
#include "simd/cpu_features.h"
#include "tools/embree_visibility.h"

namespace tessera {
namespace {

namespace ex = scene::extreme;

struct Named {
    std::string name;
    std::function<scene::Scene()> make;
};

std::vector<Named> everyScene() {
    std::vector<Named> out;
    const std::string dir = std::string(TESSERA_SHARED_DIR) + "/scenes/";
    std::ifstream in(dir + "MANIFEST.tsv");
    std::string line;
    std::getline(in, line);  // header
    while (std::getline(in, line)) {
        std::istringstream fields(line);
        std::string name, path;
        if (std::getline(fields, name, '\t') && std::getline(fields, path, '\t') && !name.empty())
            out.push_back({name, [p = dir + path] { return scene::loadGltf(p); }});
    }
    for (const char* b : {"demo", "cube", "sphere:20000", "heightfield:20000", "fan:1000", "grid:20000"})
        out.push_back({std::string("builtin:") + b, [b] { return scene::makeBuiltinScene(b); }});
    out.push_back({"extreme:sliver-fan", [] { return ex::makeSliverFanScene(12000, 640, 360, 320.3, 180.2, 170.0); }});
    out.push_back({"extreme:pixel-grid", [] { return ex::makePixelGridScene(256, 128, 640, 360, {4.3, 3.6, 635.7, 356.2}, 0.5f, 3); }});
    out.push_back({"extreme:convex", [] { return ex::makeConvexSolidsScene(true); }});
    out.push_back({"extreme:huge-fan", [] { return ex::makeHugeFanScene(61, 640, 360, 1e12); }});
    out.push_back({"extreme:sub-pixel", [] { return ex::makeSubPixelScene(640, 360, 3, nullptr); }});
    out.push_back({"extreme:zero-area", [] { return ex::makeZeroAreaScene(640, 360); }});
    out.push_back({"extreme:floor", [] { return ex::makeFloorThroughEyeScene(64, 256.0, 1.5, 1e-3); }});
    out.push_back({"extreme:far-vertices", [] { return ex::makeFarVertexScene(640, 360, {20, 40, 50}, {0.375, -0.3125, 0.21875}); }});
    out.push_back({"extreme:near-zero-w", [] { return ex::makeNearZeroWScene(1e-3); }});
    out.push_back({"extreme:depth-pairs", [] { return ex::makeDepthPairsScene({1.0, 1e3, 5e5}, 1e-6, 1e-3, 0.0); }});
    out.push_back({"extreme:offset-1e6", [] { return ex::makeOffsetScene(1e6, false); }});
    out.push_back({"extreme:mirrored", [] { return ex::makeMirroredInstancesScene(nullptr); }});
    return out;
}

struct Scan {
    uint64_t covered = 0, bad = 0;
    std::string first;  // the first offending pixel, for the message
};

// Every channel of every pixel against the contract.
Scan scan(const VisibilityBuffer& vb, const FrameTargets& t) {
    Scan s;
    for (size_t i = 0; i < vb.instId.size(); ++i) {
        const bool c = vb.covered(i);
        s.covered += c;
        bool ok = t.rgba[i * 4 + 3] == (c ? 1.0f : 0.0f);
        for (int k = 0; k < 4; ++k) ok = ok && std::isfinite(t.rgba[i * 4 + size_t(k)]);
        for (int k = 0; k < 3; ++k)
            ok = ok && std::isfinite(t.normal[i * 3 + size_t(k)]) && std::isfinite(t.albedo[i * 3 + size_t(k)]);
        ok = ok && (c ? std::isfinite(t.z[i]) : t.z[i] == std::numeric_limits<float>::infinity());
        if (!ok && s.bad++ == 0) {
            char m[256];
            std::snprintf(m, sizeof m, "pixel %zu,%zu: rgba %g %g %g %g z %g N %g %g %g albedo %g %g %g", i % size_t(vb.width),
                          i / size_t(vb.width), t.rgba[i * 4], t.rgba[i * 4 + 1], t.rgba[i * 4 + 2], t.rgba[i * 4 + 3], t.z[i],
                          t.normal[i * 3], t.normal[i * 3 + 1], t.normal[i * 3 + 2], t.albedo[i * 3], t.albedo[i * 3 + 1],
                          t.albedo[i * 3 + 2]);
            s.first = m;
        }
    }
    return s;
}

TEST(FiniteOutputs, EverySceneOfTheSuiteRasterAndReference) {
    constexpr int W = 640, H = 360;
    RenderOptions o;
    o.normalLayer = o.albedoLayer = true;
    uint64_t scenes = 0, pixels = 0;
    for (const Named& n : everyScene()) {
        const scene::Scene s = n.make();
        const CameraSetup cam = resolveCamera(s, {}, W, H);
        Renderer r(s, o);
        VisibilityBuffer vb;
        FrameTargets t;
        r.render(cam, vb, t);
        const Scan a = scan(vb, t);
        EXPECT_EQ(a.bad, 0u) << n.name << " (raster): " << a.first;
        VisibilityBuffer vbRef;
        {
            tools::EmbreeReference ref(s, r.geometry());
            ref.trace(vbRef);
        }
        FrameTargets tRef;
        tRef.resize(W, H, true, true);
        shadeFrame(s, r.geometry(), vbRef, tRef);
        const Scan b = scan(vbRef, tRef);
        EXPECT_EQ(b.bad, 0u) << n.name << " (Embree + shared shading): " << b.first;
        ++scenes;
        pixels += 2 * uint64_t(W) * H;
    }
    EXPECT_GE(scenes, 22u + 6u + 12u);
    std::printf("[finite] %llu scenes, %llu pixels x 12 channels scanned\n", (unsigned long long)scenes,
                (unsigned long long)pixels);
}

// Issue #4: every case holds on every ISA and thread count. Each scene of the suite (the
// extremes included) gives the scalar kernel's single-threaded visibility buffer, ids and
// depth bits, with every other ISA the CPU runs, each at another thread count.
TEST(FiniteOutputs, EverySceneSameVisibilityOnEveryIsaAndThreadCount) {
    constexpr int W = 640, H = 360;
    struct Variant {
        Isa isa;
        int threads;
    };
    std::vector<Variant> variants;
    const int threadCounts[] = {3, 2, 8};
    int k = 0;
    for (const Isa isa : compiledIsas())
        if (isa != Isa::Scalar && isSupported(isa)) variants.push_back({isa, threadCounts[k++ % 3]});
    variants.push_back({Isa::Scalar, 8});
    uint64_t scenes = 0;
    for (const Named& n : everyScene()) {
        const scene::Scene s = n.make();
        const CameraSetup cam = resolveCamera(s, {}, W, H);
        RenderOptions o;
        o.isa = Isa::Scalar;
        o.threads = 1;
        VisibilityBuffer ref;
        Renderer(s, o).rasterize(cam, ref);
        for (const Variant v : variants) {
            o.isa = v.isa;
            o.threads = v.threads;
            VisibilityBuffer vb;
            Renderer(s, o).rasterize(cam, vb);
            EXPECT_TRUE(vb.instId == ref.instId && vb.primId == ref.primId)
                << n.name << ": ids differ on " << isaName(v.isa) << " with " << v.threads << " threads";
            EXPECT_EQ(std::memcmp(vb.depthKey.data(), ref.depthKey.data(), ref.depthKey.size() * sizeof(double)), 0)
                << n.name << ": depth differs on " << isaName(v.isa) << " with " << v.threads << " threads";
        }
        ++scenes;
    }
    EXPECT_GE(scenes, 22u + 6u + 12u);
}

// A file the way a hostile or sloppy exporter writes it: normals (0, 0, 0), NaN and
// infinite in the binary buffer, a double-sided material seen from behind, a point light
// of intensity 1e6 one centimetre off the surface and a spot light of 1e6 on it.
std::string base64(const std::vector<unsigned char>& bytes) {
    static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < bytes.size(); i += 3) {
        const uint32_t n = uint32_t(bytes[i]) << 16 | (i + 1 < bytes.size() ? uint32_t(bytes[i + 1]) << 8 : 0) |
                           (i + 2 < bytes.size() ? bytes[i + 2] : 0);
        out += kAlphabet[n >> 18 & 63];
        out += kAlphabet[n >> 12 & 63];
        out += i + 1 < bytes.size() ? kAlphabet[n >> 6 & 63] : '=';
        out += i + 2 < bytes.size() ? kAlphabet[n & 63] : '=';
    }
    return out;
}

std::string hostileGltf() {
    const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
    const float positions[] = {-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0, 0, 0, 0};
    const float normals[] = {0, 0, 0, nan, nan, nan, inf, 0, 1, 0, 0, 1, 0, 0, 1};
    const uint16_t indices[] = {0, 1, 4, 1, 2, 4, 2, 3, 4, 3, 0, 4};
    std::vector<unsigned char> bin(sizeof positions + sizeof normals + sizeof indices);
    std::memcpy(bin.data(), positions, sizeof positions);
    std::memcpy(bin.data() + sizeof positions, normals, sizeof normals);
    std::memcpy(bin.data() + sizeof positions + sizeof normals, indices, sizeof indices);
    char json[4096];
    std::snprintf(json, sizeof json, R"({
  "asset": {"version": "2.0"},
  "extensionsUsed": ["KHR_lights_punctual"],
  "extensions": {"KHR_lights_punctual": {"lights": [
    {"type": "point", "intensity": 1e6, "color": [1, 0.9, 0.8]},
    {"type": "spot", "intensity": 1e6, "spot": {"innerConeAngle": 0.2, "outerConeAngle": 0.7}}]}},
  "scene": 0,
  "scenes": [{"nodes": [0, 1, 2, 3]}],
  "nodes": [{"mesh": 0},
            {"extensions": {"KHR_lights_punctual": {"light": 0}}, "translation": [0.3, 0.2, -0.01]},
            {"extensions": {"KHR_lights_punctual": {"light": 1}}, "translation": [-0.4, 0.1, 0]},
            {"camera": 0, "translation": [0.2, 0.1, -2.5], "rotation": [0, 1, 0, 0]}],
  "cameras": [{"type": "perspective", "perspective": {"yfov": 0.9, "znear": 0.01}}],
  "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2, "material": 0}]}],
  "materials": [{"doubleSided": true, "pbrMetallicRoughness": {"baseColorFactor": [0.8, 0.7, 0.6, 1],
                 "metallicFactor": 0.2, "roughnessFactor": 0.0}}],
  "buffers": [{"byteLength": %zu, "uri": "data:application/octet-stream;base64,%s"}],
  "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 60},
                  {"buffer": 0, "byteOffset": 60, "byteLength": 60},
                  {"buffer": 0, "byteOffset": 120, "byteLength": 24}],
  "accessors": [{"bufferView": 0, "componentType": 5126, "count": 5, "type": "VEC3", "min": [-1, -1, 0], "max": [1, 1, 0]},
                {"bufferView": 1, "componentType": 5126, "count": 5, "type": "VEC3"},
                {"bufferView": 2, "componentType": 5123, "count": 12, "type": "SCALAR"}]
})",
                  bin.size(), base64(bin).c_str());
    return json;
}

TEST(FiniteOutputs, HostileNormalsAndMillionCandelaLightsThroughExr) {
    const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                      ("tessera-finite-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string gltf = (dir / "hostile.gltf").string(), exr = (dir / "hostile.exr").string();
    std::ofstream(gltf) << hostileGltf();
    const scene::Scene s = scene::loadGltf(gltf);
    ASSERT_EQ(s.lights.size(), 2u);
    ASSERT_EQ(s.cameras.size(), 1u);
    constexpr int W = 320, H = 240;
    const CameraSetup cam = resolveCamera(s, {}, W, H);
    RenderOptions o;
    o.normalLayer = o.albedoLayer = true;
    Renderer r(s, o);
    VisibilityBuffer vb;
    FrameTargets t;
    r.render(cam, vb, t);
    const Scan a = scan(vb, t);
    EXPECT_GT(a.covered, 10000u) << "the camera must see the (back of the) quad";
    EXPECT_EQ(a.bad, 0u) << a.first;
    float maxR = 0.0f;
    for (size_t i = 0; i < vb.instId.size(); ++i) maxR = std::max(maxR, t.rgba[i * 4]);
    EXPECT_GT(maxR, 1e6f) << "a light of 1e6 at 1 cm must give values far above 1";

    scene::ImageLayers layers;
    layers.width = W;
    layers.height = H;
    layers.rgba = t.rgba.data();
    layers.z = t.z.data();
    layers.instId = vb.instId.data();
    layers.primId = vb.primId.data();
    layers.normal = t.normal.data();
    layers.albedo = t.albedo.data();
    scene::writeExr(exr, layers);
    const scene::ExrImage back = scene::readExr(exr);
    ASSERT_EQ(back.rgba.size(), t.rgba.size());
    EXPECT_EQ(std::memcmp(back.rgba.data(), t.rgba.data(), t.rgba.size() * sizeof(float)), 0) << "EXR must keep float32 RGBA";
    EXPECT_EQ(std::memcmp(back.normal.data(), t.normal.data(), t.normal.size() * sizeof(float)), 0);
    EXPECT_EQ(std::memcmp(back.z.data(), t.z.data(), t.z.size() * sizeof(float)), 0);
    std::printf("[finite] hostile glTF: %llu px covered, max R %.6g (kept bit for bit through EXR), %llu bad pixels\n",
                (unsigned long long)a.covered, double(maxR), (unsigned long long)a.bad);
    std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace tessera
