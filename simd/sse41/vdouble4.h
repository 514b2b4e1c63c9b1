// SPDX-License-Identifier: Apache-2.0
//
// simd/sse41/vdouble4.h — 4 doubles as two __m128d, lane-matched to vfloat4 / vmask4 (lanes
// 0-1 in `lo`, 2-3 in `hi`). Only what the depth test needs. Lane results equal
// vdouble_n<4>'s bit for bit. Include through simd/simd.h only (sse41 TUs).
#pragma once

#include <immintrin.h>

#include <ostream>

#include "simd/config.h"
#include "simd/sse41/vfloat4.h"
#include "simd/sse41/vint4.h"
#include "simd/sse41/vmask4.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

struct vdouble4 {
    static constexpr int kLanes = 4;
    __m128d lo, hi;

    // --- Constructors ---
    vdouble4() = default;
    TESSERA_FORCEINLINE vdouble4(__m128d l, __m128d h) : lo(l), hi(h) {}
    TESSERA_FORCEINLINE vdouble4(double x) : lo(_mm_set1_pd(x)), hi(lo) {}   // broadcast

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE double operator[](int i) const {
        alignas(16) double lanes[4];
        _mm_store_pd(lanes, lo);
        _mm_store_pd(lanes + 2, hi);
        return lanes[i];
    }

    // --- Loads and stores ---
    static TESSERA_FORCEINLINE vdouble4 loadu(const double* p) { return {_mm_loadu_pd(p), _mm_loadu_pd(p + 2)}; }
};

TESSERA_FORCEINLINE void storeu(double* p, vdouble4 a) {
    _mm_storeu_pd(p, a.lo);
    _mm_storeu_pd(p + 2, a.hi);
}
/// Writes only the lanes set in `m`: load, blend, store (SSE has no masked double store;
/// one thread owns a bin's pixels, so the read-modify-write is safe).
TESSERA_FORCEINLINE void store(vmask4 m, double* p, vdouble4 a) {
    const __m128i bits = m.asInt();
    const __m128d mLo = _mm_castsi128_pd(_mm_cvtepi32_epi64(bits));
    const __m128d mHi = _mm_castsi128_pd(_mm_cvtepi32_epi64(_mm_unpackhi_epi64(bits, bits)));
    _mm_storeu_pd(p, _mm_blendv_pd(_mm_loadu_pd(p), a.lo, mLo));
    _mm_storeu_pd(p + 2, _mm_blendv_pd(_mm_loadu_pd(p + 2), a.hi, mHi));
}

/// Lane i = m[i] ? t[i] : f[i] (a blend; with a load and a store, the masked store the
/// depth test needs without vmaskmov, which is slow on AMD cores).
TESSERA_FORCEINLINE vdouble4 select(vmask4 m, vdouble4 t, vdouble4 f) {
    const __m128i bits = m.asInt();
    const __m128d mLo = _mm_castsi128_pd(_mm_cvtepi32_epi64(bits));
    const __m128d mHi = _mm_castsi128_pd(_mm_cvtepi32_epi64(_mm_unpackhi_epi64(bits, bits)));
    return {_mm_blendv_pd(f.lo, t.lo, mLo), _mm_blendv_pd(f.hi, t.hi, mHi)};
}

// --- Arithmetic ---
TESSERA_FORCEINLINE vdouble4 operator+(vdouble4 a, vdouble4 b) {
    return {_mm_add_pd(a.lo, b.lo), _mm_add_pd(a.hi, b.hi)};
}
TESSERA_FORCEINLINE vdouble4 operator-(vdouble4 a, vdouble4 b) {
    return {_mm_sub_pd(a.lo, b.lo), _mm_sub_pd(a.hi, b.hi)};
}
TESSERA_FORCEINLINE vdouble4 operator*(vdouble4 a, vdouble4 b) {
    return {_mm_mul_pd(a.lo, b.lo), _mm_mul_pd(a.hi, b.hi)};
}
/// Clears the sign bit, NaN included.
TESSERA_FORCEINLINE vdouble4 abs(vdouble4 a) {
    const __m128d m = _mm_castsi128_pd(_mm_set1_epi64x(0x7fffffffffffffffll));
    return {_mm_and_pd(a.lo, m), _mm_and_pd(a.hi, m)};
}
/// IEEE division, correctly rounded (the view depth 1 / key of shade).
TESSERA_FORCEINLINE vdouble4 operator/(vdouble4 a, vdouble4 b) {
    return {_mm_div_pd(a.lo, b.lo), _mm_div_pd(a.hi, b.hi)};
}
/// IEEE square root, correctly rounded.
TESSERA_FORCEINLINE vdouble4 sqrt(vdouble4 a) { return {_mm_sqrt_pd(a.lo), _mm_sqrt_pd(a.hi)}; }
/// a < b ? a : b: b when either is NaN.
TESSERA_FORCEINLINE vdouble4 min(vdouble4 a, vdouble4 b) {
    return {_mm_min_pd(a.lo, b.lo), _mm_min_pd(a.hi, b.hi)};
}
/// a > b ? a : b: b when either is NaN.
TESSERA_FORCEINLINE vdouble4 max(vdouble4 a, vdouble4 b) {
    return {_mm_max_pd(a.lo, b.lo), _mm_max_pd(a.hi, b.hi)};
}

// --- Conversions and comparison (ordered: false if either is NaN) ---
/// Exact: every int32 is a double.
TESSERA_FORCEINLINE vdouble4 toDouble(vint4 a) {
    return {_mm_cvtepi32_pd(a.v), _mm_cvtepi32_pd(_mm_unpackhi_epi64(a.v, a.v))};
}
/// Exact: every float is a double.
TESSERA_FORCEINLINE vdouble4 toDouble(vfloat4 a) {
    return {_mm_cvtps_pd(a.v), _mm_cvtps_pd(_mm_movehl_ps(a.v, a.v))};
}
/// Rounds to nearest even (the default MXCSR), as float(double) does.
TESSERA_FORCEINLINE vfloat4 toFloat(vdouble4 a) { return _mm_movelh_ps(_mm_cvtpd_ps(a.lo), _mm_cvtpd_ps(a.hi)); }
/// The two 2-lane 64-bit masks narrowed to one 4-lane 32-bit mask.
TESSERA_FORCEINLINE vmask4 operator>(vdouble4 a, vdouble4 b) {
    const __m128 l = _mm_castpd_ps(_mm_cmpgt_pd(a.lo, b.lo));
    const __m128 h = _mm_castpd_ps(_mm_cmpgt_pd(a.hi, b.hi));
    return _mm_shuffle_ps(l, h, _MM_SHUFFLE(2, 0, 2, 0));
}

TESSERA_FORCEINLINE vmask4 operator<(vdouble4 a, vdouble4 b) { return b > a; }

// --- Debug printing ---
TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vdouble4 a) {
    os << '<';
    for (int i = 0; i < 4; ++i) os << (i ? ", " : "") << a[i];
    return os << '>';
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
