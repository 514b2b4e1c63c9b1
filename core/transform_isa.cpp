// SPDX-License-Identifier: Apache-2.0
//
// transform_isa.cpp — stage 1 kernel, compiled once per ISA: object-space positions to clip
// space through the double object-to-clip matrix, rounded once to float, and to eye-relative
// world space through the float object-to-eye matrix, kLanes vertices at a time. Every
// product and sum is glm's, in glm's order (mat4 * vec4 = (c0 x + c1 y) + (c2 z + c3 w),
// w = 1) and without FMA, so every ISA gives the bits of vertex_stage's glm expression
// (tests/core/transform_test.cpp holds them to it). Any worker thread, on its own range.
#include <cstddef>

#include "core/kernels.h"
#include "simd/simd.h"

namespace tessera::TESSERA_ISA_NS {

namespace {

// One vertex the scalar way (the tail of a range): the same operations, lane by lane.
TESSERA_FORCEINLINE void transformOne(const TransformJob& job, size_t i) {
    const double* m = job.objectToClip;
    const float* e = job.objectToEye;
    const float* p = job.positions + i * 3;
    const double x = p[0], y = p[1], z = p[2];
    for (int r = 0; r < 4; ++r)
        job.clip[i * 4 + size_t(r)] = float((m[r] * x + m[4 + r] * y) + (m[8 + r] * z + m[12 + r] * 1.0));
    for (int r = 0; r < 3; ++r)
        job.eye[i * 3 + size_t(r)] = (e[r] * p[0] + e[4 + r] * p[1]) + (e[8 + r] * p[2] + e[12 + r] * 1.0f);
}

}  // namespace

void transformPositions(const TransformJob& job) {
    vdoublex m[16];
    vfloatx e[16];
    for (int k = 0; k < 16; ++k) {
        m[k] = vdoublex(job.objectToClip[k]);
        e[k] = vfloatx(job.objectToEye[k]);
    }
    const vintx lane3 = vintx(step) * vintx(3);
    size_t i = 0;
    for (; i + size_t(kLanes) <= job.count; i += size_t(kLanes)) {
        const float* p = job.positions + i * 3;
        const vfloatx x = gather(p, lane3), y = gather(p, lane3 + vintx(1)), z = gather(p, lane3 + vintx(2));
        const vdoublex dx = toDouble(x), dy = toDouble(y), dz = toDouble(z);
        alignas(64) float clip[4][kLanes], eye[3][kLanes];
        for (int r = 0; r < 4; ++r)
            storeu(clip[r], toFloat((m[r] * dx + m[4 + r] * dy) + (m[8 + r] * dz + m[12 + r] * vdoublex(1.0))));
        for (int r = 0; r < 3; ++r)
            storeu(eye[r], (e[r] * x + e[4 + r] * y) + (e[8 + r] * z + e[12 + r] * vfloatx(1.0f)));
        // Back to the AoS layout the rest of the pipeline reads.
        float* c = job.clip + i * 4;
        float* q = job.eye + i * 3;
        for (int l = 0; l < kLanes; ++l) {
            for (int r = 0; r < 4; ++r) c[l * 4 + r] = clip[r][l];
            for (int r = 0; r < 3; ++r) q[l * 3 + r] = eye[r][l];
        }
    }
    for (; i < job.count; ++i) transformOne(job, i);
}

}  // namespace tessera::TESSERA_ISA_NS
