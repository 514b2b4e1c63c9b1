// SPDX-License-Identifier: Apache-2.0
//
// image_io.h — stage 7 (output): a frame's layers -> EXR (the contract's channels), PNG or
// PPM (8-bit sRGB previews), and a whole EXR read back for `tessera compare` and tests.
// In: ImageLayers (plain pointers into the frame targets). Called by tools/ on the main
// thread; image_io.cpp is the only file that includes OpenEXR or stb_image_write.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace tessera::scene {

/// Largest image the writers and readExr accept. 2^28 pixels is 16384 x 16384; it keeps
/// every 8-bit buffer stb_image_write indexes with `int` well below 2^31 bytes.
inline constexpr int64_t kMaxImagePixels = int64_t(1) << 28;  // pixels

/// The zlib level an EXR's ZIP blocks get unless asked otherwise: 1, the fastest. Lossless
/// at every level; against OpenEXR's default of 4, level 1 takes `tessera render` at 1080p
/// from 0.45-0.46 to 0.35-0.36 s on the dragon (of which the frame is ~0.1 s) and from
/// 0.39-0.42 to 0.27-0.31 s on Box, for files 6-11% larger (README, Usage).
inline constexpr int kDefaultExrZipLevel = 1;

/// What a frame hands to the writers: plain pointers to row-major planes, row 0 = top.
/// The writers only read through the pointers and keep none of them. EXR needs rgba, z,
/// instId and primId; PNG and PPM read rgba only.
struct ImageLayers {
    int width = 0, height = 0;
    const float* rgba = nullptr;       // 4 floats per pixel, linear HDR
    const float* z = nullptr;          // 1 float per pixel, +inf on background
    const uint32_t* instId = nullptr;  // 1 per pixel, 0xFFFFFFFF on background
    const uint32_t* primId = nullptr;  // 1 per pixel, 0xFFFFFFFF on background
    const float* normal = nullptr;     // optional N layer: 3 floats per pixel, or null
    const float* albedo = nullptr;     // optional albedo layer: 3 floats per pixel, or null
    int exrZipLevel = kDefaultExrZipLevel;  // EXR only: zlib level of the ZIP blocks, 1-9
};

/// The threads OpenEXR's process-wide pool (de)compresses with from now on: `threads` > 0
/// (1: the calling thread alone), what `--threads N` asks of a command; 0 leaves the
/// default, all cores up to 16 unless the process chose a count itself. Main thread.
void setExrThreads(int threads);

/// Writes by the extension of `path`, compared case-insensitively: .exr, .png or .ppm.
/// Throws std::runtime_error("PATH: problem") on an unknown extension, a size that is not
/// positive or exceeds kMaxImagePixels, a missing required layer, or an unwritable file.
/// Any thread; calls on different paths may run concurrently.
void writeImage(const std::string& path, const ImageLayers& layers);

/// Scanline EXR, ZIP compression at `exrZipLevel` (1-9, else the error names it), data
/// window = display window = (0,0)-(W-1,H-1), increasing Y. Channels R, G, B, A, Z (FLOAT),
/// instId, primId (UINT); N.X, N.Y, N.Z and albedo.R, albedo.G, albedo.B (FLOAT) only when
/// `normal` / `albedo` are given. rgba, z, instId and primId are required. The same layers
/// always give the same bytes (no timestamp is stored).
void writeExr(const std::string& path, const ImageLayers& layers);

/// 8-bit RGB PNG of `rgba` (alpha is dropped, as in the PPM), each channel encodeSrgb8.
/// Only rgba is required.
void writePng(const std::string& path, const ImageLayers& layers);

/// Binary PPM ("P6\nW H\n255\n", then RGB bytes, top row first), encoded as writePng.
void writePpm(const std::string& path, const ImageLayers& layers);

/// A whole EXR read back. Planes are row-major, row 0 = top, interleaved like ImageLayers
/// (rgba 4 floats per pixel, normal and albedo 3). Optional layers that the file lacks stay
/// empty.
struct ExrImage {
    int width = 0, height = 0;
    std::vector<float> rgba, z;
    std::vector<uint32_t> instId, primId;
    std::vector<float> normal, albedo;
};

/// Reads an EXR written to the contract (any compression, scanline or tiled). Throws
/// std::runtime_error("PATH: problem") on a missing or unreadable file, a non-EXR, a missing
/// R/G/B/A/Z/instId/primId channel, a channel of the wrong type (R..Z, N.*, albedo.* must be
/// FLOAT, the ids UINT), a subsampled channel, an optional layer with only some of its three
/// channels, a data window that differs from the display window, or a size over
/// kMaxImagePixels. Any thread.
ExrImage readExr(const std::string& path);

/// Debug/preview helper: writes `rgb` (3 bytes per pixel, row-major, row 0 = top, already
/// sRGB-encoded) as an 8-bit RGB PNG, e.g. for diff images. Throws as writeImage does.
void writePngRgb8(const std::string& path, int width, int height, const uint8_t* rgb);

/// Linear value -> 8-bit sRGB: clamped to [0, 1] (NaN -> 0), then the exact sRGB OETF
/// (12.92 v up to 0.0031308, else 1.055 v^(1/2.4) - 0.055) in double precision, times 255,
/// rounded to nearest. Pure function, any thread.
uint8_t encodeSrgb8(float linear);

}  // namespace tessera::scene
