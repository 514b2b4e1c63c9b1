// SPDX-License-Identifier: Apache-2.0
//
// simd/avx2/vdouble8.h — 8 doubles as two __m256d, lane-matched to vfloat8 / vmask8 (lanes
// 0-3 in `lo`, 4-7 in `hi`). Only what the depth test needs. Lane results equal
// vdouble_n<8>'s bit for bit. Include through simd/simd.h only (avx2 TUs).
#pragma once

#include <immintrin.h>

#include <ostream>

#include "simd/avx2/vfloat8.h"
#include "simd/avx2/vint8.h"
#include "simd/avx2/vmask8.h"
#include "simd/config.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

struct vdouble8 {
    static constexpr int kLanes = 8;
    __m256d lo, hi;

    // --- Constructors ---
    vdouble8() = default;
    TESSERA_FORCEINLINE vdouble8(__m256d l, __m256d h) : lo(l), hi(h) {}
    TESSERA_FORCEINLINE vdouble8(double x) : lo(_mm256_set1_pd(x)), hi(lo) {}   // broadcast

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE double operator[](int i) const {
        alignas(32) double lanes[8];
        _mm256_store_pd(lanes, lo);
        _mm256_store_pd(lanes + 4, hi);
        return lanes[i];
    }

    // --- Loads and stores ---
    static TESSERA_FORCEINLINE vdouble8 loadu(const double* p) {
        return {_mm256_loadu_pd(p), _mm256_loadu_pd(p + 4)};
    }
};

TESSERA_FORCEINLINE void storeu(double* p, vdouble8 a) {
    _mm256_storeu_pd(p, a.lo);
    _mm256_storeu_pd(p + 4, a.hi);
}
/// Writes only the lanes set in `m` (vmaskmovpd on each half, the 32-bit lane masks widened).
TESSERA_FORCEINLINE void store(vmask8 m, double* p, vdouble8 a) {
    const __m256i bits = m.asInt();
    _mm256_maskstore_pd(p, _mm256_cvtepi32_epi64(_mm256_castsi256_si128(bits)), a.lo);
    _mm256_maskstore_pd(p + 4, _mm256_cvtepi32_epi64(_mm256_extracti128_si256(bits, 1)), a.hi);
}

/// Lane i = m[i] ? t[i] : f[i] (a blend; with a load and a store, the masked store the
/// depth test needs without vmaskmov, which is slow on AMD cores).
TESSERA_FORCEINLINE vdouble8 select(vmask8 m, vdouble8 t, vdouble8 f) {
    const __m256i bits = m.asInt();
    const __m256d mLo = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_castsi256_si128(bits)));
    const __m256d mHi = _mm256_castsi256_pd(_mm256_cvtepi32_epi64(_mm256_extracti128_si256(bits, 1)));
    return {_mm256_blendv_pd(f.lo, t.lo, mLo), _mm256_blendv_pd(f.hi, t.hi, mHi)};
}

// --- Arithmetic ---
TESSERA_FORCEINLINE vdouble8 operator+(vdouble8 a, vdouble8 b) {
    return {_mm256_add_pd(a.lo, b.lo), _mm256_add_pd(a.hi, b.hi)};
}
TESSERA_FORCEINLINE vdouble8 operator-(vdouble8 a, vdouble8 b) {
    return {_mm256_sub_pd(a.lo, b.lo), _mm256_sub_pd(a.hi, b.hi)};
}
TESSERA_FORCEINLINE vdouble8 operator*(vdouble8 a, vdouble8 b) {
    return {_mm256_mul_pd(a.lo, b.lo), _mm256_mul_pd(a.hi, b.hi)};
}
/// Clears the sign bit, NaN included.
TESSERA_FORCEINLINE vdouble8 abs(vdouble8 a) {
    const __m256d m = _mm256_castsi256_pd(_mm256_set1_epi64x(0x7fffffffffffffffll));
    return {_mm256_and_pd(a.lo, m), _mm256_and_pd(a.hi, m)};
}
/// IEEE division, correctly rounded (the view depth 1 / key of shade).
TESSERA_FORCEINLINE vdouble8 operator/(vdouble8 a, vdouble8 b) {
    return {_mm256_div_pd(a.lo, b.lo), _mm256_div_pd(a.hi, b.hi)};
}
/// IEEE square root, correctly rounded.
TESSERA_FORCEINLINE vdouble8 sqrt(vdouble8 a) { return {_mm256_sqrt_pd(a.lo), _mm256_sqrt_pd(a.hi)}; }
/// a < b ? a : b: b when either is NaN.
TESSERA_FORCEINLINE vdouble8 min(vdouble8 a, vdouble8 b) {
    return {_mm256_min_pd(a.lo, b.lo), _mm256_min_pd(a.hi, b.hi)};
}
/// a > b ? a : b: b when either is NaN.
TESSERA_FORCEINLINE vdouble8 max(vdouble8 a, vdouble8 b) {
    return {_mm256_max_pd(a.lo, b.lo), _mm256_max_pd(a.hi, b.hi)};
}

// --- Conversions and comparison (ordered: false if either is NaN) ---
/// Exact: every int32 is a double.
TESSERA_FORCEINLINE vdouble8 toDouble(vint8 a) {
    return {_mm256_cvtepi32_pd(_mm256_castsi256_si128(a.v)), _mm256_cvtepi32_pd(_mm256_extracti128_si256(a.v, 1))};
}
/// Exact: every float is a double.
TESSERA_FORCEINLINE vdouble8 toDouble(vfloat8 a) {
    return {_mm256_cvtps_pd(_mm256_castps256_ps128(a.v)), _mm256_cvtps_pd(_mm256_extractf128_ps(a.v, 1))};
}
/// Rounds to nearest even (the default MXCSR), as float(double) does.
TESSERA_FORCEINLINE vfloat8 toFloat(vdouble8 a) {
    return _mm256_set_m128(_mm256_cvtpd_ps(a.hi), _mm256_cvtpd_ps(a.lo));
}
/// The two 4-lane 64-bit masks narrowed to one 8-lane 32-bit mask.
TESSERA_FORCEINLINE vmask8 operator>(vdouble8 a, vdouble8 b) {
    const __m256 l = _mm256_castpd_ps(_mm256_cmp_pd(a.lo, b.lo, _CMP_GT_OQ));
    const __m256 h = _mm256_castpd_ps(_mm256_cmp_pd(a.hi, b.hi, _CMP_GT_OQ));
    // Even 32-bit halves, per 128-bit lane: (l0 l1 h0 h1 | l2 l3 h2 h3); then reorder the
    // 64-bit pairs to (l0 l1 l2 l3 h0 h1 h2 h3).
    const __m256 mixed = _mm256_shuffle_ps(l, h, _MM_SHUFFLE(2, 0, 2, 0));
    return _mm256_castpd_ps(_mm256_permute4x64_pd(_mm256_castps_pd(mixed), _MM_SHUFFLE(3, 1, 2, 0)));
}

TESSERA_FORCEINLINE vmask8 operator<(vdouble8 a, vdouble8 b) { return b > a; }

// --- Debug printing ---
TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vdouble8 a) {
    os << '<';
    for (int i = 0; i < 8; ++i) os << (i ? ", " : "") << a[i];
    return os << '>';
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
