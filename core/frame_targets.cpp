// SPDX-License-Identifier: Apache-2.0
//
// frame_targets.cpp — allocation and clearing of the visibility buffer and frame targets.
// Main thread, once per frame, before raster.
#include "core/frame_targets.h"

#include <algorithm>

namespace tessera {

void VisibilityBuffer::resize(int w, int h) {
    width = w;
    height = h;
    const size_t n = size_t(w) * size_t(h);
    depthKey.resize(n);
    instId.resize(n);
    primId.resize(n);
}

void VisibilityBuffer::clear() {
    std::fill(depthKey.begin(), depthKey.end(), kBackgroundDepthKey);
    std::fill(instId.begin(), instId.end(), kNoId);
    std::fill(primId.begin(), primId.end(), kNoId);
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
