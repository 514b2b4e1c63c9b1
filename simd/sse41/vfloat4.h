// SPDX-License-Identifier: Apache-2.0
//
// simd/sse41/vfloat4.h — 4-lane float vector on SSE4.1 (roundps, blendvps), plus the
// float <-> int conversions. Lane results equal vfloat_n<4>'s bit for bit except fmadd and
// rcp (see simd/scalar/vfloat_n.h). Include through simd/simd.h only (sse41 TUs).
#pragma once

#include <immintrin.h>

#include <cstdint>
#include <ostream>

#include "simd/config.h"
#include "simd/sse41/vint4.h"
#include "simd/sse41/vmask4.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

struct vfloat4 {
    static constexpr int kLanes = 4;
    __m128 v;

    // --- Constructors ---
    vfloat4() = default;
    TESSERA_FORCEINLINE vfloat4(__m128 a) : v(a) {}
    TESSERA_FORCEINLINE vfloat4(float x) : v(_mm_set1_ps(x)) {}   // broadcast

    // --- Constants ---
    TESSERA_FORCEINLINE explicit vfloat4(ZeroTy) : v(_mm_setzero_ps()) {}
    TESSERA_FORCEINLINE explicit vfloat4(OneTy) : v(_mm_set1_ps(1.0f)) {}
    TESSERA_FORCEINLINE explicit vfloat4(StepTy) : v(_mm_setr_ps(0.0f, 1.0f, 2.0f, 3.0f)) {}

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE float operator[](int i) const {
        alignas(16) float lanes[4];
        _mm_store_ps(lanes, v);
        return lanes[i];
    }

    // --- Loads and stores ---
    /// `p` 16-byte aligned.
    static TESSERA_FORCEINLINE vfloat4 load(const float* p) { return _mm_load_ps(p); }
    static TESSERA_FORCEINLINE vfloat4 loadu(const float* p) { return _mm_loadu_ps(p); }
    static TESSERA_FORCEINLINE vfloat4 broadcast(const float* p) { return _mm_set1_ps(*p); }
};

/// `p` 16-byte aligned.
TESSERA_FORCEINLINE void store(float* p, vfloat4 a) { _mm_store_ps(p, a.v); }
TESSERA_FORCEINLINE void storeu(float* p, vfloat4 a) { _mm_storeu_ps(p, a.v); }
/// Non-temporal store (no read for ownership, not kept in cache), `p` 16-byte aligned; weakly
/// ordered: the writer fences (simd::streamFence) before another thread may read.
TESSERA_FORCEINLINE void stream(float* p, vfloat4 a) { _mm_stream_ps(p, a.v); }
/// p[4i + 0..3] = a[i], b[i], c[i], d[i] for every lane i: four planes stored as RGBA pixels
/// (4 * kLanes floats from p, no alignment needed). A transpose in registers on SIMD ISAs.
/// `nonTemporal`: streamed, p aligned to a vector, as stream() requires.
TESSERA_FORCEINLINE void storeInterleaved4(float* p, vfloat4 a, vfloat4 b, vfloat4 c, vfloat4 d,
                                           bool nonTemporal = false) {
    __m128 r0 = a.v, r1 = b.v, r2 = c.v, r3 = d.v;
    _MM_TRANSPOSE4_PS(r0, r1, r2, r3);
    const __m128 r[4] = {r0, r1, r2, r3};
    for (int i = 0; i < 4; ++i) nonTemporal ? _mm_stream_ps(p + 4 * i, r[i]) : _mm_storeu_ps(p + 4 * i, r[i]);
}
/// p[2i], p[2i + 1] = a[i], b[i] for every lane i: two planes stored as pairs (2 * kLanes
/// floats from p, no alignment needed). Moves bits only, so it serves integer pairs too
/// (through asFloat).
TESSERA_FORCEINLINE void storeInterleaved2(float* p, vfloat4 a, vfloat4 b) {
    _mm_storeu_ps(p, _mm_unpacklo_ps(a.v, b.v));
    _mm_storeu_ps(p + 4, _mm_unpackhi_ps(a.v, b.v));
}
/// a[i], b[i], c[i] = p[3i], p[3i + 1], p[3i + 2] for every lane i: 3 * kLanes packed floats
/// (xyz triples) loaded as three planes, no alignment needed. Plain loads and shuffles on SIMD
/// ISAs, where a gather of the same floats costs far more. Moves bits only, so it serves
/// integer triples too (through asInt).
TESSERA_FORCEINLINE void loadDeinterleave3(const float* p, vfloat4& a, vfloat4& b, vfloat4& c) {
    const __m128 v0 = _mm_loadu_ps(p), v1 = _mm_loadu_ps(p + 4), v2 = _mm_loadu_ps(p + 8);
    // a = p0 p3 p6 p9 = v0[0] v0[3] v1[2] v2[1]; b = v0[1] v1[0] v1[3] v2[2]; c = v0[2] v1[1] v2[0] v2[3].
    a.v = _mm_shuffle_ps(v0, _mm_shuffle_ps(v1, v2, _MM_SHUFFLE(1, 1, 2, 2)), _MM_SHUFFLE(2, 0, 3, 0));
    b.v = _mm_shuffle_ps(_mm_shuffle_ps(v0, v1, _MM_SHUFFLE(0, 0, 1, 1)), _mm_shuffle_ps(v1, v2, _MM_SHUFFLE(2, 2, 3, 3)),
                         _MM_SHUFFLE(2, 0, 2, 0));
    c.v = _mm_shuffle_ps(_mm_shuffle_ps(v0, v1, _MM_SHUFFLE(1, 1, 2, 2)), v2, _MM_SHUFFLE(3, 0, 2, 0));
}
/// p[3i + 0..2] = a[i], b[i], c[i] for every lane i: three planes stored as xyz triples
/// (3 * kLanes floats from p, no alignment needed), the inverse of loadDeinterleave3.
TESSERA_FORCEINLINE void storeInterleaved3(float* p, vfloat4 a, vfloat4 b, vfloat4 c) {
    const __m128 lo = _mm_unpacklo_ps(a.v, b.v), hi = _mm_unpackhi_ps(a.v, b.v);  // a0 b0 a1 b1, a2 b2 a3 b3
    // v0 = a0 b0 c0 a1, v1 = b1 c1 a2 b2, v2 = c2 a3 b3 c3.
    const __m128 v0 = _mm_shuffle_ps(lo, _mm_shuffle_ps(c.v, lo, _MM_SHUFFLE(2, 2, 0, 0)), _MM_SHUFFLE(2, 0, 1, 0));
    const __m128 v1 = _mm_shuffle_ps(_mm_shuffle_ps(lo, c.v, _MM_SHUFFLE(1, 1, 3, 3)), hi, _MM_SHUFFLE(1, 0, 2, 0));
    const __m128 v2 = _mm_shuffle_ps(_mm_shuffle_ps(c.v, hi, _MM_SHUFFLE(2, 2, 2, 2)),
                                     _mm_shuffle_ps(hi, c.v, _MM_SHUFFLE(3, 3, 3, 3)), _MM_SHUFFLE(2, 0, 2, 0));
    _mm_storeu_ps(p, v0);
    _mm_storeu_ps(p + 4, v1);
    _mm_storeu_ps(p + 8, v2);
}
/// Writes only the lanes set in `m`; the others are neither read nor written (emulated).
TESSERA_FORCEINLINE void store(vmask4 m, float* p, vfloat4 a) {
    alignas(16) float lanes[4];
    _mm_store_ps(lanes, a.v);
    const uint32_t bits = movemask(m);
    for (int i = 0; i < 4; ++i)
        if ((bits >> i) & 1u) p[i] = lanes[i];
}
/// Lane i = base[idx[i]]; every index must be in range. Emulated: SSE has no gather.
TESSERA_FORCEINLINE vfloat4 gather(const float* base, vint4 idx) {
    return _mm_setr_ps(base[_mm_extract_epi32(idx.v, 0)], base[_mm_extract_epi32(idx.v, 1)],
                       base[_mm_extract_epi32(idx.v, 2)], base[_mm_extract_epi32(idx.v, 3)]);
}
/// a[i], b[i], c[i], d[i] = the four floats at base + kStride * idx[i]: kLanes rows of a
/// flat per-vertex array (kStride 4: x y z w; 3: x y z and the next row's first float, so
/// the array needs one readable float after its last row). One unaligned load per row and
/// a transpose on every SIMD ISA, a fraction of the micro-ops of three or four 32-bit
/// gathers (AVX-512 too: simd/avx512/vfloat16.h has the numbers). Moves bits only.
template <int kStride>
TESSERA_FORCEINLINE void gatherRows4(const float* base, vint4 idx, vfloat4& a, vfloat4& b, vfloat4& c, vfloat4& d) {
    auto row = [&](int l) { return _mm_loadu_ps(base + kStride * size_t(uint32_t(_mm_extract_epi32(idx.v, l)))); };
    const __m128 r0 = row(0), r1 = row(1), r2 = row(2), r3 = row(3);
    const __m128 t0 = _mm_unpacklo_ps(r0, r1), t1 = _mm_unpacklo_ps(r2, r3);  // x0 x1 y0 y1, x2 x3 y2 y3
    const __m128 t2 = _mm_unpackhi_ps(r0, r1), t3 = _mm_unpackhi_ps(r2, r3);  // z0 z1 w0 w1, z2 z3 w2 w3
    a.v = _mm_movelh_ps(t0, t1);
    b.v = _mm_movehl_ps(t1, t0);
    c.v = _mm_movelh_ps(t2, t3);
    d.v = _mm_movehl_ps(t3, t2);
}
/// r[c][i] = base[kStride * idx[i] + c] for c < 8: eight floats a row (kStride 3: two
/// R G B texels side by side and two floats of the next, so the array needs two readable
/// floats after its last texel pair). Two gatherRows4, four floats apart: SSE's registers
/// hold four floats, so wider rows save no loads here. Moves bits only.
template <int kStride>
TESSERA_FORCEINLINE void gatherRows8(const float* base, vint4 idx, vfloat4 (&r)[8]) {
    gatherRows4<kStride>(base, idx, r[0], r[1], r[2], r[3]);
    gatherRows4<kStride>(base + 4, idx, r[4], r[5], r[6], r[7]);
}
// --- Arithmetic ---
TESSERA_FORCEINLINE vfloat4 operator+(vfloat4 a, vfloat4 b) { return _mm_add_ps(a.v, b.v); }
TESSERA_FORCEINLINE vfloat4 operator-(vfloat4 a, vfloat4 b) { return _mm_sub_ps(a.v, b.v); }
TESSERA_FORCEINLINE vfloat4 operator*(vfloat4 a, vfloat4 b) { return _mm_mul_ps(a.v, b.v); }
TESSERA_FORCEINLINE vfloat4 operator/(vfloat4 a, vfloat4 b) { return _mm_div_ps(a.v, b.v); }
/// Flips the sign bit, NaN included.
TESSERA_FORCEINLINE vfloat4 operator-(vfloat4 a) { return _mm_xor_ps(a.v, _mm_set1_ps(-0.0f)); }
TESSERA_FORCEINLINE vfloat4& operator+=(vfloat4& a, vfloat4 b) { return a = a + b; }
TESSERA_FORCEINLINE vfloat4& operator-=(vfloat4& a, vfloat4 b) { return a = a - b; }
TESSERA_FORCEINLINE vfloat4& operator*=(vfloat4& a, vfloat4 b) { return a = a * b; }

/// a < b ? a : b: b when either is NaN or both are zeros.
TESSERA_FORCEINLINE vfloat4 min(vfloat4 a, vfloat4 b) { return _mm_min_ps(a.v, b.v); }
/// a > b ? a : b: b when either is NaN or both are zeros.
TESSERA_FORCEINLINE vfloat4 max(vfloat4 a, vfloat4 b) { return _mm_max_ps(a.v, b.v); }
/// Clears the sign bit, NaN included.
TESSERA_FORCEINLINE vfloat4 abs(vfloat4 a) {
    return _mm_and_ps(a.v, _mm_castsi128_ps(_mm_set1_epi32(0x7fffffff)));
}
TESSERA_FORCEINLINE vfloat4 sqrt(vfloat4 a) { return _mm_sqrt_ps(a.v); }
TESSERA_FORCEINLINE vfloat4 floor(vfloat4 a) {
    return _mm_round_ps(a.v, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
}
/// To the nearest integer, ties to even.
TESSERA_FORCEINLINE vfloat4 round(vfloat4 a) {
    return _mm_round_ps(a.v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
}
/// a * b + c with two roundings (SSE4.1 has no FMA). Not bit-exact across ISAs: shading only.
TESSERA_FORCEINLINE vfloat4 fmadd(vfloat4 a, vfloat4 b, vfloat4 c) { return a * b + c; }
/// Approximate 1/a (rcpps, relative error <= 1.5 * 2^-12). Not bit-exact across ISAs.
TESSERA_FORCEINLINE vfloat4 rcp(vfloat4 a) { return _mm_rcp_ps(a.v); }

// --- Conversions ---
/// Truncates toward zero; NaN and out-of-range give INT32_MIN, also for constants (opaque).
TESSERA_FORCEINLINE vint4 toInt(vfloat4 a) {
    TESSERA_OPAQUE(a.v);
    return _mm_cvttps_epi32(a.v);
}
/// Rounds to nearest even (assumes the default MXCSR); NaN and out-of-range give INT32_MIN.
TESSERA_FORCEINLINE vint4 toIntRound(vfloat4 a) { return _mm_cvtps_epi32(a.v); }
/// Rounds to nearest even where |a| > 2^24.
TESSERA_FORCEINLINE vfloat4 toFloat(vint4 a) { return _mm_cvtepi32_ps(a.v); }
TESSERA_FORCEINLINE vint4 asInt(vfloat4 a) { return _mm_castps_si128(a.v); }
TESSERA_FORCEINLINE vfloat4 asFloat(vint4 a) { return _mm_castsi128_ps(a.v); }
/// The biased exponent field (bits 30..23) of each lane, 0..255: 0 for zeros and denormals,
/// 255 for infinities and NaNs. With significand(), the frexp of a normal float (log, pow).
TESSERA_FORCEINLINE vint4 exponentField(vfloat4 a) {
    return _mm_and_si128(_mm_srli_epi32(_mm_castps_si128(a.v), 23), _mm_set1_epi32(0xff));
}
/// |a| with its exponent field set to 127: in [1, 2) for a normal float, a == +-significand(a)
/// * 2^(exponentField(a) - 127); 1 + fraction for zeros and denormals.
TESSERA_FORCEINLINE vfloat4 significand(vfloat4 a) {
    const __m128i bits = _mm_and_si128(_mm_castps_si128(a.v), _mm_set1_epi32(0x007fffff));
    return _mm_castsi128_ps(_mm_or_si128(bits, _mm_set1_epi32(0x3f800000)));
}

// --- Comparison and select (ordered: false if either is NaN, except !=) ---
TESSERA_FORCEINLINE vmask4 operator==(vfloat4 a, vfloat4 b) { return _mm_cmpeq_ps(a.v, b.v); }
TESSERA_FORCEINLINE vmask4 operator!=(vfloat4 a, vfloat4 b) { return _mm_cmpneq_ps(a.v, b.v); }
TESSERA_FORCEINLINE vmask4 operator<(vfloat4 a, vfloat4 b) { return _mm_cmplt_ps(a.v, b.v); }
TESSERA_FORCEINLINE vmask4 operator<=(vfloat4 a, vfloat4 b) { return _mm_cmple_ps(a.v, b.v); }
TESSERA_FORCEINLINE vmask4 operator>(vfloat4 a, vfloat4 b) { return _mm_cmpgt_ps(a.v, b.v); }
TESSERA_FORCEINLINE vmask4 operator>=(vfloat4 a, vfloat4 b) { return _mm_cmpge_ps(a.v, b.v); }
/// Lane i = m[i] ? t[i] : f[i].
TESSERA_FORCEINLINE vfloat4 select(vmask4 m, vfloat4 t, vfloat4 f) {
    return _mm_blendv_ps(f.v, t.v, m.v);
}

// --- Exponent bits (simd/math.h) ---
/// 2^n, exact for -126 <= n <= 127; +0 below, +inf above (no denormals: see simd/math.h).
TESSERA_FORCEINLINE vfloat4 exp2i(vint4 n) {
    const vfloat4 pow2 = asFloat((n + vint4(127)) << 23);
    return select(n < vint4(-126), vfloat4(0.0f), select(n > vint4(127), vfloat4(__builtin_inff()), pow2));
}

// --- Debug printing ---
TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vfloat4 a) {
    return os << '<' << a[0] << ", " << a[1] << ", " << a[2] << ", " << a[3] << '>';
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
