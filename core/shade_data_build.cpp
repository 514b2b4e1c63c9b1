// SPDX-License-Identifier: Apache-2.0
//
// shade_data_build.cpp — flattens one frame's shading inputs (shade_data_build.h).
#include "core/shade_data_build.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>

#include "core/scheduler.h"

#include "core/shade.h"
#include "scene/material.h"

namespace tessera {

namespace {

void scalarShade(const void* context, uint32_t instId, uint32_t primId, int x, int y, float rgb[3],
                 float normal[3], float albedo[3]) {
    const auto* c = static_cast<const ShadeData::ScalarContext*>(context);
    const ShadedSample s = shadeSample(*c->scene, *c->geometry, instId, primId, x, y, c->shading);
    for (int k = 0; k < 3; ++k) {
        rgb[k] = s.rgb[k];
        normal[k] = s.normal[k];
        albedo[k] = s.albedo[k];
    }
}

bool textured(const scene::Material& m) {
    return m.baseColorTexture.present() || m.metallicRoughnessTexture.present() || m.emissiveTexture.present();
}

static_assert(uint32_t(scene::WrapMode::Repeat) == kWrapRepeat &&
              uint32_t(scene::WrapMode::ClampToEdge) == kWrapClampToEdge &&
              uint32_t(scene::WrapMode::MirroredRepeat) == kWrapMirroredRepeat);

// Whether the kernel's vector sampling reads every texture of m: 8-bit images (16-bit
// ones keep float texels) whose texel numbers, and the wraps' periods, fit its int32
// lanes. Else the scalar path.
bool vectorSampled(const scene::Scene& scene, const scene::Material& m) {
    for (const scene::TextureRef* ref : {&m.baseColorTexture, &m.metallicRoughnessTexture, &m.emissiveTexture}) {
        const scene::Image* image = scene::sampledImage(scene, *ref);
        if (image && (image->rgba8.size() != 4 * image->texelCount() || image->texelCount() >= (size_t(1) << 31) ||
                      image->width >= (1 << 29) || image->height >= (1 << 29)))
            return false;
    }
    return true;
}

// Image `index` decoded for ShadeTexture::rgb: scene::byteValueTable(true)'s value of each
// R, G and B byte, and two floats after the last texel (the kernels' row loads read 8
// floats from a texel pair's first, 4 from a texel).
const float* decodedRgb(const scene::Image& image, size_t index, std::vector<scene::LargeArray<float>>& decoded) {
    scene::LargeArray<float>& rgb = decoded[index];
    if (rgb.empty()) {
        const float* table = scene::byteValueTable(true);
        const size_t n = image.texelCount();
        rgb.resize(3 * n + 2, 0.0f);
        for (size_t i = 0; i < n; ++i)
            for (size_t c = 0; c < 3; ++c) rgb[3 * i + c] = table[image.rgba8[4 * i + c]];
    }
    return rgb.data();
}

// ShadeTexture::zeroBlocks of an 8-bit image: 1 for a block of 8x8 texels whose texels
// and the ring of texels around it (wrapping at the edges, which covers every wrap mode's
// neighbours) are all zero in R, G and B, else 0. Empty, so no shortcut, where under a
// quarter of the blocks are zero: then the kernels' test would cost more groups than it
// saves. Two passes: each block's own texels, then the ring of the blocks still zero.
std::vector<int32_t> zeroBlocksOf(const scene::Image& image) {
    const int w = image.width, h = image.height, size = 1 << kZeroBlockShift;
    const int blocksX = zeroBlocksAcross(w), blocksY = zeroBlocksAcross(h);
    if (w <= 0 || h <= 0 || image.rgba8.size() < 4 * image.texelCount()) return {};
    const uint8_t* texels = image.rgba8.data();
    const auto black = [&](int x, int y) {
        x = x < 0 ? x + w : x >= w ? x - w : x;
        y = y < 0 ? y + h : y >= h ? y - h : y;
        const uint8_t* t = texels + 4 * (size_t(y) * size_t(w) + size_t(x));
        return (t[0] | t[1] | t[2]) == 0;
    };
    std::vector<int32_t> blocks(size_t(blocksX) * size_t(blocksY), 1);
    for (int y = 0; y < h; ++y) {
        const uint8_t* row = texels + 4 * size_t(y) * size_t(w);
        int32_t* blockRow = blocks.data() + size_t(y >> kZeroBlockShift) * size_t(blocksX);
        for (int x = 0; x < w; ++x)
            if (row[4 * x] | row[4 * x + 1] | row[4 * x + 2]) blockRow[x >> kZeroBlockShift] = 0;
    }
    size_t zero = 0;
    for (int by = 0; by < blocksY; ++by)
        for (int bx = 0; bx < blocksX; ++bx) {
            int32_t& b = blocks[size_t(by) * size_t(blocksX) + size_t(bx)];
            if (!b) continue;
            const int x0 = bx * size, y0 = by * size, x1 = std::min(x0 + size, w), y1 = std::min(y0 + size, h);
            for (int x = x0 - 1; x <= x1 && b; ++x) b = black(x, y0 - 1) && black(x, y1);
            for (int y = y0; y < y1 && b; ++y) b = black(x0 - 1, y) && black(x1, y);
            zero += size_t(b);
        }
    if (zero * 4 < blocks.size()) blocks.clear();
    return blocks;
}

// The smallest image whose texels the kernels prefetch (ShadeTexturedMaterial::
// prefetchTexels): 4 MiB, a few cores' L2 caches. Smaller images stay in the caches, where
// the prefetches are work for nothing: at a line of 1 MiB the shared BoxTextured (256x256)
// ran 1.13x its frame time with them and TextureCoordinateTest 1.11x (the ninth stop), and
// the Cube's and Duck's 512x512 images (3 MiB decoded), prefetched then, ran 0.954x and
// 0.964-0.985x without (2 threads; 0.930x and 0.944x at 1 thread; the prefetch was a fifth of
// the Cube's textured groups' samples). Suzanne's 12 MiB is within the noise either way
// (0.986 / 1.036 at 16 MiB); the 48 MiB of a decoded 2048x2048 image gain from it:
// WaterBottle 0.767x, Avocado 0.886x, DamagedHelmet 0.916x (performance_log.md).
constexpr size_t kPrefetchedTexelBytes = size_t(1) << 22;

// A textured material's factors and textures for the kernel, its textures appended.
ShadeTexturedMaterial texturedMaterial(const scene::Scene& scene, const scene::Material& m,
                                       std::vector<ShadeTexture>& textures,
                                       std::vector<scene::LargeArray<float>>& decoded, size_t decodedTexelLimit,
                                       std::vector<std::optional<std::vector<int32_t>>>& zeroBlocks) {
    ShadeTexturedMaterial t{};
    for (int k = 0; k < 3; ++k) {
        t.baseFactor[k] = m.baseColorFactor[k];
        t.emitted[k] = m.emissiveFactor[k] * m.emissiveStrength;  // material.cpp's product
    }
    t.metallic = m.metallicFactor;
    t.roughness = m.roughnessFactor;
    const auto add = [&](const scene::TextureRef& ref, bool emissive) {
        const scene::Image* image = scene::sampledImage(scene, ref);
        if (!image || image->rgba8.empty()) return int32_t(-1);
        ShadeTexture x{};
        x.rgba8 = image->rgba8.data();
        x.width = image->width;
        x.height = image->height;
        x.wrapS = uint32_t(ref.wrapS);
        x.wrapT = uint32_t(ref.wrapT);
        x.set = ref.texCoord ? 1u : 0u;
        x.srgb = image->srgb ? 1u : 0u;
        x.rgb = image->srgb && image->texelCount() <= decodedTexelLimit ? decodedRgb(*image, size_t(ref.image), decoded)
                                                                         : nullptr;
        if (image->texelCount() * (x.rgb ? 12 : 4) >= kPrefetchedTexelBytes) t.prefetchTexels = 1u;
        if (emissive) {  // once an image
            std::optional<std::vector<int32_t>>& blocks = zeroBlocks[size_t(ref.image)];
            if (!blocks) blocks = zeroBlocksOf(*image);
            x.zeroBlocks = blocks->empty() ? nullptr : blocks->data();
            x.zeroBlocksX = zeroBlocksAcross(image->width);
        }
        for (int r = 0; r < 2; ++r)
            for (int c = 0; c < 3; ++c) x.uvTransform[3 * r + c] = ref.uvTransform[c][r];
        textures.push_back(x);
        return int32_t(textures.size() - 1);
    };
    t.baseTexture = add(m.baseColorTexture, false);
    t.metallicRoughnessTexture = add(m.metallicRoughnessTexture, false);
    t.emissiveTexture = add(m.emissiveTexture, true);
    // Shared footprints: shade_isa.cpp's footprintOf depend on these fields alone.
    const auto sameFootprint = [&](int32_t other) {
        if (t.baseTexture < 0 || other < 0) return false;
        const ShadeTexture &a = textures[size_t(t.baseTexture)], &b = textures[size_t(other)];
        return a.width == b.width && a.height == b.height && a.wrapS == b.wrapS && a.wrapT == b.wrapT &&
               a.set == b.set && std::equal(a.uvTransform, a.uvTransform + 6, b.uvTransform);
    };
    t.sharedFootprints = (sameFootprint(t.metallicRoughnessTexture) ? kSharedMetallicRoughness : 0u) |
                         (sameFootprint(t.emissiveTexture) ? kSharedEmissive : 0u);
    return t;
}

// The contract's mapping with the base colour factored out (shade_data.h).
ShadeMaterial flatMaterial(const scene::Material& m) {
    const float metallic = std::clamp(m.metallicFactor, 0.0f, 1.0f);
    const float roughness = std::clamp(m.roughnessFactor, 0.0f, 1.0f);
    ShadeMaterial f{};
    for (int k = 0; k < 3; ++k) {
        const float base = m.baseColorFactor[k];
        f.diffuse[k] = base * (1.0f - metallic);
        f.ambient[k] = base;
        f.specular1[k] = metallic * base;
        f.emitted[k] = m.emissiveFactor[k] * m.emissiveStrength;
    }
    f.specular0 = 0.04f * (1.0f - metallic);
    f.exponent = scene::specularExponent(roughness);
    return f;
}

// Whether the frame's shading reads normals: some draw has them, or the kernel is generic.
bool anyNormalsIn(const scene::Scene& scene, bool specialise) {
    if (!specialise) return true;
    for (const scene::Draw& d : scene.draws)
        if (!scene.primitives[d.primitive].normals.empty()) return true;
    return false;
}

// x times 2^-e, where 2^(e-1) <= the largest |x[i]| < 2^e: exact (a power of two), the same
// direction with its largest component in [0.5, 1), so float math on it neither under- nor
// overflows. All zeros where some x[i] is not finite or all are 0 (unusable).
template <int kN, class T>
void scaleToUnitRange(const T* x, float* out) {
    double largest = 0.0;
    bool finite = true;
    for (int i = 0; i < kN; ++i) {
        finite = finite && std::isfinite(double(x[i]));
        largest = std::max(largest, std::abs(double(x[i])));
    }
    int e = 0;
    if (finite && largest > 0.0) std::frexp(largest, &e);
    for (int i = 0; i < kN; ++i) out[i] = finite && largest > 0.0 ? float(std::ldexp(double(x[i]), -e)) : 0.0f;
}

// Whether every normal has length 1 within 1e-6 (in double).
bool allUnit(const std::vector<glm::vec3>& normals) {
    for (const glm::vec3& n : normals)
        if (!(std::abs(glm::length(glm::dvec3(n)) - 1.0) <= 1e-6)) return false;
    return !normals.empty();
}

// Whether m is a rotation (or reflection) times a uniform scale: m^T m = s^2 I within 1e-6.
bool similarity(const glm::dmat3& m) {
    const glm::dmat3 g = glm::transpose(m) * m;
    const double s2 = (g[0][0] + g[1][1] + g[2][2]) / 3.0;
    if (!(s2 > 0.0) || !std::isfinite(s2)) return false;
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            if (!(std::abs(g[c][r] - (c == r ? s2 : 0.0)) <= 1e-6 * s2)) return false;
    return true;
}

// Whether the column-major 3x3 m, scaled by scaleToUnitRange, is 0.5 I exactly: the exact
// matrix a positive power of two times I, whose turn only scales a normal exactly. (3 I
// would scale to 0.75 I and round.)
bool halfIdentity(const float m[9]) {
    for (int c = 0; c < 3; ++c)
        for (int r = 0; r < 3; ++r)
            if (m[3 * c + r] != (c == r ? 0.5f : 0.0f)) return false;
    return true;
}

}  // namespace

void buildShadeData(const scene::Scene& scene, const FrameGeometry& g, ShadeData& data, bool specialise,
                    std::optional<bool> prefetch, const ShadeOptions& shading) {
    const size_t drawCount = scene.draws.size();
    data.draws.resize(drawCount);
    // The materials as shaded, the textures, textured materials and decoded images depend
    // on the scene alone: built once for the Renderer's (immutable) scene, not every frame.
    // Specialised, a texture of one value everywhere is its factor (material.h
    // withUniformTexturesFolded): the shared Cube's 512x512 metallic-roughness image is
    // one texel repeated, which the kernel sampled in every pixel.
    if (data.texturesFor != &scene || data.texturesSpecialised != specialise) {
        data.shadedMaterials.clear();
        for (const scene::Material& m : scene.materials)
            data.shadedMaterials.push_back(specialise ? scene::withUniformTexturesFolded(scene, m) : m);
        data.shadedMaterials.push_back(scene::Material{});  // glTF's default material
        data.textures.clear();
        data.texturedMaterials.clear();
        data.texturedMaterials.reserve(data.shadedMaterials.size());
        data.decodedRgb.assign(scene.images.size(), {});
        data.zeroBlocks.assign(scene.images.size(), std::nullopt);
        for (const scene::Material& m : data.shadedMaterials)
            data.texturedMaterials.push_back(
                texturedMaterial(scene, m, data.textures, data.decodedRgb, data.decodedTexelLimit, data.zeroBlocks));
        data.texturesFor = &scene;
        data.texturesSpecialised = specialise;
    }
    data.materials.clear();
    data.materials.reserve(data.shadedMaterials.size());
    for (const scene::Material& m : data.shadedMaterials) data.materials.push_back(flatMaterial(m));
    const uint32_t defaultMaterial = uint32_t(scene.materials.size());

    // Global vertex numbers: stage 1's flat layout (FrameGeometry::vertexBase).
    size_t vertices = 0, indices = 0;
    uint32_t allFlags = 0;
    for (size_t d = 0; d < drawCount; ++d) {
        const scene::Draw& draw = scene.draws[d];
        const scene::Primitive& prim = scene.primitives[draw.primitive];
        ShadeDraw& sd = data.draws[d];
        sd.material = prim.material >= 0 ? uint32_t(prim.material) : defaultMaterial;
        const scene::Material& mat = data.shadedMaterials[sd.material];
        sd.vertexBase = g.vertexBase[d];
        sd.indexBase = uint32_t(indices);
        sd.triangleBase = g.triangleBase[d];  // stage 1's facing table, read in place
        sd.triangleCount = uint32_t(prim.triangleCount());
        sd.flags = (draw.mirrored ? kDrawMirrored : 0u) | (prim.normals.empty() ? 0u : kDrawHasNormals) |
                   (prim.colors.empty() ? 0u : kDrawHasColors) | (textured(mat) ? (vectorSampled(scene, mat) ? kDrawTextured : kDrawScalarPath) : 0u) |
                   (mat.doubleSided ? kDrawDoubleSided : 0u);
        // The views and models other than the contract's are the scalar reference's alone
        // (shade_view.h): for looking at the pipeline, not for speed.
        // Line primitives (unlit, scene.h) likewise: the kernel lights every lane it shades.
        if (!shading.isDefault() || prim.lineSegments) sd.flags |= kDrawScalarPath;
        allFlags |= sd.flags;
        scaleToUnitRange<9>(&g.draws[d].normalToWorldExact[0][0], sd.normalToWorld);
        vertices += prim.positions.size();
        indices += prim.indices.size();
    }
    const bool anyNormals = anyNormalsIn(scene, specialise);
    const bool anyColors = !specialise || (allFlags & kDrawHasColors);
    const bool anyDoubleSided = !specialise || (allFlags & kDrawDoubleSided);
    const bool anyTextured = !specialise || (allFlags & kDrawTextured);
    const bool copyStatic = data.staticFor != &scene || data.staticColors != anyColors ||
                            data.staticNormals != anyNormals || data.staticUv != anyTextured;
    if (copyStatic) {
        data.unitNormals.assign(drawCount, 0);
        parallelFor(size_t(0), drawCount, [&](size_t d) {
            data.unitNormals[d] = allUnit(scene.primitives[scene.draws[d].primitive].normals);
        });
    }
    for (size_t d = 0; d < drawCount; ++d) {
        if (!data.unitNormals[d] || !similarity(g.draws[d].normalToWorldExact)) continue;
        data.draws[d].flags |= kDrawUnitNormals;
        if (halfIdentity(data.draws[d].normalToWorld)) data.draws[d].flags |= kDrawObjectNormals;
    }
    // Streams no draw uses stay one row long (masked lanes gather row 0).
    if (copyStatic) {
        data.color.assign(anyColors ? 4 * std::max<size_t>(vertices, 1) : 4, 1.0f);
        data.uv.assign(anyTextured ? 4 * std::max<size_t>(vertices, 1) : 4, 0.0f);
        data.normal.assign(anyNormals ? 3 * std::max<size_t>(vertices, 1) + 1 : 4, 0.0f);
        data.indices.resize(indices + 1);  // the spare entry the kernel's row loads read
    }

    // Colours and object normals (the vertex streams copied; first frame only), in ranges of
    // each draw's vertices, so that one big mesh copies on every worker.
    constexpr size_t kRange = 65536;
    struct Range {
        size_t draw, begin, end;
    };
    std::vector<Range> ranges;
    for (size_t d = 0; d < drawCount && (anyColors || anyNormals || anyTextured) && copyStatic; ++d) {
        const size_t n = scene.primitives[scene.draws[d].primitive].positions.size();
        for (size_t b = 0; b < n; b += kRange) ranges.push_back({d, b, std::min(n, b + kRange)});
    }
    parallelFor(size_t(0), ranges.size(), [&](size_t r) {
        const size_t d = ranges[r].draw, i0 = ranges[r].begin, i1 = ranges[r].end;
        const scene::Primitive& prim = scene.primitives[scene.draws[d].primitive];
        const ShadeDraw& sd = data.draws[d];
        for (size_t i = i0; i < i1 && anyColors; ++i) {
            const bool hasC = i < prim.colors.size();
            const size_t o = 4 * (sd.vertexBase + i);
            data.color[o] = hasC ? prim.colors[i].r : 1.0f;
            data.color[o + 1] = hasC ? prim.colors[i].g : 1.0f;
            data.color[o + 2] = hasC ? prim.colors[i].b : 1.0f;
        }
        for (size_t i = i0; i < i1 && anyTextured; ++i) {
            float* out = &data.uv[4 * (sd.vertexBase + i)];
            if (i < prim.uv0.size()) out[0] = prim.uv0[i].x, out[1] = prim.uv0[i].y;
            if (i < prim.uv1.size()) out[2] = prim.uv1[i].x, out[3] = prim.uv1[i].y;
        }
        // Vertices past the primitive's normals keep their zeros (unusable).
        // Unit normals unscaled: per-vertex powers of two would give them different lengths.
        for (size_t i = i0; i < std::min(i1, prim.normals.size()) && anyNormals; ++i) {
            float* out = &data.normal[3 * (sd.vertexBase + i)];
            if (data.unitNormals[d])
                for (int k = 0; k < 3; ++k) out[k] = prim.normals[i][k];
            else
                scaleToUnitRange<3>(&prim.normals[i].x, out);
        }
    });
    // Triangles: indices (first frame only). Their facing the kernel reads from stage 1's
    // table (it was copied here to int32 entries each frame: 4 MB and 1.4% of the frame on
    // MetalRoughSpheresNoTextures, perf).
    if (copyStatic) {
        std::vector<Range> triangleRanges;
        for (size_t d = 0; d < drawCount; ++d) {
            const size_t n = scene.primitives[scene.draws[d].primitive].triangleCount();
            for (size_t b = 0; b < n; b += kRange) triangleRanges.push_back({d, b, std::min(n, b + kRange)});
        }
        parallelFor(size_t(0), triangleRanges.size(), [&](size_t r) {
            const size_t d = triangleRanges[r].draw, t0 = triangleRanges[r].begin, t1 = triangleRanges[r].end;
            const scene::Primitive& prim = scene.primitives[scene.draws[d].primitive];
            const ShadeDraw& sd = data.draws[d];
            std::copy(prim.indices.begin() + ptrdiff_t(t0 * 3), prim.indices.begin() + ptrdiff_t(t1 * 3),
                      data.indices.begin() + ptrdiff_t(sd.indexBase + t0 * 3));
        });
    }
    data.staticFor = &scene;
    data.staticColors = anyColors;
    data.staticNormals = anyNormals;
    data.staticUv = anyTextured;

    data.lights.clear();
    for (const FrameLight& l : g.lights) {
        ShadeLight s{};
        s.type = uint32_t(l.type);
        for (int k = 0; k < 3; ++k) {
            s.radiance[k] = l.radiance[k];
            s.positionRel[k] = l.positionRel[k];
            s.direction[k] = l.direction[k];
        }
        s.range = l.range;
        s.cosOuter = l.cosOuter;
        s.cosInner = l.cosInner;
        data.lights.push_back(s);
    }
    data.scalarContext = {&scene, &g, shading};

    ShadeFrame& f = data.frame;
    f.clip = &g.clipRows.data()->x;
    for (int k = 0; k < 3; ++k) {
        f.eyeA[k] = g.eyeFromClip.a[k];
        f.eyeB[k] = g.eyeFromClip.b[k];
        f.eyeC[k] = g.eyeFromClip.c[k];
    }
    f.normal = data.normal.data();
    f.color = data.color.data();
    f.uv = data.uv.data();
    f.indices = data.indices.data();
    f.facing = g.facingBytes.data();
    f.draws = data.draws.data();
    f.drawOfInstance = g.drawOfInstance.data();
    f.instanceCount = uint32_t(g.drawOfInstance.size());
    f.materials = data.materials.data();
    f.texturedMaterials = data.texturedMaterials.data();
    f.textures = data.textures.data();
    f.byteSrgb = scene::byteValueTable(true);
    f.lights = data.lights.data();
    f.lightCount = uint32_t(data.lights.size());
    f.width = g.camera.width;
    f.height = g.camera.height;
    f.perspective = g.camera.projection == scene::Projection::Perspective;
    for (int k = 0; k < 3; ++k) f.forward[k] = g.forward[k];
    f.scalarShade = &scalarShade;
    f.scalarContext = &data.scalarContext;
    f.anyColors = anyColors;
    f.anyNormals = anyNormals;
    f.anyScalarPath = !specialise || (allFlags & kDrawScalarPath);
    f.anyDoubleSided = anyDoubleSided;
    f.anyTextured = anyTextured;
    // The frame's streams, all draws together: many small draws (MetalRoughSpheres' 100
    // spheres, 0.3 MB each) miss in cache as one big one does, once together they outgrow
    // it (shade_data.h has the numbers of both rules).
    size_t frameStreamBytes = 0;
    for (size_t d = 0; d < drawCount; ++d) {
        const scene::Primitive& prim = scene.primitives[scene.draws[d].primitive];
        frameStreamBytes += sizeof(uint32_t) * prim.indices.size() +
                            prim.positions.size() * sizeof(float) * (4 + (anyNormals ? 3 : 0) + (anyColors ? 4 : 0));
    }
    f.prefetch = prefetch.value_or(frameStreamBytes >= kShadePrefetchMinBytes);
}

}  // namespace tessera
