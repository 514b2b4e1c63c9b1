// SPDX-License-Identifier: Apache-2.0
//
// types.h — constants and small value types shared by every stage of core/: tile and bin
// sizes, sub-pixel precision, the guard band, pixel rectangles and the depth key.
// Plain data only; included by ISA kernels too, so it uses no GLM and no <cmath> overloads.
#pragma once

#include <cstdint>

namespace tessera {

inline constexpr int kTileSize = 8;        // pixels per tile edge; one SIMD coverage unit
inline constexpr int kBinSizeTiles = 8;    // tiles per bin edge by default: 64x64-pixel bins
inline constexpr int kDefaultBinSize = kTileSize * kBinSizeTiles;  // pixels
inline constexpr int kSubpixelBits = 8;    // fraction bits of snapped window coordinates
inline constexpr int kSubpixelScale = 1 << kSubpixelBits;          // subpixels per pixel
static_assert(kTileSize * kTileSize == 64, "tile coverage must fit one uint64_t");

// Triangles reaching beyond this many pixels from the window origin are clipped in
// homogeneous space first, so that snapped coordinates fit int32 (2^21 px * 2^8 = 2^29) and
// every edge value A*x + B*y + C fits int64 with room to spare.
inline constexpr double kGuardBandPx = 2097152.0;   // 2^21 pixels
// Snapping accepts a little more than the clip planes promise, for the rounding of
// vertices that clipping puts exactly on the guard band; and little enough that an edge's
// a and b (a difference of two snapped coordinates, at most 2 * 3 * 2^28 subpixels) fit
// int32 (setup_triangle.h EdgeEquation). Exact in float, as the snapping kernels need.
inline constexpr double kSnapLimitPx = 3145728.0;   // 1.5 * 2^21 pixels
static_assert(2.0 * kSnapLimitPx * 256.0 < 2147483648.0, "edge coefficients must fit int32");

// Vertices (in front of the eye) farther than this from the window origin are beyond what
// double-precision clipping keeps exact (it loses ~2^-53 of the distance): a triangle with
// an edge between two such vertices that may cross the view is refused, counted and
// reported, never drawn wrong. Coverage is tested exact up to 2^50 px (1.1e15); errors
// appear from 2^56 px; the cut sits between, at 2^52 px (4.5e15).
inline constexpr double kMaxCoordinatePx = 4503599627370496.0;  // 2^52 pixels

inline constexpr int kMaxImageSize = 65536;  // pixels per image side (tiles, bins, int32 math)

inline constexpr uint32_t kNoId = 0xFFFFFFFFu;  // background instId / primId

/// Pixel rectangle, inclusive min, exclusive max.
struct RectPx {
    int32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
    bool empty() const { return x1 <= x0 || y1 <= y0; }
};

/// Window position snapped to 1/256 pixel (24.8 fixed point in int32).
struct SubpixelXY {
    int32_t x = 0, y = 0;
};

}  // namespace tessera
