// SPDX-License-Identifier: Apache-2.0
//
// line_primitive.h — a line primitive's storage (scene.h Primitive::lineSegments), shared
// by the glTF loader and the built-in scenes. Header-only, so that the loader's fuzz
// target (tests/fuzz/run_fuzzer.sh) builds from the loader's own sources. Pure function.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "scene/scene.h"

namespace tessera::scene {

/// A line primitive: segment k joins vertices segments[k] of `ends` (positions and any
/// uv0, uv1, colors; normals are dropped, lines are unlit), as the four corners and two
/// triangles of its line quad. No segments: a primitive of no triangles (lineSegments 0).
inline Primitive makeLineQuads(const Primitive& ends, const std::vector<std::pair<uint32_t, uint32_t>>& segments) {
    Primitive out;
    const auto copy = [&](const auto& from, auto& to) {
        if (from.empty()) return;
        to.reserve(segments.size() * 4);
        for (const auto& [a, b] : segments) to.insert(to.end(), {from[a], from[a], from[b], from[b]});
    };
    copy(ends.positions, out.positions);
    copy(ends.uv0, out.uv0);
    copy(ends.uv1, out.uv1);
    copy(ends.colors, out.colors);
    out.indices.reserve(segments.size() * 6);
    for (uint32_t k = 0; k < uint32_t(segments.size()); ++k)
        out.indices.insert(out.indices.end(), {4 * k, 4 * k + 1, 4 * k + 2, 4 * k, 4 * k + 2, 4 * k + 3});
    out.lineSegments = uint32_t(segments.size());
    out.material = ends.material;
    return out;
}

}  // namespace tessera::scene
