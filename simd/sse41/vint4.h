// SPDX-License-Identifier: Apache-2.0
//
// simd/sse41/vint4.h — 4-lane int32 vector on SSE4.1 (pmulld, pminsd, pblendvb).
// Lane results equal vint_n<4>'s bit for bit. Include through simd/simd.h only (sse41 TUs).
#pragma once

#include <immintrin.h>

#include <array>
#include <cstdint>
#include <ostream>

#include "simd/config.h"
#include "simd/sse41/vmask4.h"

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

struct vint4 {
    static constexpr int kLanes = 4;
    __m128i v;

    // --- Constructors ---
    vint4() = default;
    TESSERA_FORCEINLINE vint4(__m128i a) : v(a) {}
    TESSERA_FORCEINLINE vint4(int32_t x) : v(_mm_set1_epi32(x)) {}   // broadcast

    // --- Constants ---
    TESSERA_FORCEINLINE explicit vint4(ZeroTy) : v(_mm_setzero_si128()) {}
    TESSERA_FORCEINLINE explicit vint4(OneTy) : v(_mm_set1_epi32(1)) {}
    TESSERA_FORCEINLINE explicit vint4(StepTy) : v(_mm_setr_epi32(0, 1, 2, 3)) {}

    /// Lane i; for tests and debugging, not for kernels' inner loops.
    TESSERA_FORCEINLINE int32_t operator[](int i) const {
        alignas(16) int32_t lanes[4];
        _mm_store_si128(reinterpret_cast<__m128i*>(lanes), v);
        return lanes[i];
    }

    // --- Loads and stores ---
    /// `p` 16-byte aligned.
    static TESSERA_FORCEINLINE vint4 load(const int32_t* p) {
        return _mm_load_si128(reinterpret_cast<const __m128i*>(p));
    }
    static TESSERA_FORCEINLINE vint4 loadu(const int32_t* p) {
        return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
    }
    static TESSERA_FORCEINLINE vint4 broadcast(const int32_t* p) { return vint4(*p); }
};

/// `p` 16-byte aligned.
TESSERA_FORCEINLINE void store(int32_t* p, vint4 a) {
    _mm_store_si128(reinterpret_cast<__m128i*>(p), a.v);
}
TESSERA_FORCEINLINE void storeu(int32_t* p, vint4 a) {
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p), a.v);
}
/// Writes only the lanes set in `m`; the others are neither read nor written. SSE has no
/// masked store (maskmovdqu is non-temporal), so this is a loop over the set lanes.
TESSERA_FORCEINLINE void store(vmask4 m, int32_t* p, vint4 a) {
    alignas(16) int32_t lanes[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(lanes), a.v);
    const uint32_t bits = movemask(m);
    for (int i = 0; i < 4; ++i)
        if ((bits >> i) & 1u) p[i] = lanes[i];
}
/// Lane i = base[idx[i]]; every index must be in range. Emulated: SSE has no gather.
TESSERA_FORCEINLINE vint4 gather(const int32_t* base, vint4 idx) {
    return _mm_setr_epi32(base[_mm_extract_epi32(idx.v, 0)], base[_mm_extract_epi32(idx.v, 1)],
                          base[_mm_extract_epi32(idx.v, 2)], base[_mm_extract_epi32(idx.v, 3)]);
}

/// first[i], second[i] = base[kStride idx[i]], base[kStride idx[i] + 1]: a gather of kLanes
/// pairs of 32-bit words (kStride 2: x and y of a packed point; 1: neighbouring words, a
/// texture row's texels x and x + 1), every pair in range. On AVX2 and AVX-512 two
/// pairs an XMM register (movq, movhpd) and a deinterleave, no gathers (simd/avx512/vint16.h
/// says why).
template <int kStride = 2>
TESSERA_FORCEINLINE void gatherPairs(const int32_t* base, vint4 idx, vint4& first, vint4& second) {
    // Emulated: one 64-bit load per lane, then the pairs split into x and y planes.
    const __m128i p0 = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(base + kStride * size_t(uint32_t(_mm_extract_epi32(idx.v, 0)))));
    const __m128i p1 = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(base + kStride * size_t(uint32_t(_mm_extract_epi32(idx.v, 1)))));
    const __m128i p2 = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(base + kStride * size_t(uint32_t(_mm_extract_epi32(idx.v, 2)))));
    const __m128i p3 = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(base + kStride * size_t(uint32_t(_mm_extract_epi32(idx.v, 3)))));
    const __m128i lo = _mm_unpacklo_epi64(p0, p1), hi = _mm_unpacklo_epi64(p2, p3);  // x0 y0 x1 y1, x2 y2 x3 y3
    first.v = _mm_castps_si128(_mm_shuffle_ps(_mm_castsi128_ps(lo), _mm_castsi128_ps(hi), _MM_SHUFFLE(2, 0, 2, 0)));
    second.v = _mm_castps_si128(_mm_shuffle_ps(_mm_castsi128_ps(lo), _mm_castsi128_ps(hi), _MM_SHUFFLE(3, 1, 3, 1)));
}

namespace detail {
/// For each 4-bit lane mask, the byte shuffle that moves its set lanes to the front in order.
inline constexpr auto kCompressShuffle4 = [] {
    std::array<std::array<uint8_t, 16>, 16> table{};
    for (uint32_t bits = 0; bits < 16; ++bits) {
        int n = 0;
        for (uint32_t lane = 0; lane < 4; ++lane)
            if ((bits >> lane) & 1u) {
                for (int b = 0; b < 4; ++b) table[bits][size_t(4 * n + b)] = uint8_t(4 * lane + uint32_t(b));
                ++n;
            }
    }
    return table;
}();
}  // namespace detail

/// Left-packs the lanes of `v` set in `m` to p[0 .. popcount(m)) (vint_n.h compressStore):
/// one byte shuffle by a table row and one store of all 4 lanes (room for 4 at p).
TESSERA_FORCEINLINE int compressStore(int32_t* p, vint4 v, vmask4 m) {
    const uint32_t bits = movemask(m);
    const __m128i shuffle = _mm_loadu_si128(reinterpret_cast<const __m128i*>(detail::kCompressShuffle4[bits].data()));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(p), _mm_shuffle_epi8(v.v, shuffle));
    return __builtin_popcount(bits);
}

// --- Arithmetic ---
TESSERA_FORCEINLINE vint4 operator+(vint4 a, vint4 b) { return _mm_add_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vint4 operator-(vint4 a, vint4 b) { return _mm_sub_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vint4 operator-(vint4 a) { return _mm_sub_epi32(_mm_setzero_si128(), a.v); }
/// Low 32 bits of the product.
TESSERA_FORCEINLINE vint4 operator*(vint4 a, vint4 b) { return _mm_mullo_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vint4 operator&(vint4 a, vint4 b) { return _mm_and_si128(a.v, b.v); }
TESSERA_FORCEINLINE vint4 operator|(vint4 a, vint4 b) { return _mm_or_si128(a.v, b.v); }
TESSERA_FORCEINLINE vint4 operator^(vint4 a, vint4 b) { return _mm_xor_si128(a.v, b.v); }
TESSERA_FORCEINLINE vint4 operator~(vint4 a) { return _mm_xor_si128(a.v, _mm_set1_epi32(-1)); }
/// Shifts: 0 <= n <= 31.
TESSERA_FORCEINLINE vint4 operator<<(vint4 a, int n) { return _mm_slli_epi32(a.v, n); }
/// Arithmetic shift: copies the sign bit in.
TESSERA_FORCEINLINE vint4 operator>>(vint4 a, int n) { return _mm_srai_epi32(a.v, n); }
/// Logical shift right: shifts zeros in.
TESSERA_FORCEINLINE vint4 srl(vint4 a, int n) { return _mm_srli_epi32(a.v, n); }
TESSERA_FORCEINLINE vint4& operator+=(vint4& a, vint4 b) { return a = a + b; }
TESSERA_FORCEINLINE vint4& operator-=(vint4& a, vint4 b) { return a = a - b; }
TESSERA_FORCEINLINE vint4& operator&=(vint4& a, vint4 b) { return a = a & b; }
TESSERA_FORCEINLINE vint4& operator|=(vint4& a, vint4 b) { return a = a | b; }

TESSERA_FORCEINLINE vint4 min(vint4 a, vint4 b) { return _mm_min_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vint4 max(vint4 a, vint4 b) { return _mm_max_epi32(a.v, b.v); }
/// |a|, with abs(INT32_MIN) == INT32_MIN.
TESSERA_FORCEINLINE vint4 abs(vint4 a) { return _mm_abs_epi32(a.v); }

// --- Comparison and select (signed) ---
TESSERA_FORCEINLINE vmask4 operator==(vint4 a, vint4 b) { return _mm_cmpeq_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vmask4 operator!=(vint4 a, vint4 b) { return ~(a == b); }
TESSERA_FORCEINLINE vmask4 operator<(vint4 a, vint4 b) { return _mm_cmplt_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vmask4 operator>(vint4 a, vint4 b) { return _mm_cmpgt_epi32(a.v, b.v); }
TESSERA_FORCEINLINE vmask4 operator<=(vint4 a, vint4 b) { return ~(a > b); }
TESSERA_FORCEINLINE vmask4 operator>=(vint4 a, vint4 b) { return ~(a < b); }
/// Lane i = m[i] ? t[i] : f[i].
TESSERA_FORCEINLINE vint4 select(vmask4 m, vint4 t, vint4 f) {
    return _mm_blendv_epi8(f.v, t.v, m.asInt());
}

// --- Debug printing ---
TESSERA_FORCEINLINE std::ostream& operator<<(std::ostream& os, vint4 a) {
    return os << '<' << a[0] << ", " << a[1] << ", " << a[2] << ", " << a[3] << '>';
}

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
