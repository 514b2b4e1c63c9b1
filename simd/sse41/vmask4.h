// SPDX-License-Identifier: Apache-2.0
//
// simd/sse41/vmask4.h — 4-lane mask for vfloat4/vint4: each lane all ones or all zeros, as
// the compares produce it. Include through simd/simd.h only (sse41 TUs).
#pragma once

#include <immintrin.h>

#include <cstdint>
#include <ostream>

#include "simd/config.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

struct vmask4 {
    static constexpr int kLanes = 4;
    __m128 v;

    // --- Constructors ---
    vmask4() = default;
    TESSERA_FORCEINLINE vmask4(__m128 m) : v(m) {}
    TESSERA_FORCEINLINE vmask4(__m128i m) : v(_mm_castsi128_ps(m)) {}
    TESSERA_FORCEINLINE explicit vmask4(bool b) : v(_mm_castsi128_ps(_mm_set1_epi32(-int(b)))) {}
    /// Lane i is set where bit i of `bits` is (the inverse of movemask()).
    static TESSERA_FORCEINLINE vmask4 fromBits(uint32_t bits) {
        const __m128i laneBit = _mm_setr_epi32(1, 2, 4, 8);
        const __m128i b = _mm_and_si128(_mm_set1_epi32(int(bits)), laneBit);
        return _mm_cmpeq_epi32(b, laneBit);
    }
    TESSERA_FORCEINLINE __m128i asInt() const { return _mm_castps_si128(v); }

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE bool operator[](int i) const { return (_mm_movemask_ps(v) >> i) & 1; }
};

// --- Arithmetic (logic) ---
TESSERA_FORCEINLINE vmask4 operator&(vmask4 a, vmask4 b) { return _mm_and_ps(a.v, b.v); }
TESSERA_FORCEINLINE vmask4 operator|(vmask4 a, vmask4 b) { return _mm_or_ps(a.v, b.v); }
TESSERA_FORCEINLINE vmask4 operator^(vmask4 a, vmask4 b) { return _mm_xor_ps(a.v, b.v); }
TESSERA_FORCEINLINE vmask4 operator~(vmask4 a) { return _mm_xor_ps(a.v, vmask4(true).v); }
TESSERA_FORCEINLINE vmask4& operator&=(vmask4& a, vmask4 b) { return a = a & b; }
TESSERA_FORCEINLINE vmask4& operator|=(vmask4& a, vmask4 b) { return a = a | b; }

// --- Reductions ---
/// Bit i = lane i.
TESSERA_FORCEINLINE uint32_t movemask(vmask4 m) { return uint32_t(_mm_movemask_ps(m.v)); }
TESSERA_FORCEINLINE bool any(vmask4 m) { return movemask(m) != 0; }
TESSERA_FORCEINLINE bool none(vmask4 m) { return movemask(m) == 0; }
TESSERA_FORCEINLINE bool all(vmask4 m) { return movemask(m) == 0xF; }
TESSERA_FORCEINLINE int popcount(vmask4 m) { return __builtin_popcount(movemask(m)); }

// --- Debug printing ---
TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vmask4 m) {
    return os << '<' << m[0] << ' ' << m[1] << ' ' << m[2] << ' ' << m[3] << '>';
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
