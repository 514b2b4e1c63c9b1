// SPDX-License-Identifier: Apache-2.0
//
// simd/scalar/vfloat_n.h — portable N-lane float vector: IEEE single, round to nearest, with
// exactly the lane results SSE4.1/AVX2/AVX-512 give (min/max, conversions, NaN compares).
// The scalar variant's vfloatx (N = 8) and the tests' oracle. Include through simd/simd.h only.
#pragma once

#include <cstdint>
#include <ostream>

#include "simd/config.h"
#include "simd/scalar/vint_n.h"
#include "simd/scalar/vmask_n.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {
namespace detail {

/// cvttps2dq on one lane: truncation, and INT32_MIN (the x86 "integer indefinite") for NaN
/// and anything outside [-2^31, 2^31), where a C++ cast would be undefined.
TESSERA_FORCEINLINE int32_t truncToInt(float x) {
    return (x >= -2147483648.0f && x < 2147483648.0f) ? int32_t(x) : INT32_MIN;
}

}  // namespace detail

template <int N>
struct vfloat_n {
    static constexpr int kLanes = N;
    float v[N];

    // --- Constructors ---
    vfloat_n() = default;
    TESSERA_FORCEINLINE vfloat_n(float x) {   // broadcast; implicit so that `a * 0.5f` reads well
        for (int i = 0; i < N; ++i) v[i] = x;
    }

    // --- Constants ---
    TESSERA_FORCEINLINE explicit vfloat_n(ZeroTy) : vfloat_n(0.0f) {}
    TESSERA_FORCEINLINE explicit vfloat_n(OneTy) : vfloat_n(1.0f) {}
    TESSERA_FORCEINLINE explicit vfloat_n(StepTy) {
        for (int i = 0; i < N; ++i) v[i] = float(i);
    }

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE float operator[](int i) const { return v[i]; }

    // --- Loads and stores ---
    /// `p` aligned to sizeof(vfloat_n) in the SIMD variants; any alignment works here.
    static TESSERA_FORCEINLINE vfloat_n load(const float* p) { return loadu(p); }
    static TESSERA_FORCEINLINE vfloat_n loadu(const float* p) {
        vfloat_n r;
        for (int i = 0; i < N; ++i) r.v[i] = p[i];
        return r;
    }
    static TESSERA_FORCEINLINE vfloat_n broadcast(const float* p) { return vfloat_n(*p); }
    friend TESSERA_FORCEINLINE void store(float* p, vfloat_n a) { storeu(p, a); }
    friend TESSERA_FORCEINLINE void storeu(float* p, vfloat_n a) {
        for (int i = 0; i < N; ++i) p[i] = a.v[i];
    }
    /// A non-temporal store on the SIMD ISAs; here an ordinary one (the same values).
    friend TESSERA_FORCEINLINE void stream(float* p, vfloat_n a) { storeu(p, a); }
    /// p[4i + 0..3] = a[i], b[i], c[i], d[i] for every lane i: four planes stored as RGBA pixels
    /// (4 * kLanes floats from p, no alignment needed). A transpose in registers on SIMD ISAs.
    /// `nonTemporal` streams on the SIMD ISAs; the scalar reference stores normally.
    friend TESSERA_FORCEINLINE void storeInterleaved4(float* p, vfloat_n a, vfloat_n b, vfloat_n c, vfloat_n d,
                                                      bool /*nonTemporal*/ = false) {
        for (int i = 0; i < N; ++i) {
            p[4 * i] = a.v[i];
            p[4 * i + 1] = b.v[i];
            p[4 * i + 2] = c.v[i];
            p[4 * i + 3] = d.v[i];
        }
    }
    /// p[2i], p[2i + 1] = a[i], b[i] for every lane i: two planes stored as pairs (2 * kLanes
    /// floats from p, no alignment needed). Moves bits only, so it serves integer pairs too
    /// (through asFloat).
    friend TESSERA_FORCEINLINE void storeInterleaved2(float* p, vfloat_n a, vfloat_n b) {
        for (int i = 0; i < N; ++i) {
            p[2 * i] = a.v[i];
            p[2 * i + 1] = b.v[i];
        }
    }
    /// a[i], b[i], c[i] = p[3i], p[3i + 1], p[3i + 2] for every lane i: 3 * kLanes packed floats
    /// (xyz triples) loaded as three planes, no alignment needed. Plain loads and shuffles on SIMD
    /// ISAs, where a gather of the same floats costs far more. Moves bits only, so it serves
    /// integer triples too (through asInt).
    friend TESSERA_FORCEINLINE void loadDeinterleave3(const float* p, vfloat_n& a, vfloat_n& b, vfloat_n& c) {
        for (int i = 0; i < N; ++i) {
            a.v[i] = p[3 * i];
            b.v[i] = p[3 * i + 1];
            c.v[i] = p[3 * i + 2];
        }
    }
    /// p[3i + 0..2] = a[i], b[i], c[i] for every lane i: three planes stored as xyz triples
    /// (3 * kLanes floats from p, no alignment needed), the inverse of loadDeinterleave3.
    friend TESSERA_FORCEINLINE void storeInterleaved3(float* p, vfloat_n a, vfloat_n b, vfloat_n c) {
        for (int i = 0; i < N; ++i) {
            p[3 * i] = a.v[i];
            p[3 * i + 1] = b.v[i];
            p[3 * i + 2] = c.v[i];
        }
    }
    /// Writes only the lanes set in `m`; the others are neither read nor written.
    friend TESSERA_FORCEINLINE void store(vmask_n<N> m, float* p, vfloat_n a) {
        for (int i = 0; i < N; ++i)
            if (m.v[i]) p[i] = a.v[i];
    }

    // --- Arithmetic ---
    friend TESSERA_FORCEINLINE vfloat_n operator+(vfloat_n a, vfloat_n b) {
        for (int i = 0; i < N; ++i) a.v[i] += b.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vfloat_n operator-(vfloat_n a, vfloat_n b) {
        for (int i = 0; i < N; ++i) a.v[i] -= b.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vfloat_n operator*(vfloat_n a, vfloat_n b) {
        for (int i = 0; i < N; ++i) a.v[i] *= b.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vfloat_n operator/(vfloat_n a, vfloat_n b) {
        for (int i = 0; i < N; ++i) a.v[i] /= b.v[i];
        return a;
    }
    /// Flips the sign bit, NaN included.
    friend TESSERA_FORCEINLINE vfloat_n operator-(vfloat_n a) {
        for (int i = 0; i < N; ++i) a.v[i] = -a.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vfloat_n& operator+=(vfloat_n& a, vfloat_n b) { return a = a + b; }
    friend TESSERA_FORCEINLINE vfloat_n& operator-=(vfloat_n& a, vfloat_n b) { return a = a - b; }
    friend TESSERA_FORCEINLINE vfloat_n& operator*=(vfloat_n& a, vfloat_n b) { return a = a * b; }

    /// minps: a < b ? a : b. So b when either is NaN, and b for min(-0, +0) and min(+0, -0).
    friend TESSERA_FORCEINLINE vfloat_n min(vfloat_n a, vfloat_n b) {
        for (int i = 0; i < N; ++i) a.v[i] = a.v[i] < b.v[i] ? a.v[i] : b.v[i];
        return a;
    }
    /// maxps: a > b ? a : b. So b when either is NaN or both are zeros.
    friend TESSERA_FORCEINLINE vfloat_n max(vfloat_n a, vfloat_n b) {
        for (int i = 0; i < N; ++i) a.v[i] = a.v[i] > b.v[i] ? a.v[i] : b.v[i];
        return a;
    }
    /// Clears the sign bit, NaN included.
    friend TESSERA_FORCEINLINE vfloat_n abs(vfloat_n a) {
        for (int i = 0; i < N; ++i)
            a.v[i] = __builtin_bit_cast(float, __builtin_bit_cast(uint32_t, a.v[i]) & 0x7fffffffu);
        return a;
    }
    /// Correctly rounded (IEEE), as sqrtps.
    friend TESSERA_FORCEINLINE vfloat_n sqrt(vfloat_n a) {
        for (int i = 0; i < N; ++i) a.v[i] = __builtin_sqrtf(a.v[i]);
        return a;
    }
    friend TESSERA_FORCEINLINE vfloat_n floor(vfloat_n a) {
        for (int i = 0; i < N; ++i) a.v[i] = __builtin_floorf(a.v[i]);
        return a;
    }
    /// To the nearest integer, ties to even: round(2.5f) == 2, round(-0.3f) == -0.
    friend TESSERA_FORCEINLINE vfloat_n round(vfloat_n a) {
        for (int i = 0; i < N; ++i) a.v[i] = __builtin_roundevenf(a.v[i]);
        return a;
    }
    /// a * b + c. NOT bit-exact across ISAs: fused (one rounding) on AVX2 and AVX-512,
    /// two roundings here and on SSE4.1. For shading only, never for anything feeding the VB.
    friend TESSERA_FORCEINLINE vfloat_n fmadd(vfloat_n a, vfloat_n b, vfloat_n c) {
        return a * b + c;
    }
    /// Approximate 1/a: relative error <= 1.5 * 2^-12 on SIMD ISAs (rcpps, rcp14ps), exact
    /// here. NOT bit-exact across ISAs; never for anything feeding the VB.
    friend TESSERA_FORCEINLINE vfloat_n rcp(vfloat_n a) { return vfloat_n(1.0f) / a; }

    // --- Conversions ---
    /// Truncates toward zero (a C cast for in-range values); NaN and out-of-range give INT32_MIN.
    friend TESSERA_FORCEINLINE vint_n<N> toInt(vfloat_n a) {
        vint_n<N> r;
        for (int i = 0; i < N; ++i) r.v[i] = detail::truncToInt(a.v[i]);
        return r;
    }
    /// Rounds to nearest, ties to even (cvtps2dq under the default MXCSR); else as toInt().
    friend TESSERA_FORCEINLINE vint_n<N> toIntRound(vfloat_n a) { return toInt(round(a)); }
    /// Reinterprets the bits.
    friend TESSERA_FORCEINLINE vint_n<N> asInt(vfloat_n a) {
        vint_n<N> r;
        for (int i = 0; i < N; ++i) r.v[i] = __builtin_bit_cast(int32_t, a.v[i]);
        return r;
    }
    /// The biased exponent field (bits 30..23) of each lane, 0..255: 0 for zeros and denormals,
    /// 255 for infinities and NaNs. With significand(), the frexp of a normal float (log, pow).
    friend TESSERA_FORCEINLINE vint_n<N> exponentField(vfloat_n a) {
        vint_n<N> r;
        for (int i = 0; i < N; ++i) r.v[i] = int32_t(__builtin_bit_cast(uint32_t, a.v[i]) >> 23 & 0xffu);
        return r;
    }
    /// |a| with its exponent field set to 127: in [1, 2) for a normal float, a == +-significand(a)
    /// * 2^(exponentField(a) - 127); 1 + fraction for zeros and denormals.
    friend TESSERA_FORCEINLINE vfloat_n significand(vfloat_n a) {
        for (int i = 0; i < N; ++i)
            a.v[i] = __builtin_bit_cast(float, (__builtin_bit_cast(uint32_t, a.v[i]) & 0x007fffffu) | 0x3f800000u);
        return a;
    }

    // --- Comparison and select (ordered: false if either is NaN, except !=) ---
    friend TESSERA_FORCEINLINE vmask_n<N> operator==(vfloat_n a, vfloat_n b) {
        vmask_n<N> m;
        for (int i = 0; i < N; ++i) m.v[i] = a.v[i] == b.v[i];
        return m;
    }
    friend TESSERA_FORCEINLINE vmask_n<N> operator!=(vfloat_n a, vfloat_n b) { return ~(a == b); }
    friend TESSERA_FORCEINLINE vmask_n<N> operator<(vfloat_n a, vfloat_n b) {
        vmask_n<N> m;
        for (int i = 0; i < N; ++i) m.v[i] = a.v[i] < b.v[i];
        return m;
    }
    friend TESSERA_FORCEINLINE vmask_n<N> operator<=(vfloat_n a, vfloat_n b) {
        vmask_n<N> m;
        for (int i = 0; i < N; ++i) m.v[i] = a.v[i] <= b.v[i];
        return m;
    }
    friend TESSERA_FORCEINLINE vmask_n<N> operator>(vfloat_n a, vfloat_n b) { return b < a; }
    friend TESSERA_FORCEINLINE vmask_n<N> operator>=(vfloat_n a, vfloat_n b) { return b <= a; }
    /// Lane i = m[i] ? t[i] : f[i].
    friend TESSERA_FORCEINLINE vfloat_n select(vmask_n<N> m, vfloat_n t, vfloat_n f) {
        for (int i = 0; i < N; ++i) t.v[i] = m.v[i] ? t.v[i] : f.v[i];
        return t;
    }

    // --- Debug printing ---
    friend TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vfloat_n a) {
        os << '<';
        for (int i = 0; i < N; ++i) os << (i ? ", " : "") << a.v[i];
        return os << '>';
    }
};

/// Converts each lane, rounding to nearest even where |i| > 2^24.
template <int N>
TESSERA_FORCEINLINE vfloat_n<N> toFloat(vint_n<N> a) {
    vfloat_n<N> r;
    for (int i = 0; i < N; ++i) r.v[i] = float(a.v[i]);
    return r;
}
/// Reinterprets the bits.
template <int N>
TESSERA_FORCEINLINE vfloat_n<N> asFloat(vint_n<N> a) {
    vfloat_n<N> r;
    for (int i = 0; i < N; ++i) r.v[i] = __builtin_bit_cast(float, a.v[i]);
    return r;
}
/// 2^n, exact for -126 <= n <= 127; +0 below, +inf above (no denormals: see simd/math.h).
template <int N>
TESSERA_FORCEINLINE vfloat_n<N> exp2i(vint_n<N> n) {
    vfloat_n<N> r;
    for (int i = 0; i < N; ++i)
        r.v[i] = n.v[i] < -126 ? 0.0f
                 : n.v[i] > 127 ? __builtin_inff()
                                : __builtin_bit_cast(float, uint32_t(n.v[i] + 127) << 23);
    return r;
}
/// Lane i = base[idx[i]]; every index must be in range.
template <int N>
TESSERA_FORCEINLINE vfloat_n<N> gather(const float* base, vint_n<N> idx) {
    vfloat_n<N> r;
    for (int i = 0; i < N; ++i) r.v[i] = base[idx.v[i]];
    return r;
}
/// a[i], b[i], c[i], d[i] = the four floats at base + kStride * idx[i]: kLanes rows of a
/// flat per-vertex array (kStride 4: x y z w; 3: x y z and the next row's first float, so
/// the array needs one readable float after its last row). One unaligned load per row and
/// a transpose on every SIMD ISA, a fraction of the micro-ops of three or four 32-bit
/// gathers (AVX-512 too: simd/avx512/vfloat16.h has the numbers). Moves bits only.
template <int kStride, int N>
TESSERA_FORCEINLINE void gatherRows4(const float* base, vint_n<N> idx, vfloat_n<N>& a, vfloat_n<N>& b, vfloat_n<N>& c,
                                     vfloat_n<N>& d) {
    for (int i = 0; i < N; ++i) {
        const float* row = base + kStride * size_t(uint32_t(idx.v[i]));
        a.v[i] = row[0];
        b.v[i] = row[1];
        c.v[i] = row[2];
        d.v[i] = row[3];
    }
}
/// r[c][i] = base[kStride * idx[i] + c] for c < 8: eight floats a row (kStride 3: two
/// R G B texels side by side and two floats of the next, so the array needs two readable
/// floats after its last texel pair). One 256-bit load and a transpose on AVX2 and AVX-512,
/// half the loads of two gatherRows4. Moves bits only.
template <int kStride, int N>
TESSERA_FORCEINLINE void gatherRows8(const float* base, vint_n<N> idx, vfloat_n<N> (&r)[8]) {
    for (int i = 0; i < N; ++i) {
        const float* row = base + kStride * size_t(uint32_t(idx.v[i]));
        for (int c = 0; c < 8; ++c) r[c].v[i] = row[c];
    }
}
}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
