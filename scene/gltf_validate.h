// SPDX-License-Identifier: Apache-2.0
//
// gltf_validate.h — checks on the raw bytes of a glTF file that must pass BEFORE tinygltf
// 2.7 sees them, because tinygltf reads out of bounds, throws, truncates integers or drops
// objects silently on such input: the GLB container, the JSON's nesting, syntax, index
// and size fields, and the byte ranges tinygltf dereferences without checking; and on an
// image's encoded bytes before stb_image allocates what their headers claim.
// Internal to tessera_gltf: called by gltf_loader.cpp only, on the loading thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace tessera::scene::gltf {

/// Largest file the loader reads (the scene itself, each .bin, each image): 2^31 - 1
/// bytes keeps every size tinygltf and stb_image store in `int` or `unsigned` exact.
inline constexpr uint64_t kMaxFileBytes = (uint64_t(1) << 31) - 1;  // bytes

/// Deepest JSON nesting accepted: real glTF needs about 8 levels; tinygltf converts
/// extras and extensions recursively, so a hostile depth would overflow the stack.
inline constexpr int kMaxJsonDepth = 64;

/// A malformed file: the message says what is wrong, without the file name (the loader
/// prefixes it when it turns this into a LoadError).
struct FormatError {
    std::string what;
};

/// Where the chunks of a checked GLB lie inside the file's bytes.
struct GlbChunks {
    size_t jsonOffset = 0, jsonSize = 0;
    size_t binOffset = 0, binSize = 0;  // binSize 0: no BIN chunk
};

/// Checks the GLB header and chunk table against the file size: magic, version 2, total
/// length, JSON chunk first, every chunk inside the file and 4-byte aligned, the second
/// chunk (if any) BIN. Throws FormatError.
GlbChunks checkGlbContainer(const std::vector<unsigned char>& bytes);

/// What the JSON check needs to know about the file it came from.
struct JsonContext {
    bool isGlb = false;
    size_t glbBinSize = 0;  // BIN chunk bytes (GLB only)
    std::string baseDir;    // where relative buffer URIs are resolved
};

/// Parses the JSON once on its own and refuses what tinygltf would mishandle: nesting
/// beyond kMaxJsonDepth, syntax errors, a non-object root, glTF other than 2.x, required
/// extensions outside the supported list, index fields that are not integers in
/// [0, 2^31), size fields outside [0, 2^32), non-finite numbers, primitives without an
/// attributes object, buffers shorter than their byteLength, and image bufferViews
/// outside their buffer. Throws FormatError.
void checkJson(const char* text, size_t size, const JsonContext& context);

/// Bounds on what an encoded image's bytes can hold, before stb_image decodes them. stb
/// allocates from its headers first: a PNG chunk's declared length before reading it (a
/// few hundred bytes can ask for 2 GiB), the decompressed size of a PNG or the frame of a
/// JPEG before any entropy-coded data, and it pads a truncated JPEG with zeros. So memory
/// is bounded by the file, not by its headers: every PNG chunk must lie inside the bytes
/// and IEND must come; a PNG's pixel bytes may be at most kMaxDeflateRatio times its IDAT
/// bytes; a JPEG's texels at most kMaxJpegTexelsPerByte times the bytes after its first
/// scan header. A real image is never near either bound. Other formats, and JPEG
/// structure this walk does not need, are left to stb. Throws FormatError.
void checkEncodedImage(const unsigned char* bytes, size_t size);

/// Deflate's largest expansion: a 258-byte match in 2 bits (1-bit codes for length 258
/// and a distance), so 1032 output bytes per input byte.
inline constexpr double kMaxDeflateRatio = 1032.0;

/// A JPEG scan codes every 8x8 block of the component with the finest sampling in at
/// least one bit (a progressive DC scan; a baseline scan needs two), so one byte holds at
/// most 8 blocks of 64 texels.
inline constexpr double kMaxJpegTexelsPerByte = 512.0;

/// The extensions this loader implements; any other name in extensionsRequired is refused.
bool isSupportedExtension(const std::string& name);

}  // namespace tessera::scene::gltf
