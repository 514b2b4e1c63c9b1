// SPDX-License-Identifier: Apache-2.0
//
// image_io.cpp — stage 7 (output): ImageLayers -> EXR through OpenEXR's FrameBuffer/Slice
// API, -> PNG through stb_image_write, -> PPM by hand; and EXR -> ExrImage. The only file
// that includes OpenEXR or stb_image_write. Called by tools/ (render, validate, compare).
#include "scene/image_io.h"

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <span>
#include <stdexcept>
#include <string_view>
#include <system_error>
#include <thread>

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <ImfThreading.h>
#include <ImfVersion.h>

// Static linkage: tinygltf's translation unit may compile its own copy of stb_image_write,
// and two external copies would collide at link time. No stdio variant: files are written
// here, so that every I/O error is reported the same way.
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_IMAGE_WRITE_STATIC
#define STBI_WRITE_NO_STDIO
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#include <stb_image_write.h>
#pragma GCC diagnostic pop

namespace tessera::scene {
namespace {

/// Thrown by fail(); lets the OpenEXR wrappers rethrow our own errors untouched while they
/// wrap OpenEXR's (Iex::BaseExc derives from std::exception, not std::runtime_error).
class ImageError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
    throw ImageError(path + ": " + problem);
}

std::string errnoMessage(int err) { return std::generic_category().message(err); }

std::string lowerExtension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return char(std::tolower(c)); });
    return ext;
}

std::string sizeText(int64_t width, int64_t height) {
    return std::to_string(width) + " x " + std::to_string(height);
}

/// Refuses sizes before anything is indexed, so an absurd size is a message, not a crash
/// (or an int overflow inside stb_image_write).
void checkSize(const std::string& path, int64_t width, int64_t height) {
    if (width <= 0 || height <= 0)
        fail(path, "image size " + sizeText(width, height) + " is invalid (both must be > 0)");
    if (width > kMaxImagePixels / height)
        fail(path, "image size " + sizeText(width, height) + " exceeds the limit of " +
                       std::to_string(kMaxImagePixels) + " pixels");
}

void requireLayer(const std::string& path, const void* layer, const char* name,
                  const char* format) {
    if (!layer) fail(path, std::string(format) + " needs the " + name + " layer, which is null");
}

size_t pixelCount(const ImageLayers& layers) {
    return size_t(layers.width) * size_t(layers.height);
}

/// Writes `head` then `body` to `path` with checked stdio calls (fclose too, since a full
/// disk may only show there).
void writeFileBytes(const std::string& path, std::string_view head, std::span<const uint8_t> body) {
    std::FILE* file = std::fopen(path.c_str(), "wb");
    if (!file) fail(path, "cannot open for writing: " + errnoMessage(errno));
    // Empty parts are skipped: their data() may be null, which fwrite must not be given.
    const auto put = [file](const void* data, size_t size) {
        return size == 0 || std::fwrite(data, 1, size, file) == size;
    };
    bool ok = put(head.data(), head.size()) && put(body.data(), body.size());
    int err = ok ? 0 : errno;
    if (std::fclose(file) != 0 && ok) {
        ok = false;
        err = errno;
    }
    if (!ok) fail(path, "write failed: " + errnoMessage(err));
}

/// rgba -> 3 bytes per pixel; alpha is coverage (0 or 1) and is already in the EXR.
std::vector<uint8_t> encodeRgb8(const ImageLayers& layers) {
    const size_t count = pixelCount(layers);
    std::vector<uint8_t> rgb(count * 3);
    for (size_t i = 0; i < count; ++i)
        for (size_t c = 0; c < 3; ++c) rgb[i * 3 + c] = encodeSrgb8(layers.rgba[i * 4 + c]);
    return rgb;
}

void writePngBytes(const std::string& path, int width, int height, const uint8_t* rgb) {
    std::vector<uint8_t> png;
    const auto append = [](void* context, void* data, int size) {
        auto* out = static_cast<std::vector<uint8_t>*>(context);
        const auto* bytes = static_cast<const uint8_t*>(data);
        out->insert(out->end(), bytes, bytes + size);
    };
    // checkSize keeps width * 3 and (width * 3 + 1) * height, stb's int sizes, below 2^31.
    if (!stbi_write_png_to_func(append, &png, width, height, 3, rgb, width * 3))
        fail(path, "PNG encoding failed (out of memory)");
    writeFileBytes(path, {}, png);
}

// --- EXR ---

/// OpenEXR (de)compresses line blocks on its process-wide pool, serially while its count is
/// 0 (the default); a 1080p frame with all layers writes about 2x faster on 2 cores. With
/// INCREASING_Y the blocks still land in file order, so the bytes do not depend on the count
/// (a test checks this). Set at the first EXR read or write, unless setExrThreads came
/// first or the host application chose a count through OpenEXR itself.
std::atomic<bool> gExrThreadsChosen{false};

void useExrThreads() {
    if (gExrThreadsChosen.exchange(true)) return;
    const unsigned cores = std::thread::hardware_concurrency();
    if (Imf::globalThreadCount() == 0 && cores > 1) Imf::setGlobalThreadCount(int(std::min(cores, 16u)));
}

/// The optional 3-channel layers, in the order of their 3 floats per pixel.
constexpr const char* kNormalChannels[3] = {"N.X", "N.Y", "N.Z"};
constexpr const char* kAlbedoChannels[3] = {"albedo.R", "albedo.G", "albedo.B"};
constexpr const char* kRgbaChannels[4] = {"R", "G", "B", "A"};

const char* pixelTypeName(Imf::PixelType type) {
    switch (type) {
        case Imf::UINT: return "UINT";
        case Imf::HALF: return "HALF";
        case Imf::FLOAT: return "FLOAT";
        default: return "unknown";
    }
}

/// Adds one interleaved plane of `components` values per pixel as channels names[0..n).
/// OpenEXR only reads through the base pointer when writing, hence the const_cast.
template <typename T>
void addWriteSlices(Imf::Header& header, Imf::FrameBuffer& frame, Imf::PixelType type,
                    const T* plane, const char* const* names, int components, int width) {
    const size_t xStride = sizeof(T) * size_t(components);
    const size_t yStride = xStride * size_t(width);
    for (int c = 0; c < components; ++c) {
        header.channels().insert(names[c], Imf::Channel(type));
        frame.insert(names[c], Imf::Slice(type, reinterpret_cast<char*>(const_cast<T*>(plane + c)),
                                          xStride, yStride));
    }
}

/// Checks one channel of the file's list: absent (an error when required), or present
/// with the expected type and no subsampling. Returns whether it is present.
bool checkChannel(const std::string& path, const Imf::ChannelList& channels, const char* name,
                  Imf::PixelType type, bool required) {
    const Imf::Channel* channel = channels.findChannel(name);
    if (!channel) {
        if (required) fail(path, std::string("missing channel ") + name);
        return false;
    }
    if (channel->type != type)
        fail(path, std::string("channel ") + name + " is " + pixelTypeName(channel->type) +
                       ", expected " + pixelTypeName(type));
    if (channel->xSampling != 1 || channel->ySampling != 1)
        fail(path, std::string("channel ") + name + " is subsampled");
    return true;
}

/// An optional layer is all three channels or none; two of three is a broken file.
bool checkOptionalLayer(const std::string& path, const Imf::ChannelList& channels,
                        const char* const* names) {
    int present = 0;
    for (int c = 0; c < 3; ++c)
        present += checkChannel(path, channels, names[c], Imf::FLOAT, false);
    if (present != 0 && present != 3)
        fail(path, std::string("layer of ") + names[0] + " has only " + std::to_string(present) +
                       " of its 3 channels");
    return present == 3;
}

template <typename T>
void addReadSlices(Imf::FrameBuffer& frame, const Imath::Box2i& window, Imf::PixelType type,
                   std::vector<T>& plane, const char* const* names, int components, size_t count) {
    plane.resize(count * size_t(components));
    const size_t xStride = sizeof(T) * size_t(components);
    for (int c = 0; c < components; ++c)
        frame.insert(names[c], Imf::Slice::Make(type, plane.data() + c, window, xStride));
}

}  // namespace

uint8_t encodeSrgb8(float linear) {
    // The negated compare also catches NaN.
    if (!(linear > 0.0f)) return 0;
    if (linear >= 1.0f) return 255;
    const double v = linear;
    const double encoded = v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
    return uint8_t(std::lround(encoded * 255.0));
}

void writeImage(const std::string& path, const ImageLayers& layers) {
    const std::string ext = lowerExtension(path);
    if (ext == ".exr") {
        writeExr(path, layers);
    } else if (ext == ".png") {
        writePng(path, layers);
    } else if (ext == ".ppm") {
        writePpm(path, layers);
    } else {
        fail(path, (ext.empty() ? std::string("no file extension")
                                : "unknown image extension '" + ext + "'") +
                       "; expected .exr, .png or .ppm");
    }
}

void setExrThreads(int threads) {
    if (threads <= 0) return;
    Imf::setGlobalThreadCount(threads == 1 ? 0 : threads);  // 0: the calling thread alone
    gExrThreadsChosen.store(true);
}

void writeExr(const std::string& path, const ImageLayers& layers) {
    checkSize(path, layers.width, layers.height);
    requireLayer(path, layers.rgba, "rgba", "EXR");
    requireLayer(path, layers.z, "z", "EXR");
    requireLayer(path, layers.instId, "instId", "EXR");
    requireLayer(path, layers.primId, "primId", "EXR");

    // Header(w, h) sets data window = display window = (0,0)-(w-1,h-1), INCREASING_Y and
    // the standard attributes only: no capDate or other timestamp, so output is
    // reproducible.
    Imf::Header header(layers.width, layers.height);
    if (layers.exrZipLevel < 1 || layers.exrZipLevel > 9)
        fail(path, "EXR zip level " + std::to_string(layers.exrZipLevel) + " is not in 1-9");
    header.compression() = Imf::ZIP_COMPRESSION;
    header.zipCompressionLevel() = layers.exrZipLevel;
    Imf::FrameBuffer frame;
    const int w = layers.width;
    const char* const zName[1] = {"Z"};
    const char* const instName[1] = {"instId"};
    const char* const primName[1] = {"primId"};
    addWriteSlices(header, frame, Imf::FLOAT, layers.rgba, kRgbaChannels, 4, w);
    addWriteSlices(header, frame, Imf::FLOAT, layers.z, zName, 1, w);
    addWriteSlices(header, frame, Imf::UINT, layers.instId, instName, 1, w);
    addWriteSlices(header, frame, Imf::UINT, layers.primId, primName, 1, w);
    if (layers.normal)
        addWriteSlices(header, frame, Imf::FLOAT, layers.normal, kNormalChannels, 3, w);
    if (layers.albedo)
        addWriteSlices(header, frame, Imf::FLOAT, layers.albedo, kAlbedoChannels, 3, w);

    useExrThreads();
    try {
        Imf::OutputFile file(path.c_str(), header);
        file.setFrameBuffer(frame);
        file.writePixels(layers.height);
    } catch (const std::exception& e) {
        fail(path, std::string("cannot write EXR: ") + e.what());
    }
}

void writePng(const std::string& path, const ImageLayers& layers) {
    checkSize(path, layers.width, layers.height);
    requireLayer(path, layers.rgba, "rgba", "PNG");
    const std::vector<uint8_t> rgb = encodeRgb8(layers);
    writePngBytes(path, layers.width, layers.height, rgb.data());
}

void writePpm(const std::string& path, const ImageLayers& layers) {
    checkSize(path, layers.width, layers.height);
    requireLayer(path, layers.rgba, "rgba", "PPM");
    const std::vector<uint8_t> rgb = encodeRgb8(layers);
    const std::string head =
        "P6\n" + std::to_string(layers.width) + " " + std::to_string(layers.height) + "\n255\n";
    writeFileBytes(path, head, rgb);
}

void writePngRgb8(const std::string& path, int width, int height, const uint8_t* rgb) {
    checkSize(path, width, height);
    requireLayer(path, rgb, "rgb", "PNG");
    writePngBytes(path, width, height, rgb);
}

ExrImage readExr(const std::string& path) {
    // Our own open and magic check first: OpenEXR's messages for these two cases are less
    // plain, and a text file should read "not an OpenEXR file".
    {
        std::ifstream probe(path, std::ios::binary);
        if (!probe) fail(path, "cannot open: " + errnoMessage(errno));
        char magic[4] = {};
        probe.read(magic, sizeof magic);
        if (!probe || !Imf::isImfMagic(magic)) fail(path, "not an OpenEXR file");
    }

    ExrImage image;
    useExrThreads();
    try {
        Imf::InputFile file(path.c_str());
        const Imf::Header& header = file.header();
        const Imath::Box2i window = header.dataWindow();
        if (window != header.displayWindow())
            fail(path, "data window differs from display window (cropped EXRs are not supported)");
        const int64_t width = int64_t(window.max.x) - window.min.x + 1;
        const int64_t height = int64_t(window.max.y) - window.min.y + 1;
        checkSize(path, width, height);

        const Imf::ChannelList& channels = header.channels();
        for (const char* name : kRgbaChannels) checkChannel(path, channels, name, Imf::FLOAT, true);
        checkChannel(path, channels, "Z", Imf::FLOAT, true);
        checkChannel(path, channels, "instId", Imf::UINT, true);
        checkChannel(path, channels, "primId", Imf::UINT, true);
        const bool hasNormal = checkOptionalLayer(path, channels, kNormalChannels);
        const bool hasAlbedo = checkOptionalLayer(path, channels, kAlbedoChannels);

        image.width = int(width);
        image.height = int(height);
        const size_t count = size_t(width) * size_t(height);
        const char* const zName[1] = {"Z"};
        const char* const instName[1] = {"instId"};
        const char* const primName[1] = {"primId"};
        Imf::FrameBuffer frame;
        addReadSlices(frame, window, Imf::FLOAT, image.rgba, kRgbaChannels, 4, count);
        addReadSlices(frame, window, Imf::FLOAT, image.z, zName, 1, count);
        addReadSlices(frame, window, Imf::UINT, image.instId, instName, 1, count);
        addReadSlices(frame, window, Imf::UINT, image.primId, primName, 1, count);
        if (hasNormal)
            addReadSlices(frame, window, Imf::FLOAT, image.normal, kNormalChannels, 3, count);
        if (hasAlbedo)
            addReadSlices(frame, window, Imf::FLOAT, image.albedo, kAlbedoChannels, 3, count);
        file.setFrameBuffer(frame);
        file.readPixels(window.min.y, window.max.y);
    } catch (const ImageError&) {
        throw;
    } catch (const std::exception& e) {
        fail(path, std::string("cannot read EXR: ") + e.what());
    }
    return image;
}

}  // namespace tessera::scene
