// SPDX-License-Identifier: Apache-2.0
//
// gltf_loader_test.cpp — tests of scene/gltf_loader.cpp, gltf_validate.cpp and
// scene_summary.cpp: every scene of shared/scenes/MANIFEST.tsv against its counts, tiny
// glTF files written at test time for each rule of the contract (strip and fan order,
// index widths, sparse accessors, normalized attributes, transforms, instIds, default
// scene, materials, images, lights, cameras), and malformed files that must give one-line
// LoadErrors and never crash (also under fuzzed truncation and byte flips).
#include "scene/gltf_loader.h"

#include <gtest/gtest.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <glm/glm.hpp>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "scene/material.h"
#include "scene/scene_summary.h"

// Static: tessera_image compiles its own copy. The JPEG encoder makes test images.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_image_write.h>
#pragma GCC diagnostic pop
#include <zlib.h>

namespace tessera::scene {
namespace {

using nlohmann::json;

constexpr int kByte = 5121;   // UNSIGNED_BYTE
constexpr int kShort = 5123;  // UNSIGNED_SHORT
constexpr int kUint = 5125;   // UNSIGNED_INT
constexpr int kFloat = 5126;

const std::string kSharedScenes = std::string(TESSERA_SHARED_DIR) + "/scenes";

// --- Writing small files ---------------------------------------------------------------

std::string base64(const std::vector<uint8_t>& bytes) {
    static const char* kAlphabet =
        "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    std::string out;
    for (size_t i = 0; i < bytes.size(); i += 3) {
        const uint32_t b0 = bytes[i], b1 = i + 1 < bytes.size() ? bytes[i + 1] : 0,
                       b2 = i + 2 < bytes.size() ? bytes[i + 2] : 0;
        const uint32_t v = b0 << 16 | b1 << 8 | b2;
        out += kAlphabet[v >> 18 & 63];
        out += kAlphabet[v >> 12 & 63];
        out += i + 1 < bytes.size() ? kAlphabet[v >> 6 & 63] : '=';
        out += i + 2 < bytes.size() ? kAlphabet[v & 63] : '=';
    }
    return out;
}

void putU32(std::vector<uint8_t>& out, uint32_t v) {
    for (int i = 0; i < 4; ++i) out.push_back(uint8_t(v >> (8 * i)));
}

void putU32be(std::vector<uint8_t>& out, uint32_t v) {
    for (int i = 3; i >= 0; --i) out.push_back(uint8_t(v >> (8 * i)));
}

uint32_t crc32(const uint8_t* data, size_t size) {
    uint32_t crc = 0xFFFFFFFFu;
    for (size_t i = 0; i < size; ++i) {
        crc ^= data[i];
        for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
    }
    return ~crc;
}

// A PNG file around one zlib stream: IHDR, one IDAT, IEND.
std::vector<uint8_t> pngAround(int width, int height, int colorType, int bitDepth,
                               const std::vector<uint8_t>& zlib) {
    std::vector<uint8_t> png = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    auto chunk = [&](const char* type, const std::vector<uint8_t>& data) {
        putU32be(png, uint32_t(data.size()));
        std::vector<uint8_t> body(type, type + 4);
        body.insert(body.end(), data.begin(), data.end());
        png.insert(png.end(), body.begin(), body.end());
        putU32be(png, crc32(body.data(), body.size()));
    };
    std::vector<uint8_t> header;
    putU32be(header, uint32_t(width));
    putU32be(header, uint32_t(height));
    header.insert(header.end(), {uint8_t(bitDepth), uint8_t(colorType), 0, 0, 0});
    chunk("IHDR", header);
    chunk("IDAT", zlib);
    chunk("IEND", {});
    return png;
}

// An uncompressed PNG (zlib "stored" blocks), so tests can make 8- and 16-bit images of
// 1-4 channels without an encoder. `samples` are row-major, one value per channel.
std::vector<uint8_t> makePng(int width, int height, int colorType, int bitDepth,
                             const std::vector<uint16_t>& samples) {
    const int channels = colorType == 0 ? 1 : colorType == 2 ? 3 : colorType == 4 ? 2 : 4;
    std::vector<uint8_t> raw;
    for (int y = 0; y < height; ++y) {
        raw.push_back(0);  // filter: none
        for (int i = 0; i < width * channels; ++i) {
            const uint16_t v = samples[size_t(y * width * channels + i)];
            if (bitDepth == 16) raw.push_back(uint8_t(v >> 8));
            raw.push_back(uint8_t(v));
        }
    }
    std::vector<uint8_t> zlib = {0x78, 0x01};
    for (size_t at = 0; at < raw.size() || at == 0; at += 65535) {
        const size_t n = std::min<size_t>(65535, raw.size() - at);
        zlib.push_back(at + n >= raw.size() ? 1 : 0);
        zlib.push_back(uint8_t(n));
        zlib.push_back(uint8_t(n >> 8));
        zlib.push_back(uint8_t(~n));
        zlib.push_back(uint8_t(~n >> 8));
        zlib.insert(zlib.end(), raw.begin() + long(at), raw.begin() + long(at + n));
        if (raw.empty()) break;
    }
    uint32_t a = 1, b = 0;
    for (uint8_t v : raw) {
        a = (a + v) % 65521;
        b = (b + a) % 65521;
    }
    putU32be(zlib, b << 16 | a);
    return pngAround(width, height, colorType, bitDepth, zlib);
}

/// Builds a glTF document and its one binary buffer; written as .gltf (data: URI) or .glb.
struct GltfBuilder {
    json doc = {{"asset", {{"version", "2.0"}}}};
    std::vector<uint8_t> bin;

    int view(const void* data, size_t size, int stride = 0) {
        while (bin.size() % 4 != 0) bin.push_back(0);
        const size_t offset = bin.size();
        bin.insert(bin.end(), static_cast<const uint8_t*>(data),
                   static_cast<const uint8_t*>(data) + size);
        json v = {{"buffer", 0}, {"byteOffset", offset}, {"byteLength", size}};
        if (stride != 0) v["byteStride"] = stride;
        doc["bufferViews"].push_back(v);
        return int(doc["bufferViews"].size() - 1);
    }
    template <class T>
    int view(const std::vector<T>& values, int stride = 0) {
        return view(values.data(), values.size() * sizeof(T), stride);
    }
    int accessor(int bufferView, int componentType, size_t count, const char* type,
                 bool normalized = false) {
        json a = {{"componentType", componentType}, {"count", count}, {"type", type}};
        if (bufferView >= 0) a["bufferView"] = bufferView;
        if (normalized) a["normalized"] = true;
        doc["accessors"].push_back(a);
        return int(doc["accessors"].size() - 1);
    }
    int positions(const std::vector<glm::vec3>& p) {
        return accessor(view(p), kFloat, p.size(), "VEC3");
    }
    template <class T>
    int indices(const std::vector<T>& values, int componentType) {
        return accessor(view(values), componentType, values.size(), "SCALAR");
    }
    int mesh(json primitives) {
        doc["meshes"].push_back({{"primitives", primitives}});
        return int(doc["meshes"].size() - 1);
    }
    int node(json n) {
        doc["nodes"].push_back(n);
        return int(doc["nodes"].size() - 1);
    }
    void scene(std::vector<int> roots) {
        doc["scenes"] = json::array({{{"nodes", roots}}});
        doc["scene"] = 0;
    }
    // The document with its buffer as a data: URI (.gltf).
    json gltf() const {
        json d = doc;
        if (!bin.empty())
            d["buffers"] =
                json::array({{{"byteLength", bin.size()},
                              {"uri", "data:application/octet-stream;base64," + base64(bin)}}});
        return d;
    }
    // A GLB of this document, its buffer 0 being the BIN chunk.
    std::vector<uint8_t> glb() const {
        json d = doc;
        if (!bin.empty()) d["buffers"] = json::array({{{"byteLength", bin.size()}}});
        return assembleGlb(d, bin);
    }
    // JSON chunk padded with spaces, BIN chunk with zeros (glTF "GLB File Format").
    static std::vector<uint8_t> assembleGlb(const json& d, const std::vector<uint8_t>& binary) {
        std::string text = d.dump();
        while (text.size() % 4 != 0) text += ' ';
        std::vector<uint8_t> body = binary;
        while (body.size() % 4 != 0) body.push_back(0);
        std::vector<uint8_t> out;
        putU32(out, 0x46546C67u);
        putU32(out, 2);
        putU32(out, uint32_t(12 + 8 + text.size() + (body.empty() ? 0 : 8 + body.size())));
        putU32(out, uint32_t(text.size()));
        putU32(out, 0x4E4F534Au);
        out.insert(out.end(), text.begin(), text.end());
        if (!body.empty()) {
            putU32(out, uint32_t(body.size()));
            putU32(out, 0x004E4942u);
            out.insert(out.end(), body.begin(), body.end());
        }
        return out;
    }
};

// One triangle (0,0,0), (1,0,0), (0,1,0) on one node: the base of many tests.
GltfBuilder oneTriangle() {
    GltfBuilder b;
    const int pos = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}}}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    return b;
}

class GltfLoaderTest : public ::testing::Test {
protected:
    void SetUp() override {
        const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
        std::string name = std::string(info->test_suite_name()) + "_" + info->name();
        for (char& c : name)
            if (!std::isalnum((unsigned char)c)) c = '_';
        dir_ = std::filesystem::temp_directory_path() /
               ("tessera_gltf_" + std::to_string(::getpid()) + "_" + name);
        std::filesystem::remove_all(dir_);
        std::filesystem::create_directories(dir_);
    }
    void TearDown() override { std::filesystem::remove_all(dir_); }

    std::string write(const std::string& name, const std::vector<uint8_t>& bytes) const {
        const std::string path = (dir_ / name).string();
        std::ofstream(path, std::ios::binary)
            .write(reinterpret_cast<const char*>(bytes.data()), long(bytes.size()));
        return path;
    }
    std::string write(const std::string& name, const std::string& text) const {
        return write(name, std::vector<uint8_t>(text.begin(), text.end()));
    }
    std::string write(const std::string& name, const json& doc) const {
        return write(name, doc.dump());
    }

    Scene load(const GltfBuilder& b) const { return loadGltf(write("scene.gltf", b.gltf())); }

    // Loading must throw a one-line LoadError "PATH: ..." that mentions `keyword`.
    void expectLoadError(const std::string& path, const std::string& keyword) const {
        try {
            loadGltf(path);
            ADD_FAILURE() << path << " loaded, expected an error mentioning \"" << keyword << "\"";
        } catch (const LoadError& e) {
            const std::string what = e.what();
            EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << what;
            EXPECT_NE(what.find(keyword), std::string::npos) << what;
            EXPECT_EQ(what.find('\n'), std::string::npos) << what;
        }
    }
    void expectLoadError(const json& doc, const std::string& keyword) const {
        expectLoadError(write("bad.gltf", doc), keyword);
    }

    std::filesystem::path dir_;
};

std::vector<uint32_t> indicesOf(const Scene& s, size_t draw = 0) {
    return s.primitives[s.draws.at(draw).primitive].indices;
}

// --- Every scene of MANIFEST.tsv ---------------------------------------------------------

struct ManifestRow {
    std::map<std::string, std::string> fields;
    const std::string& operator[](const std::string& key) const { return fields.at(key); }
};

// GoogleTest names a failing row by its scene, not by its bytes.
void PrintTo(const ManifestRow& row, std::ostream* out) { *out << row.fields.at("name"); }

std::vector<ManifestRow> readManifest() {
    std::ifstream in(kSharedScenes + "/MANIFEST.tsv");
    std::vector<ManifestRow> rows;
    std::vector<std::string> header;
    for (std::string line; std::getline(in, line);) {
        std::vector<std::string> cells;
        std::stringstream cellStream(line);
        for (std::string cell; std::getline(cellStream, cell, '\t');) cells.push_back(cell);
        if (header.empty()) {
            header = cells;
            continue;
        }
        ManifestRow row;
        for (size_t i = 0; i < header.size() && i < cells.size(); ++i)
            row.fields[header[i]] = cells[i];
        rows.push_back(row);
    }
    return rows;
}

// The file's JSON, from a GLB's first chunk or the whole .gltf.
json readGltfJson(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.size() >= 20 && std::memcmp(bytes.data(), "glTF", 4) == 0) {
        uint32_t length;
        std::memcpy(&length, bytes.data() + 12, 4);
        return json::parse(bytes.begin() + 20, bytes.begin() + 20 + length);
    }
    return json::parse(bytes.begin(), bytes.end());
}

// Nodes of the JSON's default scene, found independently of the loader.
std::vector<json> defaultSceneNodes(const json& doc) {
    const json nodes = doc.value("nodes", json::array());
    std::vector<int> stack;
    if (doc.contains("scenes") && !doc["scenes"].empty()) {
        const json& scene = doc["scenes"][doc.value("scene", 0)];
        for (int n : scene.value("nodes", std::vector<int>())) stack.push_back(n);
    } else {
        std::vector<bool> child(nodes.size(), false);
        for (const json& n : nodes)
            for (int c : n.value("children", std::vector<int>())) child[size_t(c)] = true;
        for (size_t i = 0; i < nodes.size(); ++i)
            if (!child[i]) stack.push_back(int(i));
    }
    std::vector<json> out;
    while (!stack.empty()) {
        const int n = stack.back();
        stack.pop_back();
        out.push_back(nodes[size_t(n)]);
        for (int c : nodes[size_t(n)].value("children", std::vector<int>())) stack.push_back(c);
    }
    return out;
}

std::string yesPartialNo(size_t with, size_t total) {
    return with == 0 ? "no" : with == total ? "yes" : "partial";
}

class ManifestScene : public ::testing::TestWithParam<ManifestRow> {};

TEST_P(ManifestScene, LoadsWithTheManifestCounts) {
    const ManifestRow& row = GetParam();
    const std::string path = kSharedScenes + "/" + row["relative_path"];
    const Scene scene = loadGltf(path);

    uint64_t triangles = 0, vertices = 0;
    size_t withNormals = 0, withUv = 0, withColors = 0;
    uint32_t lastInstId = 0;
    for (size_t i = 0; i < scene.draws.size(); ++i) {
        const Draw& d = scene.draws[i];
        ASSERT_LT(d.primitive, scene.primitives.size());
        ASSERT_LT(d.instId, scene.instanceCount);
        if (i > 0) {
            EXPECT_GT(d.instId, lastInstId) << "draws must be in instId order";
        }
        lastInstId = d.instId;
        const Primitive& p = scene.primitives[d.primitive];
        triangles += p.triangleCount();
        vertices += p.positions.size();
        withNormals += !p.normals.empty();
        withUv += !p.uv0.empty();
        withColors += !p.colors.empty();
        // scene.h's invariants: attributes match the vertex count, indices are in range.
        for (size_t n : {p.normals.size(), p.uv0.size(), p.uv1.size(), p.colors.size()})
            EXPECT_TRUE(n == 0 || n == p.positions.size());
        EXPECT_EQ(p.indices.size() % 3, 0u);
        for (uint32_t index : p.indices) ASSERT_LT(index, p.positions.size());
        EXPECT_EQ(d.mirrored, glm::determinant(d.world) < 0.0);
        EXPECT_TRUE(p.material == -1 || size_t(p.material) < scene.materials.size());
    }
    EXPECT_EQ(triangles, std::stoull(row["triangle_count"]));
    EXPECT_EQ(scene.triangleCount(), std::stoull(row["triangle_count"]));
    EXPECT_EQ(vertices, std::stoull(row["vertex_count"]));
    EXPECT_EQ(yesPartialNo(withNormals, scene.draws.size()), row["has_normals"]);
    EXPECT_EQ(yesPartialNo(withUv, scene.draws.size()), row["has_uv"]);
    EXPECT_EQ(yesPartialNo(withColors, scene.draws.size()), row["has_vertex_colors"]);
    EXPECT_EQ(row["has_textures"] == "yes", !scene.images.empty());
    for (const Image& image : scene.images) {
        EXPECT_GT(image.width, 0);
        EXPECT_EQ(image.rgba8.size() + image.texels.size() * 4, image.texelCount() * 4);
    }

    // MANIFEST counts the camera and light objects a file declares; the scene holds one
    // per node of the default scene that instances them.
    const json doc = readGltfJson(path);
    const size_t declaredCameras = doc.value("cameras", json::array()).size();
    size_t declaredLights = 0;
    if (doc.contains("extensions") && doc["extensions"].contains("KHR_lights_punctual"))
        declaredLights = doc["extensions"]["KHR_lights_punctual"]["lights"].size();
    EXPECT_EQ(declaredCameras, std::stoull(row["cameras"]));
    EXPECT_EQ(declaredLights, std::stoull(row["lights"]));
    size_t cameraNodes = 0, lightNodes = 0;
    for (const json& node : defaultSceneNodes(doc)) {
        cameraNodes += node.contains("camera");
        lightNodes +=
            node.contains("extensions") && node["extensions"].contains("KHR_lights_punctual");
    }
    EXPECT_EQ(scene.cameras.size(), cameraNodes);
    EXPECT_EQ(scene.lights.size(), lightNodes);

    const std::string summary = describeScene(scene);
    EXPECT_NE(summary.find("triangles: " + row["triangle_count"] + "\n"), std::string::npos)
        << summary;
    EXPECT_NE(summary.find("vertices: " + row["vertex_count"] + "\n"), std::string::npos)
        << summary;
}

INSTANTIATE_TEST_SUITE_P(Shared, ManifestScene, ::testing::ValuesIn(readManifest()),
                         [](const ::testing::TestParamInfo<ManifestRow>& info) {
                             std::string name = info.param["name"];
                             for (char& c : name)
                                 if (!std::isalnum((unsigned char)c)) c = '_';
                             return name;
                         });

TEST(ManifestScenes, ManifestHasRows) { EXPECT_GE(readManifest().size(), 20u); }

// --- Triangle expansion and indices -----------------------------------------------------

const std::vector<glm::vec3> kFivePoints = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {0, 2, 0}};

TEST_F(GltfLoaderTest, TriangleStripFollowsGltfOrder) {
    GltfBuilder b;
    const int pos = b.positions(kFivePoints);
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}}}, {"mode", 5}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    // triangle i = (v_i, v_{i+1+i%2}, v_{i+2-i%2})
    EXPECT_EQ(indicesOf(load(b)), (std::vector<uint32_t>{0, 1, 2, 1, 3, 2, 2, 3, 4}));
}

TEST_F(GltfLoaderTest, IndexedTriangleStripFollowsGltfOrder) {
    GltfBuilder b;
    const int pos = b.positions(kFivePoints);
    const int idx = b.indices(std::vector<uint16_t>{4, 3, 2, 1, 0}, kShort);
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}, {"mode", 5}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    EXPECT_EQ(indicesOf(load(b)), (std::vector<uint32_t>{4, 3, 2, 3, 1, 2, 2, 1, 0}));
}

// Lines (modes 1-3) become line quads (scene.h Primitive::lineSegments): segment k's ends
// copied to vertices 4k, 4k+1 and 4k+2, 4k+3 with their colours, two triangles a segment,
// in glTF's segment order; an index out of range is refused as for triangles.
TEST_F(GltfLoaderTest, LineModesBecomeLineQuadsInGltfOrder) {
    GltfBuilder b;
    const int pos = b.positions(kFivePoints);
    std::vector<glm::vec4> colours;
    for (int i = 0; i < 5; ++i) colours.push_back({0.1f * i, 0.2f, 0.3f, 1.0f});
    const int col = b.accessor(b.view(colours), kFloat, colours.size(), "VEC4");
    const int idx = b.indices(std::vector<uint16_t>{4, 0, 2}, kShort);
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}, {"COLOR_0", col}}}, {"mode", 1}},   // LINES
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 3}},                       // LINE_STRIP
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 2}},                       // LINE_LOOP
                        {{"attributes", {{"POSITION", pos}}}, {"indices", idx}, {"mode", 3}}}));  // indexed strip
    b.node({{"mesh", 0}});
    b.scene({0});
    const Scene s = load(b);
    ASSERT_EQ(s.draws.size(), 4u);
    const std::vector<std::vector<std::pair<int, int>>> expected = {
        {{0, 1}, {2, 3}},                  // LINES: pairs, the fifth vertex ignored
        {{0, 1}, {1, 2}, {2, 3}, {3, 4}},  // LINE_STRIP
        {{0, 1}, {1, 2}, {2, 3}, {3, 4}, {4, 0}},  // LINE_LOOP: back to the first
        {{4, 0}, {0, 2}}};                 // by its indices
    for (size_t d = 0; d < 4; ++d) {
        const Primitive& p = s.primitives[s.draws[d].primitive];
        ASSERT_EQ(p.lineSegments, expected[d].size()) << d;
        ASSERT_EQ(p.triangleCount(), 2 * expected[d].size()) << d;
        ASSERT_EQ(p.positions.size(), 4 * expected[d].size()) << d;
        EXPECT_TRUE(p.normals.empty());
        for (size_t k = 0; k < expected[d].size(); ++k) {
            const auto [a, e] = expected[d][k];
            for (size_t c = 0; c < 4; ++c) {
                const int end = c < 2 ? a : e;
                EXPECT_EQ(p.positions[4 * k + c], kFivePoints[size_t(end)]) << d << " " << k << " " << c;
                if (d == 0) {
                    EXPECT_EQ(p.colors[4 * k + c], colours[size_t(end)]);
                }
            }
            const uint32_t q = uint32_t(4 * k);
            EXPECT_EQ(std::vector<uint32_t>(p.indices.begin() + long(6 * k), p.indices.begin() + long(6 * k + 6)),
                      (std::vector<uint32_t>{q, q + 1, q + 2, q, q + 2, q + 3}));
        }
    }
    std::string warnings;
    for (const std::string& w : s.warnings) warnings += w + "\n";
    EXPECT_NE(warnings.find("LINES with 5 vertices"), std::string::npos) << warnings;

    GltfBuilder bad;
    const int badPos = bad.positions(kFivePoints);
    const int badIdx = bad.indices(std::vector<uint16_t>{0, 5}, kShort);
    bad.mesh(json::array({{{"attributes", {{"POSITION", badPos}}}, {"indices", badIdx}, {"mode", 1}}}));
    bad.node({{"mesh", 0}});
    bad.scene({0});
    expectLoadError(bad.gltf(), "index value 5 at element 1");
}

TEST_F(GltfLoaderTest, TriangleFanFollowsGltfOrder) {
    GltfBuilder b;
    const int pos = b.positions(kFivePoints);
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}}}, {"mode", 6}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    // triangle i = (v_{i+1}, v_{i+2}, v_0)
    EXPECT_EQ(indicesOf(load(b)), (std::vector<uint32_t>{1, 2, 0, 2, 3, 0, 3, 4, 0}));
}

TEST_F(GltfLoaderTest, ShortStripsAndFansHaveNoTriangles) {
    GltfBuilder b;
    const int pos = b.positions({{0, 0, 0}, {1, 0, 0}});
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}}}, {"mode", 5}},
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 6}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    const Scene s = load(b);
    ASSERT_EQ(s.draws.size(), 2u);
    EXPECT_EQ(s.triangleCount(), 0u);
}

class IndexWidth : public GltfLoaderTest, public ::testing::WithParamInterface<int> {};

TEST_P(IndexWidth, ReadsEveryIndexWidth) {
    GltfBuilder b;
    const int pos = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}});
    const std::vector<uint32_t> want = {2, 0, 1, 3, 2, 1};
    int idx = -1;
    if (GetParam() == kByte) idx = b.indices(std::vector<uint8_t>(want.begin(), want.end()), kByte);
    if (GetParam() == kShort)
        idx = b.indices(std::vector<uint16_t>(want.begin(), want.end()), kShort);
    if (GetParam() == kUint) idx = b.indices(want, kUint);
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    EXPECT_EQ(indicesOf(load(b)), want);
}

INSTANTIATE_TEST_SUITE_P(Widths, IndexWidth, ::testing::Values(kByte, kShort, kUint));

TEST_F(GltfLoaderTest, NonIndexedTrianglesUseVertexOrder) {
    GltfBuilder b;
    const int pos = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}, {2, 2, 0}});
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}}}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    const Scene s = load(b);
    EXPECT_EQ(indicesOf(s), (std::vector<uint32_t>{0, 1, 2, 3, 4, 5}));
    EXPECT_TRUE(s.warnings.empty());
}

TEST_F(GltfLoaderTest, TrailingTriangleVerticesAreDroppedWithAWarning) {
    GltfBuilder b;
    const int pos = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}, {2, 1, 0}});
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}}}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    const Scene s = load(b);
    EXPECT_EQ(indicesOf(s), (std::vector<uint32_t>{0, 1, 2}));
    EXPECT_EQ(s.primitives[0].positions.size(), 5u);  // vertex arrays stay whole
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("not a multiple of 3"), std::string::npos) << s.warnings[0];
}

TEST_F(GltfLoaderTest, DegenerateTrianglesKeepTheirPrimId) {
    GltfBuilder b;
    const int pos = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    const int idx = b.indices(std::vector<uint16_t>{0, 0, 1, 0, 1, 2}, kShort);
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    const Scene s = load(b);
    EXPECT_EQ(s.primitives[0].triangleCount(), 2u);
    EXPECT_EQ(indicesOf(s), (std::vector<uint32_t>{0, 0, 1, 0, 1, 2}));
}

// --- Accessors: sparse, normalized, stride ----------------------------------------------

TEST_F(GltfLoaderTest, SparseAccessorReplacesElements) {
    GltfBuilder b;
    const int pos = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}});
    const int idxView = b.view(std::vector<uint16_t>{1, 3});
    const int valView = b.view(std::vector<glm::vec3>{{5, 6, 7}, {8, 9, 10}});
    b.doc["accessors"][pos]["sparse"] = {
        {"count", 2},
        {"indices", {{"bufferView", idxView}, {"componentType", kShort}}},
        {"values", {{"bufferView", valView}}}};
    // A second, data-less accessor: zeros plus the same substitutions.
    const int zeros = b.accessor(-1, kFloat, 4, "VEC3");
    b.doc["accessors"][zeros]["sparse"] = b.doc["accessors"][pos]["sparse"];
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}}}, {"mode", 0}},  // points: never drawn
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 6}},
                        {{"attributes", {{"POSITION", zeros}}}, {"mode", 6}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    const Scene s = load(b);
    ASSERT_EQ(s.draws.size(), 2u);
    EXPECT_EQ(s.primitives[s.draws[0].primitive].positions,
              (std::vector<glm::vec3>{{0, 0, 0}, {5, 6, 7}, {0, 1, 0}, {8, 9, 10}}));
    EXPECT_EQ(s.primitives[s.draws[1].primitive].positions,
              (std::vector<glm::vec3>{{0, 0, 0}, {5, 6, 7}, {0, 0, 0}, {8, 9, 10}}));
}

TEST_F(GltfLoaderTest, NormalizedColorsAndTexcoordsAreScaled) {
    GltfBuilder b;
    const int pos = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    // COLOR_0: unsigned byte VEC4; unsigned short VEC3 with byteStride 8 (A becomes 1).
    const int c8 =
        b.accessor(b.view(std::vector<uint8_t>{255, 0, 128, 51, 0, 255, 0, 255, 1, 2, 3, 4}), kByte,
                   3, "VEC4", true);
    const std::vector<uint16_t> c16 = {65535, 0, 32768, 0, 0, 65535, 0, 0, 13107, 13107, 13107, 0};
    const int c16a = b.accessor(b.view(c16, 8), kShort, 3, "VEC3", true);
    // TEXCOORD_0: unsigned byte VEC2 with byteStride 4; TEXCOORD_1: unsigned short VEC2.
    const int t8 =
        b.accessor(b.view(std::vector<uint8_t>{0, 255, 0, 0, 51, 102, 0, 0, 255, 255, 0, 0}, 4),
                   kByte, 3, "VEC2", true);
    const int t16 = b.accessor(b.view(std::vector<uint16_t>{65535, 0, 0, 65535, 32768, 32768}),
                               kShort, 3, "VEC2", true);
    const int cf = b.accessor(b.view(std::vector<float>{0.25f, 0.5f, 0.75f, 1, 1, 1, 0, 0, 0}),
                              kFloat, 3, "VEC3");
    b.mesh(json::array(
        {{{"attributes",
           {{"POSITION", pos}, {"COLOR_0", c8}, {"TEXCOORD_0", t8}, {"TEXCOORD_1", t16}}}},
         {{"attributes", {{"POSITION", pos}, {"COLOR_0", c16a}}}},
         {{"attributes", {{"POSITION", pos}, {"COLOR_0", cf}}}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    const Scene s = load(b);
    ASSERT_EQ(s.draws.size(), 3u);
    const Primitive& p0 = s.primitives[s.draws[0].primitive];
    EXPECT_EQ(p0.colors[0], glm::vec4(1.0f, 0.0f, 128 / 255.0f, 0.2f));
    EXPECT_EQ(p0.colors[2], glm::vec4(1 / 255.0f, 2 / 255.0f, 3 / 255.0f, 4 / 255.0f));
    EXPECT_EQ(p0.uv0, (std::vector<glm::vec2>{{0.0f, 1.0f}, {0.2f, 0.4f}, {1.0f, 1.0f}}));
    EXPECT_EQ(p0.uv1[0], glm::vec2(1.0f, 0.0f));
    EXPECT_EQ(p0.uv1[2], glm::vec2(32768 / 65535.0f, 32768 / 65535.0f));
    const Primitive& p1 = s.primitives[s.draws[1].primitive];
    EXPECT_EQ(p1.colors[0], glm::vec4(1.0f, 0.0f, 32768 / 65535.0f, 1.0f));
    EXPECT_EQ(p1.colors[2], glm::vec4(0.2f, 0.2f, 0.2f, 1.0f));
    const Primitive& p2 = s.primitives[s.draws[2].primitive];
    EXPECT_EQ(p2.colors[0], glm::vec4(0.25f, 0.5f, 0.75f, 1.0f));
    EXPECT_TRUE(p2.uv0.empty());
    EXPECT_TRUE(p2.normals.empty());
}

TEST_F(GltfLoaderTest, InterleavedAttributesHonourByteStride) {
    GltfBuilder b;
    // position xyz + normal xyz per vertex, 24 bytes.
    const std::vector<float> interleaved = {0, 0, 0, 0, 0, 1, 1, 0, 0, 0, 1, 0, 0, 1, 0, 1, 0, 0};
    const int v = b.view(interleaved, 24);
    const int pos = b.accessor(v, kFloat, 3, "VEC3");
    const int nrm = b.accessor(v, kFloat, 3, "VEC3");
    b.doc["accessors"][nrm]["byteOffset"] = 12;
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}, {"NORMAL", nrm}}}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    const Scene s = load(b);
    EXPECT_EQ(s.primitives[0].positions, (std::vector<glm::vec3>{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}));
    EXPECT_EQ(s.primitives[0].normals, (std::vector<glm::vec3>{{0, 0, 1}, {0, 1, 0}, {1, 0, 0}}));
}

// --- Nodes, instIds, default scene ------------------------------------------------------

TEST_F(GltfLoaderTest, NodeMatrixAndTrsCompose) {
    GltfBuilder b = oneTriangle();
    b.doc["nodes"] = json::array();
    // Parent: column-major matrix = translate (10, 0, 0) * scale 2. Child: T * R * S with
    // R = 90 degrees about +Z.
    b.node({{"matrix", {2, 0, 0, 0, 0, 2, 0, 0, 0, 0, 2, 0, 10, 0, 0, 1}}, {"children", {1}}});
    const double h = std::sqrt(0.5);
    b.node({{"mesh", 0},
            {"translation", {0, 1, 0}},
            {"rotation", {0, 0, h, h}},
            {"scale", {1, 2, 3}}});
    b.scene({0});
    const Scene s = load(b);
    ASSERT_EQ(s.draws.size(), 1u);
    const glm::dmat4& w = s.draws[0].world;
    auto apply = [&](glm::dvec3 p) { return glm::dvec3(w * glm::dvec4(p, 1.0)); };
    // (1,0,0): S -> (1,0,0), R -> (0,1,0), T -> (0,2,0), parent -> (10,4,0).
    const glm::dvec3 a = apply({1, 0, 0}), c = apply({0, 1, 0}), d = apply({0, 0, 1});
    EXPECT_NEAR(a.x, 10, 1e-12);
    EXPECT_NEAR(a.y, 4, 1e-12);
    EXPECT_NEAR(a.z, 0, 1e-12);
    // (0,1,0): S -> (0,2,0), R -> (-2,0,0), T -> (-2,1,0), parent -> (6,2,0).
    EXPECT_NEAR(c.x, 6, 1e-12);
    EXPECT_NEAR(c.y, 2, 1e-12);
    // (0,0,1): S -> (0,0,3), T -> (0,1,3), parent -> (10,2,6).
    EXPECT_NEAR(d.x, 10, 1e-12);
    EXPECT_NEAR(d.y, 2, 1e-12);
    EXPECT_NEAR(d.z, 6, 1e-12);
    EXPECT_FALSE(s.draws[0].mirrored);
}

TEST_F(GltfLoaderTest, NegativeDeterminantMirrors) {
    GltfBuilder b = oneTriangle();
    b.doc["nodes"] = json::array();
    b.node({{"mesh", 0}, {"scale", {-1, 1, 1}}});
    b.node({{"mesh", 0}, {"scale", {-1, -1, 1}}});
    b.node({{"mesh", 0}, {"matrix", {1, 0, 0, 0, 0, 1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1}}});
    b.node({{"children", {4}}, {"scale", {1, 1, -1}}});
    b.node({{"mesh", 0}, {"scale", {1, -1, 1}}});  // two mirrors make a rotation
    b.scene({0, 1, 2, 3});
    const Scene s = load(b);
    ASSERT_EQ(s.draws.size(), 4u);
    EXPECT_TRUE(s.draws[0].mirrored);
    EXPECT_FALSE(s.draws[1].mirrored);
    EXPECT_TRUE(s.draws[2].mirrored);
    EXPECT_FALSE(s.draws[3].mirrored);
    // Instances share one Primitive.
    EXPECT_EQ(s.primitives.size(), 1u);
    for (const Draw& d : s.draws) EXPECT_EQ(d.primitive, 0u);
}

TEST_F(GltfLoaderTest, SkippedPrimitivesConsumeInstIdsAndLinesAreDrawn) {
    GltfBuilder b;
    const int pos = b.positions({{0, 0, 0}, {1, 0, 0}, {0, 1, 0}});
    const int nrm =
        b.accessor(b.view(std::vector<glm::vec3>(3, glm::vec3(0, 0, 1))), kFloat, 3, "VEC3");
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}}}},                  // instId 0
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 0}},     // points
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 1}},     // lines
                        {{"attributes", {{"NORMAL", nrm}}}},                    // no POSITION
                        {{"attributes", {{"POSITION", pos}}}, {"mode", 5}}}));  // instId 4
    b.node({{"mesh", 0}, {"children", {1}}});
    b.node({{"mesh", 0}, {"translation", {0, 0, 1}}});
    b.scene({0});
    const Scene s = load(b);
    EXPECT_EQ(s.instanceCount, 10u);
    ASSERT_EQ(s.draws.size(), 6u);  // the lines are drawn (as line quads), the points not
    EXPECT_EQ(s.draws[0].instId, 0u);
    EXPECT_EQ(s.draws[1].instId, 2u);
    EXPECT_EQ(s.draws[2].instId, 4u);
    EXPECT_EQ(s.draws[3].instId, 5u);
    EXPECT_EQ(s.draws[4].instId, 7u);
    EXPECT_EQ(s.draws[5].instId, 9u);
    EXPECT_EQ(s.draws[3].world[3].z, 1.0);
    EXPECT_EQ(s.draws[0].primitive, s.draws[3].primitive);
    EXPECT_EQ(s.primitives.size(), 3u);
    EXPECT_EQ(s.primitives[s.draws[1].primitive].lineSegments, 1u);  // LINES of 3 vertices
    std::string warnings;
    for (const std::string& w : s.warnings) warnings += w + "\n";
    EXPECT_NE(warnings.find("2 primitive instances in mode 0 (points)"), std::string::npos) << warnings;
    EXPECT_NE(warnings.find("LINES with 3 vertices"), std::string::npos) << warnings;
    EXPECT_NE(warnings.find("2 primitive instances have no POSITION"), std::string::npos)
        << warnings;
}

// Which draw comes from which node: each node translates by its own index along x.
std::vector<double> drawOrigins(const Scene& s) {
    std::vector<double> xs;
    for (const Draw& d : s.draws) xs.push_back(d.world[3].x);
    return xs;
}

TEST_F(GltfLoaderTest, DefaultSceneSelection) {
    GltfBuilder b = oneTriangle();
    b.doc["nodes"] = json::array();
    b.node({{"mesh", 0}, {"children", {2}}});           // 0
    b.node({{"mesh", 0}, {"translation", {1, 0, 0}}});  // 1
    b.node({{"mesh", 0}, {"translation", {2, 0, 0}}});  // 2, child of 0
    b.doc["scenes"] = json::array({{{"nodes", {0}}}, {{"nodes", {1}}}});

    b.doc["scene"] = 1;
    EXPECT_EQ(drawOrigins(load(b)), (std::vector<double>{1}));
    b.doc.erase("scene");
    EXPECT_EQ(drawOrigins(load(b)), (std::vector<double>{0, 2}));
    // No scenes: every node that is nobody's child, in index order, depth first.
    b.doc.erase("scenes");
    const Scene all = load(b);
    EXPECT_EQ(drawOrigins(all), (std::vector<double>{0, 2, 1}));
    EXPECT_EQ(all.draws[1].world[3].x, 2.0);  // node 2's world includes node 0's (identity)
}

TEST_F(GltfLoaderTest, TraversalIsDepthFirstWithChildrenInOrder) {
    GltfBuilder b = oneTriangle();
    b.doc["nodes"] = json::array();
    b.node({{"children", {2, 1}}, {"translation", {0, 0, 0}}});            // 0
    b.node({{"mesh", 0}, {"translation", {1, 0, 0}}, {"children", {3}}});  // 1
    b.node({{"mesh", 0}, {"translation", {2, 0, 0}}});                     // 2
    b.node({{"mesh", 0}, {"translation", {3, 0, 0}}});                     // 3 (world x = 4)
    b.node({{"mesh", 0}, {"translation", {5, 0, 0}}});                     // 4
    b.scene({4, 0});
    EXPECT_EQ(drawOrigins(load(b)), (std::vector<double>{5, 2, 1, 4}));
}

// --- Materials, textures, images -------------------------------------------------------

// The sRGB EOTF written out here, independent of the loader's (scene/material.h).
double eotf(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }

// A scene whose one triangle uses material 0 and textures over image 0 (a 2x1 RGBA PNG).
GltfBuilder texturedTriangle(json material) {
    GltfBuilder b = oneTriangle();
    const std::vector<uint8_t> png = makePng(2, 1, 6, 8, {188, 0, 255, 255, 10, 20, 30, 128});
    b.doc["images"] = json::array({{{"bufferView", b.view(png)}, {"mimeType", "image/png"}}});
    b.doc["samplers"] = json::array({{{"wrapS", 33071}, {"wrapT", 33648}}});
    b.doc["textures"] = json::array({{{"source", 0}, {"sampler", 0}}, {{"source", 0}}});
    b.doc["materials"] = json::array({material});
    b.doc["meshes"][0]["primitives"][0]["material"] = 0;
    return b;
}

TEST_F(GltfLoaderTest, MaterialFactorsAndDefaults) {
    GltfBuilder b = texturedTriangle({{"name", "paint"},
                                      {"pbrMetallicRoughness",
                                       {{"baseColorFactor", {0.5, 0.25, 1.0, 0.75}},
                                        {"metallicFactor", 0.3},
                                        {"roughnessFactor", 0.6}}},
                                      {"emissiveFactor", {1.0, 0.5, 0.0}},
                                      {"doubleSided", true}});
    b.mesh(json::array({{{"attributes", {{"POSITION", 0}}}}}));  // mesh 1: no material
    b.node({{"mesh", 1}});
    b.scene({0, 1});
    const Scene s = load(b);
    ASSERT_EQ(s.materials.size(), 1u);
    const Material& m = s.materials[0];
    EXPECT_EQ(m.name, "paint");
    EXPECT_EQ(m.baseColorFactor, glm::vec4(0.5f, 0.25f, 1.0f, 0.75f));
    EXPECT_FLOAT_EQ(m.metallicFactor, 0.3f);
    EXPECT_FLOAT_EQ(m.roughnessFactor, 0.6f);
    EXPECT_EQ(m.emissiveFactor, glm::vec3(1.0f, 0.5f, 0.0f));
    EXPECT_EQ(m.emissiveStrength, 1.0f);
    EXPECT_TRUE(m.doubleSided);
    EXPECT_FALSE(m.baseColorTexture.present());
    EXPECT_TRUE(s.images.empty());  // no texture used: nothing decoded
    ASSERT_EQ(s.draws.size(), 2u);
    EXPECT_EQ(s.primitives[s.draws[1].primitive].material, -1);
    const Material& fallback = s.materialOf(s.draws[1]);
    EXPECT_EQ(fallback.baseColorFactor, glm::vec4(1.0f));
    EXPECT_FALSE(fallback.doubleSided);
}

TEST_F(GltfLoaderTest, EmissiveStrength) {
    GltfBuilder b = texturedTriangle(
        {{"emissiveFactor", {1.0, 0.5, 0.0}},
         {"extensions", {{"KHR_materials_emissive_strength", {{"emissiveStrength", 5.5}}}}}});
    b.doc["extensionsUsed"] = {"KHR_materials_emissive_strength"};
    const Scene s = load(b);
    ASSERT_EQ(s.materials.size(), 1u);
    EXPECT_EQ(s.materials[0].emissiveStrength, 5.5f);
    EXPECT_EQ(s.materials[0].emissiveFactor, glm::vec3(1.0f, 0.5f, 0.0f));
    EXPECT_TRUE(s.warnings.empty()) << s.warnings[0];
}

TEST_F(GltfLoaderTest, TextureTransformFoldsIntoOneMatrix) {
    // The extension's own example: the lower left quadrant, rotated; texCoord overridden.
    GltfBuilder b = texturedTriangle({{"pbrMetallicRoughness",
                                       {{"baseColorTexture",
                                         {{"index", 0},
                                          {"extensions",
                                           {{"KHR_texture_transform",
                                             {{"offset", {0, 1}},
                                              {"rotation", std::numbers::pi / 2},
                                              {"scale", {0.5, 0.5}},
                                              {"texCoord", 1}}}}}}},
                                        {"metallicRoughnessTexture", {{"index", 1}}}}}});
    b.doc["extensionsUsed"] = {"KHR_texture_transform"};
    const Scene s = load(b);
    const TextureRef& t = s.materials.at(0).baseColorTexture;
    ASSERT_TRUE(t.present());
    EXPECT_EQ(t.texCoord, 1);
    auto map = [&](glm::vec2 uv) { return glm::vec2(t.uvTransform * glm::vec3(uv, 1.0f)); };
    const float eps = 1e-6f;
    EXPECT_NEAR(map({0, 0}).x, 0.0f, eps);
    EXPECT_NEAR(map({0, 0}).y, 1.0f, eps);
    EXPECT_NEAR(map({1, 0}).x, 0.0f, eps);
    EXPECT_NEAR(map({1, 0}).y, 0.5f, eps);
    EXPECT_NEAR(map({0, 1}).x, 0.5f, eps);
    EXPECT_NEAR(map({0, 1}).y, 1.0f, eps);
    EXPECT_NEAR(map({1, 1}).x, 0.5f, eps);
    EXPECT_NEAR(map({1, 1}).y, 0.5f, eps);
    // Without the extension: identity, texCoord as given.
    const TextureRef& plain = s.materials[0].metallicRoughnessTexture;
    EXPECT_EQ(plain.uvTransform, glm::mat3(1.0f));
    EXPECT_EQ(plain.texCoord, 0);
}

TEST_F(GltfLoaderTest, ImagesPerColourSpaceAreDecodedAndShared) {
    GltfBuilder b = texturedTriangle(
        {{"pbrMetallicRoughness",
          {{"baseColorTexture", {{"index", 0}}}, {"metallicRoughnessTexture", {{"index", 1}}}}},
         {"emissiveTexture", {{"index", 1}}}});
    const Scene s = load(b);
    const Material& m = s.materials.at(0);
    // Base colour and emissive (sRGB) share one decoded image; metallic-roughness (linear)
    // gets its own.
    ASSERT_EQ(s.images.size(), 2u);
    EXPECT_EQ(m.baseColorTexture.image, m.emissiveTexture.image);
    EXPECT_NE(m.baseColorTexture.image, m.metallicRoughnessTexture.image);
    const Image& srgb = s.images[size_t(m.baseColorTexture.image)];
    const Image& linear = s.images[size_t(m.metallicRoughnessTexture.image)];
    ASSERT_EQ(srgb.width, 2);
    ASSERT_EQ(srgb.height, 1);
    EXPECT_FLOAT_EQ(srgb.texel(0).r, float(eotf(188 / 255.0)));
    EXPECT_EQ(srgb.texel(0).g, 0.0f);
    EXPECT_EQ(srgb.texel(0).b, 1.0f);
    EXPECT_FLOAT_EQ(srgb.texel(1).b, float(eotf(30 / 255.0)));
    EXPECT_FLOAT_EQ(srgb.texel(1).a, 128 / 255.0f);  // alpha stays linear
    EXPECT_FLOAT_EQ(linear.texel(0).r, 188 / 255.0f);
    EXPECT_FLOAT_EQ(linear.texel(1).g, 20 / 255.0f);
    // Sampler 0 on texture 0; texture 1 has none (Repeat).
    EXPECT_EQ(m.baseColorTexture.wrapS, WrapMode::ClampToEdge);
    EXPECT_EQ(m.baseColorTexture.wrapT, WrapMode::MirroredRepeat);
    EXPECT_EQ(m.metallicRoughnessTexture.wrapS, WrapMode::Repeat);
    EXPECT_EQ(m.metallicRoughnessTexture.wrapT, WrapMode::Repeat);
}

TEST_F(GltfLoaderTest, SixteenBitAndGreyImagesBecomeRgba) {
    GltfBuilder b =
        texturedTriangle({{"pbrMetallicRoughness", {{"metallicRoughnessTexture", {{"index", 0}}}}},
                          {"emissiveTexture", {{"index", 1}}}});
    const std::vector<uint8_t> grey16 = makePng(1, 2, 0, 16, {65535, 13107});
    const std::vector<uint8_t> greyAlpha = makePng(1, 1, 4, 8, {51, 204});
    b.doc["images"] = json::array({{{"bufferView", b.view(grey16)}, {"mimeType", "image/png"}},
                                   {{"uri", "data:image/png;base64," + base64(greyAlpha)}}});
    b.doc["textures"][1]["source"] = 1;
    const Scene s = load(b);
    const Material& m = s.materials.at(0);
    const Image& g16 = s.images[size_t(m.metallicRoughnessTexture.image)];
    ASSERT_EQ(g16.height, 2);
    EXPECT_TRUE(g16.rgba8.empty());  // 16-bit: float texels
    EXPECT_EQ(g16.texel(0), glm::vec4(1.0f));
    EXPECT_FLOAT_EQ(g16.texel(1).g, float(13107 / 65535.0));
    EXPECT_EQ(g16.texel(1).a, 1.0f);
    const Image& ga = s.images[size_t(m.emissiveTexture.image)];
    EXPECT_FLOAT_EQ(ga.texel(0).r, float(std::pow((0.2 + 0.055) / 1.055, 2.4)));
    EXPECT_FLOAT_EQ(ga.texel(0).a, 0.8f);
}

// 8-bit images keep their bytes (4 a texel, not float RGBA's 16) and read back as the
// exact EOTF of every byte value, rounded once from double; 16-bit ones are float.
TEST_F(GltfLoaderTest, EightBitImagesKeepTheirBytesAndReadAsFloats) {
    GltfBuilder b = texturedTriangle({{"pbrMetallicRoughness",
                                       {{"baseColorTexture", {{"index", 0}}}, {"metallicRoughnessTexture", {{"index", 1}}}}}});
    std::vector<uint16_t> ramp(256 * 4);
    for (int v = 0; v < 256; ++v)
        for (int k = 0; k < 4; ++k) ramp[size_t(v * 4 + k)] = uint16_t(k == 3 ? 255 - v : v);
    const std::vector<uint8_t> png = makePng(256, 1, 6, 8, ramp);
    b.doc["images"] = json::array({{{"bufferView", b.view(png)}, {"mimeType", "image/png"}}});
    const Scene s = load(b);
    const Material& m = s.materials.at(0);
    const Image& srgb = s.images[size_t(m.baseColorTexture.image)];
    const Image& linear = s.images[size_t(m.metallicRoughnessTexture.image)];
    for (const Image* image : {&srgb, &linear}) {
        ASSERT_EQ(image->texelCount(), 256u);
        EXPECT_EQ(image->rgba8.size(), 256u * 4);
        EXPECT_TRUE(image->texels.empty());
    }
    EXPECT_TRUE(srgb.srgb);
    EXPECT_FALSE(linear.srgb);
    for (int v = 0; v < 256; ++v) {
        const double c = v / 255.0;
        const float decoded = float(eotf(c));
        const float alpha = float((255 - v) / 255.0);
        EXPECT_EQ(srgb.texel(size_t(v)), glm::vec4(decoded, decoded, decoded, alpha)) << v;
        EXPECT_EQ(linear.texel(size_t(v)), glm::vec4(float(c), float(c), float(c), alpha)) << v;
    }
    // Bilinear sampling reads through texel(): halfway between bytes 10 and 11.
    TextureRef ref = m.baseColorTexture;
    ref.wrapS = ref.wrapT = WrapMode::ClampToEdge;
    EXPECT_EQ(sampleTexture(srgb, ref, {11.0f / 256.0f, 0.5f}),
              glm::mix(srgb.texel(10), srgb.texel(11), 0.5f));
}

TEST_F(GltfLoaderTest, IgnoredFeaturesWarnOncePerFile) {
    GltfBuilder b =
        texturedTriangle({{"alphaMode", "BLEND"},
                          {"normalTexture", {{"index", 0}}},
                          {"occlusionTexture", {{"index", 0}}},
                          {"extensions", {{"KHR_materials_clearcoat", {{"clearcoatFactor", 1}}}}}});
    b.doc["materials"].push_back(b.doc["materials"][0]);
    b.doc["meshes"][0]["primitives"].push_back(b.doc["meshes"][0]["primitives"][0]);
    b.doc["meshes"][0]["primitives"][1]["material"] = 1;
    b.doc["extensionsUsed"] = {"KHR_materials_clearcoat"};
    b.doc["animations"] = json::array({{{"channels", json::array()}, {"samplers", json::array()}}});
    const Scene s = load(b);
    EXPECT_EQ(s.materials.size(), 2u);
    std::map<std::string, int> topics;
    for (const std::string& w : s.warnings)
        for (const char* topic : {"alphaMode", "normalTexture", "occlusionTexture",
                                  "KHR_materials_clearcoat", "animations"})
            topics[topic] += w.find(topic) != std::string::npos;
    for (const auto& [topic, count] : topics) EXPECT_EQ(count, 1) << topic;
    EXPECT_EQ(s.warnings.size(), 5u);
}

TEST_F(GltfLoaderTest, TexCoordAboveOneIsDrawnUntexturedWithOneWarning) {
    GltfBuilder b = texturedTriangle(
        {{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}, {"texCoord", 2}}}}},
         {"emissiveTexture", {{"index", 1}, {"texCoord", 3}}}});
    const Scene s = load(b);
    EXPECT_FALSE(s.materials.at(0).baseColorTexture.present());
    EXPECT_FALSE(s.materials[0].emissiveTexture.present());
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("TEXCOORD_2"), std::string::npos) << s.warnings[0];
}

// A textured triangle whose base-colour image is a grey PNG of `bitDepth` bits that holds
// one texel but whose header claims side x side (side below 65536).
json triangleWithImageClaiming(int bitDepth, int side) {
    std::vector<uint8_t> png = makePng(1, 1, 0, bitDepth, {0});
    for (size_t at : {size_t(16), size_t(20)}) {  // IHDR's width and height, big-endian
        png[at + 2] = uint8_t(side >> 8);
        png[at + 3] = uint8_t(side & 255);
    }
    json doc = texturedTriangle({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}).gltf();
    doc["images"][0] = {{"uri", "data:image/png;base64," + base64(png)}};
    return doc;
}

TEST_F(GltfLoaderTest, HugeImagesAreRefusedBeforeDecoding) {
    // 20000 x 20000 texels: more than 2^28, fewer than the 2^30 bytes stb_image itself refuses.
    expectLoadError(triangleWithImageClaiming(8, 20000), "is 20000 x 20000, more than the 268435456 texels allowed");
}

// A 16-bit image decodes to float RGBA, 16 bytes a texel against an 8-bit one's 4: the
// limit is its decoded bytes, so it may claim a quarter of the texels. 9000 x 9000 is
// under the 8-bit limit and over the 16-bit one (81M texels, 1.2 GiB as floats).
TEST_F(GltfLoaderTest, SixteenBitImagesAreBoundedByTheirDecodedBytes) {
    expectLoadError(triangleWithImageClaiming(16, 9000),
                    "is 9000 x 9000 at 16 bits, more than the 67108864 texels allowed for 16-bit images");
    // The same claim at 8 bits passes the limit and fails later, on its bytes.
    try {
        loadGltf(write("eight.gltf", triangleWithImageClaiming(8, 9000)));
        ADD_FAILURE() << "an 8-bit PNG claiming 9000 x 9000 over one texel's bytes loaded";
    } catch (const LoadError& e) {
        EXPECT_EQ(std::string(e.what()).find("texels allowed"), std::string::npos) << e.what();
    }
}

// stb_image allocates what an image's headers claim before it reads the data; the loader
// bounds that by the bytes themselves (scene/gltf_validate.h, checkEncodedImage). Each
// case below allocated 2-4 GiB before the check (the first is a CI fuzzing finding).
TEST_F(GltfLoaderTest, ImageMemoryIsBoundedByItsBytesNotItsHeaders) {
    json doc =
        texturedTriangle({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}}).gltf();
    auto refuse = [&](const std::vector<uint8_t>& bytes, const char* mime, const std::string& why) {
        doc["images"][0] = {{"uri", std::string("data:") + mime + ";base64," + base64(bytes)}};
        expectLoadError(doc, why);
    };
    const std::vector<uint8_t> png = makePng(1, 1, 6, 8, {1, 2, 3, 4});
    constexpr size_t kIdat = 33;  // signature 8 + IHDR 25
    ASSERT_EQ(std::string(png.begin() + kIdat + 4, png.begin() + kIdat + 8), "IDAT");

    std::vector<uint8_t> lying = png;  // an IDAT length of 2^31 - 2^16
    lying[kIdat] = 0x7F, lying[kIdat + 1] = 0xFF, lying[kIdat + 2] = 0, lying[kIdat + 3] = 0;
    refuse(lying, "image/png",
           "PNG chunk IDAT at byte 33 claims 2147418112 bytes, but only " +
               std::to_string(png.size() - kIdat - 12) + " follow");
    refuse(std::vector<uint8_t>(png.begin(), png.end() - 12), "image/png", "before its IEND chunk");

    std::vector<uint8_t> wide = png;  // IHDR: 4000 x 4000 RGBA over 1 texel of data
    for (size_t at : {size_t(16), size_t(20)}) wide[at + 2] = 4000 >> 8, wide[at + 3] = 4000 & 255;
    refuse(wide, "image/png", "PNG of 4000 x 4000 needs 64000000 bytes of pixels, more than its");

    // zlib at its best on zeros comes within a few percent of deflate's 1032:1, and loads.
    const int side = 2048;
    std::vector<uint8_t> zeros(size_t(side) * (side + 1), 0);  // a filter byte per row
    uLongf packedSize = compressBound(uLong(zeros.size()));
    std::vector<uint8_t> packed(packedSize);
    ASSERT_EQ(compress2(packed.data(), &packedSize, zeros.data(), uLong(zeros.size()), 9), Z_OK);
    packed.resize(packedSize);
    EXPECT_GT(double(side) * side / double(packed.size()), 1000.0) << packed.size();
    doc["images"][0] = {{"uri", "data:image/png;base64," +
                                    base64(pngAround(side, side, 0, 8, packed))}};
    {
        const Scene s = loadGltf(write("zeros.gltf", doc));
        ASSERT_EQ(s.images.size(), 1u);
        EXPECT_EQ(s.images[0].width, side);
        EXPECT_EQ(s.images[0].texel(s.images[0].texelCount() - 1), glm::vec4(0, 0, 0, 1));
    }

    // A uniform JPEG from stb's encoder at quality 1 (about 64 texels a byte) loads; the
    // same file with its frame header claiming 16000 x 16000 is refused.
    std::vector<uint8_t> jpeg;
    const int jpegSide = 512;  // about 4 KB: a 64 KB segment length cannot fit
    const std::vector<uint8_t> grey(size_t(jpegSide) * jpegSide * 3, 128);
    ASSERT_NE(stbi_write_jpg_to_func(
                  [](void* out, void* data, int size) {
                      auto* bytes = static_cast<uint8_t*>(data);
                      static_cast<std::vector<uint8_t>*>(out)->insert(
                          static_cast<std::vector<uint8_t>*>(out)->end(), bytes, bytes + size);
                  },
                  &jpeg, jpegSide, jpegSide, 3, grey.data(), 1),
              0);
    doc["images"][0] = {{"uri", "data:image/jpeg;base64," + base64(jpeg)}};
    EXPECT_EQ(loadGltf(write("grey.gltf", doc)).images.at(0).height, jpegSide);
    EXPECT_GT(double(jpegSide) * jpegSide / double(jpeg.size()), 32.0) << jpeg.size();
    size_t sof = 2;  // walk the marker segments to the baseline frame header
    while (sof + 4 < jpeg.size() && jpeg[sof + 1] != 0xC0)
        sof += 2 + (size_t(jpeg[sof + 2]) << 8 | jpeg[sof + 3]);
    ASSERT_LT(sof + 9, jpeg.size());
    std::vector<uint8_t> tall = jpeg;
    for (size_t at : {sof + 5, sof + 7}) tall[at] = 16000 >> 8, tall[at + 1] = 16000 & 255;
    refuse(tall, "image/jpeg", "JPEG of 16000 x 16000 texels has only");
    // The segment after the frame header (stb reads headers only to there before it
    // allocates) claims bytes past the end.
    std::vector<uint8_t> cut = jpeg;
    const size_t next = sof + 2 + (size_t(jpeg[sof + 2]) << 8 | jpeg[sof + 3]);
    ASSERT_LT(next + 4, jpeg.size());
    cut[next + 2] = 0xFF, cut[next + 3] = 0xF0;
    refuse(cut, "image/jpeg", "at byte " + std::to_string(next) + " claims 65520 bytes, but only");
}

// Two glTF images over one bufferView are one decode and one Scene image, so that naming an
// image many times cannot multiply its memory.
TEST_F(GltfLoaderTest, ImagesOverOneByteRangeDecodeOnce) {
    GltfBuilder b = texturedTriangle({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}},
                                      {"emissiveTexture", {{"index", 1}}}});
    json doc = b.gltf();
    doc["images"][1] = doc["images"][0];
    doc["textures"][1]["source"] = 1;
    const Scene s = loadGltf(write("shared.gltf", doc));
    EXPECT_EQ(s.images.size(), 1u);
    EXPECT_EQ(s.materials.at(0).baseColorTexture.image, 0);
    EXPECT_EQ(s.materials[0].emissiveTexture.image, 0);
}

// --- Lights and cameras -----------------------------------------------------------------

TEST_F(GltfLoaderTest, PunctualLightsArePlacedByTheirNodes) {
    GltfBuilder b = oneTriangle();
    b.doc["extensionsUsed"] = {"KHR_lights_punctual"};
    b.doc["extensions"]["KHR_lights_punctual"]["lights"] =
        json::array({{{"type", "spot"},
                      {"color", {1, 0.5, 0.25}},
                      {"intensity", 3},
                      {"spot", {{"innerConeAngle", 0.2}, {"outerConeAngle", 0.5}}}},
                     {{"type", "point"}, {"range", 10}},
                     {{"type", "directional"}}});
    const double h = std::sqrt(0.5);
    b.node({{"translation", {1, 2, 3}},
            {"rotation", {0, h, 0, h}},  // 90 degrees about +Y
            {"extensions", {{"KHR_lights_punctual", {{"light", 0}}}}}});
    b.node({{"translation", {4, 5, 6}}, {"extensions", {{"KHR_lights_punctual", {{"light", 1}}}}}});
    b.node({{"extensions", {{"KHR_lights_punctual", {{"light", 2}}}}}});
    b.scene({0, 1, 2, 3});
    const Scene s = load(b);
    ASSERT_EQ(s.lights.size(), 3u);
    const Light& spot = s.lights[0];
    EXPECT_EQ(spot.type, LightType::Spot);
    EXPECT_EQ(spot.color, glm::vec3(1.0f, 0.5f, 0.25f));
    EXPECT_EQ(spot.intensity, 3.0f);
    EXPECT_EQ(spot.range, 0.0f);
    EXPECT_FLOAT_EQ(spot.innerConeAngle, 0.2f);
    EXPECT_FLOAT_EQ(spot.outerConeAngle, 0.5f);
    EXPECT_NEAR(spot.positionWorld.x, 1, 1e-12);
    EXPECT_NEAR(spot.positionWorld.y, 2, 1e-12);
    EXPECT_NEAR(spot.positionWorld.z, 3, 1e-12);
    // -Z turned 90 degrees about +Y points along -X.
    EXPECT_NEAR(spot.directionWorld.x, -1, 1e-12);
    EXPECT_NEAR(spot.directionWorld.y, 0, 1e-12);
    EXPECT_NEAR(spot.directionWorld.z, 0, 1e-12);
    EXPECT_EQ(s.lights[1].type, LightType::Point);
    EXPECT_EQ(s.lights[1].range, 10.0f);
    EXPECT_EQ(s.lights[1].positionWorld, glm::dvec3(4, 5, 6));
    EXPECT_EQ(s.lights[2].type, LightType::Directional);
    EXPECT_EQ(s.lights[2].color, glm::vec3(1.0f));
    EXPECT_EQ(s.lights[2].directionWorld, glm::dvec3(0, 0, -1));
}

TEST_F(GltfLoaderTest, CamerasInTraversalOrder) {
    GltfBuilder b = oneTriangle();
    b.doc["cameras"] =
        json::array({{{"type", "perspective"},
                      {"name", "wide"},
                      {"perspective", {{"yfov", 0.8}, {"znear", 0.1}}}},
                     {{"type", "orthographic"},
                      {"orthographic", {{"xmag", 3}, {"ymag", 2}, {"znear", 0.5}, {"zfar", 50}}}}});
    b.node({{"camera", 1}, {"translation", {0, 0, 5}}, {"children", {2}}});
    b.node({{"camera", 0}, {"translation", {1, 0, 0}}});
    b.scene({1, 0});
    const Scene s = load(b);
    ASSERT_EQ(s.cameras.size(), 2u);
    EXPECT_EQ(s.cameras[0].projection, Projection::Orthographic);
    EXPECT_EQ(s.cameras[0].ymag, 2.0);
    EXPECT_EQ(s.cameras[0].znear, 0.5);
    EXPECT_EQ(s.cameras[0].zfar, 50.0);
    EXPECT_EQ(s.cameras[0].world[3], glm::dvec4(0, 0, 5, 1));
    EXPECT_EQ(s.cameras[1].projection, Projection::Perspective);
    EXPECT_EQ(s.cameras[1].name, "wide");
    EXPECT_EQ(s.cameras[1].yfov, 0.8);
    EXPECT_EQ(s.cameras[1].znear, 0.1);
    EXPECT_EQ(s.cameras[1].zfar, 0.0);  // absent: infinite
    EXPECT_EQ(s.cameras[1].aspectRatio, 0.0);
    EXPECT_EQ(s.cameras[1].world[3], glm::dvec4(1, 0, 5, 1));
}

// --- Containers and the summary ---------------------------------------------------------

TEST_F(GltfLoaderTest, GlbAndGltfLoadTheSame) {
    GltfBuilder b;
    const int pos = b.positions(kFivePoints);
    const int idx =
        b.indices(std::vector<uint8_t>{0, 1, 2, 2, 1, 3}, kByte);  // 6 bytes: BIN needs padding
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}}}, {"indices", idx}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    const Scene fromGltf = load(b);
    const Scene fromGlb = loadGltf(write("scene.glb", b.glb()));
    // A GLB chosen by content even when misnamed.
    const Scene misnamed = loadGltf(write("glb-inside.gltf", b.glb()));
    for (const Scene* s : {&fromGlb, &misnamed}) {
        ASSERT_EQ(s->primitives.size(), 1u);
        EXPECT_EQ(s->primitives[0].positions, fromGltf.primitives[0].positions);
        EXPECT_EQ(s->primitives[0].indices, fromGltf.primitives[0].indices);
    }
}

TEST_F(GltfLoaderTest, ExternalBufferBesideTheFile) {
    GltfBuilder b = oneTriangle();
    write("tri.bin", b.bin);
    json doc = b.doc;
    doc["buffers"] = json::array({{{"byteLength", b.bin.size()}, {"uri", "tri.bin"}}});
    const Scene s = loadGltf(write("scene.gltf", doc));
    EXPECT_EQ(s.triangleCount(), 1u);
}

TEST_F(GltfLoaderTest, SummaryListsTheScene) {
    GltfBuilder b = oneTriangle();
    b.doc["nodes"][0]["translation"] = {1, 2, 3};
    b.doc["cameras"] =
        json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0.5}, {"znear", 0.1}}}}});
    b.node({{"camera", 0}});
    b.doc["scenes"][0]["nodes"].push_back(1);
    b.doc["animations"] = json::array({{{"channels", json::array()}, {"samplers", json::array()}}});
    const std::string path = write("summary.gltf", b.gltf());
    const std::string text = describeScene(loadGltf(path));
    for (const std::string& want :
         {"file: " + path + "\n", std::string("draws: 1 "), std::string("triangles: 1\n"),
          std::string("vertices: 3\n"), std::string("cameras: 1\n"),
          std::string("perspective, yfov"), std::string("bounds: min (1, 2, 3) max (2, 3, 3)\n"),
          std::string("warnings: 1\n"), std::string("animations are ignored")})
        EXPECT_NE(text.find(want), std::string::npos) << "missing \"" << want << "\" in\n" << text;
}

// An image's colour channels of one value (scene/material.h uniformChannels), which shading
// folds into the material's factors, are named (alpha is not shaded); a varied image names none.
TEST(SceneSummary, ImagesNameTheirChannelsOfOneValue) {
    Scene s;
    Image im;
    im.width = 2;
    im.height = 2;
    for (uint8_t i = 0; i < 4; ++i)
        for (const uint8_t b : {uint8_t(0), uint8_t(20), uint8_t(i), uint8_t(255)}) im.rgba8.push_back(b);
    s.images.push_back(im);
    for (size_t k = 0; k < im.rgba8.size(); ++k) im.rgba8[k] = uint8_t(k);
    s.images.push_back(im);
    const std::string text = describeScene(s);
    EXPECT_NE(text.find("image 0: 2 x 2, one value in every texel of R G\n"), std::string::npos) << text;
    EXPECT_NE(text.find("image 1: 2 x 2\n"), std::string::npos) << text;
}

// --- Malformed files --------------------------------------------------------------------

TEST_F(GltfLoaderTest, MissingAndEmptyFiles) {
    expectLoadError((dir_ / "nowhere.gltf").string(), "No such file");
    expectLoadError(write("empty.glb", std::string()), "empty");
    expectLoadError(dir_.string(), "directory");
}

TEST_F(GltfLoaderTest, BrokenGlbContainers) {
    const std::vector<uint8_t> good = oneTriangle().glb();
    ASSERT_GT(good.size(), 64u);
    // One little-endian u32 of the header or chunk table replaced.
    auto patched = [&](size_t at, uint32_t value) {
        std::vector<uint8_t> bytes = good;
        if (at + 4 <= bytes.size()) std::memcpy(bytes.data() + at, &value, 4);
        return bytes;
    };
    std::vector<uint8_t> magic = good;
    magic[1] = 'L';
    expectLoadError(write("magic.glb", magic), "magic");
    expectLoadError(write("version.glb", patched(4, 1)), "version 1");
    expectLoadError(write("long.glb", patched(8, uint32_t(good.size() + 64))), "truncated");
    std::vector<uint8_t> cut(good.begin(), good.end() - 8);
    expectLoadError(write("cut.glb", cut), "truncated");
    expectLoadError(write("jsonlen.glb", patched(12, uint32_t(good.size()))), "runs past the end");
    uint32_t jsonLength;
    std::memcpy(&jsonLength, good.data() + 12, 4);
    expectLoadError(write("binlen.glb", patched(20 + jsonLength, 4096)), "runs past the end");
    expectLoadError(write("bintype.glb", patched(24 + jsonLength, 0x12345678)), "not BIN");
    expectLoadError(write("short.glb", std::vector<uint8_t>{'g', 'l', 'T', 'F', 2, 0}),
                    "too short");
}

TEST_F(GltfLoaderTest, BrokenJson) {
    expectLoadError(write("syntax.gltf", std::string("{\"asset\": {\"version\": \"2.0\"},,}")),
                    "JSON syntax error");
    expectLoadError(write("deep.gltf", std::string(100000, '[') + std::string(100000, ']')),
                    "nests deeper");
    expectLoadError(write("array.gltf", std::string("[1, 2, 3]")), "not an object");
    expectLoadError(write("noasset.gltf", std::string("{\"nodes\": []}")), "asset");
    expectLoadError(json{{"asset", {{"version", "1.0"}}}}, "only glTF 2");
    json inf = oneTriangle().gltf();
    const std::string text = inf.dump();
    const std::string withInf = text.substr(0, text.size() - 1) + ", \"extras\": {\"x\": 1e999}}";
    expectLoadError(write("inf.gltf", withInf), "number overflow");
}

TEST_F(GltfLoaderTest, BuffersShorterThanTheirByteLength) {
    GltfBuilder b = oneTriangle();
    json doc = b.gltf();
    doc["buffers"][0]["byteLength"] = b.bin.size() + 12;
    expectLoadError(doc, "too short");
    write("tri.bin", b.bin);
    doc["buffers"][0]["uri"] = "tri.bin";
    expectLoadError(doc, "too short");
    doc["buffers"][0]["uri"] = "missing.bin";
    expectLoadError(doc, "not found");
    // GLB: the buffer claims more than the BIN chunk holds.
    json glbDoc = b.doc;
    glbDoc["buffers"] = json::array({{{"byteLength", b.bin.size() + 100}}});
    expectLoadError(write("binshort.glb", GltfBuilder::assembleGlb(glbDoc, b.bin)),
                    "BIN chunk has only");
    // Only buffer 0 of a GLB may be the BIN chunk.
    glbDoc["buffers"] = json::array({{{"byteLength", b.bin.size()}}, {{"byteLength", 4}}});
    expectLoadError(write("twobins.glb", GltfBuilder::assembleGlb(glbDoc, b.bin)), "only buffer 0");
}

TEST_F(GltfLoaderTest, UriNamingAFifoDoesNotBlock) {
    GltfBuilder b = oneTriangle();
    const std::string fifo = (dir_ / "pipe.bin").string();
    ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
    json doc = b.doc;
    doc["buffers"] = json::array({{{"byteLength", b.bin.size()}, {"uri", "pipe.bin"}}});
    expectLoadError(doc, "not a regular file");
}

TEST_F(GltfLoaderTest, AccessorOutsideItsBufferView) {
    json doc = oneTriangle().gltf();
    doc["accessors"][0]["count"] = 4;
    expectLoadError(doc,
                    "accessor 0 (POSITION of mesh 0 primitive 0) with count 4 reads bytes 0..48 "
                    "but bufferView 0 has 36 bytes");
    doc["accessors"][0]["count"] = 2147483648u;
    expectLoadError(doc, "count 2147483648");
    doc["accessors"][0]["count"] = 3;
    doc["accessors"][0]["byteOffset"] = 4;
    expectLoadError(doc, "reads bytes 4..40");
    doc["accessors"][0].erase("byteOffset");
    doc["bufferViews"][0]["byteStride"] = 8;
    expectLoadError(doc, "byteStride 8");
}

TEST_F(GltfLoaderTest, AbsurdCountWithoutData) {
    json doc = oneTriangle().gltf();
    doc["accessors"][0].erase("bufferView");
    doc["accessors"][0]["count"] = 2147483648u;
    expectLoadError(doc, "count 2147483648");
}

TEST_F(GltfLoaderTest, IndicesOutOfRange) {
    GltfBuilder b = oneTriangle();
    const int idx = b.indices(std::vector<uint16_t>{0, 1, 3}, kShort);
    b.doc["meshes"][0]["primitives"][0]["indices"] = idx;
    expectLoadError(
        b.gltf(),
        "index value 3 at element 2 of accessor 1 (indices of mesh 0 primitive 0) is out of range");
    json doc = oneTriangle().gltf();
    doc["accessors"][0]["bufferView"] = 7;
    expectLoadError(doc, "refers to bufferView 7");
    doc = oneTriangle().gltf();
    doc["bufferViews"][0]["buffer"] = 3;
    expectLoadError(doc, "refers to buffer 3");
    doc = oneTriangle().gltf();
    doc["bufferViews"][0]["byteLength"] = 400;
    expectLoadError(doc, "covers bytes 0..400");
    doc = oneTriangle().gltf();
    doc["nodes"][0]["mesh"] = 2;
    expectLoadError(doc, "refers to mesh 2");
    doc = oneTriangle().gltf();
    doc["meshes"][0]["primitives"][0]["attributes"]["POSITION"] = 4294967296u;  // would wrap to 0
    expectLoadError(doc, "must be an accessor index");
    doc = oneTriangle().gltf();
    doc["meshes"][0]["primitives"][0]["material"] = 0;
    expectLoadError(doc, "refers to material 0");
    doc = oneTriangle().gltf();
    doc["scene"] = 1;
    expectLoadError(doc, "refers to scene 1");
    doc = oneTriangle().gltf();
    doc["meshes"][0]["primitives"][0]["mode"] = 9;
    expectLoadError(doc, "mode 9");
}

TEST_F(GltfLoaderTest, SparseIndexOutOfRange) {
    GltfBuilder b = oneTriangle();
    const int idxView = b.view(std::vector<uint8_t>{0, 9, 0, 0});
    const int valView = b.view(std::vector<glm::vec3>(2, glm::vec3(1.0f)));
    b.doc["accessors"][0]["sparse"] = {
        {"count", 2},
        {"indices", {{"bufferView", idxView}, {"componentType", kByte}}},
        {"values", {{"bufferView", valView}}}};
    expectLoadError(b.gltf(), "sparse index 9");
    b.doc["accessors"][0]["sparse"]["count"] = 5;
    expectLoadError(b.gltf(), "sparse count 5");
}

TEST_F(GltfLoaderTest, NonFinitePosition) {
    GltfBuilder b;
    const int pos =
        b.positions({{0, 0, 0}, {std::numeric_limits<float>::quiet_NaN(), 0, 0}, {0, 1, 0}});
    b.mesh(json::array({{{"attributes", {{"POSITION", pos}}}}}));
    b.node({{"mesh", 0}});
    b.scene({0});
    expectLoadError(b.gltf(),
                    "accessor 0 (POSITION of mesh 0 primitive 0) element 1 is not finite");
    b.bin.clear();
    b.doc.erase("bufferViews");
    b.doc.erase("accessors");
    b.positions({{0, 0, 0}, {1, 0, 0}, {0, std::numeric_limits<float>::infinity(), 0}});
    expectLoadError(b.gltf(), "element 2 is not finite");
}

TEST_F(GltfLoaderTest, BrokenNodeGraphs) {
    json doc = oneTriangle().gltf();
    doc["nodes"] = json::array({{{"children", {1}}}, {{"children", {0}}, {"mesh", 0}}});
    doc.erase("scenes");
    doc.erase("scene");
    expectLoadError(doc, "cycle");
    doc["nodes"] = json::array({{{"children", {0}}, {"mesh", 0}}});
    expectLoadError(doc, "cycle through node 0");
    doc["nodes"] = json::array({{{"children", {2}}}, {{"children", {2}}}, {{"mesh", 0}}});
    expectLoadError(doc, "shared child");
    doc["nodes"] = json::array({{{"children", {1}}}, {{"mesh", 0}}});
    doc["scenes"] = json::array({{{"nodes", {0, 1}}}});
    expectLoadError(doc, "lists node 1 as a root, but it is a child of node 0");
    doc["nodes"] = json::array({{{"mesh", 0}, {"matrix", {1, 0, 0}}}});
    doc["scenes"] = json::array({{{"nodes", {0}}}});
    expectLoadError(doc, "matrix has 3 numbers");
}

TEST_F(GltfLoaderTest, UnsupportedRequiredExtension) {
    for (const char* name : {"KHR_draco_mesh_compression", "EXT_meshopt_compression",
                             "KHR_texture_basisu", "KHR_mesh_quantization"}) {
        json doc = oneTriangle().gltf();
        doc["extensionsUsed"] = {name};
        doc["extensionsRequired"] = {name};
        expectLoadError(doc, std::string("requires extension ") + name);
    }
    // Used but not required: loads, with a warning.
    json doc = oneTriangle().gltf();
    doc["extensionsUsed"] = {"KHR_draco_mesh_compression"};
    const Scene s = loadGltf(write("used.gltf", doc));
    ASSERT_EQ(s.warnings.size(), 1u);
    EXPECT_NE(s.warnings[0].find("KHR_draco_mesh_compression"), std::string::npos);
}

TEST_F(GltfLoaderTest, BrokenPrimitivesAndImages) {
    json doc = oneTriangle().gltf();
    doc["meshes"][0]["primitives"][0].erase("attributes");
    expectLoadError(doc, "has no attributes object");
    doc = oneTriangle().gltf();
    doc["accessors"][0]["componentType"] = kShort;
    doc["accessors"][0]["count"] = 6;
    expectLoadError(doc, "POSITION must be float VEC3");

    GltfBuilder b =
        texturedTriangle({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    doc = b.gltf();
    doc["bufferViews"][1]["byteLength"] = 100000;
    expectLoadError(doc, "image 0 reads bytes");
    doc = b.gltf();
    doc["images"][0] = {{"uri", "data:image/png;base64," + base64({1, 2, 3, 4, 5, 6})}};
    expectLoadError(doc, "image 0 cannot be decoded");
    doc = b.gltf();
    doc["images"][0] = {{"uri", "missing.png"}};
    expectLoadError(doc, "could not be read");
    doc = b.gltf();
    doc["textures"][0]["source"] = 5;
    expectLoadError(doc, "refers to image 5");
    doc = b.gltf();
    doc["samplers"][0]["wrapS"] = 1234;
    expectLoadError(doc, "wrap mode");
}

TEST_F(GltfLoaderTest, BrokenCamerasAndLights) {
    json doc = oneTriangle().gltf();
    doc["cameras"] =
        json::array({{{"type", "perspective"}, {"perspective", {{"yfov", 0}, {"znear", 0.1}}}}});
    expectLoadError(doc, "yfov");
    doc["cameras"] = json::array(
        {{{"type", "perspective"}, {"perspective", {{"yfov", 1}, {"znear", 1}, {"zfar", 0.5}}}}});
    expectLoadError(doc, "zfar");
    doc.erase("cameras");
    doc["extensions"]["KHR_lights_punctual"]["lights"] = json::array({{{"type", "area"}}});
    expectLoadError(doc, "type \"area\"");
    doc["extensions"]["KHR_lights_punctual"]["lights"] = json::array({{{"type", "point"}}});
    doc["nodes"][0]["extensions"]["KHR_lights_punctual"]["light"] = 1;
    expectLoadError(doc, "refers to light 1");
}

// --- Never crash: truncations and byte flips of real and generated files ---------------

// Every outcome but a LoadError or a successful load is a failure; a crash or an
// out-of-bounds read ends the test binary (under ASan, with a report).
void expectLoadsOrRefuses(const std::string& path, const std::string& label) {
    try {
        loadGltf(path);
    } catch (const LoadError& e) {
        const std::string what = e.what();
        EXPECT_EQ(what.rfind(path + ": ", 0), 0u) << label << ": " << what;
        EXPECT_EQ(what.find('\n'), std::string::npos) << label << ": " << what;
    } catch (const std::exception& e) {
        ADD_FAILURE() << label << ": not a LoadError: " << e.what();
    }
}

TEST_F(GltfLoaderTest, TruncatedGlbNeverCrashes) {
    std::ifstream in(kSharedScenes + "/Box/Box.glb", std::ios::binary);
    const std::vector<uint8_t> box((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
    ASSERT_GT(box.size(), 1000u);
    const std::string path = (dir_ / "cut.glb").string();
    for (size_t n = 0; n < box.size(); ++n) {
        write("cut.glb", std::vector<uint8_t>(box.begin(), box.begin() + long(n)));
        expectLoadsOrRefuses(path, "prefix " + std::to_string(n));
    }
}

TEST_F(GltfLoaderTest, FlippedBytesNeverCrash) {
    std::mt19937 rng(20240611);
    std::ifstream in(kSharedScenes + "/Box/Box.glb", std::ios::binary);
    const std::vector<uint8_t> box((std::istreambuf_iterator<char>(in)),
                                   std::istreambuf_iterator<char>());
    ASSERT_FALSE(box.empty());
    GltfBuilder textured =
        texturedTriangle({{"pbrMetallicRoughness", {{"baseColorTexture", {{"index", 0}}}}}});
    const std::vector<uint8_t> glb = textured.glb();
    const std::string text = textured.gltf().dump();
    const std::vector<uint8_t> gltf(text.begin(), text.end());
    struct Source {
        const char* name;
        const std::vector<uint8_t>* bytes;
        bool isJson;
    };
    for (const Source& source :
         {Source{"box.glb", &box, false}, Source{"textured.glb", &glb, false},
          Source{"textured.gltf", &gltf, true}}) {
        for (int round = 0; round < 400; ++round) {
            std::vector<uint8_t> bytes = *source.bytes;
            const int flips = 1 + int(rng() % 4);
            for (int f = 0; f < flips; ++f) {
                const size_t at = rng() % bytes.size();
                // In JSON, printable digits and quotes do the interesting damage.
                bytes[at] =
                    source.isJson ? uint8_t("0123456789\"{}[],:-e."[rng() % 21]) : uint8_t(rng());
            }
            expectLoadsOrRefuses(write(source.name, bytes),
                                 std::string(source.name) + " round " + std::to_string(round));
        }
    }
}

}  // namespace
}  // namespace tessera::scene
