// SPDX-License-Identifier: Apache-2.0
//
// shade.h — stage 6 of 6. Deferred Blinn-Phong from the visibility buffer: for each
// covered pixel, the shared perspective-correct barycentrics (barycentrics.h) from the
// ids and the pixel centre, the attributes the material uses, the material mapping and
// every light. In: VisibilityBuffer (from raster or the Embree reference), FrameGeometry.
// Out: FrameTargets. Raster calls it per bin right after rasterizing that bin.
#pragma once

#include <cstdint>

#include <glm/glm.hpp>

#include "core/frame_targets.h"
#include "core/kernels.h"
#include "core/raster.h"
#include "core/shade_view.h"
#include "core/vertex_stage.h"
#include "scene/scene.h"

namespace tessera {

/// One shaded pixel: colour and the optional layers.
struct ShadedSample {
    glm::vec3 rgb{0.0f};
    glm::vec3 normal{0.0f};  // world-space unit shading normal (after the back-face flip)
    glm::vec3 albedo{0.0f};  // r_diffuse
};

/// Shades the surface of triangle `primId` of instance `instId` seen through the centre of
/// pixel (x, y). The same function serves every backend. Any thread. `options` picks a
/// debug view or shading model (shade_view.h); the default is the contract's colour.
ShadedSample shadeSample(const scene::Scene& scene, const FrameGeometry& geometry,
                         uint32_t instId, uint32_t primId, int x, int y, const ShadeOptions& options = {});

/// View depth Z from a visibility-buffer depth key (+inf for background).
float depthFromKey(double depthKey, bool perspective);
/// Depth key from a view depth Z (what a ray caster stores).
double keyFromDepth(float z, bool perspective);

/// Shades the pixels of `rect` from `vb` into `targets` with the kernel table's shading
/// kernel (shade_isa.cpp) over the frame's flat shading data. Called per worker thread on
/// its own bin (or any disjoint rectangles).
/// `tiles`: the raster scratch the bin `rect` was just rasterized into (raster.h), read
/// instead of `vb` while it is still in cache; its ids and keys are the VB's.
void shadeRectKernel(const KernelTable& kernels, const ShadeFrame& frame, const VisibilityBuffer& vb,
                     const RectPx& rect, FrameTargets& targets, const RasterScratch* tiles = nullptr);

/// The scalar reference of the same pass, pixel by pixel through shadeSample (double
/// barycentrics): the oracle that tests compare the kernels with.
void shadeRect(const scene::Scene& scene, const FrameGeometry& geometry,
               const VisibilityBuffer& vb, const RectPx& rect, FrameTargets& targets,
               const ShadeOptions& options = {});

}  // namespace tessera
