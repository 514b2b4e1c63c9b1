// SPDX-License-Identifier: Apache-2.0
//
// stream.cpp — streamFill (stream.h): SSE2, the x86-64 baseline.
#include "simd/stream.h"

#include <emmintrin.h>

#include <cstring>

namespace tessera::simd {

namespace {
template <class T>
void fill(T* p, size_t n, T value) {
    static_assert(16 % sizeof(T) == 0);
    size_t i = 0;
    for (; i < n && (reinterpret_cast<uintptr_t>(p + i) & 15) != 0; ++i) p[i] = value;
    if (i < n && (reinterpret_cast<uintptr_t>(p + i) & 15) == 0) {
        T lanes[16 / sizeof(T)];
        for (T& l : lanes) l = value;
        __m128i v;
        std::memcpy(&v, lanes, 16);
        constexpr size_t kPer = 16 / sizeof(T);
        for (; i + kPer <= n; i += kPer) _mm_stream_si128(reinterpret_cast<__m128i*>(p + i), v);
    }
    for (; i < n; ++i) p[i] = value;
}
}  // namespace

void streamFill(float* p, size_t n, float value) { fill(p, n, value); }
void streamFill(uint32_t* p, size_t n, uint32_t value) { fill(p, n, value); }
void streamFill(double* p, size_t n, double value) { fill(p, n, value); }
void streamFence() { _mm_sfence(); }

}  // namespace tessera::simd
