// SPDX-License-Identifier: Apache-2.0
//
// simd/avx2/vmask8.h — 8-lane mask for vfloat8/vint8: each lane all ones or all zeros, as
// the compares produce it. Include through simd/simd.h only (avx2 TUs).
#pragma once

#include <immintrin.h>

#include <cstdint>
#include <ostream>

#include "simd/config.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

struct vmask8 {
    static constexpr int kLanes = 8;
    __m256 v;

    // --- Constructors ---
    vmask8() = default;
    TESSERA_FORCEINLINE vmask8(__m256 m) : v(m) {}
    TESSERA_FORCEINLINE vmask8(__m256i m) : v(_mm256_castsi256_ps(m)) {}
    TESSERA_FORCEINLINE explicit vmask8(bool b)
        : v(_mm256_castsi256_ps(_mm256_set1_epi32(-int(b)))) {}
    /// Lane i is set where bit i of `bits` is (the inverse of movemask()).
    static TESSERA_FORCEINLINE vmask8 fromBits(uint32_t bits) {
        const __m256i laneBit = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
        const __m256i b = _mm256_and_si256(_mm256_set1_epi32(int(bits)), laneBit);
        return _mm256_cmpeq_epi32(b, laneBit);
    }
    TESSERA_FORCEINLINE __m256i asInt() const { return _mm256_castps_si256(v); }

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE bool operator[](int i) const { return (_mm256_movemask_ps(v) >> i) & 1; }
};

// --- Arithmetic (logic) ---
TESSERA_FORCEINLINE vmask8 operator&(vmask8 a, vmask8 b) { return _mm256_and_ps(a.v, b.v); }
TESSERA_FORCEINLINE vmask8 operator|(vmask8 a, vmask8 b) { return _mm256_or_ps(a.v, b.v); }
TESSERA_FORCEINLINE vmask8 operator^(vmask8 a, vmask8 b) { return _mm256_xor_ps(a.v, b.v); }
TESSERA_FORCEINLINE vmask8 operator~(vmask8 a) { return _mm256_xor_ps(a.v, vmask8(true).v); }
TESSERA_FORCEINLINE vmask8& operator&=(vmask8& a, vmask8 b) { return a = a & b; }
TESSERA_FORCEINLINE vmask8& operator|=(vmask8& a, vmask8 b) { return a = a | b; }

// --- Reductions ---
/// Bit i = lane i.
TESSERA_FORCEINLINE uint32_t movemask(vmask8 m) { return uint32_t(_mm256_movemask_ps(m.v)); }
TESSERA_FORCEINLINE bool any(vmask8 m) { return movemask(m) != 0; }
TESSERA_FORCEINLINE bool none(vmask8 m) { return movemask(m) == 0; }
TESSERA_FORCEINLINE bool all(vmask8 m) { return movemask(m) == 0xFF; }
TESSERA_FORCEINLINE int popcount(vmask8 m) { return __builtin_popcount(movemask(m)); }

// --- Debug printing ---
TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vmask8 m) {
    os << '<';
    for (int i = 0; i < 8; ++i) os << (i ? " " : "") << m[i];
    return os << '>';
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
