// SPDX-License-Identifier: Apache-2.0
//
// simd/avx512/vdouble16.h — 16 doubles as two __m512d, lane-matched to vfloat16 / vmask16
// (lanes 0-7 in `lo`, 8-15 in `hi`). Only what the depth test needs. Lane results equal
// vdouble_n<16>'s bit for bit. Include through simd/simd.h only (avx512 TUs).
#pragma once

#include <cstdint>
#include <ostream>

#include "simd/avx512/intrinsics.h"
#include "simd/avx512/vfloat16.h"
#include "simd/avx512/vint16.h"
#include "simd/avx512/vmask16.h"
#include "simd/config.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

struct vdouble16 {
    static constexpr int kLanes = 16;
    __m512d lo, hi;

    // --- Constructors ---
    vdouble16() = default;
    TESSERA_FORCEINLINE vdouble16(__m512d l, __m512d h) : lo(l), hi(h) {}
    TESSERA_FORCEINLINE vdouble16(double x) : lo(_mm512_set1_pd(x)), hi(lo) {}   // broadcast

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE double operator[](int i) const {
        alignas(64) double lanes[16];
        _mm512_store_pd(lanes, lo);
        _mm512_store_pd(lanes + 8, hi);
        return lanes[i];
    }

    // --- Loads and stores ---
    static TESSERA_FORCEINLINE vdouble16 loadu(const double* p) {
        return {_mm512_loadu_pd(p), _mm512_loadu_pd(p + 8)};
    }
};

TESSERA_FORCEINLINE void storeu(double* p, vdouble16 a) {
    _mm512_storeu_pd(p, a.lo);
    _mm512_storeu_pd(p + 8, a.hi);
}
/// Writes only the lanes set in `m`.
TESSERA_FORCEINLINE void store(vmask16 m, double* p, vdouble16 a) {
    _mm512_mask_storeu_pd(p, __mmask8(m.v & 0xFF), a.lo);
    _mm512_mask_storeu_pd(p + 8, __mmask8(m.v >> 8), a.hi);
}

/// Lane i = m[i] ? t[i] : f[i] (a blend; with a load and a store, the masked store the
/// depth test needs without vmaskmov, which is slow on AMD cores).
TESSERA_FORCEINLINE vdouble16 select(vmask16 m, vdouble16 t, vdouble16 f) {
    return {_mm512_mask_blend_pd(__mmask8(m.v & 0xFF), f.lo, t.lo), _mm512_mask_blend_pd(__mmask8(m.v >> 8), f.hi, t.hi)};
}

// --- Arithmetic ---
TESSERA_FORCEINLINE vdouble16 operator+(vdouble16 a, vdouble16 b) {
    return {_mm512_add_pd(a.lo, b.lo), _mm512_add_pd(a.hi, b.hi)};
}
TESSERA_FORCEINLINE vdouble16 operator-(vdouble16 a, vdouble16 b) {
    return {_mm512_sub_pd(a.lo, b.lo), _mm512_sub_pd(a.hi, b.hi)};
}
TESSERA_FORCEINLINE vdouble16 operator*(vdouble16 a, vdouble16 b) {
    return {_mm512_mul_pd(a.lo, b.lo), _mm512_mul_pd(a.hi, b.hi)};
}
/// Clears the sign bit, NaN included.
TESSERA_FORCEINLINE vdouble16 abs(vdouble16 a) {
    const __m512i m = _mm512_set1_epi64(0x7fffffffffffffffll);
    return {_mm512_castsi512_pd(_mm512_and_si512(_mm512_castpd_si512(a.lo), m)),
            _mm512_castsi512_pd(_mm512_and_si512(_mm512_castpd_si512(a.hi), m))};
}
/// IEEE division, correctly rounded (the view depth 1 / key of shade).
TESSERA_FORCEINLINE vdouble16 operator/(vdouble16 a, vdouble16 b) {
    return {_mm512_div_pd(a.lo, b.lo), _mm512_div_pd(a.hi, b.hi)};
}
/// IEEE square root, correctly rounded.
TESSERA_FORCEINLINE vdouble16 sqrt(vdouble16 a) { return {_mm512_sqrt_pd(a.lo), _mm512_sqrt_pd(a.hi)}; }
/// a < b ? a : b: b when either is NaN.
TESSERA_FORCEINLINE vdouble16 min(vdouble16 a, vdouble16 b) {
    return {_mm512_min_pd(a.lo, b.lo), _mm512_min_pd(a.hi, b.hi)};
}
/// a > b ? a : b: b when either is NaN.
TESSERA_FORCEINLINE vdouble16 max(vdouble16 a, vdouble16 b) {
    return {_mm512_max_pd(a.lo, b.lo), _mm512_max_pd(a.hi, b.hi)};
}

// --- Conversions and comparison (ordered: false if either is NaN) ---
/// Exact: every int32 is a double.
TESSERA_FORCEINLINE vdouble16 toDouble(vint16 a) {
    return {_mm512_cvtepi32_pd(_mm512_castsi512_si256(a.v)), _mm512_cvtepi32_pd(_mm512_extracti64x4_epi64(a.v, 1))};
}
/// Exact: every float is a double.
TESSERA_FORCEINLINE vdouble16 toDouble(vfloat16 a) {
    const __m256 hi = _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(a.v), 1));
    return {_mm512_cvtps_pd(_mm512_castps512_ps256(a.v)), _mm512_cvtps_pd(hi)};
}
/// Rounds to nearest even (the default MXCSR), as float(double) does.
TESSERA_FORCEINLINE vfloat16 toFloat(vdouble16 a) {
    const __m512d lo = _mm512_castps_pd(_mm512_castps256_ps512(_mm512_cvtpd_ps(a.lo)));
    return _mm512_castpd_ps(_mm512_insertf64x4(lo, _mm256_castps_pd(_mm512_cvtpd_ps(a.hi)), 1));
}
TESSERA_FORCEINLINE vmask16 operator>(vdouble16 a, vdouble16 b) {
    __mmask8 l = _mm512_cmp_pd_mask(a.lo, b.lo, _CMP_GT_OQ);
    __mmask8 h = _mm512_cmp_pd_mask(a.hi, b.hi, _CMP_GT_OQ);
    // Same g++ 12.2 guard as movemask() in vmask16.h: no compare fused with the extension.
    __asm__("" : "+k"(l), "+k"(h));
    return __mmask16(uint32_t(l) | (uint32_t(h) << 8));
}

TESSERA_FORCEINLINE vmask16 operator<(vdouble16 a, vdouble16 b) { return b > a; }

// --- Debug printing ---
TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vdouble16 a) {
    os << '<';
    for (int i = 0; i < 16; ++i) os << (i ? ", " : "") << a[i];
    return os << '>';
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
