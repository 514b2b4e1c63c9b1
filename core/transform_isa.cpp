// SPDX-License-Identifier: Apache-2.0
//
// transform_isa.cpp — stage 1 kernel, compiled once per ISA: object-space positions to clip
// space through the double object-to-clip matrix, rounded once to float, kLanes vertices
// at a time. Every
// product and sum is glm's, in glm's order (mat4 * vec4 = (c0 x + c1 y) + (c2 z + c3 w),
// w = 1) and without FMA, so every ISA gives the bits of vertex_stage's glm expression
// (tests/core/transform_test.cpp holds them to it). Then outcodes and snapping, the same
// decisions as clip.cpp's clipOutcode and snap.h, lane by lane: float compares where
// those are float, the plane distances in double. No normals: shading turns those of the
// triangles it shows (shade_data.h); here they were a third of this stage, bound by memory,
// for vertices most of which no pixel shows (transform_bench, perf); nor eye-relative
// positions, which shading derives from the clip rows (vertex_stage.h EyeFromClip): a
// second row written per vertex, 12 of its 28 bytes. A job whose draw passed the whole-draw
// test (inside_view.h) skips the outcode tests, half of this kernel's instructions, and only
// snaps. Any worker thread, on its own range.
#include <cstddef>

#include "core/clip.h"
#include "core/kernels.h"
#include "core/snap.h"
#include "simd/simd.h"

namespace tessera::TESSERA_ISA_NS {

namespace {

// One vertex the scalar way (the tail of a range): the same operations, lane by lane.
TESSERA_FORCEINLINE void transformOne(const TransformJob& job, size_t i) {
    const double* m = job.objectToClip;
    const float* p = job.positions + i * 3;
    const double x = p[0], y = p[1], z = p[2];
    for (int r = 0; r < 4; ++r)
        job.clip[i * 4 + size_t(r)] = float((m[r] * x + m[4 + r] * y) + (m[8 + r] * z + m[12 + r] * 1.0));
    const float* c = job.clip + i * 4;
    SubpixelXY s;
    const uint32_t code = outcodeAndSnap(glm::vec4(c[0], c[1], c[2], c[3]), *job.planes, job.width, job.height, s);
    job.outcode[i] = code;
    if (job.outcodeUnion) *job.outcodeUnion |= code;
    job.snapped[i * 2] = s.x;
    job.snapped[i * 2 + 1] = s.y;
}

TESSERA_FORCEINLINE vintx bitIf(vmaskx m, uint32_t bit) { return select(m, vintx(int32_t(bit)), vintx(zero)); }

// snap.h: window coordinates in float, then 1/256 px, half to even (unchecked).
TESSERA_FORCEINLINE void snapWindow(const TransformJob& job, vfloatx x, vfloatx y, vfloatx w, vfloatx& xs,
                                    vfloatx& ys) {
    const vfloatx px = ((x / w + vfloatx(1.0f)) / vfloatx(2.0f)) * vfloatx(float(job.width));
    const vfloatx py = ((vfloatx(1.0f) - y / w) / vfloatx(2.0f)) * vfloatx(float(job.height));
    xs = round(px * vfloatx(float(kSubpixelScale)));
    ys = round(py * vfloatx(float(kSubpixelScale)));
}

// clipOutcode and snapToSubpixel(clipToWindow(...)) for kLanes vertices.
TESSERA_FORCEINLINE void classifyAndSnap(const TransformJob& job, vfloatx x, vfloatx y, vfloatx z, vfloatx w,
                                         vintx& code, vintx& sx, vintx& sy) {
    const ClipPlanes& p = *job.planes;
    const vfloatx inf(__builtin_inff());
    const vmaskx finite = (abs(x) < inf) & (abs(y) < inf) & (abs(z) < inf) & (abs(w) < inf);
    code = bitIf(x > w, kOutRight) | bitIf(x < -w, kOutLeft) | bitIf(y > w, kOutTop) | bitIf(y < -w, kOutBottom);
    const vdoublex dx = toDouble(x), dy = toDouble(y), dz = toDouble(z), dw = toDouble(w);
    const vdoublex zero0(0.0);
    code = code | bitIf((dz - vdoublex(double(p.znear))) < zero0, kOutNear);
    if (p.zfar > 0.0f) code = code | bitIf((vdoublex(double(p.zfar)) - dz) < zero0, kOutFar);
    const vmaskx guard = ((vdoublex(p.guardX) * dw - dx) < zero0) | ((dx - vdoublex(p.guardXMinus) * dw) < zero0) |
                         ((vdoublex(p.guardYPlus) * dw - dy) < zero0) | ((dy - vdoublex(p.guardYMinus) * dw) < zero0);
    code = code | bitIf(guard, kOutGuard);
    const vmaskx positiveW = w > vfloatx(0.0f);
    code = code | bitIf(~positiveW, kOutUnsnappable);
    code = code | bitIf(positiveW & (max(abs(dx), abs(dy)) > vdoublex(p.coordinateLimit) * dw), kOutBeyondLimit);
    code = select(finite, code, vintx(int32_t(kOutUnsnappable)));

    vfloatx xs, ys;
    snapWindow(job, x, y, w, xs, ys);
    const vfloatx limit(float(kSnapLimitPx * kSubpixelScale));
    const vmaskx snappable = (code & vintx(int32_t(kOutUnsnappable))) == vintx(zero);
    const vmaskx fits = (abs(xs) <= limit) & (abs(ys) <= limit);
    code = code | bitIf(snappable & ~fits, kOutUnsnappable);
    const vmaskx ok = snappable & fits;
    sx = select(ok, toInt(xs), vintx(zero));
    sy = select(ok, toInt(ys), vintx(zero));
}

}  // namespace

void transformPositions(const TransformJob& job) {
    vdoublex m[16];
    for (int k = 0; k < 16; ++k) m[k] = vdoublex(job.objectToClip[k]);
    size_t i = 0;
    vintx codes(zero);  // the OR of the outcodes, lane by lane
    for (; i + size_t(kLanes) <= job.count; i += size_t(kLanes)) {
        vfloatx x, y, z;
        loadDeinterleave3(job.positions + i * 3, x, y, z);
        const vdoublex dx = toDouble(x), dy = toDouble(y), dz = toDouble(z);
        vfloatx cl[4];
        for (int r = 0; r < 4; ++r)
            cl[r] = toFloat((m[r] * dx + m[4 + r] * dy) + (m[8 + r] * dz + m[12 + r] * vdoublex(1.0)));
        vintx code, sx, sy;
        if (job.insideView) {  // every outcode 0 (kernels.h): only the snapping
            vfloatx xs, ys;
            snapWindow(job, cl[0], cl[1], cl[3], xs, ys);
            code = vintx(zero);
            sx = toInt(xs);
            sy = toInt(ys);
        } else {
            classifyAndSnap(job, cl[0], cl[1], cl[2], cl[3], code, sx, sy);
        }
        storeu(reinterpret_cast<int32_t*>(job.outcode + i), code);
        codes |= code;
        storeInterleaved4(job.clip + i * 4, cl[0], cl[1], cl[2], cl[3]);
        // The (x, y) pairs in registers: a scalar loop storing word by word was a tenth of
        // this kernel's instructions (callgrind, the 4M height field).
        storeInterleaved2(reinterpret_cast<float*>(job.snapped + i * 2), asFloat(sx), asFloat(sy));
    }
    if (job.outcodeUnion) {
        *job.outcodeUnion = 0;
        for (int l = 0; l < kLanes; ++l) *job.outcodeUnion |= uint32_t(codes[l]);
    }
    for (; i < job.count; ++i) transformOne(job, i);
}

}  // namespace tessera::TESSERA_ISA_NS
