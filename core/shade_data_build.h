// SPDX-License-Identifier: Apache-2.0
//
// shade_data_build.h — builds the flat ShadeFrame (shade_data.h) the shading kernels read,
// once per frame, from the scene and FrameGeometry (stage 1). Main thread drives it; the
// per-draw copies run on the pool. The vertex positions are not copied: the kernel reads
// stage 1's flat arrays in place. Only what the frame needs is copied: colours only for
// draws with COLOR_0, normals only for draws with NORMAL, facing only for double-sided
// materials; and what does not depend on the camera (indices, colours, object normals)
// only on the first frame of a scene.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

#include "core/shade_data.h"
#include "core/shade_view.h"
#include "core/vertex_stage.h"
#include "scene/scene.h"

namespace tessera {

/// Owns the flat arrays that ShadeFrame points into.
// The largest sRGB image decoded to float R, G, B for the kernels (2^22 texels, 48 MiB of
// floats: 2048x2048): an sRGB texel's three bytes otherwise cost three table gathers a
// sample. Decoded at first this was limited to 2^20 texels, so as not to triple the memory
// traffic of the minified 2048x2048 images of the shared DamagedHelmet and Avocado; with
// those images in huge pages and their texels prefetched (shade_isa.cpp), decoding them
// too ran Avocado 0.92x its frame time, DamagedHelmet 0.89x, WaterBottle 0.99x (1080p,
// 2 threads, 7 alternated pairs; 0.88x and 0.94x at 1 thread), for 48 MiB more memory an
// image (DamagedHelmet's peak RSS 121 -> 220 MB). Larger images keep their bytes.
constexpr size_t kDecodedTexelLimit = size_t(1) << 22;

struct ShadeData {
    std::vector<float> color;   // 4 per vertex (ShadeFrame)
    std::vector<float> normal;  // 3 per vertex + 1 (ShadeFrame); clip and eye are FrameGeometry's
    std::vector<float> uv;      // 4 per vertex (ShadeFrame), where some draw is textured
    std::vector<uint8_t> unitNormals;  // per draw: all its normals of length 1 (kDrawUnitNormals)
    std::vector<uint32_t> indices;
    std::vector<ShadeDraw> draws;
    // The scene's materials and glTF's default one as the kernels shade them: specialised,
    // with their uniform textures folded (scene::withUniformTexturesFolded). By material.
    std::vector<scene::Material> shadedMaterials;
    std::vector<ShadeMaterial> materials;
    std::vector<ShadeTexturedMaterial> texturedMaterials;  // one per entry of `materials`
    std::vector<ShadeTexture> textures;
    // sRGB images of at most decodedTexelLimit texels decoded once to float R, G, B
    // (ShadeTexture::rgb), by image; empty where not decoded. A test lowers the limit to
    // shade the images' bytes through the table (larger images take that path).
    size_t decodedTexelLimit = kDecodedTexelLimit;
    std::vector<scene::LargeArray<float>> decodedRgb;  // huge pages from 4 MiB
    // Emissive images' ShadeTexture::zeroBlocks, by image, once each (empty: no shortcut).
    std::vector<std::optional<std::vector<int32_t>>> zeroBlocks;
    // Whose shaded materials, textures, textured materials and decodedRgb, specialised or not.
    const scene::Scene* texturesFor = nullptr;
    bool texturesSpecialised = false;
    std::vector<ShadeLight> lights;
    struct ScalarContext {
        const scene::Scene* scene;
        const FrameGeometry* geometry;
        ShadeOptions shading;
    } scalarContext{};
    ShadeFrame frame{};
    // The scene whose camera-independent streams (indices, colours, normals, uvs) are already
    // copied, and with which specialisation. A Renderer's scene is immutable for its lifetime.
    const scene::Scene* staticFor = nullptr;
    bool staticColors = false, staticNormals = false, staticUv = false;
};

/// Fills `data` for this frame. `data.frame` points into `data` and into `geometry` (its
/// vertex streams, read in place) afterwards: don't copy it, and keep `geometry` alive.
/// `specialise` = false sets every any* flag (the generic kernel), to measure what the
/// specialisation saves. `prefetch` forces ShadeFrame::prefetch on or off (else it is on
/// where the streams reach kShadePrefetchMinBytes). `shading` other than the default (a
/// debug view, Gouraud, affine weights: shade_view.h) puts every draw on the scalar path.
void buildShadeData(const scene::Scene& scene, const FrameGeometry& geometry, ShadeData& data,
                    bool specialise = true, std::optional<bool> prefetch = std::nullopt,
                    const ShadeOptions& shading = {});

}  // namespace tessera
