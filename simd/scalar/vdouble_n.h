// SPDX-License-Identifier: Apache-2.0
//
// simd/scalar/vdouble_n.h — portable N-lane double vector, lane-matched to vfloat_n<N> and
// vmask_n<N> (lane i of a vdouble is pixel i of the float vectors beside it). Only what the
// depth test and the vertex transform need: broadcast, +, *, min, max, ">", conversions,
// loads and stores. IEEE double, round to nearest, so the SIMD variants give the same
// lanes bit for bit. The scalar variant's vdoublex (N = 8) and the tests' oracle.
// Include through simd/simd.h only.
#pragma once

#include <ostream>

#include "simd/config.h"
#include "simd/scalar/vfloat_n.h"
#include "simd/scalar/vint_n.h"
#include "simd/scalar/vmask_n.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

template <int N>
struct vdouble_n {
    static constexpr int kLanes = N;
    double v[N];

    // --- Constructors ---
    vdouble_n() = default;
    TESSERA_FORCEINLINE vdouble_n(double x) {   // broadcast
        for (int i = 0; i < N; ++i) v[i] = x;
    }

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE double operator[](int i) const { return v[i]; }

    // --- Loads and stores ---
    static TESSERA_FORCEINLINE vdouble_n loadu(const double* p) {
        vdouble_n r;
        for (int i = 0; i < N; ++i) r.v[i] = p[i];
        return r;
    }
    friend TESSERA_FORCEINLINE void storeu(double* p, vdouble_n a) {
        for (int i = 0; i < N; ++i) p[i] = a.v[i];
    }
    /// Writes only the lanes set in `m`.
    friend TESSERA_FORCEINLINE void store(vmask_n<N> m, double* p, vdouble_n a) {
        for (int i = 0; i < N; ++i)
            if (m.v[i]) p[i] = a.v[i];
    }

    /// Lane i = m[i] ? t[i] : f[i] (a blend; with a load and a store, the masked store the
    /// depth test needs without vmaskmov, which is slow on AMD cores).
    friend TESSERA_FORCEINLINE vdouble_n select(vmask_n<N> m, vdouble_n t, vdouble_n f) {
        for (int i = 0; i < N; ++i) t.v[i] = m.v[i] ? t.v[i] : f.v[i];
        return t;
    }

    // --- Arithmetic ---
    friend TESSERA_FORCEINLINE vdouble_n operator+(vdouble_n a, vdouble_n b) {
        for (int i = 0; i < N; ++i) a.v[i] += b.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vdouble_n operator-(vdouble_n a, vdouble_n b) {
        for (int i = 0; i < N; ++i) a.v[i] -= b.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vdouble_n operator*(vdouble_n a, vdouble_n b) {
        for (int i = 0; i < N; ++i) a.v[i] *= b.v[i];
        return a;
    }
    /// Clears the sign bit, NaN included.
    friend TESSERA_FORCEINLINE vdouble_n abs(vdouble_n a) {
        for (int i = 0; i < N; ++i) a.v[i] = __builtin_fabs(a.v[i]);
        return a;
    }
    /// IEEE division, correctly rounded (the view depth 1 / key of shade).
    friend TESSERA_FORCEINLINE vdouble_n operator/(vdouble_n a, vdouble_n b) {
        for (int i = 0; i < N; ++i) a.v[i] /= b.v[i];
        return a;
    }
    /// IEEE square root, correctly rounded (sqrtpd); NaN for negative lanes.
    friend TESSERA_FORCEINLINE vdouble_n sqrt(vdouble_n a) {
        for (int i = 0; i < N; ++i) a.v[i] = __builtin_sqrt(a.v[i]);
        return a;
    }
    /// a < b ? a : b, like minpd: b when either is NaN.
    friend TESSERA_FORCEINLINE vdouble_n min(vdouble_n a, vdouble_n b) {
        for (int i = 0; i < N; ++i) a.v[i] = a.v[i] < b.v[i] ? a.v[i] : b.v[i];
        return a;
    }
    /// a > b ? a : b, like maxpd: b when either is NaN.
    friend TESSERA_FORCEINLINE vdouble_n max(vdouble_n a, vdouble_n b) {
        for (int i = 0; i < N; ++i) a.v[i] = a.v[i] > b.v[i] ? a.v[i] : b.v[i];
        return a;
    }

    // --- Comparison (ordered: false if either is NaN) ---
    friend TESSERA_FORCEINLINE vmask_n<N> operator>(vdouble_n a, vdouble_n b) {
        vmask_n<N> m;
        for (int i = 0; i < N; ++i) m.v[i] = a.v[i] > b.v[i];
        return m;
    }

    friend TESSERA_FORCEINLINE vmask_n<N> operator<(vdouble_n a, vdouble_n b) { return b > a; }

    // --- Debug printing ---
    friend TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vdouble_n a) {
        os << '<';
        for (int i = 0; i < N; ++i) os << (i ? ", " : "") << a.v[i];
        return os << '>';
    }
};

/// Exact: every float is a double.
template <int N>
TESSERA_FORCEINLINE vdouble_n<N> toDouble(vfloat_n<N> a) {
    vdouble_n<N> r;
    for (int i = 0; i < N; ++i) r.v[i] = double(a[i]);
    return r;
}
/// Rounds to nearest even, as float(double) does (overflow gives +-inf, NaN stays NaN).
template <int N>
TESSERA_FORCEINLINE vfloat_n<N> toFloat(vdouble_n<N> a) {
    alignas(64) float lanes[N];
    for (int i = 0; i < N; ++i) lanes[i] = float(a.v[i]);
    return vfloat_n<N>::loadu(lanes);
}
/// Exact: every int32 is a double. (Free templates: found through their argument types.)
template <int N>
TESSERA_FORCEINLINE vdouble_n<N> toDouble(vint_n<N> a) {
    vdouble_n<N> r;
    for (int i = 0; i < N; ++i) r.v[i] = double(a[i]);
    return r;
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
