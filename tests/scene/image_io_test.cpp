// SPDX-License-Identifier: Apache-2.0
//
// image_io_test.cpp — tests scene/image_io.cpp: EXR channels round-trip bit-exactly and the
// file's header says what the contract says (checked by a byte-level parser here, and with
// OpenEXR's API where this target can include it); PNG/PPM bytes match an independent
// double-precision sRGB formula; errors name the path. Part of tessera_scene_tests.
#include "scene/image_io.h"

#include <algorithm>
#include <bit>
#include <climits>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include <gtest/gtest.h>

// Static, PNG only: tinygltf's translation unit in the same executable may carry its own
// external copy of stb_image.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_ONLY_PNG
#include <stb/stb_image.h>

// OpenEXR's headers include Imath's by bare name, so they need OpenEXR::OpenEXR's include
// directories, which tessera_image keeps private. Where this target has them, the header is
// also checked with OpenEXR's own API; otherwise those tests report a skip.
#if __has_include(<ImfInputFile.h>)
#define TESSERA_TEST_HAS_OPENEXR 1
#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfThreading.h>
#else
#define TESSERA_TEST_HAS_OPENEXR 0
#endif

namespace tessera::scene {
namespace {

constexpr float kInf = std::numeric_limits<float>::infinity();
constexpr float kNan = std::numeric_limits<float>::quiet_NaN();

// --- Helpers ---

/// A per-test file name in the test temp folder, so parallel ctest processes never share one.
std::string tempPath(const std::string& name) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    return ::testing::TempDir() + "tessera_image_io_" + info->test_suite_name() + "_" +
           info->name() + "_" + name;
}

std::vector<uint8_t> readBytes(const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    if (!in) throw std::runtime_error("cannot open " + path);
    return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

void writeBytes(const std::string& path, const std::vector<uint8_t>& bytes) {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
    if (!out) throw std::runtime_error("cannot write " + path);
}

/// The message of the std::runtime_error `fn` throws, or a marker when it throws none.
std::string thrownMessage(const std::function<void()>& fn) {
    try {
        fn();
    } catch (const std::runtime_error& e) {
        return e.what();
    }
    return "(nothing thrown)";
}

/// The contract's error shape: "PATH: problem".
::testing::AssertionResult namesPath(const std::string& message, const std::string& path) {
    if (message.rfind(path + ": ", 0) == 0 && message.size() > path.size() + 2)
        return ::testing::AssertionSuccess();
    return ::testing::AssertionFailure() << "message \"" << message << "\" does not start with \""
                                         << path << ": \"";
}

/// The part of "PATH: problem" after the path, so that a search cannot match the path.
std::string problemOf(const std::string& message, const std::string& path) {
    return message.rfind(path + ": ", 0) == 0 ? message.substr(path.size() + 2) : message;
}

/// The reference the tests hold encodeSrgb8 to, written independently: IEC 61966-2-1 OETF
/// in double, round half up with floor.
uint8_t referenceSrgb8(double linear) {
    if (std::isnan(linear) || linear <= 0.0) return 0;
    const double x = std::min(linear, 1.0);
    const double v = x <= 0.0031308 ? x * 12.92 : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
    return uint8_t(std::floor(v * 255.0 + 0.5));
}

// --- A byte-level EXR header parser, independent of OpenEXR and of readExr ---

struct RawChannel {
    std::string name;
    int32_t pixelType = -1;  // 0 UINT, 1 HALF, 2 FLOAT (OpenEXR file layout)
    int32_t xSampling = 0, ySampling = 0;
    size_t nameOffset = 0;   // byte offsets in the file, for tests that corrupt a header
    size_t typeOffset = 0;
};

struct RawHeader {
    uint32_t versionField = 0;
    std::vector<std::string> attributes;  // names, in file order
    std::vector<RawChannel> channels;     // in file order
    int32_t dataWindow[4] = {};           // xMin, yMin, xMax, yMax
    int32_t displayWindow[4] = {};
    int lineOrder = -1;
    int compression = -1;
};

int32_t le32(const std::vector<uint8_t>& b, size_t at) {
    if (at + 4 > b.size()) throw std::runtime_error("EXR header truncated");
    return int32_t(uint32_t(b[at]) | uint32_t(b[at + 1]) << 8 | uint32_t(b[at + 2]) << 16 |
                   uint32_t(b[at + 3]) << 24);
}

std::string cString(const std::vector<uint8_t>& b, size_t& at) {
    std::string s;
    while (at < b.size() && b[at] != 0) s.push_back(char(b[at++]));
    if (at >= b.size()) throw std::runtime_error("EXR string unterminated");
    ++at;
    return s;
}

/// Single-part scanline header of the OpenEXR file layout document: magic, version, then
/// (name, type, size, value) attributes up to an empty name.
RawHeader parseExrHeader(const std::vector<uint8_t>& b) {
    RawHeader h;
    if (b.size() < 8 || b[0] != 0x76 || b[1] != 0x2f || b[2] != 0x31 || b[3] != 0x01)
        throw std::runtime_error("no EXR magic");
    h.versionField = uint32_t(le32(b, 4));
    size_t at = 8;
    for (;;) {
        const std::string name = cString(b, at);
        if (name.empty()) break;
        const std::string type = cString(b, at);
        const size_t size = size_t(le32(b, at));
        at += 4;
        const size_t end = at + size;
        if (end > b.size()) throw std::runtime_error("EXR attribute truncated");
        h.attributes.push_back(name);
        if (name == "channels" && type == "chlist") {
            size_t p = at;
            for (;;) {
                RawChannel c;
                c.nameOffset = p;
                c.name = cString(b, p);
                if (c.name.empty()) break;
                c.typeOffset = p;
                c.pixelType = le32(b, p);
                c.xSampling = le32(b, p + 8);  // after pLinear (1) and 3 reserved bytes
                c.ySampling = le32(b, p + 12);
                p += 16;
                h.channels.push_back(c);
            }
        } else if ((name == "dataWindow" || name == "displayWindow") && type == "box2i") {
            int32_t* box = name == "dataWindow" ? h.dataWindow : h.displayWindow;
            for (int i = 0; i < 4; ++i) box[i] = le32(b, at + 4 * size_t(i));
        } else if (name == "lineOrder" && type == "lineOrder") {
            h.lineOrder = b[at];
        } else if (name == "compression" && type == "compression") {
            h.compression = b[at];
        }
        at = end;
    }
    return h;
}

std::vector<std::string> channelNames(const RawHeader& h) {
    std::vector<std::string> names;
    for (const RawChannel& c : h.channels) names.push_back(c.name);
    return names;
}

const RawChannel* findChannel(const RawHeader& h, const std::string& name) {
    for (const RawChannel& c : h.channels)
        if (c.name == name) return &c;
    return nullptr;
}

// --- A test frame full of values that a lossy or HALF path would break ---

struct TestFrame {
    int width = 0, height = 0;
    std::vector<float> rgba, z, normal, albedo;
    std::vector<uint32_t> instId, primId;

    ImageLayers layers(bool withNormal, bool withAlbedo) const {
        ImageLayers l;
        l.width = width;
        l.height = height;
        l.rgba = rgba.data();
        l.z = z.data();
        l.instId = instId.data();
        l.primId = primId.data();
        l.normal = withNormal ? normal.data() : nullptr;
        l.albedo = withAlbedo ? albedo.data() : nullptr;
        return l;
    }
};

/// 7 x 5 (odd, not square: a transposed or flipped plane cannot pass). Every third pixel is
/// background (+inf Z, 0xFFFFFFFF ids); the others cycle through HDR extremes.
TestFrame makeFrame() {
    static const float kValues[] = {0.0f,   1.0f,    0.5f,       1e6f,    1e-30f,   70000.0f,
                                    3.4e38f, 1e-40f, -0.0f,      0.1f,    123.456f, 65504.0f,
                                    2.5e-8f, 1e30f,  0.0031308f, 0.333f,  7.0f};
    constexpr size_t kCount = sizeof(kValues) / sizeof(kValues[0]);
    TestFrame f;
    f.width = 7;
    f.height = 5;
    const size_t n = size_t(f.width) * size_t(f.height);
    for (size_t i = 0; i < n; ++i) {
        const bool background = i % 3 == 0;
        for (size_t c = 0; c < 3; ++c)
            f.rgba.push_back(background ? 0.0f : kValues[(i * 3 + c) % kCount]);
        f.rgba.push_back(background ? 0.0f : 1.0f);
        f.z.push_back(background ? kInf : (i % 2 ? 1e-30f * float(i) : 1e6f + float(i)));
        const uint32_t ids[] = {0u, 1u, 0x80000000u, 0xFFFFFFFEu, uint32_t(i * 2654435761u)};
        f.instId.push_back(background ? 0xFFFFFFFFu : ids[i % 5]);
        f.primId.push_back(background ? 0xFFFFFFFFu : ids[(i + 2) % 5] ^ 0x5A5A5A5Au);
        for (size_t c = 0; c < 3; ++c) {
            f.normal.push_back(kValues[(i + c * 5) % kCount] - 0.25f);
            f.albedo.push_back(kValues[(i * 7 + c) % kCount] * 0.5f);
        }
    }
    return f;
}

/// Bit patterns, so that -0.0, +inf and denormals compare exactly.
std::vector<uint32_t> bitsOf(const std::vector<float>& v) {
    std::vector<uint32_t> bits;
    for (float x : v) bits.push_back(std::bit_cast<uint32_t>(x));
    return bits;
}

// --- encodeSrgb8 ---

TEST(EncodeSrgb8, KnownValues) {
    EXPECT_EQ(encodeSrgb8(0.0f), 0);
    EXPECT_EQ(encodeSrgb8(1.0f), 255);
    EXPECT_EQ(encodeSrgb8(0.5f), 188);  // 1.055 * 0.5^(1/2.4) - 0.055 = 0.73536 -> 187.52
    EXPECT_EQ(referenceSrgb8(0.5), 188);
    // The end of the linear segment: 12.92 * 0.0031308 * 255 = 10.31.
    EXPECT_EQ(referenceSrgb8(double(0.0031308f)), 10);
    EXPECT_EQ(encodeSrgb8(0.0031308f), 10);
    EXPECT_EQ(encodeSrgb8(0.18f), referenceSrgb8(double(0.18f)));  // 18% grey -> 118
    EXPECT_EQ(encodeSrgb8(0.18f), 118);
}

TEST(EncodeSrgb8, MatchesDoubleFormulaNearEveryRoundingStep) {
    // Sweep [0, 1] by bit pattern, plus a few floats each side of every k + 0.5 boundary,
    // where a float or fused evaluation would round differently.
    for (uint32_t bits = 0; bits <= std::bit_cast<uint32_t>(1.0f); bits += 4099) {
        const float x = std::bit_cast<float>(bits);
        ASSERT_EQ(encodeSrgb8(x), referenceSrgb8(x)) << "x = " << x;
    }
    for (int k = 0; k < 255; ++k) {
        const double encoded = (k + 0.5) / 255.0;
        const double linear = encoded <= 0.04045 ? encoded / 12.92
                                                 : std::pow((encoded + 0.055) / 1.055, 2.4);
        float x = float(linear);
        for (int step = 0; step < 4; ++step) x = std::nextafter(x, 0.0f);
        for (int step = 0; step < 8; ++step, x = std::nextafter(x, 2.0f))
            ASSERT_EQ(encodeSrgb8(x), referenceSrgb8(x)) << "k = " << k << ", x = " << x;
    }
}

TEST(EncodeSrgb8, ClampsAndIsNanSafe) {
    for (float above : {std::nextafter(1.0f, 2.0f), 1.5f, 1e6f, 3.4e38f, kInf})
        EXPECT_EQ(encodeSrgb8(above), 255) << above;
    for (float below : {-0.0f, -1e-40f, -1e-30f, -0.5f, -1e6f, -kInf})
        EXPECT_EQ(encodeSrgb8(below), 0) << below;
    EXPECT_EQ(encodeSrgb8(kNan), 0);
    EXPECT_EQ(encodeSrgb8(-kNan), 0);
    EXPECT_EQ(encodeSrgb8(std::numeric_limits<float>::signaling_NaN()), 0);
    EXPECT_EQ(encodeSrgb8(1e-40f), 0);  // denormal: 12.92 * 1e-40 * 255 rounds to 0
}

// --- EXR ---

TEST(Exr, RoundTripOfEveryChannelIsBitExact) {
    const TestFrame f = makeFrame();
    const std::string path = tempPath("frame.exr");
    writeExr(path, f.layers(true, true));
    const ExrImage img = readExr(path);
    EXPECT_EQ(img.width, f.width);
    EXPECT_EQ(img.height, f.height);
    EXPECT_EQ(bitsOf(img.rgba), bitsOf(f.rgba));
    EXPECT_EQ(bitsOf(img.z), bitsOf(f.z));
    EXPECT_EQ(img.instId, f.instId);
    EXPECT_EQ(img.primId, f.primId);
    EXPECT_EQ(bitsOf(img.normal), bitsOf(f.normal));
    EXPECT_EQ(bitsOf(img.albedo), bitsOf(f.albedo));
    // Spot checks that the frame really holds what a HALF channel could not.
    ASSERT_TRUE(std::isinf(img.z[0]) && img.z[0] > 0);
    EXPECT_EQ(img.instId[0], 0xFFFFFFFFu);
    EXPECT_EQ(img.primId[0], 0xFFFFFFFFu);
    EXPECT_EQ(img.rgba[4 * 1 + 0], 1e6f);
    EXPECT_EQ(img.rgba[4 * 1 + 1], 1e-30f);
    EXPECT_EQ(img.rgba[4 * 1 + 2], 70000.0f);  // above HALF's 65504
    EXPECT_EQ(img.rgba[4 * 2 + 0], 3.4e38f);
    EXPECT_EQ(img.rgba[4 * 2 + 1], 1e-40f);    // denormal
    EXPECT_TRUE(std::signbit(img.rgba[4 * 2 + 2]) && img.rgba[4 * 2 + 2] == 0.0f);
    std::remove(path.c_str());
}

TEST(Exr, HeaderHasTheContractChannelsAndWindows) {
    const TestFrame f = makeFrame();
    const std::string path = tempPath("frame.exr");
    writeExr(path, f.layers(true, true));
    const RawHeader h = parseExrHeader(readBytes(path));

    // Version 2, single-part scanline: none of the tiled/long-name/deep/multi-part flags.
    EXPECT_EQ(h.versionField & 0xFFu, 2u);
    EXPECT_EQ(h.versionField & ~0xFFu, 0u);
    // OpenEXR stores the list sorted by name (bytewise, so upper case first).
    const std::vector<std::string> expected = {"A",   "B",        "G",        "N.X",
                                               "N.Y", "N.Z",      "R",        "Z",
                                               "albedo.B", "albedo.G", "albedo.R", "instId",
                                               "primId"};
    EXPECT_EQ(channelNames(h), expected);
    for (const RawChannel& c : h.channels) {
        const bool isId = c.name == "instId" || c.name == "primId";
        EXPECT_EQ(c.pixelType, isId ? 0 : 2) << c.name << " (0 UINT, 1 HALF, 2 FLOAT)";
        EXPECT_NE(c.pixelType, 1) << c.name << " must never be HALF";
        EXPECT_EQ(c.xSampling, 1) << c.name;
        EXPECT_EQ(c.ySampling, 1) << c.name;
    }
    const int32_t window[4] = {0, 0, f.width - 1, f.height - 1};
    EXPECT_TRUE(std::equal(window, window + 4, h.dataWindow));
    EXPECT_TRUE(std::equal(window, window + 4, h.displayWindow));
    EXPECT_EQ(h.lineOrder, 0);    // INCREASING_Y: row 0 (top) first
    EXPECT_EQ(h.compression, 3);  // ZIP_COMPRESSION, lossless
    // Reproducible output: no time stamp attributes.
    for (const std::string& name : h.attributes) {
        EXPECT_NE(name, "capDate");
        EXPECT_NE(name, "utcOffset");
    }
    std::remove(path.c_str());
}

TEST(Exr, HeaderAndPixelsReadWithOpenExrApi) {
#if TESSERA_TEST_HAS_OPENEXR
    const TestFrame f = makeFrame();
    const std::string path = tempPath("frame.exr");
    writeExr(path, f.layers(true, true));
    Imf::InputFile file(path.c_str());
    const Imf::Header& header = file.header();
    const Imath::Box2i window(Imath::V2i(0, 0), Imath::V2i(f.width - 1, f.height - 1));
    EXPECT_EQ(header.dataWindow(), window);
    EXPECT_EQ(header.displayWindow(), header.dataWindow());
    EXPECT_EQ(header.lineOrder(), Imf::INCREASING_Y);
    EXPECT_EQ(header.find("capDate"), header.end());
    std::vector<std::string> names;
    for (auto it = header.channels().begin(); it != header.channels().end(); ++it) {
        names.push_back(it.name());
        const bool isId = std::string(it.name()) == "instId" || std::string(it.name()) == "primId";
        EXPECT_EQ(it.channel().type, isId ? Imf::UINT : Imf::FLOAT) << it.name();
        EXPECT_NE(it.channel().type, Imf::HALF) << it.name();
    }
    EXPECT_EQ(names.size(), 13u);
    // Read R and primId ourselves: y = 0 in the file must be row 0 of the input (the top).
    std::vector<float> red(size_t(f.width) * size_t(f.height));
    std::vector<uint32_t> prim(red.size());
    Imf::FrameBuffer frame;
    frame.insert("R", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(red.data()), sizeof(float),
                                 sizeof(float) * size_t(f.width)));
    frame.insert("primId", Imf::Slice(Imf::UINT, reinterpret_cast<char*>(prim.data()),
                                      sizeof(uint32_t), sizeof(uint32_t) * size_t(f.width)));
    file.setFrameBuffer(frame);
    file.readPixels(0, f.height - 1);
    for (size_t i = 0; i < red.size(); ++i) {
        EXPECT_EQ(std::bit_cast<uint32_t>(red[i]), std::bit_cast<uint32_t>(f.rgba[4 * i])) << i;
        EXPECT_EQ(prim[i], f.primId[i]) << i;
    }
    std::remove(path.c_str());
#else
    GTEST_SKIP() << "this test target lacks OpenEXR's include directories (link "
                    "OpenEXR::OpenEXR to tessera_scene_tests); the byte-level header test "
                    "still checks the same facts";
#endif
}

TEST(Exr, OptionalLayersArePresentOnlyWhenGiven) {
    const TestFrame f = makeFrame();
    const std::vector<std::string> base = {"A", "B", "G", "R", "Z", "instId", "primId"};
    struct Case {
        bool normal, albedo;
        std::vector<std::string> names;
    };
    const Case cases[] = {
        {false, false, base},
        {true, false, {"A", "B", "G", "N.X", "N.Y", "N.Z", "R", "Z", "instId", "primId"}},
        {false, true,
         {"A", "B", "G", "R", "Z", "albedo.B", "albedo.G", "albedo.R", "instId", "primId"}},
    };
    for (const Case& c : cases) {
        SCOPED_TRACE(::testing::Message() << "normal " << c.normal << ", albedo " << c.albedo);
        const std::string path = tempPath("optional.exr");
        writeExr(path, f.layers(c.normal, c.albedo));
        EXPECT_EQ(channelNames(parseExrHeader(readBytes(path))), c.names);
        const ExrImage img = readExr(path);
        EXPECT_EQ(img.normal.size(), c.normal ? f.normal.size() : 0u);
        EXPECT_EQ(img.albedo.size(), c.albedo ? f.albedo.size() : 0u);
        if (c.normal) {
            EXPECT_EQ(bitsOf(img.normal), bitsOf(f.normal));
        }
        if (c.albedo) {
            EXPECT_EQ(bitsOf(img.albedo), bitsOf(f.albedo));
        }
        EXPECT_EQ(bitsOf(img.rgba), bitsOf(f.rgba));
        std::remove(path.c_str());
    }
}

TEST(Exr, SameImageGivesSameBytes) {
    const TestFrame f = makeFrame();
    const TestFrame copy = makeFrame();  // other addresses, same values
    const std::string a = tempPath("a.exr"), b = tempPath("b.exr");
    writeExr(a, f.layers(true, true));
    writeExr(b, copy.layers(true, true));
    const std::vector<uint8_t> first = readBytes(a);
    EXPECT_EQ(first, readBytes(b));
    writeExr(a, f.layers(true, true));  // overwrite in place
    EXPECT_EQ(first, readBytes(a));
    // And a changed pixel does change the file, so the comparison is not vacuous.
    TestFrame changed = makeFrame();
    changed.primId[17] ^= 1u;
    writeExr(b, changed.layers(true, true));
    EXPECT_NE(first, readBytes(b));
    std::remove(a.c_str());
    std::remove(b.c_str());
}

TEST(Exr, BytesDoNotDependOnOpenExrThreadCount) {
#if TESSERA_TEST_HAS_OPENEXR
    // 40 rows are three ZIP blocks of 16 lines, so a pool can finish them out of order.
    TestFrame f = makeFrame();
    TestFrame tall;
    tall.width = f.width;
    tall.height = 40;
    for (int copy = 0; copy < 8; ++copy) {
        tall.rgba.insert(tall.rgba.end(), f.rgba.begin(), f.rgba.end());
        tall.z.insert(tall.z.end(), f.z.begin(), f.z.end());
        tall.instId.insert(tall.instId.end(), f.instId.begin(), f.instId.end());
        tall.primId.insert(tall.primId.end(), f.primId.begin(), f.primId.end());
        tall.normal.insert(tall.normal.end(), f.normal.begin(), f.normal.end());
        tall.albedo.insert(tall.albedo.end(), f.albedo.begin(), f.albedo.end());
    }
    const std::string a = tempPath("serial.exr"), b = tempPath("pool.exr");
    writeExr(a, tall.layers(true, true));  // lets writeExr pick its count first
    const int chosen = Imf::globalThreadCount();
    Imf::setGlobalThreadCount(0);
    writeExr(a, tall.layers(true, true));
    Imf::setGlobalThreadCount(4);
    writeExr(b, tall.layers(true, true));
    Imf::setGlobalThreadCount(chosen);
    EXPECT_EQ(readBytes(a), readBytes(b));
    std::remove(a.c_str());
    std::remove(b.c_str());
#else
    GTEST_SKIP() << "needs OpenEXR's include directories (see HeaderAndPixelsReadWithOpenExrApi)";
#endif
}

// The zlib level changes the bytes and the size, never a pixel: a 256x64 frame of smooth
// gradients (what levels compress differently) reads back bit for bit at levels 1 and 9,
// level 9's file is the smaller, and a level outside 1-9 is refused, naming the file.
TEST(Exr, ZipLevelTradesSizeNotPixels) {
    TestFrame f;
    f.width = 256;
    f.height = 64;
    const size_t n = size_t(f.width) * size_t(f.height);
    f.rgba.resize(n * 4);
    f.z.resize(n);
    f.instId.resize(n);
    f.primId.resize(n);
    for (int y = 0; y < f.height; ++y)
        for (int x = 0; x < f.width; ++x) {
            const size_t i = size_t(y) * size_t(f.width) + size_t(x);
            for (int c = 0; c < 3; ++c) f.rgba[4 * i + size_t(c)] = float(x * (c + 1) + y) / 997.0f;
            f.rgba[4 * i + 3] = 1.0f;
            f.z[i] = 1.0f + float(x + y) / 64.0f;
            f.instId[i] = uint32_t(x / 32);
            f.primId[i] = uint32_t((y / 2) * 128 + x / 2);
        }
    ImageLayers l = f.layers(false, false);
    const std::string fast = tempPath("level1.exr"), small = tempPath("level9.exr");
    l.exrZipLevel = 1;
    writeExr(fast, l);
    l.exrZipLevel = 9;
    writeExr(small, l);
    for (const std::string& path : {fast, small}) {
        const ExrImage img = readExr(path);
        EXPECT_EQ(bitsOf(img.rgba), bitsOf(f.rgba)) << path;
        EXPECT_EQ(bitsOf(img.z), bitsOf(f.z)) << path;
        EXPECT_EQ(img.instId, f.instId) << path;
        EXPECT_EQ(img.primId, f.primId) << path;
    }
    EXPECT_LT(readBytes(small).size(), readBytes(fast).size());
    for (const int bad : {0, 10}) {
        const std::string path = tempPath("bad-level.exr");
        std::filesystem::remove(path);
        l.exrZipLevel = bad;
        const std::string msg = thrownMessage([&] { writeExr(path, l); });
        EXPECT_TRUE(namesPath(msg, path)) << msg;
        EXPECT_NE(problemOf(msg, path).find("zip level"), std::string::npos) << msg;
        EXPECT_FALSE(std::filesystem::exists(path));
    }
    std::remove(fast.c_str());
    std::remove(small.c_str());
}

// --threads N reaches OpenEXR's pool (setExrThreads), 1 as no pool at all; 0 leaves it.
TEST(Exr, SetExrThreadsSetsThePoolAndWritingKeepsIt) {
#if TESSERA_TEST_HAS_OPENEXR
    const TestFrame f = makeFrame();
    const std::string path = tempPath("threads.exr");
    writeExr(path, f.layers(false, false));  // the default policy has run
    const int chosen = Imf::globalThreadCount();
    setExrThreads(3);
    writeExr(path, f.layers(false, false));
    EXPECT_EQ(Imf::globalThreadCount(), 3);
    setExrThreads(1);
    writeExr(path, f.layers(false, false));
    EXPECT_EQ(Imf::globalThreadCount(), 0);
    setExrThreads(0);
    EXPECT_EQ(Imf::globalThreadCount(), 0);
    Imf::setGlobalThreadCount(chosen);
    std::remove(path.c_str());
#else
    GTEST_SKIP() << "needs OpenEXR's include directories (see HeaderAndPixelsReadWithOpenExrApi)";
#endif
}

TEST(Exr, RequiredLayersMustBeGiven) {
    const TestFrame f = makeFrame();
    const std::string path = tempPath("missing.exr");
    std::filesystem::remove(path);
    ImageLayers l = f.layers(false, false);
    l.z = nullptr;
    std::string msg = thrownMessage([&] { writeExr(path, l); });
    EXPECT_TRUE(namesPath(msg, path));
    EXPECT_NE(problemOf(msg, path).find("the z layer"), std::string::npos) << msg;
    l = f.layers(false, false);
    l.instId = nullptr;
    EXPECT_TRUE(namesPath(thrownMessage([&] { writeImage(path, l); }), path));
    l = f.layers(false, false);
    l.primId = nullptr;
    EXPECT_TRUE(namesPath(thrownMessage([&] { writeExr(path, l); }), path));
    l = f.layers(false, false);
    l.rgba = nullptr;
    EXPECT_TRUE(namesPath(thrownMessage([&] { writeExr(path, l); }), path));
    EXPECT_FALSE(std::filesystem::exists(path));
}

// --- readExr errors ---

TEST(ReadExr, MissingFileThrowsWithPath) {
    const std::string path = tempPath("does_not_exist.exr");
    std::remove(path.c_str());
    EXPECT_TRUE(namesPath(thrownMessage([&] { readExr(path); }), path));
}

TEST(ReadExr, NonExrFileThrowsWithPath) {
    const std::string text = tempPath("text.exr");
    writeBytes(text, {'h', 'e', 'l', 'l', 'o', '\n'});
    EXPECT_TRUE(namesPath(thrownMessage([&] { readExr(text); }), text));
    const std::string empty = tempPath("empty.exr");
    writeBytes(empty, {});
    EXPECT_TRUE(namesPath(thrownMessage([&] { readExr(empty); }), empty));
    // A PNG under an .exr name.
    const TestFrame f = makeFrame();
    const std::string png = tempPath("png.exr");
    writePng(png, f.layers(false, false));
    EXPECT_TRUE(namesPath(thrownMessage([&] { readExr(png); }), png));
    std::remove(text.c_str());
    std::remove(empty.c_str());
    std::remove(png.c_str());
}

TEST(ReadExr, TruncatedFileThrowsWithPath) {
    const TestFrame f = makeFrame();
    const std::string path = tempPath("cut.exr");
    writeExr(path, f.layers(true, true));
    std::vector<uint8_t> bytes = readBytes(path);
    for (size_t keep : {size_t(12), bytes.size() / 2, bytes.size() - 1}) {
        SCOPED_TRACE(keep);
        writeBytes(path, std::vector<uint8_t>(bytes.begin(), bytes.begin() + std::ptrdiff_t(keep)));
        EXPECT_TRUE(namesPath(thrownMessage([&] { readExr(path); }), path));
    }
    std::remove(path.c_str());
}

/// One byte of a channel's entry in the file's channel list: a character of its name, or
/// the low byte of its pixel type (0 UINT, 1 HALF, 2 FLOAT).
struct HeaderPatch {
    const char* channel;
    int nameIndex;  // -1: the pixel type
    uint8_t value;
};

/// Writes a valid file, patches one header byte in place (same length, so the rest of the
/// file stays readable) and expects readExr to refuse it, naming the path and `expected`.
void expectPatchedHeaderRefused(const std::string& name, HeaderPatch patch,
                                const std::string& expected) {
    const std::string path = tempPath(name);
    const TestFrame f = makeFrame();
    writeExr(path, f.layers(true, true));
    std::vector<uint8_t> bytes = readBytes(path);
    const RawHeader header = parseExrHeader(bytes);
    const RawChannel* channel = findChannel(header, patch.channel);
    ASSERT_NE(channel, nullptr) << patch.channel;
    bytes[patch.nameIndex < 0 ? channel->typeOffset
                              : channel->nameOffset + size_t(patch.nameIndex)] = patch.value;
    writeBytes(path, bytes);
    const std::string msg = thrownMessage([&] { readExr(path); });
    EXPECT_TRUE(namesPath(msg, path));
    EXPECT_NE(problemOf(msg, path).find(expected), std::string::npos) << msg;
    std::remove(path.c_str());
}

TEST(ReadExr, MissingRequiredChannelThrows) {
    // "Z" -> "Y": still sorted between "R" and "albedo.B", so only the name is wrong.
    expectPatchedHeaderRefused("noz.exr", {"Z", 0, 'Y'}, "Z");
    expectPatchedHeaderRefused("noinst.exr", {"instId", 5, 'e'}, "instId");  // "instIe"
}

TEST(ReadExr, WrongChannelTypeThrows) {
    // primId UINT -> FLOAT and R FLOAT -> UINT keep the pixel size; G FLOAT -> HALF does not,
    // but the type check comes before any pixel is read.
    expectPatchedHeaderRefused("primfloat.exr", {"primId", -1, 2}, "primId is FLOAT");
    expectPatchedHeaderRefused("ruint.exr", {"R", -1, 0}, "R is UINT");
    expectPatchedHeaderRefused("ghalf.exr", {"G", -1, 1}, "G is HALF");
    expectPatchedHeaderRefused("nhalf.exr", {"N.Y", -1, 1}, "N.Y is HALF");
}

TEST(ReadExr, IncompleteOptionalLayerThrows) {
    // "albedo.G" -> "albedo.H": two of the three albedo channels remain.
    expectPatchedHeaderRefused("albedo2.exr", {"albedo.G", 7, 'H'}, "albedo");
}

#if TESSERA_TEST_HAS_OPENEXR
TEST(ReadExr, HalfColourFromAnotherWriterThrows) {
    const std::string path = tempPath("half.exr");
    const int w = 2, h = 2;
    Imf::Header header(w, h);
    std::vector<float> plane(4, 0.0f);
    std::vector<uint32_t> ids(4, 0u);
    Imf::FrameBuffer frame;
    for (const char* name : {"R", "G", "B", "A", "Z"}) {
        const bool half = std::string(name) == "G";
        header.channels().insert(name, Imf::Channel(half ? Imf::HALF : Imf::FLOAT));
    }
    header.channels().insert("instId", Imf::Channel(Imf::UINT));
    header.channels().insert("primId", Imf::Channel(Imf::UINT));
    for (const char* name : {"R", "B", "A", "Z"})
        frame.insert(name, Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(plane.data()), 4, 8));
    std::vector<uint16_t> halfZeros(4, 0u);  // OpenEXR does not convert FLOAT slices to HALF
    frame.insert("G", Imf::Slice(Imf::HALF, reinterpret_cast<char*>(halfZeros.data()), 2, 4));
    for (const char* name : {"instId", "primId"})
        frame.insert(name, Imf::Slice(Imf::UINT, reinterpret_cast<char*>(ids.data()), 4, 8));
    {
        Imf::OutputFile out(path.c_str(), header);
        out.setFrameBuffer(frame);
        out.writePixels(h);
    }
    const std::string msg = thrownMessage([&] { readExr(path); });
    EXPECT_TRUE(namesPath(msg, path));
    EXPECT_NE(problemOf(msg, path).find("HALF"), std::string::npos) << msg;
    std::remove(path.c_str());
}
#endif

// --- PNG and PPM ---

/// 4 x 3 frame of known linear values, including out-of-range and NaN ones, no two rows
/// alike (a flipped image cannot pass); alpha varies so that a writer which multiplied or
/// kept it would show.
TestFrame makeLdrFrame() {
    static const float kValues[] = {
        0.0f,    1.0f,   0.5f,    0.0031308f, 0.18f,  0.001f, 0.9f,  2.0f,   -1.0f,
        kNan,    kInf,   -kInf,   1e-30f,     0.04f,  0.7f,   0.25f, 0.999f, 1e6f,
        0.0001f, 0.3f,   0.6f,    -0.0f,      0.05f,  0.8f,   0.01f, 0.02f,  0.4f,
        0.45f,   0.55f,  0.65f,   0.75f,      0.85f,  0.95f,  0.12f, 0.002f, 0.0035f};
    TestFrame f;
    f.width = 4;
    f.height = 3;
    const size_t n = size_t(f.width) * size_t(f.height);
    static_assert(sizeof(kValues) / sizeof(kValues[0]) == 36);
    for (size_t i = 0; i < n; ++i) {
        for (size_t c = 0; c < 3; ++c) f.rgba.push_back(kValues[i * 3 + c]);
        f.rgba.push_back(i % 2 ? 1.0f : 0.0f);
    }
    return f;
}

std::vector<uint8_t> expectedRgb8(const TestFrame& f) {
    std::vector<uint8_t> rgb;
    for (size_t i = 0; i < f.rgba.size(); i += 4)
        for (size_t c = 0; c < 3; ++c) rgb.push_back(referenceSrgb8(f.rgba[i + c]));
    return rgb;
}

TEST(Png, DecodesToTheExpectedSrgbBytes) {
    const TestFrame f = makeLdrFrame();
    const std::string path = tempPath("ldr.png");
    ImageLayers l;  // PNG needs rgba only
    l.width = f.width;
    l.height = f.height;
    l.rgba = f.rgba.data();
    writePng(path, l);
    int w = 0, h = 0, comp = 0;
    stbi_uc* pixels = stbi_load(path.c_str(), &w, &h, &comp, 0);
    ASSERT_NE(pixels, nullptr) << stbi_failure_reason();
    const std::vector<uint8_t> decoded(pixels, pixels + size_t(w) * size_t(h) * size_t(comp));
    stbi_image_free(pixels);
    EXPECT_EQ(w, f.width);
    EXPECT_EQ(h, f.height);
    ASSERT_EQ(comp, 3);
    const std::vector<uint8_t> expected = expectedRgb8(f);
    EXPECT_EQ(decoded, expected);
    // The first pixels by hand, in case the reference itself drifted: 0, 1, 0.5 / 0.0031308,
    // 0.18, 0.001 / 0.9, 2 (clamped), -1 (clamped) / NaN, inf, -inf.
    const std::vector<uint8_t> head = {0, 255, 188, 10, 118, 3, 243, 255, 0, 0, 255, 0};
    EXPECT_EQ(std::vector<uint8_t>(decoded.begin(), decoded.begin() + 12), head);
    std::remove(path.c_str());
}

TEST(Png, SameImageGivesSameBytes) {
    const TestFrame f = makeLdrFrame();
    const std::string a = tempPath("a.png"), b = tempPath("b.png");
    writePng(a, f.layers(false, false));
    writeImage(b, f.layers(false, false));
    EXPECT_EQ(readBytes(a), readBytes(b));
    std::remove(a.c_str());
    std::remove(b.c_str());
}

TEST(Png, Rgb8HelperRoundTrips) {
    const int w = 5, h = 3;
    std::vector<uint8_t> rgb;
    for (int i = 0; i < w * h * 3; ++i) rgb.push_back(uint8_t(i * 17 + 3));
    const std::string path = tempPath("rgb8.png");
    writePngRgb8(path, w, h, rgb.data());
    int dw = 0, dh = 0, comp = 0;
    stbi_uc* pixels = stbi_load(path.c_str(), &dw, &dh, &comp, 0);
    ASSERT_NE(pixels, nullptr) << stbi_failure_reason();
    const std::vector<uint8_t> decoded(pixels, pixels + size_t(dw) * size_t(dh) * size_t(comp));
    stbi_image_free(pixels);
    EXPECT_EQ(dw, w);
    EXPECT_EQ(dh, h);
    EXPECT_EQ(comp, 3);
    EXPECT_EQ(decoded, rgb);
    std::remove(path.c_str());
}

TEST(Ppm, HeaderAndBytes) {
    const TestFrame f = makeLdrFrame();
    const std::string path = tempPath("ldr.ppm");
    ImageLayers l;
    l.width = f.width;
    l.height = f.height;
    l.rgba = f.rgba.data();
    writePpm(path, l);
    const std::string head = "P6\n4 3\n255\n";
    std::vector<uint8_t> expected(head.begin(), head.end());
    const std::vector<uint8_t> rgb = expectedRgb8(f);
    expected.insert(expected.end(), rgb.begin(), rgb.end());
    EXPECT_EQ(readBytes(path), expected);
    std::remove(path.c_str());
}

// --- writeImage dispatch and errors ---

TEST(WriteImage, DispatchesByExtensionCaseInsensitively) {
    const TestFrame f = makeFrame();
    const ImageLayers l = f.layers(false, false);
    const std::vector<uint8_t> pngMagic = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    const std::vector<uint8_t> exrMagic = {0x76, 0x2f, 0x31, 0x01};
    const std::vector<uint8_t> ppmMagic = {'P', '6', '\n'};
    const struct {
        const char* name;
        const std::vector<uint8_t>& magic;
    } cases[] = {{"a.exr", exrMagic}, {"b.EXR", exrMagic}, {"c.ExR", exrMagic}, {"d.png", pngMagic},
                 {"e.PNG", pngMagic}, {"f.ppm", ppmMagic}, {"g.PpM", ppmMagic}};
    for (const auto& c : cases) {
        const std::string path = tempPath(c.name);
        writeImage(path, l);
        const std::vector<uint8_t> bytes = readBytes(path);
        ASSERT_GE(bytes.size(), c.magic.size()) << c.name;
        EXPECT_TRUE(std::equal(c.magic.begin(), c.magic.end(), bytes.begin())) << c.name;
        if (c.magic == exrMagic) {
            EXPECT_EQ(readExr(path).primId, f.primId) << c.name;
        }
        std::remove(path.c_str());
    }
}

TEST(WriteImage, UnknownExtensionThrowsWithPath) {
    const TestFrame f = makeFrame();
    for (const char* name : {"out.tif", "out", "out.exr.bak", "out.jpg", "out.pngx"}) {
        const std::string path = tempPath(name);
        std::filesystem::remove(path);
        const std::string msg = thrownMessage([&] { writeImage(path, f.layers(false, false)); });
        EXPECT_TRUE(namesPath(msg, path));
        EXPECT_FALSE(std::filesystem::exists(path)) << path;
    }
}

TEST(WriteImage, UnwritablePathThrowsWithPath) {
    const TestFrame f = makeFrame();
    const std::string dir = tempPath("no_such_dir");
    std::filesystem::remove_all(dir);
    for (const char* name : {"/out.exr", "/out.png", "/out.ppm"}) {
        const std::string path = dir + name;
        const std::string msg = thrownMessage([&] { writeImage(path, f.layers(true, true)); });
        EXPECT_TRUE(namesPath(msg, path));
    }
    const uint8_t rgb[3] = {1, 2, 3};
    const std::string png = dir + "/rgb8.png";
    EXPECT_TRUE(namesPath(thrownMessage([&] { writePngRgb8(png, 1, 1, rgb); }), png));
    // A directory where the file should be.
    const std::string isDir = tempPath("is_a_dir.png");
    std::filesystem::create_directories(isDir);
    const ImageLayers l = f.layers(false, false);
    EXPECT_TRUE(namesPath(thrownMessage([&] { writeImage(isDir, l); }), isDir));
    const std::string isDirExr = tempPath("is_a_dir.exr");
    std::filesystem::create_directories(isDirExr);
    EXPECT_TRUE(namesPath(thrownMessage([&] { writeImage(isDirExr, l); }), isDirExr));
    std::filesystem::remove_all(isDir);
    std::filesystem::remove_all(isDirExr);
}

TEST(WriteImage, RefusesInvalidAndAbsurdSizes) {
    // The checks come before any pixel is read, so these one-pixel buffers are never overrun
    // (AddressSanitizer would say so).
    const float rgba[4] = {};
    const float z[1] = {kInf};
    const uint32_t id[1] = {0xFFFFFFFFu};
    const uint8_t rgb[3] = {};
    const int sizes[][2] = {{0, 1}, {1, 0}, {-1, 5}, {5, -1}, {INT_MIN, INT_MIN},
                            {1 << 16, 1 << 13}, {INT_MAX, INT_MAX}, {INT_MAX, 1}, {1, INT_MAX}};
    for (const auto& s : sizes) {
        SCOPED_TRACE(::testing::Message() << s[0] << " x " << s[1]);
        ImageLayers l;
        l.width = s[0];
        l.height = s[1];
        l.rgba = rgba;
        l.z = z;
        l.instId = id;
        l.primId = id;
        for (const char* name : {"size.exr", "size.png", "size.ppm"}) {
            const std::string path = tempPath(name);
            std::filesystem::remove(path);  // a crashed earlier run may have left one
            EXPECT_TRUE(namesPath(thrownMessage([&] { writeImage(path, l); }), path));
            EXPECT_FALSE(std::filesystem::exists(path));
        }
        const std::string path = tempPath("size_rgb8.png");
        EXPECT_TRUE(namesPath(thrownMessage([&] { writePngRgb8(path, s[0], s[1], rgb); }), path));
    }
    // The limit itself is a size, not an off-by-one: exactly kMaxImagePixels is allowed
    // through the size check (then refused here only for the null layer).
    ImageLayers l;
    l.width = int(kMaxImagePixels);
    l.height = 1;
    const std::string path = tempPath("limit.png");
    const std::string msg = thrownMessage([&] { writePng(path, l); });
    EXPECT_TRUE(namesPath(msg, path));
    EXPECT_NE(problemOf(msg, path).find("rgba"), std::string::npos) << msg;
}

TEST(WriteImage, PngAndPpmNeedOnlyRgba) {
    const TestFrame f = makeLdrFrame();
    ImageLayers l;
    l.width = f.width;
    l.height = f.height;
    l.rgba = f.rgba.data();
    for (const char* name : {"only.png", "only.ppm"}) {
        const std::string path = tempPath(name);
        EXPECT_NO_THROW(writeImage(path, l)) << name;
        std::remove(path.c_str());
    }
    l.rgba = nullptr;
    for (const char* name : {"none.png", "none.ppm"}) {
        const std::string path = tempPath(name);
        const std::string msg = thrownMessage([&] { writeImage(path, l); });
        EXPECT_TRUE(namesPath(msg, path));
        EXPECT_NE(problemOf(msg, path).find("rgba"), std::string::npos) << msg;
    }
}

}  // namespace
}  // namespace tessera::scene
