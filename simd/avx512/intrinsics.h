// SPDX-License-Identifier: Apache-2.0
//
// simd/avx512/intrinsics.h — <immintrin.h> for the avx512 headers. g++ 12 warns, at -O2,
// that the deliberately uninitialized _mm512_undefined_*() inside many AVX-512 intrinsics
// "may be used uninitialized" in our inlined code; the warning is false, so it is turned off
// for the intrinsics header's own lines only (diagnostic pragmas are positional).
#pragma once

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <immintrin.h>
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
