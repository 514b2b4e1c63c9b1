// SPDX-License-Identifier: Apache-2.0
//
// scene.h — the flat render scene: plain data, GLM only, no file formats.
// Filled once by gltf_loader.cpp or procedural.cpp (main thread); read by every stage of
// core/ and by the Embree reference in tools/. Nothing here changes during a frame.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/large_array.h"

namespace tessera::scene {

inline constexpr uint32_t kInvalidId = 0xFFFFFFFFu;  // background instId / primId

/// One mesh primitive after expansion to a triangle list (strips and fans unrolled in
/// glTF's order, see conventions.md "Triangles"). Attribute arrays are empty when the
/// file has no such attribute; otherwise they have positions.size() entries.
struct Primitive {
    std::vector<glm::vec3> positions;  // object space
    std::vector<glm::vec3> normals;    // object space, as stored (not normalised)
    std::vector<glm::vec2> uv0;        // TEXCOORD_0
    std::vector<glm::vec2> uv1;        // TEXCOORD_1
    std::vector<glm::vec4> colors;     // COLOR_0, linear RGBA (RGB files get A = 1)
    std::vector<uint32_t> indices;     // 3 per triangle; triangle i is primId i
    int32_t material = -1;             // index into Scene::materials, -1 = glTF default
    // A line primitive (glTF modes 1-3) when > 0: segment k is drawn as the lecture notes'
    // line quad of CameraSetup::lineWidth pixels, vertices 4k, 4k + 1 at its first end and
    // 4k + 2, 4k + 3 at its second (each a copy of that end's attributes, no normals) and
    // triangles 2k = (4k, 4k+1, 4k+2), 2k + 1 = (4k, 4k+2, 4k+3). Stage 1 moves the corners
    // apart in window space every frame (vertex_stage.h lineQuadCorners); primId 2k or
    // 2k + 1 is segment k.
    uint32_t lineSegments = 0;

    uint32_t triangleCount() const { return uint32_t(indices.size() / 3); }
};

/// A drawn (node, primitive) pair. instId is its index in depth-first traversal of the
/// default scene, counting every primitive of every mode (conventions.md), so draws that
/// are skipped (points, lines, no POSITION) leave gaps in the sequence of instIds.
struct Draw {
    uint32_t instId = 0;
    uint32_t primitive = 0;     // index into Scene::primitives (shared between instances)
    glm::dmat4 world{1.0};      // object -> world, double precision
    bool mirrored = false;      // det(world) < 0: glTF reverses the winding
};

enum class WrapMode : uint8_t { Repeat, ClampToEdge, MirroredRepeat };

/// Decoded texture image, RGBA, row 0 at the top (glTF's uv (0,0) corner). texel() gives
/// a texel as linear float RGBA: colour textures (base colour, emissive) decoded from sRGB,
/// data textures (metallic-roughness) as stored, scaled to [0, 1]; alpha always linear.
/// 8-bit files (nearly all) keep their bytes, 4 a texel, turned into float per read
/// through a 256-entry table (material.cpp): a quarter of the memory of float texels, the
/// same values bit for bit. 16-bit files are decoded to float at load time.
struct Image {
    int width = 0;
    int height = 0;
    bool srgb = false;              // colour texture: rgba8's R, G, B are sRGB-encoded
    LargeArray<uint8_t> rgba8;      // 8-bit files: width * height * 4, row-major (huge pages)
    std::vector<glm::vec4> texels;  // 16-bit files: width * height, row-major, linear

    size_t texelCount() const { return size_t(width) * size_t(height); }
    glm::vec4 texel(size_t i) const;  // i < texelCount(); material.cpp
};

/// A material's reference to a texture: which decoded image, how to wrap, which uv set,
/// and KHR_texture_transform folded into a 3x3 affine matrix (identity when absent).
struct TextureRef {
    int32_t image = -1;  // index into Scene::images, -1 = no texture
    WrapMode wrapS = WrapMode::Repeat;
    WrapMode wrapT = WrapMode::Repeat;
    uint8_t texCoord = 0;     // 0 = TEXCOORD_0, 1 = TEXCOORD_1
    glm::mat3 uvTransform{1.0f};

    bool present() const { return image >= 0; }
};

/// glTF metallic-roughness material, reduced to what the contract's mapping uses.
struct Material {
    std::string name;
    glm::vec4 baseColorFactor{1.0f};
    TextureRef baseColorTexture;           // sRGB-decoded image
    float metallicFactor = 1.0f;
    float roughnessFactor = 1.0f;
    TextureRef metallicRoughnessTexture;   // linear image: B = metallic, G = roughness
    glm::vec3 emissiveFactor{0.0f};
    TextureRef emissiveTexture;            // sRGB-decoded image
    float emissiveStrength = 1.0f;         // KHR_materials_emissive_strength
    bool doubleSided = false;
};

enum class LightType : uint8_t { Directional, Point, Spot };

/// KHR_lights_punctual light placed by its node, in world space.
struct Light {
    LightType type = LightType::Directional;
    glm::vec3 color{1.0f};
    float intensity = 1.0f;
    float range = 0.0f;             // 0 = no range window
    float innerConeAngle = 0.0f;    // radians
    float outerConeAngle = 0.785398163f;
    glm::dvec3 positionWorld{0.0};
    glm::dvec3 directionWorld{0.0, 0.0, -1.0};  // unit; the way the light travels (node -Z)
};

enum class Projection : uint8_t { Perspective, Orthographic };

/// A glTF camera instanced by a node of the default scene, in traversal order.
struct Camera {
    std::string name;
    Projection projection = Projection::Perspective;
    double yfov = 0.785398163;  // radians, perspective
    double ymag = 1.0;          // orthographic half height
    double znear = 0.1;
    double zfar = 0.0;          // 0 = infinite (perspective only)
    double aspectRatio = 0.0;   // as in the file (0 = absent); the image's always wins
    glm::dmat4 world{1.0};      // camera node's world matrix
};

/// The whole render scene.
struct Scene {
    std::string sourcePath;     // file it came from, or "builtin:<name>"
    std::vector<Primitive> primitives;
    std::vector<Draw> draws;    // in instId order
    std::vector<Material> materials;
    std::vector<Image> images;
    std::vector<Light> lights;
    std::vector<Camera> cameras;
    uint32_t instanceCount = 0; // instIds handed out (draws plus skipped primitives)
    std::vector<std::string> warnings;  // one per ignored feature, for the user

    /// Material of a draw, or the glTF default material when it has none.
    const Material& materialOf(const Draw& draw) const {
        static const Material kDefault{};
        const int32_t m = primitives[draw.primitive].material;
        return m >= 0 ? materials[size_t(m)] : kDefault;
    }
    uint64_t triangleCount() const {
        uint64_t n = 0;
        for (const Draw& d : draws) n += primitives[d.primitive].triangleCount();
        return n;
    }
};

}  // namespace tessera::scene
