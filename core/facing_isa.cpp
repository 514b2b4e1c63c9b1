// SPDX-License-Identifier: Apache-2.0
//
// facing_isa.cpp — stage 1's facing table kernel, compiled once per ISA: the Facing of each
// triangle of a double-sided draw (facing.h vertexFacing), kLanes triangles at a time, from
// the index list and stage 1's outcodes and snapped positions: the sign of the doubled
// snapped area, exact in int32 for spans below 2^15 subpixels (setup_isa.cpp says why).
// A lane with an unsnappable vertex or a longer span takes vertexFacing itself, so every
// byte is the scalar rule's. Shading reads the table to turn back faces' normals; one
// scalar call a triangle was 5% of a frame of the 1M-triangle MetalRoughSpheres (perf).
// Any worker thread, on its own range of triangles.
#include <cstdint>

#include "core/facing.h"
#include "core/kernels.h"
#include "simd/simd.h"

namespace tessera::TESSERA_ISA_NS {

namespace {

constexpr int kSpanBits = 15;  // as setup_isa.cpp's classifier

TESSERA_FORCEINLINE vintx min3(vintx a, vintx b, vintx c) { return min(min(a, b), c); }
TESSERA_FORCEINLINE vintx max3(vintx a, vintx b, vintx c) { return max(max(a, b), c); }

// The kLanes triangles first + lane; lanes at or past `count` are not written.
void facingGroup(const FacingJob& job, uint32_t first, uint32_t count) {
    const uint32_t* tri = job.indices + size_t(first) * 3;
    vintx v[3];
    if (count >= uint32_t(kLanes)) {
        vfloatx f[3];
        loadDeinterleave3(reinterpret_cast<const float*>(tri), f[0], f[1], f[2]);
        for (int k = 0; k < 3; ++k) v[k] = asInt(f[k]);
    } else {  // the draw's last, partial vector: lane by lane, never past the index list
        alignas(64) int32_t index[3][kLanes];
        for (int l = 0; l < kLanes; ++l) {
            const uint32_t* t = uint32_t(l) < count ? tri + 3 * l : tri;
            for (int k = 0; k < 3; ++k) index[k][l] = int32_t(t[k]);
        }
        for (int k = 0; k < 3; ++k) v[k] = vintx::load(index[k]);
    }
    const int32_t* outcodes = reinterpret_cast<const int32_t*>(job.outcode);
    const int32_t* xy = &job.snapped->x;
    vintx anyOut(zero), x[3], y[3];
    for (int k = 0; k < 3; ++k) {
        if (!job.noOutcodes) anyOut |= gather(outcodes, v[k]);
        gatherPairs(xy, v[k], x[k], y[k]);
    }
    const vintx minX = min3(x[0], x[1], x[2]), maxX = max3(x[0], x[1], x[2]);
    const vintx minY = min3(y[0], y[1], y[2]), maxY = max3(y[0], y[1], y[2]);
    const vmaskx inRange = (srl(maxX - minX, kSpanBits) | srl(maxY - minY, kSpanBits)) == vintx(zero);
    const vmaskx scalar = ((anyOut & vintx(int32_t(kOutUnsnappable))) != vintx(zero)) | ~inRange;
    const vintx area2 = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
    const vmaskx ccw = area2 < vintx(zero);  // counter-clockwise on screen: front unless mirrored
    const vmaskx front = job.mirrored ? ~ccw : ccw;
    vintx facing = select(front, vintx(int32_t(Facing::Front)), vintx(int32_t(Facing::Back)));
    facing = select(area2 == vintx(zero), vintx(int32_t(Facing::Degenerate)), facing);
    alignas(64) int32_t out[kLanes];
    store(out, facing);
    const uint32_t scalarBits = movemask(scalar);
    const int n = count < uint32_t(kLanes) ? int(count) : kLanes;
    uint8_t* dst = job.out + first;
    if (scalarBits == 0 && n == kLanes) {  // the common case: every lane decided here
        for (int l = 0; l < kLanes; ++l) dst[l] = uint8_t(out[l]);
        return;
    }
    for (int l = 0; l < n; ++l) {
        if ((scalarBits >> l) & 1u) {
            dst[l] = uint8_t(vertexFacing(tri + 3 * l, reinterpret_cast<const glm::vec4*>(job.clip), job.snapped,
                                          job.outcode, job.width, job.height, job.mirrored));
        } else {
            dst[l] = uint8_t(out[l]);
        }
    }
}

}  // namespace

void facingTriangles(const FacingJob& job) {
    for (uint32_t done = 0; done < job.count; done += uint32_t(kLanes))
        facingGroup(job, job.first + done, job.count - done);
}

}  // namespace tessera::TESSERA_ISA_NS
