// SPDX-License-Identifier: Apache-2.0
//
// snap.h — clip space -> window coordinates -> 1/256-pixel fixed point, exactly as
// conventions.md "Pixels, snapping and coverage" says: float32, no fused multiply-add
// (every unit builds with -ffp-contract=off), round half to even. Used by triangle setup
// (stage 3) and by the facing rule that raster and the ray caster share.
#pragma once

#include <cmath>

#include "core/types.h"

namespace tessera {

/// Window coordinates of a clip-space point, y down, pixel centres at +0.5.
struct WindowXY {
    float x = 0.0f, y = 0.0f;
};

inline WindowXY clipToWindow(float xClip, float yClip, float wClip, int width, int height) {
    const float xNdc = xClip / wClip;
    const float yNdc = yClip / wClip;
    WindowXY p;
    p.x = (xNdc + 1.0f) / 2.0f * float(width);
    p.y = (1.0f - yNdc) / 2.0f * float(height);
    return p;
}

/// Snaps window coordinates to 1/256 pixel, rounding half to even (the default rounding
/// mode; scaling by 256 is exact). Returns false when the point is not finite or lies
/// beyond kSnapLimitPx, where fixed point would overflow: the caller clips first.
inline bool snapToSubpixel(WindowXY p, SubpixelXY& out) {
    constexpr float kLimit = float(kSnapLimitPx * kSubpixelScale);
    const float xs = std::nearbyint(p.x * float(kSubpixelScale));
    const float ys = std::nearbyint(p.y * float(kSubpixelScale));
    if (!(std::fabs(xs) <= kLimit) || !(std::fabs(ys) <= kLimit)) return false;  // NaN too
    out.x = int32_t(xs);
    out.y = int32_t(ys);
    return true;
}

/// Twice the signed area of a snapped triangle, y down: (x1-x0)(y2-y0) - (y1-y0)(x2-x0).
/// Negative = counter-clockwise as seen by the viewer = glTF front face. Exact in int64.
inline int64_t snappedArea2(SubpixelXY a, SubpixelXY b, SubpixelXY c) {
    return int64_t(b.x - a.x) * int64_t(c.y - a.y) - int64_t(b.y - a.y) * int64_t(c.x - a.x);
}

}  // namespace tessera
