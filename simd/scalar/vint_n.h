// SPDX-License-Identifier: Apache-2.0
//
// simd/scalar/vint_n.h — portable N-lane int32 vector. Wrap-around arithmetic (computed in
// uint32_t, so no signed-overflow UB) with the results the SIMD ISAs give. The scalar
// variant's vintx (N = 8) and the tests' oracle. Include through simd/simd.h only.
#pragma once

#include <cstdint>
#include <ostream>

#include "simd/config.h"
#include "simd/scalar/vmask_n.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

template <int N>
struct vint_n {
    static constexpr int kLanes = N;
    int32_t v[N];

    // --- Constructors ---
    vint_n() = default;
    TESSERA_FORCEINLINE vint_n(int32_t x) {   // broadcast; implicit so that `e >= 0` reads well
        for (int i = 0; i < N; ++i) v[i] = x;
    }

    // --- Constants ---
    TESSERA_FORCEINLINE explicit vint_n(ZeroTy) : vint_n(0) {}
    TESSERA_FORCEINLINE explicit vint_n(OneTy) : vint_n(1) {}
    TESSERA_FORCEINLINE explicit vint_n(StepTy) {
        for (int i = 0; i < N; ++i) v[i] = i;
    }

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE int32_t operator[](int i) const { return v[i]; }

    // --- Loads and stores ---
    /// `p` aligned to sizeof(vint_n) in the SIMD variants; any alignment works here.
    static TESSERA_FORCEINLINE vint_n load(const int32_t* p) { return loadu(p); }
    static TESSERA_FORCEINLINE vint_n loadu(const int32_t* p) {
        vint_n r;
        for (int i = 0; i < N; ++i) r.v[i] = p[i];
        return r;
    }
    static TESSERA_FORCEINLINE vint_n broadcast(const int32_t* p) { return vint_n(*p); }
    friend TESSERA_FORCEINLINE void store(int32_t* p, vint_n a) { storeu(p, a); }
    friend TESSERA_FORCEINLINE void storeu(int32_t* p, vint_n a) {
        for (int i = 0; i < N; ++i) p[i] = a.v[i];
    }
    /// Writes only the lanes set in `m`; the others are neither read nor written.
    friend TESSERA_FORCEINLINE void store(vmask_n<N> m, int32_t* p, vint_n a) {
        for (int i = 0; i < N; ++i)
            if (m.v[i]) p[i] = a.v[i];
    }

    // --- Arithmetic ---
    friend TESSERA_FORCEINLINE vint_n operator+(vint_n a, vint_n b) {
        for (int i = 0; i < N; ++i) a.v[i] = int32_t(uint32_t(a.v[i]) + uint32_t(b.v[i]));
        return a;
    }
    friend TESSERA_FORCEINLINE vint_n operator-(vint_n a, vint_n b) {
        for (int i = 0; i < N; ++i) a.v[i] = int32_t(uint32_t(a.v[i]) - uint32_t(b.v[i]));
        return a;
    }
    friend TESSERA_FORCEINLINE vint_n operator-(vint_n a) { return vint_n(0) - a; }
    /// Low 32 bits of the product (pmulld).
    friend TESSERA_FORCEINLINE vint_n operator*(vint_n a, vint_n b) {
        for (int i = 0; i < N; ++i) a.v[i] = int32_t(uint32_t(a.v[i]) * uint32_t(b.v[i]));
        return a;
    }
    friend TESSERA_FORCEINLINE vint_n operator&(vint_n a, vint_n b) {
        for (int i = 0; i < N; ++i) a.v[i] &= b.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vint_n operator|(vint_n a, vint_n b) {
        for (int i = 0; i < N; ++i) a.v[i] |= b.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vint_n operator^(vint_n a, vint_n b) {
        for (int i = 0; i < N; ++i) a.v[i] ^= b.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vint_n operator~(vint_n a) {
        for (int i = 0; i < N; ++i) a.v[i] = ~a.v[i];
        return a;
    }
    /// Shifts: 0 <= n <= 31 (the SIMD variants give 0 or the sign for larger n; this one, UB).
    friend TESSERA_FORCEINLINE vint_n operator<<(vint_n a, int n) {
        for (int i = 0; i < N; ++i) a.v[i] = int32_t(uint32_t(a.v[i]) << n);
        return a;
    }
    /// Arithmetic shift: copies the sign bit in.
    friend TESSERA_FORCEINLINE vint_n operator>>(vint_n a, int n) {
        for (int i = 0; i < N; ++i) a.v[i] >>= n;
        return a;
    }
    /// Logical shift right: shifts zeros in.
    friend TESSERA_FORCEINLINE vint_n srl(vint_n a, int n) {
        for (int i = 0; i < N; ++i) a.v[i] = int32_t(uint32_t(a.v[i]) >> n);
        return a;
    }
    friend TESSERA_FORCEINLINE vint_n& operator+=(vint_n& a, vint_n b) { return a = a + b; }
    friend TESSERA_FORCEINLINE vint_n& operator-=(vint_n& a, vint_n b) { return a = a - b; }
    friend TESSERA_FORCEINLINE vint_n& operator&=(vint_n& a, vint_n b) { return a = a & b; }
    friend TESSERA_FORCEINLINE vint_n& operator|=(vint_n& a, vint_n b) { return a = a | b; }

    friend TESSERA_FORCEINLINE vint_n min(vint_n a, vint_n b) {
        for (int i = 0; i < N; ++i) a.v[i] = a.v[i] < b.v[i] ? a.v[i] : b.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vint_n max(vint_n a, vint_n b) {
        for (int i = 0; i < N; ++i) a.v[i] = a.v[i] > b.v[i] ? a.v[i] : b.v[i];
        return a;
    }
    /// |a|, with abs(INT32_MIN) == INT32_MIN (pabsd).
    friend TESSERA_FORCEINLINE vint_n abs(vint_n a) {
        for (int i = 0; i < N; ++i) a.v[i] = a.v[i] < 0 ? int32_t(0u - uint32_t(a.v[i])) : a.v[i];
        return a;
    }

    // --- Comparison and select (signed) ---
    friend TESSERA_FORCEINLINE vmask_n<N> operator==(vint_n a, vint_n b) {
        vmask_n<N> m;
        for (int i = 0; i < N; ++i) m.v[i] = a.v[i] == b.v[i];
        return m;
    }
    friend TESSERA_FORCEINLINE vmask_n<N> operator!=(vint_n a, vint_n b) { return ~(a == b); }
    friend TESSERA_FORCEINLINE vmask_n<N> operator<(vint_n a, vint_n b) {
        vmask_n<N> m;
        for (int i = 0; i < N; ++i) m.v[i] = a.v[i] < b.v[i];
        return m;
    }
    friend TESSERA_FORCEINLINE vmask_n<N> operator>(vint_n a, vint_n b) { return b < a; }
    friend TESSERA_FORCEINLINE vmask_n<N> operator<=(vint_n a, vint_n b) { return ~(b < a); }
    friend TESSERA_FORCEINLINE vmask_n<N> operator>=(vint_n a, vint_n b) { return ~(a < b); }
    /// Lane i = m[i] ? t[i] : f[i].
    friend TESSERA_FORCEINLINE vint_n select(vmask_n<N> m, vint_n t, vint_n f) {
        for (int i = 0; i < N; ++i) t.v[i] = m.v[i] ? t.v[i] : f.v[i];
        return t;
    }

    // --- Debug printing ---
    friend TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vint_n a) {
        os << '<';
        for (int i = 0; i < N; ++i) os << (i ? ", " : "") << a.v[i];
        return os << '>';
    }
};

/// Lane i = base[idx[i]]; every index must be in range.
template <int N>
TESSERA_FORCEINLINE vint_n<N> gather(const int32_t* base, vint_n<N> idx) {
    vint_n<N> r;
    for (int i = 0; i < N; ++i) r.v[i] = base[idx.v[i]];
    return r;
}

/// first[i], second[i] = base[kStride idx[i]], base[kStride idx[i] + 1]: a gather of kLanes
/// pairs of 32-bit words (kStride 2: x and y of a packed point; 1: neighbouring words, a
/// texture row's texels x and x + 1), every pair in range. On AVX2 and AVX-512 two
/// pairs an XMM register (movq, movhpd) and a deinterleave, no gathers (simd/avx512/vint16.h
/// says why).
template <int kStride = 2, int N>
TESSERA_FORCEINLINE void gatherPairs(const int32_t* base, vint_n<N> idx, vint_n<N>& first, vint_n<N>& second) {
    for (int i = 0; i < N; ++i) {
        first.v[i] = base[kStride * size_t(uint32_t(idx.v[i]))];
        second.v[i] = base[kStride * size_t(uint32_t(idx.v[i])) + 1];
    }
}

/// Left-packs: the lanes of `v` set in `m`, in lane order, to p[0 .. popcount(m)), and
/// returns that count. The SIMD forms store a whole vector (past the count, unspecified
/// values), so p must have room for kLanes elements whatever the count.
template <int N>
TESSERA_FORCEINLINE int compressStore(int32_t* p, vint_n<N> v, vmask_n<N> m) {
    int n = 0;
    for (int i = 0; i < N; ++i)
        if (m.v[i]) p[n++] = v.v[i];
    return n;
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
