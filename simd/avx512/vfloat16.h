// SPDX-License-Identifier: Apache-2.0
//
// simd/avx512/vfloat16.h — 16-lane float vector on AVX-512, plus the float <-> int
// conversions. Lane results equal vfloat_n<16>'s bit for bit except fmadd (fused here) and
// rcp (rcp14ps; see simd/scalar/vfloat_n.h). Include through simd/simd.h only.
#pragma once

#include <cstdint>
#include <ostream>

#include "simd/avx512/intrinsics.h"
#include "simd/avx512/vint16.h"
#include "simd/avx512/vmask16.h"
#include "simd/config.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

struct vfloat16 {
    static constexpr int kLanes = 16;
    __m512 v;

    // --- Constructors ---
    vfloat16() = default;
    TESSERA_FORCEINLINE vfloat16(__m512 a) : v(a) {}
    TESSERA_FORCEINLINE vfloat16(float x) : v(_mm512_set1_ps(x)) {}   // broadcast

    // --- Constants ---
    TESSERA_FORCEINLINE explicit vfloat16(ZeroTy) : v(_mm512_setzero_ps()) {}
    TESSERA_FORCEINLINE explicit vfloat16(OneTy) : v(_mm512_set1_ps(1.0f)) {}
    TESSERA_FORCEINLINE explicit vfloat16(StepTy)
        : v(_mm512_setr_ps(0.0f, 1.0f, 2.0f, 3.0f, 4.0f, 5.0f, 6.0f, 7.0f, 8.0f, 9.0f, 10.0f, 11.0f,
                           12.0f, 13.0f, 14.0f, 15.0f)) {}

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE float operator[](int i) const {
        alignas(64) float lanes[16];
        _mm512_store_ps(lanes, v);
        return lanes[i];
    }

    // --- Loads and stores ---
    /// `p` 64-byte aligned.
    static TESSERA_FORCEINLINE vfloat16 load(const float* p) { return _mm512_load_ps(p); }
    static TESSERA_FORCEINLINE vfloat16 loadu(const float* p) { return _mm512_loadu_ps(p); }
    static TESSERA_FORCEINLINE vfloat16 broadcast(const float* p) { return _mm512_set1_ps(*p); }
};

/// `p` 64-byte aligned.
TESSERA_FORCEINLINE void store(float* p, vfloat16 a) { _mm512_store_ps(p, a.v); }
TESSERA_FORCEINLINE void storeu(float* p, vfloat16 a) { _mm512_storeu_ps(p, a.v); }
/// Non-temporal store (no read for ownership, not kept in cache), `p` 64-byte aligned; weakly
/// ordered: the writer fences (simd::streamFence) before another thread may read.
TESSERA_FORCEINLINE void stream(float* p, vfloat16 a) { _mm512_stream_ps(p, a.v); }
/// p[4i + 0..3] = a[i], b[i], c[i], d[i] for every lane i: four planes stored as RGBA pixels
/// (4 * kLanes floats from p, no alignment needed). A transpose in registers on SIMD ISAs.
/// `nonTemporal`: streamed, p aligned to a vector, as stream() requires.
TESSERA_FORCEINLINE void storeInterleaved4(float* p, vfloat16 a, vfloat16 b, vfloat16 c, vfloat16 d,
                                           bool nonTemporal = false) {
    // Per 128-bit quarter q: a 4x4 transpose, u_j.q = pixel 4q + j; then the quarters reordered.
    const __m512 t0 = _mm512_unpacklo_ps(a.v, b.v), t1 = _mm512_unpackhi_ps(a.v, b.v);
    const __m512 t2 = _mm512_unpacklo_ps(c.v, d.v), t3 = _mm512_unpackhi_ps(c.v, d.v);
    const __m512 u0 = _mm512_shuffle_ps(t0, t2, 0x44), u1 = _mm512_shuffle_ps(t0, t2, 0xEE);
    const __m512 u2 = _mm512_shuffle_ps(t1, t3, 0x44), u3 = _mm512_shuffle_ps(t1, t3, 0xEE);
    const __m512 v0 = _mm512_shuffle_f32x4(u0, u1, 0x44), v1 = _mm512_shuffle_f32x4(u2, u3, 0x44);  // q 0, 1
    const __m512 v2 = _mm512_shuffle_f32x4(u0, u1, 0xEE), v3 = _mm512_shuffle_f32x4(u2, u3, 0xEE);  // q 2, 3
    const __m512 r[4] = {_mm512_shuffle_f32x4(v0, v1, 0x88), _mm512_shuffle_f32x4(v0, v1, 0xDD),
                         _mm512_shuffle_f32x4(v2, v3, 0x88), _mm512_shuffle_f32x4(v2, v3, 0xDD)};
    for (int i = 0; i < 4; ++i) nonTemporal ? _mm512_stream_ps(p + 16 * i, r[i]) : _mm512_storeu_ps(p + 16 * i, r[i]);
}
/// p[2i], p[2i + 1] = a[i], b[i] for every lane i: two planes stored as pairs (2 * kLanes
/// floats from p, no alignment needed). Moves bits only, so it serves integer pairs too
/// (through asFloat).
TESSERA_FORCEINLINE void storeInterleaved2(float* p, vfloat16 a, vfloat16 b) {
    const __m512 lo = _mm512_unpacklo_ps(a.v, b.v);  // pairs 0 1 | 4 5 | 8 9 | 12 13
    const __m512 hi = _mm512_unpackhi_ps(a.v, b.v);  // pairs 2 3 | 6 7 | 10 11 | 14 15
    // Quarters in pair order: lo.0 hi.0 lo.1 hi.1, then lo.2 hi.2 lo.3 hi.3.
    const __m512i first = _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 4, 5, 6, 7, 20, 21, 22, 23);
    const __m512i second = _mm512_setr_epi32(8, 9, 10, 11, 24, 25, 26, 27, 12, 13, 14, 15, 28, 29, 30, 31);
    _mm512_storeu_ps(p, _mm512_permutex2var_ps(lo, first, hi));
    _mm512_storeu_ps(p + 16, _mm512_permutex2var_ps(lo, second, hi));
}
namespace detail {
// The index vectors of two chained permutex2var (indices 0-15 pick from the first operand,
// 16-31 from the second), built from the rule they implement rather than written out.
struct PermutePair {
    alignas(64) int32_t first[16];
    alignas(64) int32_t second[16];
};
// loadDeinterleave3, plane k: lane e is word 3e + k of v0:v1:v2, picked from v0:v1 where
// 3e + k < 32, then from v2.
constexpr PermutePair deinterleave3(int k) {
    PermutePair p{};
    for (int e = 0; e < 16; ++e) {
        const int w = 3 * e + k;
        p.first[e] = w < 32 ? w : 0;
        p.second[e] = w < 32 ? e : 16 + (w - 32);
    }
    return p;
}
// storeInterleaved3, output vector j: word 16j + s is lane (16j + s) / 3 of plane
// (16j + s) mod 3, picked from a:b, then from c.
constexpr PermutePair interleave3(int j) {
    PermutePair p{};
    for (int s = 0; s < 16; ++s) {
        const int w = 16 * j + s, plane = w % 3, lane = w / 3;
        p.first[s] = plane == 0 ? lane : plane == 1 ? 16 + lane : 0;
        p.second[s] = plane == 2 ? 16 + lane : s;
    }
    return p;
}
TESSERA_FORCEINLINE __m512 permute2(__m512 x, __m512 y, __m512 z, const PermutePair& p) {
    const __m512 t = _mm512_permutex2var_ps(x, _mm512_load_si512(p.first), y);
    return _mm512_permutex2var_ps(t, _mm512_load_si512(p.second), z);
}
}  // namespace detail
/// a[i], b[i], c[i] = p[3i], p[3i + 1], p[3i + 2] for every lane i: 3 * kLanes packed floats
/// (xyz triples) loaded as three planes, no alignment needed. Plain loads and shuffles on SIMD
/// ISAs, where a gather of the same floats costs far more. Moves bits only, so it serves
/// integer triples too (through asInt).
TESSERA_FORCEINLINE void loadDeinterleave3(const float* p, vfloat16& a, vfloat16& b, vfloat16& c) {
    static constexpr detail::PermutePair kPlane[3] = {detail::deinterleave3(0), detail::deinterleave3(1),
                                                      detail::deinterleave3(2)};
    const __m512 v0 = _mm512_loadu_ps(p), v1 = _mm512_loadu_ps(p + 16), v2 = _mm512_loadu_ps(p + 32);
    a.v = detail::permute2(v0, v1, v2, kPlane[0]);
    b.v = detail::permute2(v0, v1, v2, kPlane[1]);
    c.v = detail::permute2(v0, v1, v2, kPlane[2]);
}
/// p[3i + 0..2] = a[i], b[i], c[i] for every lane i: three planes stored as xyz triples
/// (3 * kLanes floats from p, no alignment needed), the inverse of loadDeinterleave3.
TESSERA_FORCEINLINE void storeInterleaved3(float* p, vfloat16 a, vfloat16 b, vfloat16 c) {
    static constexpr detail::PermutePair kOutput[3] = {detail::interleave3(0), detail::interleave3(1),
                                                       detail::interleave3(2)};
    for (int j = 0; j < 3; ++j) _mm512_storeu_ps(p + 16 * j, detail::permute2(a.v, b.v, c.v, kOutput[j]));
}
/// Writes only the lanes set in `m`; the others are neither written nor fault.
TESSERA_FORCEINLINE void store(vmask16 m, float* p, vfloat16 a) {
    _mm512_mask_storeu_ps(p, m.v, a.v);
}
/// Lane i = base[idx[i]]; every index must be in range.
TESSERA_FORCEINLINE vfloat16 gather(const float* base, vint16 idx) {
    return _mm512_i32gather_ps(idx.v, base, 4);
}
/// a[i], b[i], c[i], d[i] = the four floats at base + kStride * idx[i]: kLanes rows of a
/// flat per-vertex array (kStride 4: x y z w; 3: x y z and the next row's first float, so
/// the array needs one readable float after its last row). One unaligned load per row and
/// a 4x4 transpose per 128-bit block, as on SSE4.1 and AVX2: four 16-lane gathers were
/// most of the shading kernel's samples on the dragon on an AMD Zen 4 core (perf), whose
/// gathers issue a load per lane, and Intel's are slower still under the GDS microcode
/// mitigation. Moves bits only.
template <int kStride>
TESSERA_FORCEINLINE void gatherRows4(const float* base, vint16 idx, vfloat16& a, vfloat16& b, vfloat16& c,
                                     vfloat16& d) {
    alignas(64) int32_t at[16];
    _mm512_store_si512(at, idx.v);
    auto row = [&](int l) { return _mm_loadu_ps(base + kStride * size_t(uint32_t(at[l]))); };
    // Rows l, l + 4, l + 8, l + 12 in the four blocks: block j then holds rows 4j .. 4j + 3,
    // and the per-block transpose below is AVX2's per-half one (vfloat8.h), block-wide.
    auto blocks = [&](int l) { return detail::fromBlocks(row(l), row(l + 4), row(l + 8), row(l + 12)); };
    const __m512 r0 = blocks(0), r1 = blocks(1), r2 = blocks(2), r3 = blocks(3);
    const __m512 t0 = _mm512_unpacklo_ps(r0, r1), t1 = _mm512_unpacklo_ps(r2, r3);  // x0 x1 y0 y1, x2 x3 y2 y3
    const __m512 t2 = _mm512_unpackhi_ps(r0, r1), t3 = _mm512_unpackhi_ps(r2, r3);  // z0 z1 w0 w1, z2 z3 w2 w3
    a.v = _mm512_shuffle_ps(t0, t1, _MM_SHUFFLE(1, 0, 1, 0));
    b.v = _mm512_shuffle_ps(t0, t1, _MM_SHUFFLE(3, 2, 3, 2));
    c.v = _mm512_shuffle_ps(t2, t3, _MM_SHUFFLE(1, 0, 1, 0));
    d.v = _mm512_shuffle_ps(t2, t3, _MM_SHUFFLE(3, 2, 3, 2));
}
/// r[c][i] = base[kStride * idx[i] + c] for c < 8: eight floats a row (kStride 3: two
/// R G B texels side by side and two floats of the next, so the array needs two readable
/// floats after its last texel pair). One 256-bit load a row, rows l and l + 8 in one ZMM,
/// then AVX2's 8x8 transpose in each half and one two-source permute a column: half the
/// loads and index moves of two gatherRows4 for a texture row's texels x and x + 1.
/// Moves bits only.
template <int kStride>
TESSERA_FORCEINLINE void gatherRows8(const float* base, vint16 idx, vfloat16 (&r)[8]) {
    alignas(64) int32_t at[16];
    _mm512_store_si512(at, idx.v);
    auto row = [&](int l) { return _mm256_loadu_ps(base + kStride * size_t(uint32_t(at[l]))); };
    __m512 z[8];
    for (int l = 0; l < 8; ++l) z[l] = _mm512_insertf32x8(_mm512_castps256_ps512(row(l)), row(l + 8), 1);
    __m512 t[8], u[8];
    for (int k = 0; k < 4; ++k) {
        t[2 * k] = _mm512_unpacklo_ps(z[2 * k], z[2 * k + 1]);  // per block: a0 b0 a1 b1 (a4 b4 a5 b5)
        t[2 * k + 1] = _mm512_unpackhi_ps(z[2 * k], z[2 * k + 1]);  // a2 b2 a3 b3 (a6 b6 a7 b7)
    }
    for (int k = 0; k < 2; ++k) {  // rows 0-3 (k = 0) and 4-7 of each half
        u[4 * k + 0] = _mm512_shuffle_ps(t[4 * k], t[4 * k + 2], _MM_SHUFFLE(1, 0, 1, 0));      // columns 0, 4
        u[4 * k + 1] = _mm512_shuffle_ps(t[4 * k], t[4 * k + 2], _MM_SHUFFLE(3, 2, 3, 2));      // 1, 5
        u[4 * k + 2] = _mm512_shuffle_ps(t[4 * k + 1], t[4 * k + 3], _MM_SHUFFLE(1, 0, 1, 0));  // 2, 6
        u[4 * k + 3] = _mm512_shuffle_ps(t[4 * k + 1], t[4 * k + 3], _MM_SHUFFLE(3, 2, 3, 2));  // 3, 7
    }
    // Column c (c < 4) is block 0 of u[c] (rows 0-3), block 0 of u[c + 4] (rows 4-7), then
    // their blocks 2 (rows 8-15); column c + 4 the same from blocks 1 and 3.
    const __m512i low = _mm512_setr_epi32(0, 1, 2, 3, 16, 17, 18, 19, 8, 9, 10, 11, 24, 25, 26, 27);
    const __m512i high = _mm512_setr_epi32(4, 5, 6, 7, 20, 21, 22, 23, 12, 13, 14, 15, 28, 29, 30, 31);
    for (int c = 0; c < 4; ++c) {
        r[c].v = _mm512_permutex2var_ps(u[c], low, u[c + 4]);
        r[c + 4].v = _mm512_permutex2var_ps(u[c], high, u[c + 4]);
    }
}
// --- Arithmetic ---
TESSERA_FORCEINLINE vfloat16 operator+(vfloat16 a, vfloat16 b) { return _mm512_add_ps(a.v, b.v); }
TESSERA_FORCEINLINE vfloat16 operator-(vfloat16 a, vfloat16 b) { return _mm512_sub_ps(a.v, b.v); }
TESSERA_FORCEINLINE vfloat16 operator*(vfloat16 a, vfloat16 b) { return _mm512_mul_ps(a.v, b.v); }
TESSERA_FORCEINLINE vfloat16 operator/(vfloat16 a, vfloat16 b) { return _mm512_div_ps(a.v, b.v); }
/// Flips the sign bit, NaN included.
TESSERA_FORCEINLINE vfloat16 operator-(vfloat16 a) {
    return _mm512_xor_ps(a.v, _mm512_set1_ps(-0.0f));
}
TESSERA_FORCEINLINE vfloat16& operator+=(vfloat16& a, vfloat16 b) { return a = a + b; }
TESSERA_FORCEINLINE vfloat16& operator-=(vfloat16& a, vfloat16 b) { return a = a - b; }
TESSERA_FORCEINLINE vfloat16& operator*=(vfloat16& a, vfloat16 b) { return a = a * b; }

/// a < b ? a : b: b when either is NaN or both are zeros.
TESSERA_FORCEINLINE vfloat16 min(vfloat16 a, vfloat16 b) { return _mm512_min_ps(a.v, b.v); }
/// a > b ? a : b: b when either is NaN or both are zeros.
TESSERA_FORCEINLINE vfloat16 max(vfloat16 a, vfloat16 b) { return _mm512_max_ps(a.v, b.v); }
/// Clears the sign bit, NaN included.
TESSERA_FORCEINLINE vfloat16 abs(vfloat16 a) { return _mm512_abs_ps(a.v); }
TESSERA_FORCEINLINE vfloat16 sqrt(vfloat16 a) { return _mm512_sqrt_ps(a.v); }
TESSERA_FORCEINLINE vfloat16 floor(vfloat16 a) {
    return _mm512_roundscale_ps(a.v, _MM_FROUND_TO_NEG_INF | _MM_FROUND_NO_EXC);
}
/// To the nearest integer, ties to even.
TESSERA_FORCEINLINE vfloat16 round(vfloat16 a) {
    return _mm512_roundscale_ps(a.v, _MM_FROUND_TO_NEAREST_INT | _MM_FROUND_NO_EXC);
}
/// a * b + c with ONE rounding (vfmadd). Not bit-exact across ISAs: shading only.
TESSERA_FORCEINLINE vfloat16 fmadd(vfloat16 a, vfloat16 b, vfloat16 c) {
    return _mm512_fmadd_ps(a.v, b.v, c.v);
}
/// Approximate 1/a (rcp14ps, relative error < 2^-14). Not bit-exact across ISAs.
TESSERA_FORCEINLINE vfloat16 rcp(vfloat16 a) { return _mm512_rcp14_ps(a.v); }

// --- Conversions ---
/// Truncates toward zero; NaN and out-of-range give INT32_MIN, also for constants (opaque).
TESSERA_FORCEINLINE vint16 toInt(vfloat16 a) {
    TESSERA_OPAQUE(a.v);
    return _mm512_cvttps_epi32(a.v);
}
/// Rounds to nearest even (assumes the default MXCSR); NaN and out-of-range give INT32_MIN.
TESSERA_FORCEINLINE vint16 toIntRound(vfloat16 a) { return _mm512_cvtps_epi32(a.v); }
/// Rounds to nearest even where |a| > 2^24.
TESSERA_FORCEINLINE vfloat16 toFloat(vint16 a) { return _mm512_cvtepi32_ps(a.v); }
TESSERA_FORCEINLINE vint16 asInt(vfloat16 a) { return _mm512_castps_si512(a.v); }
TESSERA_FORCEINLINE vfloat16 asFloat(vint16 a) { return _mm512_castsi512_ps(a.v); }
/// The biased exponent field (bits 30..23) of each lane, 0..255: 0 for zeros and denormals,
/// 255 for infinities and NaNs. With significand(), the frexp of a normal float (log, pow).
TESSERA_FORCEINLINE vint16 exponentField(vfloat16 a) {
    return _mm512_and_si512(_mm512_srli_epi32(_mm512_castps_si512(a.v), 23), _mm512_set1_epi32(0xff));
}
/// |a| with its exponent field set to 127: in [1, 2) for a normal float, a == +-significand(a)
/// * 2^(exponentField(a) - 127); 1 + fraction for zeros and denormals.
TESSERA_FORCEINLINE vfloat16 significand(vfloat16 a) {
    const __m512i bits = _mm512_and_si512(_mm512_castps_si512(a.v), _mm512_set1_epi32(0x007fffff));
    return _mm512_castsi512_ps(_mm512_or_si512(bits, _mm512_set1_epi32(0x3f800000)));
}

// --- Comparison and select (ordered: false if either is NaN, except !=) ---
TESSERA_FORCEINLINE vmask16 operator==(vfloat16 a, vfloat16 b) {
    return _mm512_cmp_ps_mask(a.v, b.v, _CMP_EQ_OQ);
}
TESSERA_FORCEINLINE vmask16 operator!=(vfloat16 a, vfloat16 b) {
    return _mm512_cmp_ps_mask(a.v, b.v, _CMP_NEQ_UQ);
}
TESSERA_FORCEINLINE vmask16 operator<(vfloat16 a, vfloat16 b) {
    return _mm512_cmp_ps_mask(a.v, b.v, _CMP_LT_OQ);
}
TESSERA_FORCEINLINE vmask16 operator<=(vfloat16 a, vfloat16 b) {
    return _mm512_cmp_ps_mask(a.v, b.v, _CMP_LE_OQ);
}
TESSERA_FORCEINLINE vmask16 operator>(vfloat16 a, vfloat16 b) {
    return _mm512_cmp_ps_mask(a.v, b.v, _CMP_GT_OQ);
}
TESSERA_FORCEINLINE vmask16 operator>=(vfloat16 a, vfloat16 b) {
    return _mm512_cmp_ps_mask(a.v, b.v, _CMP_GE_OQ);
}
/// Lane i = m[i] ? t[i] : f[i].
TESSERA_FORCEINLINE vfloat16 select(vmask16 m, vfloat16 t, vfloat16 f) {
    return _mm512_mask_blend_ps(m.v, f.v, t.v);
}

// --- Exponent bits (simd/math.h) ---
/// 2^n, exact for -126 <= n <= 127; +0 below, +inf above (no denormals: see simd/math.h).
TESSERA_FORCEINLINE vfloat16 exp2i(vint16 n) {
    const vfloat16 pow2 = asFloat((n + vint16(127)) << 23);
    return select(n < vint16(-126), vfloat16(0.0f), select(n > vint16(127), vfloat16(__builtin_inff()), pow2));
}

// --- Debug printing ---
TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vfloat16 a) {
    os << '<';
    for (int i = 0; i < 16; ++i) os << (i ? ", " : "") << a[i];
    return os << '>';
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
