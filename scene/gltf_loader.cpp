// SPDX-License-Identifier: Apache-2.0
//
// gltf_loader.cpp — glTF 2.0 -> scene::Scene, the only translation unit that compiles
// tinygltf (and the stb_image it decodes with). Order of work: read the file, check its
// container and JSON (gltf_validate.cpp), parse with tinygltf, validate the parsed model,
// then walk the default scene and build primitives, materials and images on first use.
// Runs on the caller's thread; nothing is shared between calls.
#include "scene/gltf_loader.h"

#include "scene/line_primitive.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <numbers>
#include <set>
#include <sstream>
#include <tuple>
#include <utility>
#include <vector>

#include "scene/gltf_validate.h"
#include "scene/material.h"

// Third-party headers compiled here only: their own warnings are not ours to fix.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-function"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wunused-but-set-variable"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wimplicit-fallthrough"
#pragma GCC diagnostic ignored "-Wtype-limits"
#ifndef __clang__
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
// stb_image with internal linkage, so it cannot clash with another library's copy.
#define STB_IMAGE_STATIC
#define STB_IMAGE_IMPLEMENTATION
#define STBI_NO_STDIO
#include <stb_image.h>
// We decode images ourselves (after validating their bytes) and never write files.
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
#pragma GCC diagnostic pop

namespace tessera::scene {
namespace {

namespace tg = tinygltf;

static_assert(std::endian::native == std::endian::little,
              "glTF buffers are little-endian and are read with memcpy");

// Sanity caps: they bound memory on hostile input and are far above any real scene.
constexpr uint64_t kMaxViewlessCount = uint64_t(1) << 24;  // elements of a data-less accessor
constexpr uint64_t kMaxGeometryBytes = uint64_t(1) << 32;  // decoded vertex + index bytes
// Images by the bytes their texels take once decoded: 4 a texel for 8-bit (kept as bytes),
// 16 for 16-bit (float RGBA), so a 16-bit image may have a quarter of the texels.
constexpr uint64_t kMaxImageBytes = uint64_t(1) << 30;       // per image: 16384 x 16384 of 8-bit RGBA
constexpr uint64_t kMaxTotalImageBytes = uint64_t(1) << 31;  // all images of a scene together
constexpr uint32_t kMaxInstances = uint32_t(1) << 22;      // instIds per scene
constexpr uint64_t kMaxReadBytes = uint64_t(1) << 33;      // all files a scene's URIs name
constexpr size_t kMaxMessageChars = 500;                   // of a LoadError, after the path

// Results of primitiveFor() that are not indices into Scene::primitives.
constexpr int32_t kSkippedPointsLines = -1;
constexpr int32_t kSkippedNoPosition = -2;
constexpr int32_t kNotBuilt = -3;

// A double for a message: shortest of %g's forms, not std::to_string's fixed 6 decimals.
std::string formatNumber(double v) {
    char text[32];
    std::snprintf(text, sizeof text, "%.9g", v);
    return text;
}

// Joins a multi-line message (tinygltf ends lines with '\n') into one line.
std::string oneLine(const std::string& text) {
    std::string out;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
        while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
        if (line.empty()) continue;
        if (!out.empty()) out += "; ";
        out += line;
    }
    return out;
}

std::vector<std::string> splitLines(const std::string& text) {
    std::vector<std::string> out;
    std::istringstream lines(text);
    for (std::string line; std::getline(lines, line);) {
        line = oneLine(line);
        if (!line.empty()) out.push_back(line);
    }
    return out;
}

// --- Files -------------------------------------------------------------------------------

// Reads a whole regular file. O_NONBLOCK and the fstat check keep a URI naming a FIFO or
// a device from blocking or streaming forever; kMaxFileBytes bounds the allocation.
bool readRegularFile(const std::string& path, std::vector<unsigned char>& out, std::string& why) {
    const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) {
        why = std::strerror(errno);
        return false;
    }
    const std::unique_ptr<int, void (*)(int*)> closer(new int(fd), [](int* f) {
        ::close(*f);
        delete f;
    });
    struct stat st {};
    if (::fstat(fd, &st) != 0) {
        why = std::strerror(errno);
        return false;
    }
    if (!S_ISREG(st.st_mode)) {
        why = S_ISDIR(st.st_mode) ? "is a directory" : "is not a regular file";
        return false;
    }
    if (uint64_t(st.st_size) > gltf::kMaxFileBytes) {
        why = "is larger than the " + std::to_string(gltf::kMaxFileBytes) + " bytes allowed";
        return false;
    }
    out.resize(size_t(st.st_size));
    size_t done = 0;
    while (done < out.size()) {
        const ssize_t n = ::read(fd, out.data() + done, out.size() - done);
        if (n < 0 && errno == EINTR) continue;
        if (n < 0) {
            why = std::strerror(errno);
            return false;
        }
        if (n == 0) break;  // the file shrank under us: keep what is there
        done += size_t(n);
    }
    out.resize(done);
    return true;
}

// tinygltf's file system: only regular files inside the scene's folder. tinygltf also
// tries "./uri", the process's working directory, which must not change what loads.
struct FsContext {
    std::string prefix;      // base directory with a trailing '/'
    uint64_t bytesRead = 0;  // by all URIs together, capped by kMaxReadBytes
};

bool fsFileExists(const std::string& path, void* user) {
    const auto* context = static_cast<const FsContext*>(user);
    struct stat st {};
    return path.rfind(context->prefix, 0) == 0 && ::stat(path.c_str(), &st) == 0 &&
           S_ISREG(st.st_mode);
}

std::string fsExpandFilePath(const std::string& path, void*) { return path; }

// Buffers and images named by URI; many entries naming one big file read it many times,
// so the total is capped too.
bool fsReadWholeFile(std::vector<unsigned char>* out, std::string* err, const std::string& path,
                     void* user) {
    auto* context = static_cast<FsContext*>(user);
    std::string why;
    if (readRegularFile(path, *out, why)) {
        context->bytesRead += out->size();
        if (context->bytesRead <= kMaxReadBytes) return true;
        out->clear();
        why = "the files this scene names add up to more than " + std::to_string(kMaxReadBytes) +
              " bytes";
    }
    if (err) *err += path + ": " + why + "\n";
    return false;
}

bool fsWriteWholeFile(std::string* err, const std::string&, const std::vector<unsigned char>&,
                      void*) {
    if (err) *err += "the loader never writes files\n";
    return false;
}

// tinygltf's image callback. It keeps the encoded bytes of URI images and decodes nothing:
// images are decoded on first use, after validation. For a bufferView image tinygltf
// passes a pointer it never checked, so those bytes are taken later from the model.
bool stashEncodedImage(tg::Image* image, const int, std::string*, std::string*, int, int,
                       const unsigned char* bytes, int size, void*) {
    if (image->bufferView < 0 && bytes && size > 0) image->image.assign(bytes, bytes + size);
    return true;
}

// stb's reason for the last failure on this thread (it may have recorded none).
std::string stbReason() {
    const char* reason = stbi_failure_reason();
    return reason ? reason : "unknown reason";
}

// --- Small glTF helpers ------------------------------------------------------------------

int componentBytes(int componentType) {  // 0: not allowed in a glTF 2.0 accessor
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return 1;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            return 2;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            return 4;
        default:
            return 0;
    }
}

int componentCount(int type) {
    switch (type) {
        case TINYGLTF_TYPE_SCALAR:
            return 1;
        case TINYGLTF_TYPE_VEC2:
            return 2;
        case TINYGLTF_TYPE_VEC3:
            return 3;
        case TINYGLTF_TYPE_VEC4:
            return 4;
        case TINYGLTF_TYPE_MAT2:
            return 4;
        case TINYGLTF_TYPE_MAT3:
            return 9;
        case TINYGLTF_TYPE_MAT4:
            return 16;
        default:
            return 0;
    }
}

// Bytes of one element. glTF starts every matrix column on a 4-byte boundary, which pads
// MAT2/MAT3 of 1-byte and MAT3 of 2-byte components.
uint64_t elementBytes(int componentType, int type) {
    const uint64_t c = uint64_t(componentBytes(componentType));
    if (type == TINYGLTF_TYPE_MAT2 && c == 1) return 8;
    if (type == TINYGLTF_TYPE_MAT3 && c == 1) return 12;
    if (type == TINYGLTF_TYPE_MAT3 && c == 2) return 24;
    return c * uint64_t(componentCount(type));
}

std::string formatName(const tg::Accessor& a) {
    std::string comp;
    switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_BYTE:
            comp = "byte";
            break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            comp = "unsigned byte";
            break;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
            comp = "short";
            break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
            comp = "unsigned short";
            break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
            comp = "unsigned int";
            break;
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
            comp = "float";
            break;
        default:
            comp = "componentType " + std::to_string(a.componentType);
    }
    static const std::map<int, const char*> kTypes = {
        {TINYGLTF_TYPE_SCALAR, "SCALAR"}, {TINYGLTF_TYPE_VEC2, "VEC2"},
        {TINYGLTF_TYPE_VEC3, "VEC3"},     {TINYGLTF_TYPE_VEC4, "VEC4"},
        {TINYGLTF_TYPE_MAT2, "MAT2"},     {TINYGLTF_TYPE_MAT3, "MAT3"},
        {TINYGLTF_TYPE_MAT4, "MAT4"}};
    const auto type = kTypes.find(a.type);
    return (a.normalized ? "normalized " : "") + comp + " " +
           (type == kTypes.end() ? std::string("?") : type->second);
}

// One component as float, with glTF's normalisation of integers ("Accessor data types").
float componentAsFloat(const unsigned char* p, int componentType, bool normalized) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
            float f;
            std::memcpy(&f, p, 4);
            return f;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return normalized ? float(*p) / 255.0f : float(*p);
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? float(v) / 65535.0f : float(v);
        }
        case TINYGLTF_COMPONENT_TYPE_BYTE: {
            const float v = float(int8_t(*p));
            return normalized ? std::max(v / 127.0f, -1.0f) : v;
        }
        case TINYGLTF_COMPONENT_TYPE_SHORT: {
            int16_t v;
            std::memcpy(&v, p, 2);
            return normalized ? std::max(float(v) / 32767.0f, -1.0f) : float(v);
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
            uint32_t v;
            std::memcpy(&v, p, 4);
            return float(v);
        }
        default:
            return 0.0f;
    }
}

uint32_t componentAsUnsigned(const unsigned char* p, int componentType) {
    switch (componentType) {
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
            return *p;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
            uint16_t v;
            std::memcpy(&v, p, 2);
            return v;
        }
        default: {
            uint32_t v;
            std::memcpy(&v, p, 4);
            return v;
        }
    }
}

bool isIndexComponent(int componentType) {
    return componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
           componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT ||
           componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT;
}

// Float, or normalized unsigned byte/short: what TEXCOORD_n and COLOR_0 may hold.
bool isFloatOrUnorm(const tg::Accessor& a) {
    return a.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT ||
           (a.normalized && (a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                             a.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT));
}

// The light a node carries through KHR_lights_punctual, -1 for none.
int lightIndexOf(const tg::Node& node) {
    const auto it = node.extensions.find("KHR_lights_punctual");
    if (it == node.extensions.end() || !it->second.IsObject() || !it->second.Has("light"))
        return -1;
    const tg::Value& light = it->second.Get("light");
    return light.IsInt() ? light.Get<int>() : -1;  // an integer: checked before parsing
}

bool finite(const glm::dmat4& m) {
    for (int c = 0; c < 4; ++c)
        for (int r = 0; r < 4; ++r)
            if (!std::isfinite(m[c][r])) return false;
    return true;
}

// A node's local matrix: `matrix` if present, else T * R * S (glTF "Transformations").
glm::dmat4 localMatrix(const tg::Node& node) {
    glm::dmat4 m(1.0);
    if (node.matrix.size() == 16) {
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) m[c][r] = node.matrix[size_t(c * 4 + r)];
        return m;
    }
    const auto& t = node.translation;
    const auto& q = node.rotation;  // x, y, z, w
    const auto& s = node.scale;
    const double x = q.empty() ? 0.0 : q[0], y = q.empty() ? 0.0 : q[1];
    const double z = q.empty() ? 0.0 : q[2], w = q.empty() ? 1.0 : q[3];
    const glm::dvec3 scale = s.empty() ? glm::dvec3(1.0) : glm::dvec3(s[0], s[1], s[2]);
    // Columns of the rotation matrix of the unit quaternion, each times its scale.
    m[0] =
        glm::dvec4(1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w), 0) * scale.x;
    m[1] =
        glm::dvec4(2 * (x * y - z * w), 1 - 2 * (x * x + z * z), 2 * (y * z + x * w), 0) * scale.y;
    m[2] =
        glm::dvec4(2 * (x * z + y * w), 2 * (y * z - x * w), 1 - 2 * (x * x + y * y), 0) * scale.z;
    m[3] = t.empty() ? glm::dvec4(0, 0, 0, 1) : glm::dvec4(t[0], t[1], t[2], 1);
    return m;
}

WrapMode wrapMode(int glWrap) {
    switch (glWrap) {
        case TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE:
            return WrapMode::ClampToEdge;
        case TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT:
            return WrapMode::MirroredRepeat;
        default:
            return WrapMode::Repeat;
    }
}

bool isWrapMode(int glWrap) {
    return glWrap == TINYGLTF_TEXTURE_WRAP_REPEAT ||
           glWrap == TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE ||
           glWrap == TINYGLTF_TEXTURE_WRAP_MIRRORED_REPEAT;
}

// --- The loader --------------------------------------------------------------------------

class Loader {
public:
    explicit Loader(std::string path) : path_(std::move(path)) {
        baseDir_ = std::filesystem::path(path_).parent_path().string();
        if (baseDir_.empty()) baseDir_ = ".";
        fs_.prefix = baseDir_.back() == '/' ? baseDir_ : baseDir_ + "/";
    }

    Scene run() {
        parse();
        validateModel();
        walkDefaultScene();
        addFeatureWarnings();
        scene_.sourcePath = path_;
        return std::move(scene_);
    }

    // Throws the one-line LoadError. tinygltf quotes whole data: URIs in some messages,
    // so the text is cut short.
    [[noreturn]] void fail(const std::string& what) const {
        std::string text = oneLine(what);
        if (text.size() > kMaxMessageChars) text = text.substr(0, kMaxMessageChars) + "...";
        throw LoadError(path_ + ": " + text);
    }

private:
    // One warning per topic and file; the text names the first occurrence.
    void warnOnce(const std::string& topic, const std::string& text) {
        if (warned_.insert(topic).second) scene_.warnings.push_back(text);
    }
    void warnOnce(const std::string& text) { warnOnce(text, text); }

    // --- Parsing ---

    void parse() {
        std::vector<unsigned char> bytes;
        std::string why;
        if (!readRegularFile(path_, bytes, why)) fail("cannot read file: " + why);
        if (bytes.empty()) fail("file is empty");
        const bool glbMagic = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
        std::string ext = std::filesystem::path(path_).extension().string();
        std::transform(ext.begin(), ext.end(), ext.begin(),
                       [](unsigned char c) { return std::tolower(c); });

        tg::TinyGLTF parser;
        parser.SetFsCallbacks(
            {&fsFileExists, &fsExpandFilePath, &fsReadWholeFile, &fsWriteWholeFile, &fs_});
        parser.SetImageLoader(&stashEncodedImage, nullptr);
        std::string err, warn;
        bool ok = false;
        try {
            gltf::JsonContext context;
            context.baseDir = baseDir_;
            if (glbMagic || ext == ".glb") {
                const gltf::GlbChunks chunks = gltf::checkGlbContainer(bytes);
                context.isGlb = true;
                context.glbBinSize = chunks.binSize;
                gltf::checkJson(reinterpret_cast<const char*>(bytes.data()) + chunks.jsonOffset,
                                chunks.jsonSize, context);
                ok = parser.LoadBinaryFromMemory(&model_, &err, &warn, bytes.data(),
                                                 unsigned(bytes.size()), baseDir_);
            } else {
                gltf::checkJson(reinterpret_cast<const char*>(bytes.data()), bytes.size(), context);
                ok = parser.LoadASCIIFromString(&model_, &err, &warn,
                                                reinterpret_cast<const char*>(bytes.data()),
                                                unsigned(bytes.size()), baseDir_);
            }
        } catch (const gltf::FormatError& e) {
            fail(e.what);
        } catch (const std::bad_alloc&) {
            fail("out of memory while parsing");
        } catch (const std::exception& e) {
            fail(std::string("tinygltf failed: ") + e.what());
        }
        for (const std::string& line : splitLines(warn))
            scene_.warnings.push_back("tinygltf: " + line);
        // tinygltf also reports some malformed values in `err` while returning true.
        if (!ok || !err.empty()) fail(err.empty() ? "tinygltf could not parse the file" : err);
    }

    // --- Validation of the parsed model ---

    static bool inRange(int index, size_t size) { return index >= 0 && size_t(index) < size; }

    std::string accessorName(size_t index) const {
        std::string name = "accessor " + std::to_string(index);
        if (index < accessorRoles_.size() && !accessorRoles_[index].empty())
            name += " (" + accessorRoles_[index] + ")";
        return name;
    }

    void requireIndex(int index, size_t size, const std::string& what, const char* kind) const {
        if (!inRange(index, size))
            fail(what + " refers to " + kind + " " + std::to_string(index) + ", but the file has " +
                 (size == 0 ? std::string("none") : "only " + std::to_string(size)));
    }

    void validateModel() {
        const tg::Model& m = model_;
        // The first use of each accessor names it in messages.
        accessorRoles_.assign(m.accessors.size(), std::string());
        auto role = [&](int accessor, const std::string& text) {
            if (inRange(accessor, accessorRoles_.size()) &&
                accessorRoles_[size_t(accessor)].empty())
                accessorRoles_[size_t(accessor)] = text;
        };
        for (size_t i = 0; i < m.meshes.size(); ++i)
            for (size_t j = 0; j < m.meshes[i].primitives.size(); ++j) {
                const tg::Primitive& p = m.meshes[i].primitives[j];
                const std::string where =
                    "of mesh " + std::to_string(i) + " primitive " + std::to_string(j);
                role(p.indices, "indices " + where);
                for (const auto& [semantic, accessor] : p.attributes)
                    role(accessor, semantic + " " + where);
            }

        for (size_t i = 0; i < m.bufferViews.size(); ++i) validateBufferView(i);
        for (size_t i = 0; i < m.accessors.size(); ++i) validateAccessor(i);
        for (size_t i = 0; i < m.meshes.size(); ++i)
            for (size_t j = 0; j < m.meshes[i].primitives.size(); ++j) validatePrimitive(i, j);
        for (size_t i = 0; i < m.materials.size(); ++i) validateMaterial(i);
        for (size_t i = 0; i < m.textures.size(); ++i) {
            const std::string what = "texture " + std::to_string(i);
            if (m.textures[i].source != -1)
                requireIndex(m.textures[i].source, m.images.size(), what, "image");
            if (m.textures[i].sampler != -1)
                requireIndex(m.textures[i].sampler, m.samplers.size(), what, "sampler");
        }
        for (size_t i = 0; i < m.samplers.size(); ++i)
            if (!isWrapMode(m.samplers[i].wrapS) || !isWrapMode(m.samplers[i].wrapT))
                fail("sampler " + std::to_string(i) + " has an unknown wrap mode (wrapS " +
                     std::to_string(m.samplers[i].wrapS) + ", wrapT " +
                     std::to_string(m.samplers[i].wrapT) + ")");
        for (size_t i = 0; i < m.skins.size(); ++i) {
            const tg::Skin& s = m.skins[i];
            const std::string what = "skin " + std::to_string(i);
            for (int joint : s.joints) requireIndex(joint, m.nodes.size(), what, "node");
            if (s.skeleton != -1) requireIndex(s.skeleton, m.nodes.size(), what, "node");
            if (s.inverseBindMatrices != -1)
                requireIndex(s.inverseBindMatrices, m.accessors.size(), what, "accessor");
        }
        for (size_t i = 0; i < m.animations.size(); ++i) {
            const tg::Animation& a = m.animations[i];
            const std::string what = "animation " + std::to_string(i);
            for (const tg::AnimationChannel& c : a.channels) {
                requireIndex(c.sampler, a.samplers.size(), what + " channel", "sampler");
                if (c.target_node != -1)
                    requireIndex(c.target_node, m.nodes.size(), what + " channel", "node");
            }
            for (const tg::AnimationSampler& s : a.samplers) {
                requireIndex(s.input, m.accessors.size(), what + " sampler", "accessor");
                requireIndex(s.output, m.accessors.size(), what + " sampler", "accessor");
            }
        }
        for (size_t i = 0; i < m.cameras.size(); ++i) validateCamera(i);
        for (size_t i = 0; i < m.lights.size(); ++i) validateLight(i);
        for (size_t i = 0; i < m.nodes.size(); ++i) validateNode(i);
        validateNodeGraph();
    }

    void validateBufferView(size_t i) const {
        const tg::BufferView& v = model_.bufferViews[i];
        const std::string what = "bufferView " + std::to_string(i);
        requireIndex(v.buffer, model_.buffers.size(), what, "buffer");
        const size_t size = model_.buffers[size_t(v.buffer)].data.size();
        if (v.byteLength == 0) fail(what + " has byteLength 0");
        if (v.byteOffset > size || v.byteLength > size - v.byteOffset)
            fail(what + " covers bytes " + std::to_string(v.byteOffset) + ".." +
                 std::to_string(uint64_t(v.byteOffset) + v.byteLength) + " but buffer " +
                 std::to_string(v.buffer) + " has " + std::to_string(size) + " bytes");
        if (v.byteStride != 0 && (v.byteStride < 4 || v.byteStride > 252 || v.byteStride % 4 != 0))
            fail(what + " byteStride " + std::to_string(v.byteStride) +
                 " is not a multiple of 4 in [4, 252]");
    }

    // Checks that every byte an accessor (and its sparse part) reads lies in its view.
    void validateAccessor(size_t i) const {
        const tg::Accessor& a = model_.accessors[i];
        const std::string name = accessorName(i);
        if (componentBytes(a.componentType) == 0)
            fail(name + " has componentType " + std::to_string(a.componentType) +
                 ", which glTF 2.0 does not allow");
        if (componentCount(a.type) == 0) fail(name + " has an unknown type");
        if (a.count == 0) fail(name + " has count 0");
        const uint64_t element = elementBytes(a.componentType, a.type);
        const uint64_t count = a.count;  // < 2^32: checked before parsing
        if (a.bufferView >= 0) {
            requireIndex(a.bufferView, model_.bufferViews.size(), name, "bufferView");
            const tg::BufferView& v = model_.bufferViews[size_t(a.bufferView)];
            if (v.byteStride != 0 && v.byteStride < element)
                fail(name + " elements have " + std::to_string(element) + " bytes but bufferView " +
                     std::to_string(a.bufferView) + " has byteStride " +
                     std::to_string(v.byteStride));
            const uint64_t stride = v.byteStride != 0 ? v.byteStride : element;
            const uint64_t end = uint64_t(a.byteOffset) + stride * (count - 1) + element;
            if (end > v.byteLength)
                fail(name + " with count " + std::to_string(count) + " reads bytes " +
                     std::to_string(a.byteOffset) + ".." + std::to_string(end) +
                     " but bufferView " + std::to_string(a.bufferView) + " has " +
                     std::to_string(v.byteLength) + " bytes");
        } else if (count > kMaxViewlessCount) {
            fail(name + " has no bufferView and count " + std::to_string(count) +
                 ", more than the " + std::to_string(kMaxViewlessCount) +
                 " allowed for an accessor without data");
        }
        if (!a.sparse.isSparse) return;
        const auto& s = a.sparse;
        const std::string sparse = name + " sparse";
        if (s.count < 1 || uint64_t(s.count) > count)
            fail(sparse + " count " + std::to_string(s.count) + " is not in [1, " +
                 std::to_string(count) + "]");
        if (!isIndexComponent(s.indices.componentType))
            fail(sparse + " indices have componentType " + std::to_string(s.indices.componentType) +
                 " (must be unsigned byte, short or int)");
        const struct {
            const char* part;
            int view, offset;
            uint64_t bytes;
        } parts[] = {{"indices", s.indices.bufferView, s.indices.byteOffset,
                      uint64_t(componentBytes(s.indices.componentType))},
                     {"values", s.values.bufferView, s.values.byteOffset, element}};
        for (const auto& part : parts) {
            const std::string what = sparse + " " + part.part;
            requireIndex(part.view, model_.bufferViews.size(), what, "bufferView");
            const uint64_t length = model_.bufferViews[size_t(part.view)].byteLength;
            const uint64_t end = uint64_t(part.offset) + uint64_t(s.count) * part.bytes;
            if (part.offset < 0 || end > length)
                fail(what + " read bytes " + std::to_string(part.offset) + ".." +
                     std::to_string(end) + " but bufferView " + std::to_string(part.view) +
                     " has " + std::to_string(length) + " bytes");
        }
    }

    void validatePrimitive(size_t mesh, size_t prim) const {
        const tg::Primitive& p = model_.meshes[mesh].primitives[prim];
        const std::string where =
            "mesh " + std::to_string(mesh) + " primitive " + std::to_string(prim);
        const size_t accessors = model_.accessors.size();
        if (p.mode < 0 || p.mode > 6)
            fail(where + " has mode " + std::to_string(p.mode) + ", not a glTF mode");
        if (p.material != -1) requireIndex(p.material, model_.materials.size(), where, "material");
        for (const auto& [semantic, accessor] : p.attributes)
            requireIndex(accessor, accessors, where + " " + semantic, "accessor");
        for (const auto& target : p.targets)
            for (const auto& [semantic, accessor] : target)
                requireIndex(accessor, accessors, where + " morph target " + semantic, "accessor");
        if (p.indices != -1) {
            requireIndex(p.indices, accessors, where + " indices", "accessor");
            const tg::Accessor& a = model_.accessors[size_t(p.indices)];
            if (a.type != TINYGLTF_TYPE_SCALAR || !isIndexComponent(a.componentType))
                fail(accessorName(size_t(p.indices)) + " is " + formatName(a) +
                     "; indices must be unsigned byte, short or int SCALAR");
        }
        // The formats of the attributes we read, and one vertex count for all attributes.
        const auto position = p.attributes.find("POSITION");
        for (const auto& [semantic, accessor] : p.attributes) {
            const tg::Accessor& a = model_.accessors[size_t(accessor)];
            const char* must = nullptr;
            if (semantic == "POSITION" || semantic == "NORMAL") {
                if (a.type != TINYGLTF_TYPE_VEC3 ||
                    a.componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
                    must = "float VEC3 (KHR_mesh_quantization is not supported)";
            } else if (semantic == "TEXCOORD_0" || semantic == "TEXCOORD_1") {
                if (a.type != TINYGLTF_TYPE_VEC2 || !isFloatOrUnorm(a))
                    must = "VEC2 of float or normalized unsigned byte/short";
            } else if (semantic == "COLOR_0") {
                if ((a.type != TINYGLTF_TYPE_VEC3 && a.type != TINYGLTF_TYPE_VEC4) ||
                    !isFloatOrUnorm(a))
                    must = "VEC3/VEC4 of float or normalized unsigned byte/short";
            }
            if (must)
                fail(accessorName(size_t(accessor)) + " is " + formatName(a) + "; " + semantic +
                     " must be " + must);
            if (position != p.attributes.end()) {
                const size_t vertices = model_.accessors[size_t(position->second)].count;
                if (a.count != vertices)
                    fail(accessorName(size_t(accessor)) + " has " + std::to_string(a.count) +
                         " elements but POSITION has " + std::to_string(vertices));
            }
        }
    }

    void validateTextureInfo(int index, const std::string& what) const {
        if (index != -1) requireIndex(index, model_.textures.size(), what, "texture");
    }

    void validateMaterial(size_t i) const {
        const tg::Material& mat = model_.materials[i];
        const std::string what = "material " + std::to_string(i);
        const auto& pbr = mat.pbrMetallicRoughness;
        if (pbr.baseColorFactor.size() != 4) fail(what + " baseColorFactor must have 4 numbers");
        if (mat.emissiveFactor.size() != 3) fail(what + " emissiveFactor must have 3 numbers");
        if (mat.alphaMode != "OPAQUE" && mat.alphaMode != "MASK" && mat.alphaMode != "BLEND")
            fail(what + " has alphaMode \"" + mat.alphaMode + "\"");
        validateTextureInfo(pbr.baseColorTexture.index, what + " baseColorTexture");
        validateTextureInfo(pbr.metallicRoughnessTexture.index, what + " metallicRoughnessTexture");
        validateTextureInfo(mat.normalTexture.index, what + " normalTexture");
        validateTextureInfo(mat.occlusionTexture.index, what + " occlusionTexture");
        validateTextureInfo(mat.emissiveTexture.index, what + " emissiveTexture");
    }

    void validateCamera(size_t i) const {
        const tg::Camera& c = model_.cameras[i];
        const std::string what = "camera " + std::to_string(i);
        if (c.type == "perspective") {
            const auto& p = c.perspective;
            if (!(p.yfov > 0.0 && p.yfov < std::numbers::pi))
                fail(what + " yfov " + formatNumber(p.yfov) + " is not in (0, pi)");
            if (!(p.znear > 0.0))
                fail(what + " znear " + formatNumber(p.znear) + " is not positive");
            if (p.zfar != 0.0 && !(p.zfar > p.znear)) fail(what + " zfar is not beyond znear");
            if (p.aspectRatio < 0.0) fail(what + " aspectRatio is negative");
        } else {
            const auto& o = c.orthographic;
            if (o.xmag == 0.0 || o.ymag == 0.0) fail(what + " xmag and ymag must not be zero");
            if (!(o.znear >= 0.0)) fail(what + " znear is negative");
            if (!(o.zfar > o.znear)) fail(what + " zfar is not beyond znear");
        }
    }

    void validateLight(size_t i) const {
        const tg::Light& l = model_.lights[i];
        const std::string what = "light " + std::to_string(i);
        if (l.type != "directional" && l.type != "point" && l.type != "spot")
            fail(what + " has type \"" + l.type + "\" (directional, point or spot)");
        if (!l.color.empty() && l.color.size() != 3) fail(what + " color must have 3 numbers");
        if (l.intensity < 0.0) fail(what + " intensity is negative");
        if (l.range < 0.0) fail(what + " range is negative");
        if (l.type == "spot") {
            const double inner = l.spot.innerConeAngle, outer = l.spot.outerConeAngle;
            if (!(inner >= 0.0 && inner <= outer && outer > 0.0 &&
                  outer <= std::numbers::pi / 2 + 1e-6))
                fail(what + " cone angles (inner " + formatNumber(inner) + ", outer " +
                     formatNumber(outer) + ") must satisfy 0 <= inner <= outer <= pi/2");
        }
    }

    void validateNode(size_t i) const {
        const tg::Node& n = model_.nodes[i];
        const std::string what = "node " + std::to_string(i);
        if (n.mesh != -1) requireIndex(n.mesh, model_.meshes.size(), what, "mesh");
        if (n.camera != -1) requireIndex(n.camera, model_.cameras.size(), what, "camera");
        if (n.skin != -1) requireIndex(n.skin, model_.skins.size(), what, "skin");
        for (int child : n.children)
            requireIndex(child, model_.nodes.size(), what + " children", "node");
        const auto ext = n.extensions.find("KHR_lights_punctual");
        if (ext != n.extensions.end()) {
            if (lightIndexOf(n) < 0) fail(what + " KHR_lights_punctual has no light index");
            requireIndex(lightIndexOf(n), model_.lights.size(), what, "light");
        }
        const struct {
            const char* name;
            size_t size, want;
        } arrays[] = {{"matrix", n.matrix.size(), 16},
                      {"translation", n.translation.size(), 3},
                      {"rotation", n.rotation.size(), 4},
                      {"scale", n.scale.size(), 3}};
        for (const auto& a : arrays)
            if (a.size != 0 && a.size != a.want)
                fail(what + " " + a.name + " has " + std::to_string(a.size) + " numbers, not " +
                     std::to_string(a.want));
    }

    // glTF node graphs are forests: every node has at most one parent and none is its own
    // ancestor. The traversal below relies on that to terminate and to visit each node once.
    void validateNodeGraph() {
        const size_t count = model_.nodes.size();
        parents_.assign(count, -1);
        for (size_t i = 0; i < count; ++i)
            for (int child : model_.nodes[i].children) {
                int& parent = parents_[size_t(child)];
                if (parent == int(i))
                    fail("node " + std::to_string(i) + " lists child " + std::to_string(child) +
                         " twice");
                if (parent != -1)
                    fail("node " + std::to_string(child) + " is a child of both node " +
                         std::to_string(parent) + " and node " + std::to_string(i) +
                         " (shared child)");
                parent = int(i);
            }
        // With single parents, a node that no walk down from a parentless node reaches sits
        // on or below a cycle; following its parents from there finds the cycle.
        std::vector<char> reached(count, 0);
        std::vector<int> stack;
        for (size_t i = 0; i < count; ++i)
            if (parents_[i] == -1) stack.push_back(int(i));
        while (!stack.empty()) {
            const int node = stack.back();
            stack.pop_back();
            reached[size_t(node)] = 1;
            for (int child : model_.nodes[size_t(node)].children) stack.push_back(child);
        }
        for (size_t i = 0; i < count; ++i) {
            if (reached[i]) continue;
            std::vector<char> seen(count, 0);
            int node = int(i);
            while (!seen[size_t(node)]) {
                seen[size_t(node)] = 1;
                node = parents_[size_t(node)];
            }
            fail("node graph has a cycle through node " + std::to_string(node));
        }
        for (size_t s = 0; s < model_.scenes.size(); ++s) {
            const std::string what = "scene " + std::to_string(s);
            std::set<int> listed;
            for (int root : model_.scenes[s].nodes) {
                requireIndex(root, count, what, "node");
                if (parents_[size_t(root)] != -1)
                    fail(what + " lists node " + std::to_string(root) +
                         " as a root, but it is a child of node " +
                         std::to_string(parents_[size_t(root)]));
                if (!listed.insert(root).second)
                    fail(what + " lists node " + std::to_string(root) + " twice");
            }
        }
        if (model_.defaultScene != -1)
            requireIndex(model_.defaultScene, model_.scenes.size(), "the default scene", "scene");
    }

    // --- Accessor decoding (accessors are validated) ---

    void chargeGeometry(uint64_t bytes) {
        geometryBytes_ += bytes;
        if (geometryBytes_ > kMaxGeometryBytes)
            fail("the default scene's geometry needs more than " +
                 std::to_string(kMaxGeometryBytes) + " bytes");
    }

    // Calls store(element, component, bytes) for every component of an accessor: first the
    // bufferView data (none: zeros, left to the caller), then the sparse substitutions.
    template <class Store>
    void forEachComponent(size_t index, Store store) const {
        const tg::Accessor& a = model_.accessors[index];
        const int components = componentCount(a.type);
        const size_t compBytes = size_t(componentBytes(a.componentType));
        const size_t element = compBytes * size_t(components);
        auto viewData = [&](int view, size_t offset) {
            const tg::BufferView& v = model_.bufferViews[size_t(view)];
            return model_.buffers[size_t(v.buffer)].data.data() + v.byteOffset + offset;
        };
        if (a.bufferView >= 0) {
            const size_t strideBytes = model_.bufferViews[size_t(a.bufferView)].byteStride;
            const size_t stride = strideBytes != 0 ? strideBytes : element;
            const unsigned char* base = viewData(a.bufferView, a.byteOffset);
            for (size_t i = 0; i < a.count; ++i)
                for (int c = 0; c < components; ++c)
                    store(i, c, base + i * stride + size_t(c) * compBytes);
        }
        if (!a.sparse.isSparse) return;
        const auto& s = a.sparse;
        const unsigned char* indices = viewData(s.indices.bufferView, size_t(s.indices.byteOffset));
        const unsigned char* values = viewData(s.values.bufferView, size_t(s.values.byteOffset));
        const size_t indexBytes = size_t(componentBytes(s.indices.componentType));
        for (size_t k = 0; k < size_t(s.count); ++k) {
            const uint32_t target =
                componentAsUnsigned(indices + k * indexBytes, s.indices.componentType);
            if (target >= a.count)
                fail(accessorName(index) + " sparse index " + std::to_string(target) + " (entry " +
                     std::to_string(k) + ") is out of range: the accessor has " +
                     std::to_string(a.count) + " elements");
            for (int c = 0; c < components; ++c)
                store(size_t(target), c, values + k * element + size_t(c) * compBytes);
        }
    }

    // Floats of a vector attribute into glm vectors of L components (the accessor's own
    // component count may be smaller: COLOR_0 VEC3 leaves the caller's alpha in place).
    template <glm::length_t L>
    void decodeVectors(int index, std::vector<glm::vec<L, float>>& out, glm::vec<L, float> fill) {
        const tg::Accessor& a = model_.accessors[size_t(index)];
        chargeGeometry(uint64_t(a.count) * sizeof(glm::vec<L, float>));
        out.assign(a.count, fill);
        forEachComponent(size_t(index), [&](size_t i, int c, const unsigned char* p) {
            out[i][c] = componentAsFloat(p, a.componentType, a.normalized);
        });
    }

    template <glm::length_t L>
    void requireFinite(int index, const std::vector<glm::vec<L, float>>& values) const {
        for (size_t i = 0; i < values.size(); ++i)
            for (glm::length_t c = 0; c < L; ++c)
                if (!std::isfinite(values[i][c]))
                    fail(accessorName(size_t(index)) + " element " + std::to_string(i) +
                         " is not finite (NaN or infinity)");
    }

    // --- Primitives ---

    int32_t primitiveFor(int mesh, size_t prim) {
        if (primitiveCache_.empty()) {
            primitiveCache_.resize(model_.meshes.size());
            for (size_t i = 0; i < model_.meshes.size(); ++i)
                primitiveCache_[i].assign(model_.meshes[i].primitives.size(), kNotBuilt);
        }
        int32_t& slot = primitiveCache_[size_t(mesh)][prim];
        if (slot == kNotBuilt) slot = buildPrimitive(size_t(mesh), prim);
        return slot;
    }

    int32_t buildPrimitive(size_t mesh, size_t prim) {
        const tg::Primitive& p = model_.meshes[mesh].primitives[prim];
        const std::string where =
            "mesh " + std::to_string(mesh) + " primitive " + std::to_string(prim);
        if (p.mode == TINYGLTF_MODE_POINTS) return kSkippedPointsLines;
        const auto position = p.attributes.find("POSITION");
        if (position == p.attributes.end()) return kSkippedNoPosition;

        Primitive out;
        decodeVectors<3>(position->second, out.positions, glm::vec3(0.0f));
        requireFinite<3>(position->second, out.positions);
        const auto attribute = [&](const char* semantic) {
            const auto it = p.attributes.find(semantic);
            return it == p.attributes.end() ? -1 : it->second;
        };
        // Normals are kept as stored: the shading contract handles non-finite ones.
        if (const int a = attribute("NORMAL"); a >= 0)
            decodeVectors<3>(a, out.normals, glm::vec3(0.0f));
        if (const int a = attribute("TEXCOORD_0"); a >= 0) {
            decodeVectors<2>(a, out.uv0, glm::vec2(0.0f));
            requireFinite<2>(a, out.uv0);
        }
        if (const int a = attribute("TEXCOORD_1"); a >= 0) {
            decodeVectors<2>(a, out.uv1, glm::vec2(0.0f));
            requireFinite<2>(a, out.uv1);
        }
        if (const int a = attribute("COLOR_0"); a >= 0) {
            decodeVectors<4>(a, out.colors, glm::vec4(0.0f, 0.0f, 0.0f, 1.0f));
            requireFinite<4>(a, out.colors);
        }
        if (p.mode >= TINYGLTF_MODE_TRIANGLES)
            out.indices = triangleList(p, where, uint32_t(out.positions.size()));
        else
            out = lineQuadsOf(p, where, out);
        if (p.material >= 0) out.material = materialFor(p.material);
        scene_.primitives.push_back(std::move(out));
        return int32_t(scene_.primitives.size() - 1);
    }

    // A line primitive's segments in glTF's order (LINES: pairs; LINE_STRIP: each vertex to
    // the next; LINE_LOOP: the strip and the last vertex back to the first), each made the
    // four corners and two triangles of its line quad (scene.h Primitive::lineSegments).
    // The corners copy their end's attributes; a line has no normals (it is unlit).
    Primitive lineQuadsOf(const tg::Primitive& p, const std::string& where, const Primitive& out) {
        const std::vector<uint32_t> sequence = vertexSequence(p, uint32_t(out.positions.size()));
        const size_t n = sequence.size();
        std::vector<std::pair<uint32_t, uint32_t>> segments;
        if (p.mode == TINYGLTF_MODE_LINE) {
            if (n % 2 != 0)
                warnOnce(where + ": LINES with " + std::to_string(n) + " vertices, not a multiple of 2; the last is ignored");
            for (size_t i = 0; i + 1 < n; i += 2) segments.emplace_back(sequence[i], sequence[i + 1]);
        } else if (n >= 2) {
            for (size_t i = 0; i + 1 < n; ++i) segments.emplace_back(sequence[i], sequence[i + 1]);
            if (p.mode == TINYGLTF_MODE_LINE_LOOP) segments.emplace_back(sequence[n - 1], sequence[0]);
        }
        chargeGeometry(uint64_t(segments.size()) * (4 * (12 + 16 + 8 + 8) + 24));
        return tessera::scene::makeLineQuads(out, segments);  // line_primitive.h
    }

    // The primitive's vertex sequence: its indices (each checked against the vertex count),
    // or 0..n-1.
    std::vector<uint32_t> vertexSequence(const tg::Primitive& p, uint32_t vertices) {
        std::vector<uint32_t> sequence;
        if (p.indices >= 0) {
            const tg::Accessor& a = model_.accessors[size_t(p.indices)];
            chargeGeometry(uint64_t(a.count) * 4);
            sequence.assign(a.count, 0);
            forEachComponent(size_t(p.indices), [&](size_t i, int, const unsigned char* b) {
                sequence[i] = componentAsUnsigned(b, a.componentType);
            });
            for (size_t i = 0; i < sequence.size(); ++i)
                if (sequence[i] >= vertices)
                    fail("index value " + std::to_string(sequence[i]) + " at element " +
                         std::to_string(i) + " of " + accessorName(size_t(p.indices)) +
                         " is out of range: the primitive has " + std::to_string(vertices) +
                         " vertices");
        } else {
            chargeGeometry(uint64_t(vertices) * 4);
            sequence.resize(vertices);
            for (uint32_t i = 0; i < vertices; ++i) sequence[i] = i;
        }
        return sequence;
    }

    // The primitive's vertex sequence expanded to a triangle list in glTF's order, so that
    // triangle i is primId i (conventions.md "Triangles").
    std::vector<uint32_t> triangleList(const tg::Primitive& p, const std::string& where,
                                       uint32_t vertices) {
        std::vector<uint32_t> sequence = vertexSequence(p, vertices);
        const size_t n = sequence.size();
        std::vector<uint32_t> list;
        if (p.mode == TINYGLTF_MODE_TRIANGLES) {
            if (n % 3 != 0)
                warnOnce(where + ": TRIANGLES with " + std::to_string(n) +
                         " vertices, not a multiple of 3; the last " + std::to_string(n % 3) +
                         " are ignored");
            sequence.resize(n - n % 3);
            return sequence;
        }
        if (n < 3) return list;
        chargeGeometry(uint64_t(n - 2) * 12);
        list.reserve((n - 2) * 3);
        for (size_t i = 0; i + 2 < n; ++i) {
            if (p.mode == TINYGLTF_MODE_TRIANGLE_STRIP) {
                list.insert(list.end(),
                            {sequence[i], sequence[i + 1 + i % 2], sequence[i + 2 - i % 2]});
            } else {  // TRIANGLE_FAN
                list.insert(list.end(), {sequence[i + 1], sequence[i + 2], sequence[0]});
            }
        }
        return list;
    }

    // --- Materials and images ---

    int32_t materialFor(int index) {
        if (const auto it = materialCache_.find(index); it != materialCache_.end())
            return it->second;
        const tg::Material& m = model_.materials[size_t(index)];
        const std::string what = "material " + std::to_string(index);
        const auto& pbr = m.pbrMetallicRoughness;
        Material out;
        out.name = m.name;
        out.baseColorFactor = glm::vec4(pbr.baseColorFactor[0], pbr.baseColorFactor[1],
                                        pbr.baseColorFactor[2], pbr.baseColorFactor[3]);
        out.baseColorTexture = textureRef(pbr.baseColorTexture, true, what + " baseColorTexture");
        out.metallicFactor = float(pbr.metallicFactor);
        out.roughnessFactor = float(pbr.roughnessFactor);
        out.metallicRoughnessTexture =
            textureRef(pbr.metallicRoughnessTexture, false, what + " metallicRoughnessTexture");
        out.emissiveFactor =
            glm::vec3(m.emissiveFactor[0], m.emissiveFactor[1], m.emissiveFactor[2]);
        out.emissiveTexture = textureRef(m.emissiveTexture, true, what + " emissiveTexture");
        out.doubleSided = m.doubleSided;
        if (const auto ext = m.extensions.find("KHR_materials_emissive_strength");
            ext != m.extensions.end()) {
            if (ext->second.IsObject() && ext->second.Has("emissiveStrength")) {
                const tg::Value& v = ext->second.Get("emissiveStrength");
                if (!v.IsNumber() || v.GetNumberAsDouble() < 0.0)
                    fail(what +
                         " KHR_materials_emissive_strength emissiveStrength must be a number >= 0");
                out.emissiveStrength = float(v.GetNumberAsDouble());
            }
        }
        const int32_t result = int32_t(scene_.materials.size());
        scene_.materials.push_back(std::move(out));
        materialCache_[index] = result;
        return result;
    }

    double number(const tg::Value& v, const std::string& what) const {
        if (!v.IsNumber()) fail(what + " must be a number");
        return v.GetNumberAsDouble();
    }

    // KHR_texture_transform as one matrix, uv' = T * R * S * (u, v, 1). R follows the
    // extension's matrix as printed, read row by row (u' = cos u + sin v): that is what its
    // own example ("offset [0, 1], rotation pi/2, scale 0.5 -> lower left quadrant") and
    // common viewers do; its GLSL snippet, read column-major, would rotate the other way.
    glm::dmat3 textureTransform(const tg::Value& ext, const std::string& what,
                                int& texCoord) const {
        double offset[2] = {0.0, 0.0}, scale[2] = {1.0, 1.0}, rotation = 0.0;
        if (!ext.IsObject()) return glm::dmat3(1.0);
        for (const auto& [key, target] : {std::pair{"offset", offset}, std::pair{"scale", scale}}) {
            if (!ext.Has(key)) continue;
            const tg::Value& v = ext.Get(key);
            if (!v.IsArray() || v.ArrayLen() != 2) fail(what + " " + key + " must be 2 numbers");
            target[0] = number(v.Get(0), what + " " + key);
            target[1] = number(v.Get(1), what + " " + key);
        }
        if (ext.Has("rotation")) rotation = number(ext.Get("rotation"), what + " rotation");
        if (ext.Has("texCoord"))
            texCoord = ext.Get("texCoord").GetNumberAsInt();  // integer: checked before parsing
        const double c = std::cos(rotation), s = std::sin(rotation);
        glm::dmat3 t(1.0), r(1.0), sc(1.0);  // glm: m[column][row]
        t[2][0] = offset[0];
        t[2][1] = offset[1];
        r[0][0] = c;
        r[1][0] = s;
        r[0][1] = -s;
        r[1][1] = c;
        sc[0][0] = scale[0];
        sc[1][1] = scale[1];
        return t * r * sc;
    }

    TextureRef textureRef(const tg::TextureInfo& info, bool srgb, const std::string& what) {
        TextureRef ref;
        if (info.index < 0) return ref;
        const tg::Texture& texture = model_.textures[size_t(info.index)];
        int texCoord = info.texCoord;
        glm::dmat3 transform(1.0);
        if (const auto ext = info.extensions.find("KHR_texture_transform");
            ext != info.extensions.end())
            transform = textureTransform(ext->second, what + " KHR_texture_transform", texCoord);
        if (texture.source < 0) {
            warnOnce("no source", "texture " + std::to_string(info.index) +
                                      " has no source image this loader can decode; drawn "
                                      "untextured (and any like it)");
            return ref;
        }
        if (texCoord > 1) {
            warnOnce("texCoord", what + " uses TEXCOORD_" + std::to_string(texCoord) +
                                     "; only TEXCOORD_0 and TEXCOORD_1 are supported, drawn "
                                     "untextured (and any like it)");
            return ref;
        }
        ref.texCoord = uint8_t(texCoord);
        if (texture.sampler >= 0) {
            ref.wrapS = wrapMode(model_.samplers[size_t(texture.sampler)].wrapS);
            ref.wrapT = wrapMode(model_.samplers[size_t(texture.sampler)].wrapT);
        }
        ref.uvTransform = glm::mat3(transform);
        ref.image = imageFor(texture.source, srgb);
        return ref;
    }

    // One scene::Image per (encoded bytes, colour space) in use: colour textures are decoded
    // from sRGB per texel, data textures kept linear.
    int32_t imageFor(int index, bool srgb) {
        const tg::Image& image = model_.images[size_t(index)];
        const std::string what = "image " + std::to_string(index) +
                                 (image.uri.empty() ? "" : " (\"" + image.uri + "\")");
        const unsigned char* bytes = image.image.data();
        size_t size = image.image.size();
        if (image.bufferView >= 0) {  // inside its buffer: checked before parsing
            const tg::BufferView& v = model_.bufferViews[size_t(image.bufferView)];
            bytes = model_.buffers[size_t(v.buffer)].data.data() + v.byteOffset;
            size = v.byteLength;
        }
        if (size == 0) fail(what + " could not be read (missing or empty file)");
        if (size > size_t(INT_MAX)) fail(what + " is too large to decode");
        // Keyed by the bytes, not the glTF image: images over the same byte range (one
        // bufferView named by many) decode once, so a file cannot multiply one image's
        // memory by naming it again.
        const auto key = std::tuple(bytes, size, srgb);
        if (const auto it = imageCache_.find(key); it != imageCache_.end()) return it->second;
        int width = 0, height = 0, channels = 0;
        if (!stbi_info_from_memory(bytes, int(size), &width, &height, &channels))
            fail(what + " cannot be decoded: " + stbReason());
        const uint64_t texels = uint64_t(width) * uint64_t(height);
        // A 16-bit PNG decodes to float texels, four times an 8-bit one's bytes: bounded by
        // those bytes, a small file of a high deflate ratio cannot ask for 4 GiB.
        const bool sixteenBit = stbi_is_16_bit_from_memory(bytes, int(size)) != 0;
        const uint64_t texelBytes = sixteenBit ? sizeof(glm::vec4) : 4;
        const uint64_t maxTexels = kMaxImageBytes / texelBytes;
        if (texels > maxTexels)
            fail(what + " is " + std::to_string(width) + " x " + std::to_string(height) +
                 (sixteenBit ? " at 16 bits" : "") + ", more than the " + std::to_string(maxTexels) +
                 " texels allowed" + (sixteenBit ? " for 16-bit images (float RGBA, 16 bytes a texel)" : ""));
        totalImageBytes_ += texels * texelBytes;
        if (totalImageBytes_ > kMaxTotalImageBytes)
            fail("the scene's images need more than " + std::to_string(kMaxTotalImageBytes >> 20) +
                 " MiB once decoded");
        try {
            gltf::checkEncodedImage(bytes, size);
        } catch (const gltf::FormatError& e) {
            fail(what + " cannot be decoded: " + e.what);
        }

        // The texels are allocated only once stb has decoded the data.
        Image out;
        out.width = width;
        out.height = height;
        out.srgb = srgb;
        int w = 0, h = 0, c = 0;
        // stb expands grey, grey+alpha and RGB to RGBA (alpha 1) with 4 requested channels.
        if (sixteenBit) {
            const std::unique_ptr<stbi_us, void (*)(void*)> data(
                stbi_load_16_from_memory(bytes, int(size), &w, &h, &c, 4), &stbi_image_free);
            if (!data || w != width || h != height)
                fail(what + " cannot be decoded: " + stbReason());
            out.texels.resize(size_t(texels));
            for (size_t t = 0; t < texels; ++t)
                for (int k = 0; k < 4; ++k) {
                    const double v = data.get()[t * 4 + size_t(k)] / 65535.0;
                    out.texels[t][k] = float(srgb && k < 3 ? srgbToLinear(v) : v);
                }
        } else {  // the bytes kept as they are (Image::texel decodes them)
            const std::unique_ptr<stbi_uc, void (*)(void*)> data(
                stbi_load_from_memory(bytes, int(size), &w, &h, &c, 4), &stbi_image_free);
            if (!data || w != width || h != height)
                fail(what + " cannot be decoded: " + stbReason());
            out.rgba8.assign(data.get(), data.get() + size_t(texels) * 4);
        }
        const int32_t result = int32_t(scene_.images.size());
        scene_.images.push_back(std::move(out));
        imageCache_[key] = result;
        return result;
    }

    // --- Traversal of the default scene ---

    void walkDefaultScene() {
        std::vector<int> roots;
        if (model_.defaultScene >= 0)
            roots = model_.scenes[size_t(model_.defaultScene)].nodes;
        else if (!model_.scenes.empty())
            roots = model_.scenes[0].nodes;
        else
            for (size_t i = 0; i < model_.nodes.size(); ++i)
                if (parents_[i] == -1) roots.push_back(int(i));

        // Depth first, node before children, children in order; an explicit stack, since a
        // chain of nodes can be as deep as the file is long.
        struct Visit {
            int node;
            glm::dmat4 parentWorld;
        };
        std::vector<Visit> stack;
        for (auto it = roots.rbegin(); it != roots.rend(); ++it)
            stack.push_back({*it, glm::dmat4(1.0)});
        while (!stack.empty()) {
            const Visit visit = stack.back();
            stack.pop_back();
            const tg::Node& node = model_.nodes[size_t(visit.node)];
            const glm::dmat4 world = visit.parentWorld * localMatrix(node);
            if (!finite(world))
                fail("node " + std::to_string(visit.node) + " world matrix is not finite");
            visitNode(visit.node, world);
            for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
                stack.push_back({*it, world});
        }
    }

    void visitNode(int index, const glm::dmat4& world) {
        const tg::Node& node = model_.nodes[size_t(index)];
        if (node.mesh >= 0) {
            const bool mirrored = glm::determinant(world) < 0.0;
            const size_t count = model_.meshes[size_t(node.mesh)].primitives.size();
            for (size_t p = 0; p < count; ++p) {
                if (scene_.instanceCount >= kMaxInstances)
                    fail("more than " + std::to_string(kMaxInstances) + " primitive instances");
                const uint32_t instId = scene_.instanceCount++;  // skipped ones consume theirs too
                const int32_t prim = primitiveFor(node.mesh, p);
                if (prim == kSkippedPointsLines)
                    ++skippedPointsLines_;
                else if (prim == kSkippedNoPosition)
                    ++skippedNoPosition_;
                else
                    scene_.draws.push_back(Draw{instId, uint32_t(prim), world, mirrored});
            }
        }
        if (node.camera >= 0) scene_.cameras.push_back(makeCamera(node.camera, world));
        if (const int light = lightIndexOf(node); light >= 0)
            scene_.lights.push_back(makeLight(index, light, world));
    }

    Camera makeCamera(int index, const glm::dmat4& world) const {
        const tg::Camera& c = model_.cameras[size_t(index)];
        Camera out;
        out.name = c.name;
        out.world = world;
        if (c.type == "perspective") {
            out.projection = Projection::Perspective;
            out.yfov = c.perspective.yfov;
            out.znear = c.perspective.znear;
            out.zfar = c.perspective.zfar;  // 0 when absent: infinite
            out.aspectRatio = c.perspective.aspectRatio;
        } else {
            out.projection = Projection::Orthographic;
            out.ymag = c.orthographic.ymag;  // xmag follows from the image (conventions.md)
            out.znear = c.orthographic.znear;
            out.zfar = c.orthographic.zfar;
        }
        return out;
    }

    Light makeLight(int node, int index, const glm::dmat4& world) {
        const tg::Light& l = model_.lights[size_t(index)];
        Light out;
        out.type = l.type == "point"  ? LightType::Point
                   : l.type == "spot" ? LightType::Spot
                                      : LightType::Directional;
        if (l.color.size() == 3) out.color = glm::vec3(l.color[0], l.color[1], l.color[2]);
        out.intensity = float(l.intensity);
        out.range = float(l.range);  // 0 when absent: no range window
        if (out.type == LightType::Spot) {
            out.innerConeAngle = float(l.spot.innerConeAngle);
            out.outerConeAngle = float(l.spot.outerConeAngle);
        }
        out.positionWorld = glm::dvec3(world * glm::dvec4(0.0, 0.0, 0.0, 1.0));
        const glm::dvec3 direction = glm::dvec3(world * glm::dvec4(0.0, 0.0, -1.0, 0.0));
        const double length = glm::length(direction);
        if (length > 0.0 && std::isfinite(length)) {
            out.directionWorld = direction / length;
        } else if (out.type != LightType::Point) {
            warnOnce(
                "light direction",
                "light node " + std::to_string(node) +
                    " has a degenerate transform; its direction defaults to -Z (and any like it)");
        }
        return out;
    }

    // One warning per ignored feature of the file (conventions.md, "ignored" column).
    void addFeatureWarnings() {
        if (skippedPointsLines_ > 0)
            warnOnce(std::to_string(skippedPointsLines_) +
                     " primitive instances in mode 0 (points) are not drawn");
        if (skippedNoPosition_ > 0)
            warnOnce(std::to_string(skippedNoPosition_) +
                     " primitive instances have no POSITION and are not drawn");
        bool alpha = false, normal = false, occlusion = false, morph = false;
        std::set<std::string> extensions(model_.extensionsUsed.begin(),
                                         model_.extensionsUsed.end());
        for (const tg::Material& m : model_.materials) {
            alpha |= m.alphaMode != "OPAQUE";
            normal |= m.normalTexture.index >= 0;
            occlusion |= m.occlusionTexture.index >= 0;
            for (const auto& [name, value] : m.extensions) extensions.insert(name);
        }
        for (const tg::Texture& t : model_.textures)
            for (const auto& [name, value] : t.extensions) extensions.insert(name);
        for (const tg::Mesh& mesh : model_.meshes)
            for (const tg::Primitive& p : mesh.primitives) morph |= !p.targets.empty();
        if (alpha) warnOnce("alphaMode MASK and BLEND are ignored: drawn opaque");
        if (normal) warnOnce("normalTexture is ignored");
        if (occlusion) warnOnce("occlusionTexture is ignored");
        if (!model_.skins.empty())
            warnOnce("skins are ignored: skinned meshes are drawn in bind pose");
        if (morph) warnOnce("morph targets are ignored: the base mesh is drawn");
        if (!model_.animations.empty())
            warnOnce("animations are ignored: the static pose is drawn");
        for (const std::string& name : extensions)
            if (!gltf::isSupportedExtension(name))
                warnOnce("extension " + name + " is not supported; ignored");
    }

    std::string path_, baseDir_;
    FsContext fs_;
    tg::Model model_;
    Scene scene_;
    std::set<std::string> warned_;
    std::vector<std::string> accessorRoles_;            // first use of each accessor, for messages
    std::vector<int> parents_;                          // parent node of each node, -1 for roots
    std::vector<std::vector<int32_t>> primitiveCache_;  // [mesh][primitive] -> Scene::primitives
    std::map<int, int32_t> materialCache_;              // glTF material -> Scene::materials
    // (encoded bytes, their size, sRGB) -> Scene::images
    std::map<std::tuple<const unsigned char*, size_t, bool>, int32_t> imageCache_;
    uint64_t geometryBytes_ = 0, totalImageBytes_ = 0;
    uint32_t skippedPointsLines_ = 0, skippedNoPosition_ = 0;
};

}  // namespace

Scene loadGltf(const std::string& path) {
    Loader loader(path);
    try {
        return loader.run();
    } catch (const LoadError&) {
        throw;
    } catch (const std::bad_alloc&) {
        loader.fail("out of memory");
    } catch (const std::exception& e) {
        loader.fail(std::string("internal error: ") + e.what());
    }
}

}  // namespace tessera::scene
