// SPDX-License-Identifier: Apache-2.0
//
// frame_targets.h — the visibility buffer (the seam between raster, stage 5, and shade,
// stage 6) and the shaded frame targets (HDR colour, Z, optional AOVs).
// Row-major, row 0 at the top. Each bin's pixels are written by one worker thread.
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>
#include <vector>

#include "core/frame_memory.h"
#include "core/types.h"

namespace tessera {

/// Depth key stored in the visibility buffer: larger is nearer. Perspective: 1/w = 1/Z,
/// linear in screen space and finest where it matters (near the eye); orthographic: -Z.
/// Background is -inf, so every fragment beats it.
///
/// The key is a double. Chosen from tests/golden/depth_extremes_test.cpp (issue #4: surfaces
/// 1e-6 of the distance apart at near 1e-3, far 1e6 or infinite, and planes crossing at every
/// gap from 0 up; a disagreement beyond 1e-7 relative is a fault): float 1/w, however it is
/// evaluated, cannot meet 1e-7, because float's spacing is 6e-8 to 1.2e-7 relative, so two
/// keys 1e-7 apart can round to the same float, and stepping a float across a tile adds
/// ulps; it gave 324 faults at 1 m and 1,291 at 1 km on the crossing planes. The double
/// plane, stepped in double across the tile, errs by ~1e-16 and gave 0. It costs 4 bytes a
/// pixel (the VB is 16 a pixel) and a depth test at half the float lanes per instruction.
inline constexpr double kBackgroundDepthKey = -std::numeric_limits<double>::infinity();

/// Per pixel: depth key, instId, primId. Written by raster (or by a ray caster), read by
/// shade, which rebuilds everything else from the ids.
struct VisibilityBuffer {
    int width = 0, height = 0;
    FrameVector<double> depthKey;
    FrameVector<uint32_t> instId;
    FrameVector<uint32_t> primId;
    /// Whether Renderer::render keeps the depth keys here. Shading takes each bin's depth
    /// from the raster scratch and the frame targets carry Z, so a caller that reads only
    /// the targets and the ids (the render and bench commands, peer_compare) turns this
    /// off and the frame writes 28 bytes a pixel, the contract's, instead of 36: a fifth
    /// less memory traffic for an empty frame. Renderer::rasterize keeps them regardless
    /// (depth is its only output besides the ids), and shadeFrame needs them.
    bool keepDepthKey = true;

    void resize(int w, int h, bool withDepthKey = true);  // depthKey empty if !withDepthKey
    void clear();  // background everywhere
    void clear(const RectPx& r);  // background in `r` only (depthKey, if kept, too)
    size_t index(int x, int y) const { return size_t(y) * size_t(width) + size_t(x); }
    bool covered(size_t i) const { return instId[i] != kNoId; }
};

/// What the shading pass writes: the contract's EXR channels.
struct FrameTargets {
    int width = 0, height = 0;
    FrameVector<float> rgba;    // 4 per pixel, linear HDR, A = coverage
    FrameVector<float> z;       // view depth, +inf on background
    FrameVector<float> normal;  // 3 per pixel when requested, else empty
    FrameVector<float> albedo;  // 3 per pixel when requested, else empty

    /// Sizes the targets; contents are undefined until shaded (shadeRect writes them all).
    void resize(int w, int h, bool withNormal, bool withAlbedo);
    /// What shading writes for background pixels, in `r`: colour, N and albedo 0, Z +inf.
    void writeBackground(const RectPx& r);
};

}  // namespace tessera
