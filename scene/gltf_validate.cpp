// SPDX-License-Identifier: Apache-2.0
//
// gltf_validate.cpp — the checks gltf_loader.cpp runs on a file's raw bytes before tinygltf
// parses them (see gltf_validate.h for why each one exists). Plain nlohmann::json, no
// tinygltf: everything here throws FormatError, which the loader turns into a LoadError.
// Loading thread only; no state survives a call.
#include "scene/gltf_validate.h"

#include <sys/stat.h>

#include <array>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <string_view>

namespace tessera::scene::gltf {
namespace {

using nlohmann::json;

constexpr uint32_t kGlbMagic = 0x46546C67u;   // "glTF" little-endian
constexpr uint32_t kChunkJson = 0x4E4F534Au;  // "JSON"
constexpr uint32_t kChunkBin = 0x004E4942u;   // "BIN\0"
constexpr uint64_t kMaxIndex = 0x7FFFFFFFu;   // tinygltf stores indices in int
constexpr uint64_t kMaxSize = 0xFFFFFFFFu;    // no file beyond kMaxFileBytes can need more

constexpr std::array<std::string_view, 3> kSupportedExtensions = {
    "KHR_lights_punctual", "KHR_materials_emissive_strength", "KHR_texture_transform"};

[[noreturn]] void fail(std::string what) { throw FormatError{std::move(what)}; }

uint32_t readU32le(const std::vector<unsigned char>& bytes, size_t at) {
    return uint32_t(bytes[at]) | uint32_t(bytes[at + 1]) << 8 | uint32_t(bytes[at + 2]) << 16 |
           uint32_t(bytes[at + 3]) << 24;
}

std::string hex32(uint32_t v) {
    char text[16];
    std::snprintf(text, sizeof text, "0x%08X", v);
    return text;
}

uint32_t readU32be(const unsigned char* p) {
    return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}

uint32_t readU16be(const unsigned char* p) { return uint32_t(p[0]) << 8 | uint32_t(p[1]); }

// A PNG chunk type for a message: its four letters when they are letters, else hex.
std::string pngChunkName(const unsigned char* type) {
    for (int i = 0; i < 4; ++i)
        if (!std::isalpha(type[i])) return hex32(readU32be(type));
    return std::string(reinterpret_cast<const char*>(type), 4);
}

// Bits a PNG pixel takes before filtering; 0 for a colour type stb will refuse anyway.
int pngBitsPerPixel(unsigned depth, unsigned colourType) {
    switch (colourType) {
        case 0: return int(depth);      // grey
        case 2: return 3 * int(depth);  // RGB
        case 3: return int(depth);      // palette index
        case 4: return 2 * int(depth);  // grey + alpha
        case 6: return 4 * int(depth);  // RGBA
        default: return 0;
    }
}

void checkPng(const unsigned char* bytes, size_t size) {
    uint64_t width = 0, height = 0, idatBytes = 0;
    int bitsPerPixel = 0;
    for (size_t at = 8;;) {
        if (size - at < 12)
            fail("PNG ends at byte " + std::to_string(at) + " before its IEND chunk");
        const uint32_t length = readU32be(bytes + at);
        const std::string type = pngChunkName(bytes + at + 4);
        const size_t follow = size - at - 12;  // bytes left after this chunk's frame
        if (length > follow)
            fail("PNG chunk " + type + " at byte " + std::to_string(at) + " claims " +
                 std::to_string(length) + " bytes, but only " + std::to_string(follow) + " follow");
        const unsigned char* data = bytes + at + 8;
        if (at == 8) {
            if (type != "IHDR" || length != 13) fail("PNG does not begin with a 13-byte IHDR chunk");
            width = readU32be(data);
            height = readU32be(data + 4);
            bitsPerPixel = pngBitsPerPixel(data[8], data[9]);
        }
        if (type == "IDAT") idatBytes += length;
        if (type == "IEND") break;
        at += 12 + size_t(length);
    }
    // A lower bound on the inflated size (filter bytes left out), in double: w * h * 64
    // bits can pass 2^64.
    const double pixelBytes = double(width) * double(height) * bitsPerPixel / 8.0;
    if (pixelBytes > kMaxDeflateRatio * double(idatBytes))
        fail("PNG of " + std::to_string(width) + " x " + std::to_string(height) + " needs " +
             std::to_string(uint64_t(pixelBytes)) + " bytes of pixels, more than its " +
             std::to_string(idatBytes) + " bytes of IDAT can inflate to (deflate expands at most " +
             std::to_string(int(kMaxDeflateRatio)) + ":1)");
}

// Walks the JPEG's marker segments to its frame header (SOFn) and first scan header
// (SOS); what it does not find is left to stb, which refuses such files.
void checkJpeg(const unsigned char* bytes, size_t size) {
    uint64_t width = 0, height = 0;
    for (size_t at = 2; at + 2 <= size;) {
        if (bytes[at] != 0xFF) return;
        const unsigned marker = bytes[at + 1];
        if (marker == 0xFF) {  // fill byte
            ++at;
            continue;
        }
        if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) {  // no length field
            at += 2;
            continue;
        }
        if (size - at < 4) return;
        const size_t length = readU16be(bytes + at + 2);  // counts itself, not the marker
        if (length < 2 || length > size - at - 2) {
            char name[8];
            std::snprintf(name, sizeof name, "0xFF%02X", marker);
            fail("JPEG segment " + std::string(name) + " at byte " + std::to_string(at) +
                 " claims " + std::to_string(length) + " bytes, but only " +
                 std::to_string(size - at - 2) + " follow");
        }
        const bool frame = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 &&
                           marker != 0xC8 && marker != 0xCC;
        if (frame && length >= 8) {
            height = readU16be(bytes + at + 5);
            width = readU16be(bytes + at + 7);
        }
        if (marker == 0xDA) {  // start of scan: entropy-coded data to the end
            const size_t scanBytes = size - at - 2 - length;
            const double texels = double(width) * double(height);
            if (texels > kMaxJpegTexelsPerByte * double(scanBytes))
                fail("JPEG of " + std::to_string(width) + " x " + std::to_string(height) +
                     " texels has only " + std::to_string(scanBytes) +
                     " bytes of scan data, which can code at most " +
                     std::to_string(int(kMaxJpegTexelsPerByte)) + " texels a byte");
            return;
        }
        at += 2 + length;
    }
}

// A JSON value as a short quotation for an error message.
std::string quote(const json& value) {
    std::string text = value.dump();
    if (text.size() > 40) text = text.substr(0, 37) + "...";
    return text;
}

// Depth of [ and { outside strings, without parsing: rejects hostile nesting before any
// recursive code (tinygltf's extras conversion, our own walk below) can see it.
void checkNesting(const char* text, size_t size) {
    int depth = 0;
    bool inString = false, escaped = false;
    for (size_t i = 0; i < size; ++i) {
        const char c = text[i];
        if (inString) {
            if (escaped)
                escaped = false;
            else if (c == '\\')
                escaped = true;
            else if (c == '"')
                inString = false;
        } else if (c == '"') {
            inString = true;
        } else if (c == '[' || c == '{') {
            if (++depth > kMaxJsonDepth)
                fail("JSON nests deeper than " + std::to_string(kMaxJsonDepth) + " levels");
        } else if (c == ']' || c == '}') {
            --depth;
        }
    }
}

// Infinite numbers (1e999 parses to inf) anywhere in the document; depth is bounded above.
void checkFinite(const json& value, std::string& path) {
    if (value.is_number_float() && !std::isfinite(value.get<double>()))
        fail("number at " + (path.empty() ? std::string("/") : path) + " is out of range");
    if (!value.is_structured()) return;
    const size_t keep = path.size();
    if (value.is_object()) {
        for (auto it = value.begin(); it != value.end(); ++it) {
            path += '/';
            path += it.key();
            checkFinite(it.value(), path);
            path.resize(keep);
        }
    } else {
        size_t i = 0;
        for (const json& element : value) {
            path += '/';
            path += std::to_string(i++);
            checkFinite(element, path);
            path.resize(keep);
        }
    }
}

bool isIntegerIn(const json& v, uint64_t max) {
    if (v.is_number_unsigned()) return v.get<uint64_t>() <= max;
    if (v.is_number_integer()) return v.get<int64_t>() >= 0 && uint64_t(v.get<int64_t>()) <= max;
    return false;
}

// Percent-decoding of a relative URI, as tinygltf does before it opens the file.
std::string decodeUri(const std::string& uri) {
    std::string out;
    for (size_t i = 0; i < uri.size(); ++i) {
        if (uri[i] == '%' && i + 2 < uri.size() && std::isxdigit((unsigned char)uri[i + 1]) &&
            std::isxdigit((unsigned char)uri[i + 2])) {
            out += char(std::stoi(uri.substr(i + 1, 2), nullptr, 16));
            i += 2;
        } else {
            out += uri[i];
        }
    }
    return out;
}

// Bytes tinygltf's base64 decoder produces from a data: URI (it stops at '=' or at the
// first character outside the alphabet).
uint64_t dataUriBytes(const std::string& uri) {
    const size_t comma = uri.find(',');
    if (comma == std::string::npos) return 0;
    uint64_t chars = 0;
    for (size_t i = comma + 1; i < uri.size(); ++i) {
        const unsigned char c = uri[i];
        if (!(std::isalnum(c) || c == '+' || c == '/')) break;
        ++chars;
    }
    const uint64_t rest = chars % 4;
    return chars / 4 * 3 + (rest > 1 ? rest - 1 : 0);
}

/// The structural checks, one glTF array at a time. Messages name objects the way the
/// rest of the loader does ("accessor 3", "mesh 0 primitive 1").
class JsonChecker {
public:
    JsonChecker(const json& root, const JsonContext& context) : root_(root), context_(context) {}

    void run() {
        checkAsset();
        checkRequiredExtensions();
        forEach("accessors", "accessor", [&](const json& a, const std::string& where) {
            index(a, "bufferView", where);
            size(a, "byteOffset", where);
            size(a, "count", where);
            size(a, "componentType", where);
            if (const json* sparse = member(a, "sparse")) {
                const std::string at = where + " sparse";
                requireObject(*sparse, at);
                index(*sparse, "count", at);
                for (const char* part : {"indices", "values"}) {
                    const json* p = member(*sparse, part);
                    if (!p) fail(at + " has no " + part);
                    requireObject(*p, at + " " + part);
                    index(*p, "bufferView", at + " " + part);
                    index(*p, "byteOffset", at + " " + part);
                    index(*p, "componentType", at + " " + part);
                }
            }
        });
        forEach("bufferViews", "bufferView", [&](const json& v, const std::string& where) {
            index(v, "buffer", where);
            for (const char* key : {"byteOffset", "byteLength", "byteStride"}) size(v, key, where);
        });
        forEach("meshes", "mesh", [&](const json& m, const std::string& where) {
            const json* prims = member(m, "primitives");
            if (!prims) return;
            if (!prims->is_array()) fail(where + " primitives must be an array");
            for (size_t j = 0; j < prims->size(); ++j) checkPrimitive((*prims)[j], where, j);
        });
        forEach("nodes", "node", [&](const json& n, const std::string& where) {
            for (const char* key : {"camera", "mesh", "skin"}) index(n, key, where);
            indexArray(n, "children", where);
            if (const json* ext = member(n, "extensions"))
                if (const json* lights = member(*ext, "KHR_lights_punctual"))
                    index(*lights, "light", where + " KHR_lights_punctual");
        });
        forEach("scenes", "scene",
                [&](const json& s, const std::string& where) { indexArray(s, "nodes", where); });
        index(root_, "scene", "the root object");
        forEach("materials", "material", [&](const json& m, const std::string& where) {
            if (const json* pbr = member(m, "pbrMetallicRoughness")) {
                textureInfo(*pbr, "baseColorTexture", where);
                textureInfo(*pbr, "metallicRoughnessTexture", where);
            }
            for (const char* key : {"normalTexture", "occlusionTexture", "emissiveTexture"})
                textureInfo(m, key, where);
        });
        forEach("textures", "texture", [&](const json& t, const std::string& where) {
            index(t, "sampler", where);
            index(t, "source", where);
        });
        forEach("samplers", "sampler", [&](const json& s, const std::string& where) {
            for (const char* key : {"magFilter", "minFilter", "wrapS", "wrapT"})
                index(s, key, where);
        });
        forEach("skins", "skin", [&](const json& s, const std::string& where) {
            index(s, "inverseBindMatrices", where);
            index(s, "skeleton", where);
            indexArray(s, "joints", where);
        });
        forEach("animations", "animation", [&](const json& a, const std::string& where) {
            forEachIn(a, "channels", where + " channel", [&](const json& c, const std::string& at) {
                index(c, "sampler", at);
                if (const json* target = member(c, "target")) index(*target, "node", at);
            });
            forEachIn(a, "samplers", where + " sampler", [&](const json& s, const std::string& at) {
                index(s, "input", at);
                index(s, "output", at);
            });
        });
        checkBuffers();
        checkImages();
    }

private:
    static const json* member(const json& object, const char* key) {
        if (!object.is_object()) return nullptr;
        const auto it = object.find(key);
        return it == object.end() ? nullptr : &*it;
    }

    static void requireObject(const json& value, const std::string& where) {
        if (!value.is_object()) fail(where + " is not a JSON object");
    }

    // An optional index field: tinygltf keeps it in an int, and would wrap 2^32 + 1 to 1.
    static void index(const json& object, const char* key, const std::string& where) {
        const json* v = member(object, key);
        if (v && !isIntegerIn(*v, kMaxIndex))
            fail(where + " " + key + " must be an integer in [0, 2147483647], not " + quote(*v));
    }

    static void indexArray(const json& object, const char* key, const std::string& where) {
        const json* v = member(object, key);
        if (!v) return;
        if (!v->is_array()) fail(where + " " + key + " must be an array");
        for (const json& e : *v)
            if (!isIntegerIn(e, kMaxIndex))
                fail(where + " " + key + " must hold integers in [0, 2147483647], not " + quote(e));
    }

    // An optional byte offset, length or count: tinygltf drops negative ones silently.
    static void size(const json& object, const char* key, const std::string& where) {
        const json* v = member(object, key);
        if (v && !isIntegerIn(*v, kMaxSize))
            fail(where + " " + key + " must be an integer in [0, 4294967295], not " + quote(*v));
    }

    static void textureInfo(const json& owner, const char* key, const std::string& where) {
        const json* info = member(owner, key);
        if (!info) return;
        const std::string at = where + " " + key;
        requireObject(*info, at);
        index(*info, "index", at);
        index(*info, "texCoord", at);
        if (const json* ext = member(*info, "extensions"))
            if (const json* transform = member(*ext, "KHR_texture_transform"))
                index(*transform, "texCoord", at + " KHR_texture_transform");
    }

    // tinygltf silently drops a primitive without an attributes object, which would shift
    // the instIds of every later primitive.
    static void checkPrimitive(const json& p, const std::string& mesh, size_t j) {
        const std::string where = mesh + " primitive " + std::to_string(j);
        requireObject(p, where);
        const json* attributes = member(p, "attributes");
        if (!attributes || !attributes->is_object()) fail(where + " has no attributes object");
        for (auto it = attributes->begin(); it != attributes->end(); ++it)
            if (!isIntegerIn(it.value(), kMaxIndex))
                fail(where + " attribute " + it.key() + " must be an accessor index, not " +
                     quote(it.value()));
        for (const char* key : {"indices", "material", "mode"}) index(p, key, where);
        if (const json* targets = member(p, "targets")) {
            if (!targets->is_array()) fail(where + " targets must be an array");
            for (const json& t : *targets) {
                requireObject(t, where + " morph target");
                for (auto it = t.begin(); it != t.end(); ++it)
                    if (!isIntegerIn(it.value(), kMaxIndex))
                        fail(where + " morph target " + it.key() +
                             " must be an accessor index, not " + quote(it.value()));
            }
        }
    }

    template <class Fn>
    static void forEachIn(const json& owner, const char* key, const std::string& what, Fn fn) {
        const json* array = member(owner, key);
        if (!array) return;
        if (!array->is_array()) fail(std::string(key) + " must be an array");
        for (size_t i = 0; i < array->size(); ++i) {
            const std::string where = what + " " + std::to_string(i);
            requireObject((*array)[i], where);
            fn((*array)[i], where);
        }
    }

    template <class Fn>
    void forEach(const char* key, const char* what, Fn fn) const {
        forEachIn(root_, key, what, fn);
    }

    void checkAsset() const {
        const json* asset = member(root_, "asset");
        if (!asset || !asset->is_object()) fail("no asset object: not a glTF file");
        const json* version = member(*asset, "version");
        if (!version || !version->is_string()) fail("asset has no version string");
        const std::string v = version->get<std::string>();
        if (v.rfind("2.", 0) != 0)
            fail("asset version \"" + v + "\" is not supported (only glTF 2.x)");
    }

    void checkRequiredExtensions() const {
        for (const char* key : {"extensionsUsed", "extensionsRequired"}) {
            const json* list = member(root_, key);
            if (!list) continue;
            if (!list->is_array()) fail(std::string(key) + " must be an array");
            for (const json& name : *list) {
                if (!name.is_string()) fail(std::string(key) + " must hold strings");
                if (std::string_view(key) == "extensionsRequired" &&
                    !isSupportedExtension(name.get<std::string>()))
                    fail("requires extension " + name.get<std::string>() +
                         ", which this loader does not implement");
            }
        }
    }

    static uint64_t sizeOf(const json& object, const char* key, uint64_t fallback) {
        const json* v = member(object, key);
        return v ? v->get<uint64_t>() : fallback;  // range checked by size() above
    }

    // Buffer sizes tinygltf insists on (it demands exact equality and otherwise prints the
    // whole data: URI), and the GLB BIN rules it does not check.
    void checkBuffers() {
        const json* buffers = member(root_, "buffers");
        if (!buffers) return;
        for (size_t i = 0; i < buffers->size(); ++i) {
            const json& b = (*buffers)[i];
            const std::string where = "buffer " + std::to_string(i);
            const json* lengthField = member(b, "byteLength");
            if (!lengthField) fail(where + " has no byteLength");
            size(b, "byteLength", where);
            const uint64_t length = lengthField->get<uint64_t>();
            if (length == 0) fail(where + " has byteLength 0");
            bufferBytes_.push_back(length);
            const json* uriField = member(b, "uri");
            if (uriField && !uriField->is_string()) fail(where + " uri must be a string");
            const std::string uri = uriField ? uriField->get<std::string>() : std::string();
            if (uri.empty()) {
                if (!context_.isGlb) fail(where + " has no uri");
                if (i != 0)
                    fail(where + " has no uri (only buffer 0 of a GLB may use its BIN chunk)");
                if (context_.glbBinSize == 0) fail(where + " refers to a BIN chunk the GLB lacks");
                if (length > context_.glbBinSize)
                    fail(where + " has byteLength " + std::to_string(length) +
                         " but the GLB BIN chunk has only " + std::to_string(context_.glbBinSize) +
                         " bytes");
            } else if (uri.rfind("data:", 0) == 0) {
                if (uri.find(";base64,") == std::string::npos)
                    fail(where + " data: URI is not base64");
                const uint64_t held = dataUriBytes(uri);
                if (held != length)
                    fail(where + " byteLength is " + std::to_string(length) +
                         " but its data: URI holds " + std::to_string(held) + " bytes" +
                         (held < length ? " (buffer too short)" : ""));
            } else {
                const std::string file = context_.baseDir + "/" + decodeUri(uri);
                struct stat st {};
                if (::stat(file.c_str(), &st) != 0)
                    fail(where + " file \"" + uri + "\" not found: " + std::strerror(errno));
                if (!S_ISREG(st.st_mode))
                    fail(where + " file \"" + uri + "\" is not a regular file");
                if (uint64_t(st.st_size) != length)
                    fail(where + " file \"" + uri + "\" has " + std::to_string(st.st_size) +
                         " bytes but byteLength says " + std::to_string(length) +
                         (uint64_t(st.st_size) < length ? " (buffer too short)" : ""));
            }
        }
    }

    // tinygltf hands &buffer.data[byteOffset] with byteLength to the image decoder
    // without checking either against the buffer.
    void checkImages() const {
        const json* images = member(root_, "images");
        const json* views = member(root_, "bufferViews");
        if (!images) return;
        for (size_t i = 0; i < images->size(); ++i) {
            const json* viewField = member((*images)[i], "bufferView");
            if (!viewField) continue;
            const std::string where = "image " + std::to_string(i);
            const uint64_t view = viewField->get<uint64_t>();
            if (!views || view >= views->size())
                fail(where + " refers to bufferView " + std::to_string(view) +
                     ", which does not exist");
            const json& v = (*views)[view];
            const json* bufferField = member(v, "buffer");
            if (!bufferField) fail("bufferView " + std::to_string(view) + " has no buffer");
            const uint64_t buffer = bufferField->get<uint64_t>();
            if (buffer >= bufferBytes_.size())
                fail("bufferView " + std::to_string(view) + " refers to buffer " +
                     std::to_string(buffer) + ", which does not exist");
            const uint64_t offset = sizeOf(v, "byteOffset", 0), length = sizeOf(v, "byteLength", 0);
            if (length == 0 || offset + length > bufferBytes_[buffer])
                fail(where + " reads bytes " + std::to_string(offset) + ".." +
                     std::to_string(offset + length) + " of bufferView " + std::to_string(view) +
                     " but buffer " + std::to_string(buffer) + " has " +
                     std::to_string(bufferBytes_[buffer]) + " bytes");
        }
    }

    const json& root_;
    const JsonContext& context_;
    std::vector<uint64_t> bufferBytes_;
};

}  // namespace

void checkEncodedImage(const unsigned char* bytes, size_t size) {
    static constexpr unsigned char kPngSignature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
    if (size >= 8 && std::memcmp(bytes, kPngSignature, 8) == 0) checkPng(bytes, size);
    if (size >= 3 && bytes[0] == 0xFF && bytes[1] == 0xD8 && bytes[2] == 0xFF) checkJpeg(bytes, size);
}

bool isSupportedExtension(const std::string& name) {
    for (std::string_view s : kSupportedExtensions)
        if (s == name) return true;
    return false;
}

GlbChunks checkGlbContainer(const std::vector<unsigned char>& bytes) {
    const size_t size = bytes.size();
    if (size < 12) fail("too short for a GLB header (" + std::to_string(size) + " bytes, need 12)");
    if (readU32le(bytes, 0) != kGlbMagic) fail("not a GLB file: wrong magic (expected \"glTF\")");
    const uint32_t version = readU32le(bytes, 4);
    if (version != 2) fail("GLB version " + std::to_string(version) + " is not supported (only 2)");
    const uint32_t length = readU32le(bytes, 8);
    if (length != size)
        fail("GLB header length says " + std::to_string(length) + " bytes but the file has " +
             std::to_string(size) + (length > size ? " (truncated)" : ""));
    if (size < 20) fail("GLB has no JSON chunk");

    GlbChunks chunks;
    const uint32_t jsonLength = readU32le(bytes, 12);
    const uint32_t jsonType = readU32le(bytes, 16);
    if (jsonType != kChunkJson) fail("GLB chunk 0 has type " + hex32(jsonType) + ", not JSON");
    if (jsonLength == 0) fail("GLB JSON chunk is empty");
    if (jsonLength > size - 20)
        fail("GLB JSON chunk length " + std::to_string(jsonLength) +
             " runs past the end of the file (" + std::to_string(size) + " bytes)");
    if (jsonLength % 4 != 0)
        fail("GLB JSON chunk length " + std::to_string(jsonLength) + " is not a multiple of 4");
    chunks.jsonOffset = 20;
    chunks.jsonSize = jsonLength;

    // Every later chunk must lie inside the file; the second one, if any, must be BIN.
    size_t at = 20 + size_t(jsonLength);
    for (int chunk = 1; at < size; ++chunk) {
        const std::string name = "GLB chunk " + std::to_string(chunk);
        if (size - at < 8)
            fail(name + " header is truncated (" + std::to_string(size - at) + " bytes left)");
        const uint32_t chunkLength = readU32le(bytes, at);
        const uint32_t chunkType = readU32le(bytes, at + 4);
        if (chunkLength > size - at - 8)
            fail(name + " length " + std::to_string(chunkLength) +
                 " runs past the end of the file (" + std::to_string(size) + " bytes)");
        if (chunkLength % 4 != 0)
            fail(name + " length " + std::to_string(chunkLength) + " is not a multiple of 4");
        if (chunk == 1) {
            if (chunkType != kChunkBin) fail(name + " has type " + hex32(chunkType) + ", not BIN");
            if (chunkLength == 0) fail("GLB BIN chunk is empty");
            chunks.binOffset = at + 8;
            chunks.binSize = chunkLength;
        }
        at += 8 + size_t(chunkLength);
    }
    return chunks;
}

void checkJson(const char* text, size_t size, const JsonContext& context) {
    checkNesting(text, size);
    json root;
    try {
        root = json::parse(text, text + size);
    } catch (const json::exception& e) {
        // nlohmann prefixes "[json.exception.parse_error.101] "; the rest says where.
        std::string what = e.what();
        if (const size_t close = what.find("] ");
            what.rfind("[json.", 0) == 0 && close != std::string::npos)
            what = what.substr(close + 2);
        fail((e.id >= 100 && e.id < 200 ? "JSON syntax error: " : "JSON error: ") + what);
    }
    if (!root.is_object()) fail("JSON root is not an object");
    std::string path;
    checkFinite(root, path);
    JsonChecker(root, context).run();
}

}  // namespace tessera::scene::gltf
