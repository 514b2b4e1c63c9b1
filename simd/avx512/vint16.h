// SPDX-License-Identifier: Apache-2.0
//
// simd/avx512/vint16.h — 16-lane int32 vector on AVX-512 F/VL/BW/DQ/CD (two tile rows per
// register). Lane results equal vint_n<16>'s bit for bit. Include through simd/simd.h only.
#pragma once

#include <cstdint>
#include <ostream>

#include "simd/avx512/intrinsics.h"
#include "simd/avx512/vmask16.h"
#include "simd/config.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

struct vint16 {
    static constexpr int kLanes = 16;
    __m512i v;

    // --- Constructors ---
    vint16() = default;
    TESSERA_FORCEINLINE vint16(__m512i a) : v(a) {}
    TESSERA_FORCEINLINE vint16(int32_t x) : v(_mm512_set1_epi32(x)) {}   // broadcast

    // --- Constants ---
    TESSERA_FORCEINLINE explicit vint16(ZeroTy) : v(_mm512_setzero_si512()) {}
    TESSERA_FORCEINLINE explicit vint16(OneTy) : v(_mm512_set1_epi32(1)) {}
    TESSERA_FORCEINLINE explicit vint16(StepTy)
        : v(_mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15)) {}

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE int32_t operator[](int i) const {
        alignas(64) int32_t lanes[16];
        _mm512_store_si512(lanes, v);
        return lanes[i];
    }

    // --- Loads and stores ---
    /// `p` 64-byte aligned.
    static TESSERA_FORCEINLINE vint16 load(const int32_t* p) { return _mm512_load_si512(p); }
    static TESSERA_FORCEINLINE vint16 loadu(const int32_t* p) { return _mm512_loadu_si512(p); }
    static TESSERA_FORCEINLINE vint16 broadcast(const int32_t* p) { return vint16(*p); }
};

/// `p` 64-byte aligned.
TESSERA_FORCEINLINE void store(int32_t* p, vint16 a) { _mm512_store_si512(p, a.v); }
TESSERA_FORCEINLINE void storeu(int32_t* p, vint16 a) { _mm512_storeu_si512(p, a.v); }
/// Writes only the lanes set in `m`; the others are neither written nor fault.
TESSERA_FORCEINLINE void store(vmask16 m, int32_t* p, vint16 a) {
    _mm512_mask_storeu_epi32(p, m.v, a.v);
}
/// Lane i = base[idx[i]]; every index must be in range.
TESSERA_FORCEINLINE vint16 gather(const int32_t* base, vint16 idx) {
    return _mm512_i32gather_epi32(idx.v, base, 4);
}

namespace detail {
/// The register whose 128-bit block j is bj: four XMM loads in one ZMM, the first step of
/// the row loads that stand in for gathers here (gatherPairs) and in vfloat16.h (gatherRows4).
TESSERA_FORCEINLINE __m512 fromBlocks(__m128 b0, __m128 b1, __m128 b2, __m128 b3) {
    const __m512 r = _mm512_insertf32x4(_mm512_castps128_ps512(b0), b1, 1);
    return _mm512_insertf32x4(_mm512_insertf32x4(r, b2, 2), b3, 3);
}
}  // namespace detail

/// first[i], second[i] = base[kStride idx[i]], base[kStride idx[i] + 1]: a gather of kLanes
/// pairs of 32-bit words (kStride 2: x and y of a packed point; 1: neighbouring words, a
/// texture row's texels x and x + 1), every pair in range. Two pairs an XMM register
/// (movq, movhpd), four registers a ZMM and a deinterleave, as on AVX2: the two 64-bit
/// gathers this replaces cost more on AMD Zen 4 cores (a load per lane, like the row
/// gathers of gatherRows4). Moves bits only.
template <int kStride = 2>
TESSERA_FORCEINLINE void gatherPairs(const int32_t* base, vint16 idx, vint16& first, vint16& second) {
    alignas(64) int32_t at[16];
    _mm512_store_si512(at, idx.v);
    auto pairs = [&](int l, int m) {
        const __m128d lo = _mm_castsi128_pd(
            _mm_loadl_epi64(reinterpret_cast<const __m128i*>(base + kStride * size_t(uint32_t(at[l])))));
        return _mm_castpd_ps(_mm_loadh_pd(lo, reinterpret_cast<const double*>(base + kStride * size_t(uint32_t(at[m])))));
    };
    // Block j of a: pairs 4j, 4j + 1; of b: pairs 4j + 2, 4j + 3.
    const __m512 a = detail::fromBlocks(pairs(0, 1), pairs(4, 5), pairs(8, 9), pairs(12, 13));
    const __m512 b = detail::fromBlocks(pairs(2, 3), pairs(6, 7), pairs(10, 11), pairs(14, 15));
    first.v = _mm512_castps_si512(_mm512_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0)));
    second.v = _mm512_castps_si512(_mm512_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1)));
}

/// Left-packs the lanes of `v` set in `m` to p[0 .. popcount(m)) (vint_n.h compressStore):
/// vpcompressd into a register, then one store of all 16 lanes (room for 16 at p). Not the
/// compressing store itself, which is microcoded and slow on AMD Zen 4.
TESSERA_FORCEINLINE int compressStore(int32_t* p, vint16 v, vmask16 m) {
    _mm512_storeu_si512(p, _mm512_maskz_compress_epi32(m.v, v.v));
    return __builtin_popcount(movemask(m));
}

// --- Arithmetic ---
TESSERA_FORCEINLINE vint16 operator+(vint16 a, vint16 b) { return _mm512_add_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vint16 operator-(vint16 a, vint16 b) { return _mm512_sub_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vint16 operator-(vint16 a) {
    return _mm512_sub_epi32(_mm512_setzero_si512(), a.v);
}
/// Low 32 bits of the product.
TESSERA_FORCEINLINE vint16 operator*(vint16 a, vint16 b) { return _mm512_mullo_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vint16 operator&(vint16 a, vint16 b) { return _mm512_and_si512(a.v, b.v); }
TESSERA_FORCEINLINE vint16 operator|(vint16 a, vint16 b) { return _mm512_or_si512(a.v, b.v); }
TESSERA_FORCEINLINE vint16 operator^(vint16 a, vint16 b) { return _mm512_xor_si512(a.v, b.v); }
TESSERA_FORCEINLINE vint16 operator~(vint16 a) {
    return _mm512_xor_si512(a.v, _mm512_set1_epi32(-1));
}
/// Shifts: 0 <= n <= 31.
TESSERA_FORCEINLINE vint16 operator<<(vint16 a, int n) { return _mm512_slli_epi32(a.v, n); }
/// Arithmetic shift: copies the sign bit in.
TESSERA_FORCEINLINE vint16 operator>>(vint16 a, int n) { return _mm512_srai_epi32(a.v, n); }
/// Logical shift right: shifts zeros in.
TESSERA_FORCEINLINE vint16 srl(vint16 a, int n) { return _mm512_srli_epi32(a.v, n); }
TESSERA_FORCEINLINE vint16& operator+=(vint16& a, vint16 b) { return a = a + b; }
TESSERA_FORCEINLINE vint16& operator-=(vint16& a, vint16 b) { return a = a - b; }
TESSERA_FORCEINLINE vint16& operator&=(vint16& a, vint16 b) { return a = a & b; }
TESSERA_FORCEINLINE vint16& operator|=(vint16& a, vint16 b) { return a = a | b; }

TESSERA_FORCEINLINE vint16 min(vint16 a, vint16 b) { return _mm512_min_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vint16 max(vint16 a, vint16 b) { return _mm512_max_epi32(a.v, b.v); }
/// |a|, with abs(INT32_MIN) == INT32_MIN.
TESSERA_FORCEINLINE vint16 abs(vint16 a) { return _mm512_abs_epi32(a.v); }

// --- Comparison and select (signed) ---
TESSERA_FORCEINLINE vmask16 operator==(vint16 a, vint16 b) {
    return _mm512_cmpeq_epi32_mask(a.v, b.v);
}
TESSERA_FORCEINLINE vmask16 operator!=(vint16 a, vint16 b) {
    return _mm512_cmpneq_epi32_mask(a.v, b.v);
}
TESSERA_FORCEINLINE vmask16 operator<(vint16 a, vint16 b) {
    return _mm512_cmplt_epi32_mask(a.v, b.v);
}
TESSERA_FORCEINLINE vmask16 operator<=(vint16 a, vint16 b) {
    return _mm512_cmple_epi32_mask(a.v, b.v);
}
TESSERA_FORCEINLINE vmask16 operator>(vint16 a, vint16 b) {
    return _mm512_cmpgt_epi32_mask(a.v, b.v);
}
TESSERA_FORCEINLINE vmask16 operator>=(vint16 a, vint16 b) {
    return _mm512_cmpge_epi32_mask(a.v, b.v);
}
/// Lane i = m[i] ? t[i] : f[i].
TESSERA_FORCEINLINE vint16 select(vmask16 m, vint16 t, vint16 f) {
    return _mm512_mask_blend_epi32(m.v, f.v, t.v);
}

// --- Debug printing ---
TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vint16 a) {
    os << '<';
    for (int i = 0; i < 16; ++i) os << (i ? ", " : "") << a[i];
    return os << '>';
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
