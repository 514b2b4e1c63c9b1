// SPDX-License-Identifier: Apache-2.0
//
// simd/avx2/vint8.h — 8-lane int32 vector on AVX2 (one tile row per register).
// Lane results equal vint_n<8>'s bit for bit. Include through simd/simd.h only (avx2 TUs).
#pragma once

#include <immintrin.h>

#include <array>
#include <cstdint>
#include <ostream>

#include "simd/avx2/vmask8.h"
#include "simd/config.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

struct vint8 {
    static constexpr int kLanes = 8;
    __m256i v;

    // --- Constructors ---
    vint8() = default;
    TESSERA_FORCEINLINE vint8(__m256i a) : v(a) {}
    TESSERA_FORCEINLINE vint8(int32_t x) : v(_mm256_set1_epi32(x)) {}   // broadcast

    // --- Constants ---
    TESSERA_FORCEINLINE explicit vint8(ZeroTy) : v(_mm256_setzero_si256()) {}
    TESSERA_FORCEINLINE explicit vint8(OneTy) : v(_mm256_set1_epi32(1)) {}
    TESSERA_FORCEINLINE explicit vint8(StepTy) : v(_mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)) {}

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE int32_t operator[](int i) const {
        alignas(32) int32_t lanes[8];
        _mm256_store_si256(reinterpret_cast<__m256i*>(lanes), v);
        return lanes[i];
    }

    // --- Loads and stores ---
    /// `p` 32-byte aligned.
    static TESSERA_FORCEINLINE vint8 load(const int32_t* p) {
        return _mm256_load_si256(reinterpret_cast<const __m256i*>(p));
    }
    static TESSERA_FORCEINLINE vint8 loadu(const int32_t* p) {
        return _mm256_loadu_si256(reinterpret_cast<const __m256i*>(p));
    }
    static TESSERA_FORCEINLINE vint8 broadcast(const int32_t* p) { return vint8(*p); }
};

/// `p` 32-byte aligned.
TESSERA_FORCEINLINE void store(int32_t* p, vint8 a) {
    _mm256_store_si256(reinterpret_cast<__m256i*>(p), a.v);
}
TESSERA_FORCEINLINE void storeu(int32_t* p, vint8 a) {
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), a.v);
}
/// Writes only the lanes set in `m`; the others are neither written nor fault (vpmaskmovd).
TESSERA_FORCEINLINE void store(vmask8 m, int32_t* p, vint8 a) {
    _mm256_maskstore_epi32(reinterpret_cast<int*>(p), m.asInt(), a.v);
}
/// Lane i = base[idx[i]]; every index must be in range.
TESSERA_FORCEINLINE vint8 gather(const int32_t* base, vint8 idx) {
    return _mm256_i32gather_epi32(reinterpret_cast<const int*>(base), idx.v, 4);
}

// --- Arithmetic ---
/// first[i], second[i] = base[kStride idx[i]], base[kStride idx[i] + 1]: a gather of kLanes
/// pairs of 32-bit words (kStride 2: x and y of a packed point; 1: neighbouring words, a
/// texture row's texels x and x + 1), every pair in range. On AVX2 and AVX-512 two
/// pairs an XMM register (movq, movhpd) and a deinterleave, no gathers (simd/avx512/vint16.h
/// says why).
template <int kStride = 2>
TESSERA_FORCEINLINE void gatherPairs(const int32_t* base, vint8 idx, vint8& first, vint8& second) {
    alignas(32) int32_t at[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(at), idx.v);
    // Two pairs a register (movq, movhpd), lanes l and l + 4 in the two halves.
    auto pairs = [&](int l, int m) {
        const __m128d lo = _mm_castsi128_pd(
            _mm_loadl_epi64(reinterpret_cast<const __m128i*>(base + kStride * size_t(uint32_t(at[l])))));
        return _mm_castpd_ps(_mm_loadh_pd(lo, reinterpret_cast<const double*>(base + kStride * size_t(uint32_t(at[m])))));
    };
    const __m256 a = _mm256_insertf128_ps(_mm256_castps128_ps256(pairs(0, 1)), pairs(4, 5), 1);  // x0 y0 x1 y1 | x4 ..
    const __m256 b = _mm256_insertf128_ps(_mm256_castps128_ps256(pairs(2, 3)), pairs(6, 7), 1);  // x2 y2 x3 y3 | x6 ..
    first.v = _mm256_castps_si256(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(2, 0, 2, 0)));
    second.v = _mm256_castps_si256(_mm256_shuffle_ps(a, b, _MM_SHUFFLE(3, 1, 3, 1)));
}

namespace detail {
/// For each 8-bit lane mask, the numbers of its set lanes in order, a byte each (0 after).
inline constexpr auto kCompressLanes8 = [] {
    std::array<uint64_t, 256> table{};
    for (uint32_t bits = 0; bits < 256; ++bits) {
        int n = 0;
        for (uint32_t lane = 0; lane < 8; ++lane)
            if ((bits >> lane) & 1u) table[bits] |= uint64_t(lane) << (8 * n++);
    }
    return table;
}();
}  // namespace detail

/// Left-packs the lanes of `v` set in `m` to p[0 .. popcount(m)) (vint_n.h compressStore):
/// one permute by a table row and one store of all 8 lanes (room for 8 at p).
TESSERA_FORCEINLINE int compressStore(int32_t* p, vint8 v, vmask8 m) {
    const uint32_t bits = movemask(m);
    const __m256i lanes = _mm256_cvtepu8_epi32(_mm_cvtsi64_si128(int64_t(detail::kCompressLanes8[bits])));
    _mm256_storeu_si256(reinterpret_cast<__m256i*>(p), _mm256_permutevar8x32_epi32(v.v, lanes));
    return __builtin_popcount(bits);
}

TESSERA_FORCEINLINE vint8 operator+(vint8 a, vint8 b) { return _mm256_add_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vint8 operator-(vint8 a, vint8 b) { return _mm256_sub_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vint8 operator-(vint8 a) {
    return _mm256_sub_epi32(_mm256_setzero_si256(), a.v);
}
/// Low 32 bits of the product.
TESSERA_FORCEINLINE vint8 operator*(vint8 a, vint8 b) { return _mm256_mullo_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vint8 operator&(vint8 a, vint8 b) { return _mm256_and_si256(a.v, b.v); }
TESSERA_FORCEINLINE vint8 operator|(vint8 a, vint8 b) { return _mm256_or_si256(a.v, b.v); }
TESSERA_FORCEINLINE vint8 operator^(vint8 a, vint8 b) { return _mm256_xor_si256(a.v, b.v); }
TESSERA_FORCEINLINE vint8 operator~(vint8 a) {
    return _mm256_xor_si256(a.v, _mm256_set1_epi32(-1));
}
/// Shifts: 0 <= n <= 31.
TESSERA_FORCEINLINE vint8 operator<<(vint8 a, int n) { return _mm256_slli_epi32(a.v, n); }
/// Arithmetic shift: copies the sign bit in.
TESSERA_FORCEINLINE vint8 operator>>(vint8 a, int n) { return _mm256_srai_epi32(a.v, n); }
/// Logical shift right: shifts zeros in.
TESSERA_FORCEINLINE vint8 srl(vint8 a, int n) { return _mm256_srli_epi32(a.v, n); }
TESSERA_FORCEINLINE vint8& operator+=(vint8& a, vint8 b) { return a = a + b; }
TESSERA_FORCEINLINE vint8& operator-=(vint8& a, vint8 b) { return a = a - b; }
TESSERA_FORCEINLINE vint8& operator&=(vint8& a, vint8 b) { return a = a & b; }
TESSERA_FORCEINLINE vint8& operator|=(vint8& a, vint8 b) { return a = a | b; }

TESSERA_FORCEINLINE vint8 min(vint8 a, vint8 b) { return _mm256_min_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vint8 max(vint8 a, vint8 b) { return _mm256_max_epi32(a.v, b.v); }
/// |a|, with abs(INT32_MIN) == INT32_MIN.
TESSERA_FORCEINLINE vint8 abs(vint8 a) { return _mm256_abs_epi32(a.v); }

// --- Comparison and select (signed) ---
TESSERA_FORCEINLINE vmask8 operator==(vint8 a, vint8 b) { return _mm256_cmpeq_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vmask8 operator!=(vint8 a, vint8 b) { return ~(a == b); }
TESSERA_FORCEINLINE vmask8 operator>(vint8 a, vint8 b) { return _mm256_cmpgt_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vmask8 operator<(vint8 a, vint8 b) { return b > a; }
TESSERA_FORCEINLINE vmask8 operator<=(vint8 a, vint8 b) { return ~(a > b); }
TESSERA_FORCEINLINE vmask8 operator>=(vint8 a, vint8 b) { return ~(b > a); }
/// Lane i = m[i] ? t[i] : f[i].
TESSERA_FORCEINLINE vint8 select(vmask8 m, vint8 t, vint8 f) {
    return _mm256_blendv_epi8(f.v, t.v, m.asInt());
}

// --- Debug printing ---
TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vint8 a) {
    os << '<';
    for (int i = 0; i < 8; ++i) os << (i ? ", " : "") << a[i];
    return os << '>';
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
