// SPDX-License-Identifier: Apache-2.0
//
// simd/scalar/vmask_n.h — portable N-lane mask, one bool per lane. With vint_n and vfloat_n
// it is the scalar variant (N = 8) and the bit-exact oracle every SIMD ISA is tested against.
// Include through simd/simd.h only.
#pragma once

#include <cstdint>
#include <ostream>

#include "simd/config.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

template <int N>
struct vmask_n {
    static_assert(N >= 1 && N <= 32, "movemask() returns the lanes as bits of a uint32_t");
    static constexpr int kLanes = N;
    bool v[N];

    // --- Constructors ---
    vmask_n() = default;
    TESSERA_FORCEINLINE explicit vmask_n(bool b) {
        for (int i = 0; i < N; ++i) v[i] = b;
    }
    /// Lane i is set where bit i of `bits` is (the inverse of movemask()).
    static TESSERA_FORCEINLINE vmask_n fromBits(uint32_t bits) {
        vmask_n m;
        for (int i = 0; i < N; ++i) m.v[i] = (bits >> i) & 1u;
        return m;
    }

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE bool operator[](int i) const { return v[i]; }

    // --- Arithmetic (logic) ---
    friend TESSERA_FORCEINLINE vmask_n operator&(vmask_n a, vmask_n b) {
        for (int i = 0; i < N; ++i) a.v[i] = a.v[i] && b.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vmask_n operator|(vmask_n a, vmask_n b) {
        for (int i = 0; i < N; ++i) a.v[i] = a.v[i] || b.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vmask_n operator^(vmask_n a, vmask_n b) {
        for (int i = 0; i < N; ++i) a.v[i] = a.v[i] != b.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vmask_n operator~(vmask_n a) {
        for (int i = 0; i < N; ++i) a.v[i] = !a.v[i];
        return a;
    }
    friend TESSERA_FORCEINLINE vmask_n& operator&=(vmask_n& a, vmask_n b) { return a = a & b; }
    friend TESSERA_FORCEINLINE vmask_n& operator|=(vmask_n& a, vmask_n b) { return a = a | b; }

    // --- Reductions ---
    /// Bit i = lane i.
    friend TESSERA_FORCEINLINE uint32_t movemask(vmask_n m) {
        uint32_t bits = 0;
        for (int i = 0; i < N; ++i) bits |= uint32_t(m.v[i]) << i;
        return bits;
    }
    friend TESSERA_FORCEINLINE bool any(vmask_n m) { return movemask(m) != 0; }
    friend TESSERA_FORCEINLINE bool none(vmask_n m) { return movemask(m) == 0; }
    friend TESSERA_FORCEINLINE bool all(vmask_n m) {
        return movemask(m) == (N == 32 ? ~0u : (1u << N) - 1);
    }
    friend TESSERA_FORCEINLINE int popcount(vmask_n m) {
        int count = 0;
        for (int i = 0; i < N; ++i) count += m.v[i];
        return count;
    }

    // --- Debug printing ---
    friend TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vmask_n m) {
        os << '<';
        for (int i = 0; i < N; ++i) os << (i ? " " : "") << int(m.v[i]);
        return os << '>';
    }
};

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
