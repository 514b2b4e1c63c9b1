// SPDX-License-Identifier: Apache-2.0
//
// simd/avx512/vmask16.h — 16-lane mask for vfloat16/vint16: an opmask register (__mmask16),
// bit i = lane i. Include through simd/simd.h only (avx512 TUs).
#pragma once

#include <cstdint>
#include <ostream>

#include "simd/avx512/intrinsics.h"
#include "simd/config.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

struct vmask16 {
    static constexpr int kLanes = 16;
    __mmask16 v;

    // --- Constructors ---
    vmask16() = default;
    TESSERA_FORCEINLINE vmask16(__mmask16 m) : v(m) {}
    TESSERA_FORCEINLINE explicit vmask16(bool b) : v(b ? 0xFFFF : 0) {}
    /// Lane i is set where bit i of `bits` is (the inverse of movemask()).
    static TESSERA_FORCEINLINE vmask16 fromBits(uint32_t bits) { return __mmask16(bits); }

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE bool operator[](int i) const { return (v >> i) & 1; }
};

// --- Arithmetic (logic) ---
TESSERA_FORCEINLINE vmask16 operator&(vmask16 a, vmask16 b) { return _kand_mask16(a.v, b.v); }
TESSERA_FORCEINLINE vmask16 operator|(vmask16 a, vmask16 b) { return _kor_mask16(a.v, b.v); }
TESSERA_FORCEINLINE vmask16 operator^(vmask16 a, vmask16 b) { return _kxor_mask16(a.v, b.v); }
TESSERA_FORCEINLINE vmask16 operator~(vmask16 a) { return _knot_mask16(a.v); }
TESSERA_FORCEINLINE vmask16& operator&=(vmask16& a, vmask16 b) { return a = a & b; }
TESSERA_FORCEINLINE vmask16& operator|=(vmask16& a, vmask16 b) { return a = a | b; }

// --- Reductions ---
/// Bit i = lane i. The empty asm keeps g++ 12.2 from fusing the compare that made `m` with
/// this zero extension (*avx512f_cmpv16si3_zero_extendsi_2): that pattern writes only the low
/// 16 bits of the 32-bit result, and when the result is spilled (a 2-byte kmovw store, 4-byte
/// loads) bits 16..31 come from the stack. tests/tsan/README.md has the proof and a
/// reproducer; it showed under TSan, but any spill in any build would do the same.
TESSERA_FORCEINLINE uint32_t movemask(vmask16 m) {
    __mmask16 v = m.v;
    __asm__("" : "+k"(v));
    return v;
}
TESSERA_FORCEINLINE bool any(vmask16 m) { return m.v != 0; }
TESSERA_FORCEINLINE bool none(vmask16 m) { return m.v == 0; }
TESSERA_FORCEINLINE bool all(vmask16 m) { return m.v == 0xFFFF; }
TESSERA_FORCEINLINE int popcount(vmask16 m) { return __builtin_popcount(movemask(m)); }

// --- Debug printing ---
TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vmask16 m) {
    os << '<';
    for (int i = 0; i < 16; ++i) os << (i ? " " : "") << m[i];
    return os << '>';
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
