// SPDX-License-Identifier: Apache-2.0
//
// simd/avx2/vfloat8.h — 8-lane float vector on AVX2 + FMA, plus the float <-> int
// conversions. Lane results equal vfloat_n<8>'s bit for bit except fmadd (fused here) and
// rcp (see simd/scalar/vfloat_n.h). Include through simd/simd.h only (avx2 TUs).
#pragma once

#include <immintrin.h>

#include <cstdint>
#include <ostream>

#include "simd/avx2/vint8.h"
#include "simd/avx2/vmask8.h"
#include "simd/config.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

struct vfloat8 {
    static constexpr int kLanes = 8;
    __m256 v;

    // --- Constructors ---
    vfloat8() = default;
    TESSERA_FORCEINLINE vfloat8(__m256 a) : v(a) {}
    TESSERA_FORCEINLINE vfloat8(float x) : v(_mm256_set1_ps(x)) {}   // broadcast

    // --- Constants ---
    TESSERA_FORCEINLINE explicit vfloat8(ZeroTy) : v(_mm256_setzero_ps()) {}
    TESSERA_FORCEINLINE explicit vfloat8(OneTy) : v(_mm256_set1_ps(1.0f)) {}
    TESSERA_FORCEINLINE explicit vfloat8(StepTy)
        : v(_mm256_setr_ps(0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f)) {}

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE float operator[](int i) const {
        alignas(32) float lanes[8];
        _mm256_store_ps(lanes, v);
        return lanes[i];
    }

    // --- Loads and stores ---
    /// `p` 32-byte aligned.
    static TESSERA_FORCEINLINE vfloat8 load(const float* p) { return _mm256_load_ps(p); }
    static TESSERA_FORCEINLINE vfloat8 loadu(const float* p) { return _mm256_loadu_ps(p); }
    static TESSERA_FORCEINLINE vfloat8 broadcast(const float* p) { return _mm256_broadcast_ss(p); }
};

/// `p` 32-byte aligned.
TESSERA_FORCEINLINE void store(float* p, vfloat8 a) { _mm256_store_ps(p, a.v); }
TESSERA_FORCEINLINE void storeu(float* p, vfloat8 a) { _mm256_storeu_ps(p, a.v); }
/// Non-temporal store (no read for ownership, not kept in cache), `p` 32-byte aligned; weakly
/// ordered: the writer fences (simd::streamFence) before another thread may read.
TESSERA_FORCEINLINE void stream(float* p, vfloat8 a) { _mm256_stream_ps(p, a.v); }
/// p[4i + 0..3] = a[i], b[i], c[i], d[i] for every lane i: four planes stored as RGBA pixels
/// (4 * kLanes floats from p, no alignment needed). A transpose in registers on SIMD ISAs.
/// `nonTemporal`: streamed, p aligned to a vector, as stream() requires.
TESSERA_FORCEINLINE void storeInterleaved4(float* p, vfloat8 a, vfloat8 b, vfloat8 c, vfloat8 d,
                                           bool nonTemporal = false) {
    // Per 128-bit half: a 4x4 transpose (pixels 0-3 low, 4-7 high), then the halves reordered.
    const __m256 t0 = _mm256_unpacklo_ps(a.v, b.v), t1 = _mm256_unpackhi_ps(a.v, b.v);
    const __m256 t2 = _mm256_unpacklo_ps(c.v, d.v), t3 = _mm256_unpackhi_ps(c.v, d.v);
    const __m256 u0 = _mm256_shuffle_ps(t0, t2, 0x44), u1 = _mm256_shuffle_ps(t0, t2, 0xEE);
    const __m256 u2 = _mm256_shuffle_ps(t1, t3, 0x44), u3 = _mm256_shuffle_ps(t1, t3, 0xEE);
    const __m256 r[4] = {_mm256_permute2f128_ps(u0, u1, 0x20), _mm256_permute2f128_ps(u2, u3, 0x20),
                         _mm256_permute2f128_ps(u0, u1, 0x31), _mm256_permute2f128_ps(u2, u3, 0x31)};
    for (int i = 0; i < 4; ++i) nonTemporal ? _mm256_stream_ps(p + 8 * i, r[i]) : _mm256_storeu_ps(p + 8 * i, r[i]);
}
/// p[2i], p[2i + 1] = a[i], b[i] for every lane i: two planes stored as pairs (2 * kLanes
/// floats from p, no alignment needed). Moves bits only, so it serves integer pairs too
/// (through asFloat): stage 1's snapped positions, which a scalar loop stored one word at a
/// time.
TESSERA_FORCEINLINE void storeInterleaved2(float* p, vfloat8 a, vfloat8 b) {
    const __m256 lo = _mm256_unpacklo_ps(a.v, b.v);  // pairs 0 1 | 4 5
    const __m256 hi = _mm256_unpackhi_ps(a.v, b.v);  // pairs 2 3 | 6 7
    _mm256_storeu_ps(p, _mm256_permute2f128_ps(lo, hi, 0x20));
    _mm256_storeu_ps(p + 8, _mm256_permute2f128_ps(lo, hi, 0x31));
}
/// a[i], b[i], c[i] = p[3i], p[3i + 1], p[3i + 2] for every lane i: 3 * kLanes packed floats
/// (xyz triples) loaded as three planes, no alignment needed. Plain loads and shuffles on SIMD
/// ISAs, where a gather of the same floats costs far more. Moves bits only, so it serves
/// integer triples too (through asInt).
TESSERA_FORCEINLINE void loadDeinterleave3(const float* p, vfloat8& a, vfloat8& b, vfloat8& c) {
    const __m256 v0 = _mm256_loadu_ps(p), v1 = _mm256_loadu_ps(p + 8), v2 = _mm256_loadu_ps(p + 16);
    // Element e of plane k is p[3e + k]. Blending slot s from v[(s - k) mod 3] puts every
    // wanted float in some slot (p[3e + k] sits in slot (3e + k) mod 8 of v[(3e + k) / 8]);
    // one permute then orders the slots by lane.
    const __m256 ta = _mm256_blend_ps(_mm256_blend_ps(v0, v1, 0x92), v2, 0x24);
    const __m256 tb = _mm256_blend_ps(_mm256_blend_ps(v0, v1, 0x24), v2, 0x49);
    const __m256 tc = _mm256_blend_ps(_mm256_blend_ps(v0, v1, 0x49), v2, 0x92);
    a.v = _mm256_permutevar8x32_ps(ta, _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
    b.v = _mm256_permutevar8x32_ps(tb, _mm256_setr_epi32(1, 4, 7, 2, 5, 0, 3, 6));
    c.v = _mm256_permutevar8x32_ps(tc, _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
}
/// p[3i + 0..2] = a[i], b[i], c[i] for every lane i: three planes stored as xyz triples
/// (3 * kLanes floats from p, no alignment needed), the inverse of loadDeinterleave3.
TESSERA_FORCEINLINE void storeInterleaved3(float* p, vfloat8 a, vfloat8 b, vfloat8 c) {
    // loadDeinterleave3 run backwards: each plane permuted into the slots it occupies, then
    // output vector j blends slot s from plane (s - j) mod 3.
    const __m256 ta = _mm256_permutevar8x32_ps(a.v, _mm256_setr_epi32(0, 3, 6, 1, 4, 7, 2, 5));
    const __m256 tb = _mm256_permutevar8x32_ps(b.v, _mm256_setr_epi32(5, 0, 3, 6, 1, 4, 7, 2));
    const __m256 tc = _mm256_permutevar8x32_ps(c.v, _mm256_setr_epi32(2, 5, 0, 3, 6, 1, 4, 7));
    _mm256_storeu_ps(p, _mm256_blend_ps(_mm256_blend_ps(ta, tb, 0x92), tc, 0x24));
    _mm256_storeu_ps(p + 8, _mm256_blend_ps(_mm256_blend_ps(ta, tb, 0x24), tc, 0x49));
    _mm256_storeu_ps(p + 16, _mm256_blend_ps(_mm256_blend_ps(ta, tb, 0x49), tc, 0x92));
}
/// Writes only the lanes set in `m`; the others are neither written nor fault (vmaskmovps).
TESSERA_FORCEINLINE void store(vmask8 m, float* p, vfloat8 a) {
    _mm256_maskstore_ps(p, m.asInt(), a.v);
}
/// Lane i = base[idx[i]]; every index must be in range.
TESSERA_FORCEINLINE vfloat8 gather(const float* base, vint8 idx) {
    return _mm256_i32gather_ps(base, idx.v, 4);
}
/// a[i], b[i], c[i], d[i] = the four floats at base + kStride * idx[i]: kLanes rows of a
/// flat per-vertex array (kStride 4: x y z w; 3: x y z and the next row's first float, so
/// the array needs one readable float after its last row). One unaligned load per row and
/// a transpose on every SIMD ISA, a fraction of the micro-ops of three or four 32-bit
/// gathers (AVX-512 too: simd/avx512/vfloat16.h has the numbers). Moves bits only.
template <int kStride>
TESSERA_FORCEINLINE void gatherRows4(const float* base, vint8 idx, vfloat8& a, vfloat8& b, vfloat8& c, vfloat8& d) {
    alignas(32) int32_t at[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(at), idx.v);
    auto row = [&](int l) { return _mm_loadu_ps(base + kStride * size_t(uint32_t(at[l]))); };
    // Rows l and l + 4 in the two halves, then a 4x4 transpose per half.
    const __m256 r0 = _mm256_insertf128_ps(_mm256_castps128_ps256(row(0)), row(4), 1);
    const __m256 r1 = _mm256_insertf128_ps(_mm256_castps128_ps256(row(1)), row(5), 1);
    const __m256 r2 = _mm256_insertf128_ps(_mm256_castps128_ps256(row(2)), row(6), 1);
    const __m256 r3 = _mm256_insertf128_ps(_mm256_castps128_ps256(row(3)), row(7), 1);
    const __m256 t0 = _mm256_unpacklo_ps(r0, r1), t1 = _mm256_unpacklo_ps(r2, r3);  // x0 x1 y0 y1, x2 x3 y2 y3
    const __m256 t2 = _mm256_unpackhi_ps(r0, r1), t3 = _mm256_unpackhi_ps(r2, r3);  // z0 z1 w0 w1, z2 z3 w2 w3
    a.v = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(1, 0, 1, 0));
    b.v = _mm256_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 2, 3, 2));
    c.v = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(1, 0, 1, 0));
    d.v = _mm256_shuffle_ps(t2, t3, _MM_SHUFFLE(3, 2, 3, 2));
}
/// r[c][i] = base[kStride * idx[i] + c] for c < 8: eight floats a row (kStride 3: two
/// R G B texels side by side and two floats of the next, so the array needs two readable
/// floats after its last texel pair). One 256-bit load a row and an 8x8 transpose: half the
/// loads of two gatherRows4 for a texture row's texels x and x + 1. Moves bits only.
template <int kStride>
TESSERA_FORCEINLINE void gatherRows8(const float* base, vint8 idx, vfloat8 (&r)[8]) {
    alignas(32) int32_t at[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(at), idx.v);
    __m256 z[8], t[8], u[8];
    for (int l = 0; l < 8; ++l) z[l] = _mm256_loadu_ps(base + kStride * size_t(uint32_t(at[l])));
    for (int k = 0; k < 4; ++k) {
        t[2 * k] = _mm256_unpacklo_ps(z[2 * k], z[2 * k + 1]);      // a0 b0 a1 b1 | a4 b4 a5 b5
        t[2 * k + 1] = _mm256_unpackhi_ps(z[2 * k], z[2 * k + 1]);  // a2 b2 a3 b3 | a6 b6 a7 b7
    }
    for (int k = 0; k < 2; ++k) {  // rows 0-3 (k = 0) and 4-7
        u[4 * k + 0] = _mm256_shuffle_ps(t[4 * k], t[4 * k + 2], _MM_SHUFFLE(1, 0, 1, 0));      // columns 0 | 4
        u[4 * k + 1] = _mm256_shuffle_ps(t[4 * k], t[4 * k + 2], _MM_SHUFFLE(3, 2, 3, 2));      // 1 | 5
        u[4 * k + 2] = _mm256_shuffle_ps(t[4 * k + 1], t[4 * k + 3], _MM_SHUFFLE(1, 0, 1, 0));  // 2 | 6
        u[4 * k + 3] = _mm256_shuffle_ps(t[4 * k + 1], t[4 * k + 3], _MM_SHUFFLE(3, 2, 3, 2));  // 3 | 7
    }
    for (int c = 0; c < 4; ++c) {
        r[c].v = _mm256_permute2f128_ps(u[c], u[c + 4], 0x20);
        r[c + 4].v = _mm256_permute2f128_ps(u[c], u[c + 4], 0x31);
    }
}
// --- Arithmetic ---
TESSERA_FORCEINLINE vfloat8 operator+(vfloat8 a, vfloat8 b) { return _mm256_add_ps(a.v, b.v); }
TESSERA_FORCEINLINE vfloat8 operator-(vfloat8 a, vfloat8 b) { return _mm256_sub_ps(a.v, b.v); }
TESSERA_FORCEINLINE vfloat8 operator*(vfloat8 a, vfloat8 b) { return _mm256_mul_ps(a.v, b.v); }
TESSERA_FORCEINLINE vfloat8 operator/(vfloat8 a, vfloat8 b) { return _mm256_div_ps(a.v, b.v); }
/// Flips the sign bit, NaN included.
TESSERA_FORCEINLINE vfloat8 operator-(vfloat8 a) {
    return _mm256_xor_ps(a.v, _mm256_set1_ps(-0.0f));
}
TESSERA_FORCEINLINE vfloat8& operator+=(vfloat8& a, vfloat8 b) { return a = a + b; }
TESSERA_FORCEINLINE vfloat8& operator-=(vfloat8& a, vfloat8 b) { return a = a - b; }
TESSERA_FORCEINLINE vfloat8& operator*=(vfloat8& a, vfloat8 b) { return a = a * b; }

/// a < b ? a : b: b when either is NaN or both are zeros.
TESSERA_FORCEINLINE vfloat8 min(vfloat8 a, vfloat8 b) { return _mm256_min_ps(a.v, b.v); }
/// a > b ? a : b: b when either is NaN or both are zeros.
TESSERA_FORCEINLINE vfloat8 max(vfloat8 a, vfloat8 b) { return _mm256_max_ps(a.v, b.v); }
/// Clears the sign bit, NaN included.
TESSERA_FORCEINLINE vfloat8 abs(vfloat8 a) {
    return _mm256_and_ps(a.v, _mm256_castsi256_ps(_mm256_set1_epi32(0x7fffffff)));
}
TESSERA_FORCEINLINE vfloat8 sqrt(vfloat8 a) { return _mm256_sqrt_ps(a.v); }
TESSERA_FORCEINLINE vfloat8 floor(vfloat8 a) {
    return _mm256_round_ps(a.v, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
}
/// To the nearest integer, ties to even.
TESSERA_FORCEINLINE vfloat8 round(vfloat8 a) {
    return _mm256_round_ps(a.v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
}
/// a * b + c with ONE rounding (vfmadd). Not bit-exact across ISAs: shading only.
TESSERA_FORCEINLINE vfloat8 fmadd(vfloat8 a, vfloat8 b, vfloat8 c) {
    return _mm256_fmadd_ps(a.v, b.v, c.v);
}
/// Approximate 1/a (rcpps, relative error <= 1.5 * 2^-12). Not bit-exact across ISAs.
TESSERA_FORCEINLINE vfloat8 rcp(vfloat8 a) { return _mm256_rcp_ps(a.v); }

// --- Conversions ---
/// Truncates toward zero; NaN and out-of-range give INT32_MIN, also for constants (opaque).
TESSERA_FORCEINLINE vint8 toInt(vfloat8 a) {
    TESSERA_OPAQUE(a.v);
    return _mm256_cvttps_epi32(a.v);
}
/// Rounds to nearest even (assumes the default MXCSR); NaN and out-of-range give INT32_MIN.
TESSERA_FORCEINLINE vint8 toIntRound(vfloat8 a) { return _mm256_cvtps_epi32(a.v); }
/// Rounds to nearest even where |a| > 2^24.
TESSERA_FORCEINLINE vfloat8 toFloat(vint8 a) { return _mm256_cvtepi32_ps(a.v); }
TESSERA_FORCEINLINE vint8 asInt(vfloat8 a) { return _mm256_castps_si256(a.v); }
TESSERA_FORCEINLINE vfloat8 asFloat(vint8 a) { return _mm256_castsi256_ps(a.v); }
/// The biased exponent field (bits 30..23) of each lane, 0..255: 0 for zeros and denormals,
/// 255 for infinities and NaNs. With significand(), the frexp of a normal float (log, pow).
TESSERA_FORCEINLINE vint8 exponentField(vfloat8 a) {
    return _mm256_and_si256(_mm256_srli_epi32(_mm256_castps_si256(a.v), 23), _mm256_set1_epi32(0xff));
}
/// |a| with its exponent field set to 127: in [1, 2) for a normal float, a == +-significand(a)
/// * 2^(exponentField(a) - 127); 1 + fraction for zeros and denormals.
TESSERA_FORCEINLINE vfloat8 significand(vfloat8 a) {
    const __m256i bits = _mm256_and_si256(_mm256_castps_si256(a.v), _mm256_set1_epi32(0x007fffff));
    return _mm256_castsi256_ps(_mm256_or_si256(bits, _mm256_set1_epi32(0x3f800000)));
}

// --- Comparison and select (ordered: false if either is NaN, except !=) ---
TESSERA_FORCEINLINE vmask8 operator==(vfloat8 a, vfloat8 b) {
    return _mm256_cmp_ps(a.v, b.v, _CMP_EQ_OQ);
}
TESSERA_FORCEINLINE vmask8 operator!=(vfloat8 a, vfloat8 b) {
    return _mm256_cmp_ps(a.v, b.v, _CMP_NEQ_UQ);
}
TESSERA_FORCEINLINE vmask8 operator<(vfloat8 a, vfloat8 b) {
    return _mm256_cmp_ps(a.v, b.v, _CMP_LT_OQ);
}
TESSERA_FORCEINLINE vmask8 operator<=(vfloat8 a, vfloat8 b) {
    return _mm256_cmp_ps(a.v, b.v, _CMP_LE_OQ);
}
TESSERA_FORCEINLINE vmask8 operator>(vfloat8 a, vfloat8 b) {
    return _mm256_cmp_ps(a.v, b.v, _CMP_GT_OQ);
}
TESSERA_FORCEINLINE vmask8 operator>=(vfloat8 a, vfloat8 b) {
    return _mm256_cmp_ps(a.v, b.v, _CMP_GE_OQ);
}
/// Lane i = m[i] ? t[i] : f[i].
TESSERA_FORCEINLINE vfloat8 select(vmask8 m, vfloat8 t, vfloat8 f) {
    return _mm256_blendv_ps(f.v, t.v, m.v);
}

// --- Exponent bits (simd/math.h) ---
/// 2^n, exact for -126 <= n <= 127; +0 below, +inf above (no denormals: see simd/math.h).
TESSERA_FORCEINLINE vfloat8 exp2i(vint8 n) {
    const vfloat8 pow2 = asFloat((n + vint8(127)) << 23);
    return select(n < vint8(-126), vfloat8(0.0f), select(n > vint8(127), vfloat8(__builtin_inff()), pow2));
}

// --- Debug printing ---
TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vfloat8 a) {
    os << '<';
    for (int i = 0; i < 8; ++i) os << (i ? ", " : "") << a[i];
    return os << '>';
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
