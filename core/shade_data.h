// SPDX-License-Identifier: Apache-2.0
//
// shade_data.h — the flat, SIMD-friendly form of a frame's shading inputs, built once per
// frame from FrameGeometry (stage 1) for the per-ISA shading kernel (shade_isa.cpp, stage
// 6): vertex streams as flat arrays of rows indexed by a global vertex number, so that
// any lane can gather any triangle of any draw with one load per row; materials pre-mapped to Blinn-Phong terms;
// lights as plain records. Plain data: no GLM, no std templates in the POD part.
#pragma once

#include <cstddef>
#include <cstdint>

namespace tessera {

/// Per draw: where its vertices, indices and triangles start in the flat arrays, and what
/// its material needs.
struct ShadeDraw {
    uint32_t vertexBase;    // first vertex in the flat vertex arrays
    uint32_t indexBase;     // first index in `indices`
    uint32_t triangleBase;  // first triangle in `facing`
    uint32_t material;      // index into ShadeFrame::materials
    uint32_t flags;         // ShadeDrawFlags
    uint32_t triangleCount; // its triangles (primIds 0 .. triangleCount - 1)
    // The inverse transpose of world's 3x3, column-major, times a power of two that puts
    // its largest entry in [0.5, 1) (the same directions, exactly); zeros where it is not
    // finite. Float is enough then: object normals are scaled alike (ShadeFrame::normal).
    float normalToWorld[9];
};
enum ShadeDrawFlags : uint32_t {
    kDrawMirrored = 1,      // det(world) < 0: the face normal points the other way
    kDrawHasNormals = 2,
    kDrawHasColors = 4,
    kDrawScalarPath = 8,    // shaded by the scalar reference, per lane: a debug view or
                            // shading model (shade_view.h), a line, a 16-bit texture
    kDrawDoubleSided = 16,
    // Every object normal of the draw has length 1 (within 1e-6) and its normal matrix is a
    // rotation times a uniform scale: world normals then share one length, so shading
    // interpolates M n and normalises once, the same direction as normalising each vertex
    // first (to rounding); their rows are stored unscaled. Real assets' normals are unit.
    kDrawUnitNormals = 32,
    // kDrawUnitNormals, and the normal matrix is a positive power of two times the identity
    // (a node with no rotation and a scale of 1 or a power of two: MetalRough's spheres, the
    // Stanford scans): shading uses the object normals as stored. Once normalised they give
    // the turned ones' bits, to the sign of a zero component (kernels_test
    // ObjectNormalsShadeAsTheTurnedOnes); under another uniform scale the turn rounds, and
    // is kept.
    kDrawObjectNormals = 64,
    // The material has textures, all 8-bit: the kernel samples them per lane
    // (ShadeTexturedMaterial) and maps the result per pixel as evaluateMaterial does.
    kDrawTextured = 128,
};

/// The contract's material mapping with base colour factored out, so that COLOR_0 (c)
/// applies per pixel: r_diffuse = diffuse * c, r_ambient = ambient * c,
/// r_specular = specular0 + specular1 * c (= mix(0.04, base * c, metallic)).
struct ShadeMaterial {
    float diffuse[3];
    float ambient[3];
    float specular0, specular1[3];
    float exponent;
    float emitted[3];
};

/// scene::WrapMode's values (static_asserted in shade_data_build.cpp).
enum ShadeWrap : uint32_t { kWrapRepeat = 0, kWrapClampToEdge = 1, kWrapMirroredRepeat = 2 };

/// One texture of a textured material: an 8-bit image read in place (Scene::images), its
/// sampler and KHR_texture_transform's rows: s = (m[0] u + m[1] v) + m[2], t likewise from
/// m[3..5] (glm's mat3 * vec3(u, v, 1), the scalar sampleTexture's order).
struct ShadeTexture {
    const uint8_t* rgba8;   // width * height texels, 4 bytes each, row-major
    const float* rgb;       // small sRGB images: R, G, B decoded (3 floats a texel), or null
    int32_t width, height;  // > 0, width * height < 2^31
    uint32_t wrapS, wrapT;  // ShadeWrap
    uint32_t set;           // 0 = TEXCOORD_0, 1 = TEXCOORD_1
    uint32_t srgb;          // decode R, G, B from sRGB (scene::byteValueTable)
    float uvTransform[6];
    // Emissive images mostly black (shade_data_build.cpp zeroBlocksOf): per block of
    // 2^kZeroBlockShift x 2^kZeroBlockShift texels, row-major, zeroBlocksX blocks a row,
    // nonzero where the block's texels and the ring of texels around it (wrapping at the
    // image's edges) are all zero in R, G and B; a bilinear sample whose texel A lies in
    // such a block reads zeros alone. Null where not built (never a wrong answer, only no
    // shortcut).
    const int32_t* zeroBlocks;
    int32_t zeroBlocksX;
};
constexpr int kZeroBlockShift = 3;
/// How many blocks of zeroBlocks span `texels` texels (ShadeTexture::zeroBlocksX: the width).
constexpr int32_t zeroBlocksAcross(int32_t texels) {
    return (texels + (1 << kZeroBlockShift) - 1) >> kZeroBlockShift;
}

/// A textured material's raw factors (the mapping runs per pixel, after sampling) and its
/// textures, by index into ShadeFrame::textures; -1 where absent (a sample of 1).
struct ShadeTexturedMaterial {
    float baseFactor[3];
    float metallic, roughness;  // the factors, unclamped
    float emitted[3];           // emissive factor * strength
    int32_t baseTexture, metallicRoughnessTexture, emissiveTexture;
    // Which textures sample where the base colour texture does (the same size, uv set,
    // transform and wraps, as in most glTF materials): their texels and weights are the
    // base's, worked out once. kSharedMetallicRoughness, kSharedEmissive.
    uint32_t sharedFootprints;
    // Some texture's image outgrows the caches (kPrefetchedTexelBytes, 4 MiB): the kernels
    // prefetch the texels two rows below each group (shade_isa.cpp prefetchTexelsAt).
    uint32_t prefetchTexels;
};
constexpr uint32_t kSharedMetallicRoughness = 1u, kSharedEmissive = 2u;

struct ShadeLight {
    uint32_t type;          // scene::LightType
    float radiance[3];
    float positionRel[3];   // minus the eye
    float direction[3];     // unit, the way the light travels
    float range;            // 0 = no window
    float cosOuter, cosInner;
};

/// Writes one pixel with the scalar reference (shade.cpp), for lanes on the scalar path.
using ShadeScalarFn = void (*)(const void* context, uint32_t instId, uint32_t primId, int x,
                               int y, float rgb[3], float normal[3], float albedo[3]);

/// Everything the kernel reads. Pointers into ShadeData's vectors (shade_data_build.h).
struct ShadeFrame {
    // A row per global vertex: a vertex's values of one stream are adjacent, so a lane
    // reads one row, not three scattered planes. (As separate planes the 9 values of a
    // vertex sat on 9 cache lines, and the 27 gathers of a group of small triangles were
    // half the shading time of a dense mesh: perf, MetalRoughSpheres.) The clip rows are
    // stage 1's own array (FrameGeometry::clipRows), read in place; eye-relative positions
    // come from them (eyeA/B/C below), one row fewer to miss in cache a vertex. Normals are
    // turned to world space here, per shaded triangle (through ShadeDraw::normalToWorld):
    // stage 1 turning every vertex's was a third of its time, memory-bound, and most of a
    // dense mesh's vertices are on back faces or between pixel centres (the 4M-triangle
    // height field shades 5% of its triangles).
    const float* clip;    // 4 a vertex: x, y, z, w
    float eyeA[3], eyeB[3], eyeC[3];  // FrameGeometry::eyeFromClip: p = x A + y B + z C
    const float* normal;  // 3 a vertex: the OBJECT normal x, y, z, as stored for a draw with
                          // kDrawUnitNormals, else times a power of two that puts its
                          // largest component in [0.5, 1); 0 = unusable; + 1 spare
    const float* color;   // 4 a vertex: r, g, b (COLOR_0, 1 where absent), 1
    const float* uv;      // 4 a vertex: TEXCOORD_0 u, v, TEXCOORD_1 u, v (0 where absent)
    const uint32_t* indices;                         // global vertex numbers, 3 per triangle, + 1 spare
    const uint8_t* facing;                           // per global triangle, a Facing: stage 1's
                                                     // FrameGeometry::facingBytes, read in place
    const ShadeDraw* draws;
    const uint32_t* drawOfInstance;                  // instId -> draw, 0xFFFFFFFF = none
    uint32_t instanceCount;
    const ShadeMaterial* materials;
    const ShadeTexturedMaterial* texturedMaterials;  // by material index, like `materials`
    const ShadeTexture* textures;
    const float* byteSrgb;                           // scene::byteValueTable(true)
    const ShadeLight* lights;
    uint32_t lightCount;
    int width, height;
    bool perspective;
    float forward[3];                                // camera forward, world
    ShadeScalarFn scalarShade;
    const void* scalarContext;
    // What the frame needs ("model only what a scene requires"): the kernel is compiled
    // for each combination and picks the one that skips every stream no draw uses.
    bool anyColors;        // some draw has COLOR_0
    bool anyNormals;       // some draw has NORMAL
    bool anyScalarPath;    // some draw is shaded by the scalar reference
    bool anyTextured;      // some draw samples textures (kDrawTextured; needs `uv`)
    bool anyDoubleSided;   // some draw is double-sided (needs the facing table)
    // Fetch the rows of the groups ahead (shade_isa.cpp): worth its instructions only where
    // one draw's streams outgrow the caches (kShadePrefetchMinBytes).
    bool prefetch;
};

/// The size of the streams shading reads (indices, clip rows and the normal and colour rows
/// it uses), all of a frame's draws together, from which buildShadeData turns prefetching
/// on. Measured on the 2-core EPYC VM (Zen 3, 512 KiB L2 a core, 32 MiB L3), 2 threads,
/// frames alternating with and without it in one run: the Stanford bunny (1.8 MB)
/// 1.05-1.09x and procedural spheres of 100k, 200k and 400k triangles (2.6, 5 and 10 MB)
/// 1.10-1.14x, 1.08-1.11x and 1.01-1.03x slower with it; the 1M-triangle sphere (26 MB)
/// 0.96-0.97x and the dragon (23 MB) 0.91-0.92x faster. MetalRoughSpheresNoTextures' 100
/// spheres (31 MB together, 0.3 MB each): 0.934-0.954x with it on the same EPYC (bench
/// --versus "--shade-prefetch on", 20 frame pairs, 3 runs at 1 thread and 3 at 2, all
/// faster), where on the 2-core AVX-512 Xeon VM (48 MiB L3) they were 0.4-3.5% slower
/// with it (7 runs); the rule was per draw for the Xeon's sake and is per frame since
/// 2026-12-22 for the EPYC's larger gain. The single-mesh scenes are the same either way.
inline constexpr size_t kShadePrefetchMinBytes = size_t(16) << 20;

/// One bin's shading job: VB in, frame targets out, both row-major.
struct ShadeBinJob {
    const ShadeFrame* frame;
    int x0, y0, x1, y1;                // pixel rectangle
    const double* depthKey;
    const uint32_t* instId;
    const uint32_t* primId;
    // Optional: the same ids and keys in the bin's tile-major raster scratch (raster_isa.cpp:
    // 8x8 tiles row by row from (x0, y0), `tilesX` a row, 64 pixels each, row-major inside),
    // still in cache right after raster. Read instead of the VB where set.
    const double* tileDepthKey = nullptr;
    const uint32_t* tileInstId = nullptr;
    const uint32_t* tilePrimId = nullptr;
    int tilesX = 0;
    float* rgba;                       // 4 per pixel
    float* z;
    float* normal;                     // 3 per pixel, or null
    float* albedo;                     // 3 per pixel, or null
};

}  // namespace tessera
