// SPDX-License-Identifier: Apache-2.0
//
// frame_targets.cpp — allocation and clearing of the visibility buffer and frame targets.
// Main thread, once per frame, before raster; the rectangle forms run on the bin's worker.
#include "core/frame_targets.h"

#include <algorithm>
#include <cstddef>
#include <limits>

#include "simd/stream.h"

namespace tessera {

void VisibilityBuffer::resize(int w, int h, bool withDepthKey) {
    width = w;
    height = h;
    const size_t n = size_t(w) * size_t(h);
    depthKey.resize(withDepthKey ? n : 0);
    instId.resize(n);
    primId.resize(n);
}

void VisibilityBuffer::clear() {
    std::fill(depthKey.begin(), depthKey.end(), kBackgroundDepthKey);
    std::fill(instId.begin(), instId.end(), kNoId);
    std::fill(primId.begin(), primId.end(), kNoId);
}

// The rectangle forms below write a bin nobody reads back before the frame ends: streamed
// (simd/stream.h), about half the time of ordinary stores on a mostly empty frame.
void VisibilityBuffer::clear(const RectPx& r) {
    for (int y = r.y0; y < r.y1; ++y) {
        const size_t row = index(r.x0, y), n = size_t(r.x1 - r.x0);
        if (!depthKey.empty()) simd::streamFill(depthKey.data() + row, n, kBackgroundDepthKey);
        simd::streamFill(instId.data() + row, n, kNoId);
        simd::streamFill(primId.data() + row, n, kNoId);
    }
    simd::streamFence();
}

void FrameTargets::writeBackground(const RectPx& r) {
    for (int y = r.y0; y < r.y1; ++y) {
        const size_t row = size_t(y) * size_t(width) + size_t(r.x0), n = size_t(r.x1 - r.x0);
        simd::streamFill(rgba.data() + row * 4, n * 4, 0.0f);
        simd::streamFill(z.data() + row, n, std::numeric_limits<float>::infinity());
        if (!normal.empty()) simd::streamFill(normal.data() + row * 3, n * 3, 0.0f);
        if (!albedo.empty()) simd::streamFill(albedo.data() + row * 3, n * 3, 0.0f);
    }
    simd::streamFence();
}

void FrameTargets::resize(int w, int h, bool withNormal, bool withAlbedo) {
    width = w;
    height = h;
    // No clearing: shading writes every pixel of every bin, background included, so a
    // frame of the same size reuses the memory untouched (a 1080p clear is ~40 MB).
    const size_t n = size_t(w) * size_t(h);
    rgba.resize(n * 4);
    z.resize(n);
    normal.resize(withNormal ? n * 3 : 0);
    albedo.resize(withAlbedo ? n * 3 : 0);
}

}  // namespace tessera
