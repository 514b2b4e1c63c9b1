// SPDX-License-Identifier: Apache-2.0
//
// config.h — what every per-ISA translation unit (simd/ headers, *_isa.cpp kernels and
// tests) agrees on: TESSERA_FORCEINLINE, TESSERA_LAMBDA_INLINE and TESSERA_NOINLINE, which
// ISA this TU is built for (from TESSERA_ISA_NS, set by tessera_add_isa_variants() in
// simd/isa.cmake), a check that the matching compiler flags are on, kThisIsa, and the
// constant tags zero, one and step.
#pragma once

#include "simd/isa.h"

#if defined(_MSC_VER)
#define TESSERA_FORCEINLINE __forceinline
#define TESSERA_NOINLINE __declspec(noinline)
#else
#define TESSERA_FORCEINLINE inline __attribute__((always_inline))
#define TESSERA_NOINLINE __attribute__((noinline))
#endif

/// Makes an x86 vector register's value opaque to the optimizer, at no run-time cost. For
/// conversions g++ would otherwise constant-fold by C rules (cvttps2dq of NaN to 0, not to
/// the INT32_MIN the instruction gives).
#if defined(__GNUC__) && (defined(__x86_64__) || defined(__i386__))
#define TESSERA_OPAQUE(reg) __asm__("" : "+v"(reg))
#else
#define TESSERA_OPAQUE(reg) ((void)0)
#endif

#ifndef TESSERA_ISA_NS
// Only per-ISA TUs (tessera_add_isa_variants) include simd/simd.h; ISA-neutral code includes
// simd/isa.h and simd/cpu_features.h.
#error "TESSERA_ISA_NS undefined: simd/simd.h is for per-ISA TUs (neutral code: simd/isa.h)"
#endif

// TESSERA_ISA_ID: 1 scalar, 2 sse41, 3 avx2, 4 avx512, 0 for anything else (pasting turns
// the namespace name into the name of one of these macros, so no second define can disagree).
#define TESSERA_ISA_ID_scalar 1
#define TESSERA_ISA_ID_sse41 2
#define TESSERA_ISA_ID_avx2 3
#define TESSERA_ISA_ID_avx512 4
#define TESSERA_ISA_PASTE_(a, b) a##b
#define TESSERA_ISA_PASTE(a, b) TESSERA_ISA_PASTE_(a, b)
#define TESSERA_ISA_ID TESSERA_ISA_PASTE(TESSERA_ISA_ID_, TESSERA_ISA_NS)

#if TESSERA_ISA_ID == 0
#error "TESSERA_ISA_NS must be one of scalar, sse41, avx2, avx512"
#endif

/// 1 in the TU built for that ISA, 0 elsewhere; usable in #if. Only simd/ and the tests may
/// branch on these: kernels put ISA differences behind named helpers in simd/<isa>/.
#define TESSERA_ISA_IS_SCALAR (TESSERA_ISA_ID == 1)
#define TESSERA_ISA_IS_SSE41 (TESSERA_ISA_ID == 2)
#define TESSERA_ISA_IS_AVX2 (TESSERA_ISA_ID == 3)
#define TESSERA_ISA_IS_AVX512 (TESSERA_ISA_ID == 4)

/// TESSERA_FORCEINLINE for a lambda, between its parameters and its body: g++ left the
/// texel lambdas of the shading kernel's sampleAt outlined, calls that took a third of the
/// Cube's frame (perf), their vectors passed through memory; inlined, 0.93x its frame time.
/// Only a speed matter, so not forced where speed is not the point, the scalar reference and
/// the sanitizer builds (TESSERA_SANITIZED, from CMake): there it doubled g++'s time on the
/// shading TU (scalar at -O3: 201 s against 116; avx2 under ASan + UBSan: 268 s against 121),
/// the two longest compiles of CI.
#if defined(_MSC_VER) || TESSERA_ISA_IS_SCALAR || defined(TESSERA_SANITIZED)
#define TESSERA_LAMBDA_INLINE
#else
#define TESSERA_LAMBDA_INLINE __attribute__((always_inline))
#endif

// The MOC guard: a TU that claims an ISA must be compiled with every flag of that ISA
// (simd/isa.cmake), or its code would silently be the baseline's. MSVC's /arch flags define
// only __AVX2__ / __AVX512F__, and SSE4.1 needs no flag there.
#if !defined(__GNUC__) || defined(__SSE4_1__)
#define TESSERA_HAS_SSE41_FLAGS 1
#else
#define TESSERA_HAS_SSE41_FLAGS 0
#endif
#if defined(__AVX2__) && (!defined(__GNUC__) || (defined(__FMA__) && defined(__BMI__) && \
                                                 defined(__BMI2__) && defined(__LZCNT__) && \
                                                 defined(__F16C__)))
#define TESSERA_HAS_AVX2_FLAGS 1
#else
#define TESSERA_HAS_AVX2_FLAGS 0
#endif
#if defined(__AVX512F__) && (!defined(__GNUC__) || (defined(__AVX512VL__) &&            \
                                                    defined(__AVX512BW__) &&            \
                                                    defined(__AVX512DQ__) && defined(__AVX512CD__)))
#define TESSERA_HAS_AVX512_FLAGS 1
#else
#define TESSERA_HAS_AVX512_FLAGS 0
#endif
#if TESSERA_ISA_IS_SSE41 && !TESSERA_HAS_SSE41_FLAGS
#error "sse41 TU built without -msse4.1: use tessera_add_isa_variants()"
#endif
#if TESSERA_ISA_IS_AVX2 && !TESSERA_HAS_AVX2_FLAGS
#error "avx2 TU built without -mavx2 -mfma -mbmi -mbmi2 -mlzcnt -mf16c (tessera_add_isa_variants)"
#endif
#if TESSERA_ISA_IS_AVX512 && !(TESSERA_HAS_AVX2_FLAGS && TESSERA_HAS_AVX512_FLAGS)
#error "avx512 TU built without the avx2 flags and -mavx512f/vl/bw/dq/cd (tessera_add_isa_variants)"
#endif

namespace tessera::TESSERA_ISA_NS {
/// The ISA this translation unit is compiled for; kernel tables record it (style.md 6).
inline constexpr Isa kThisIsa = Isa(TESSERA_ISA_ID - 1);
}  // namespace tessera::TESSERA_ISA_NS

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {   // distinct symbols per ISA build

// --- Constant tags: vfloatx(zero), vintx(one), vintx(step) ------------------------------
struct ZeroTy {};
struct OneTy {};
struct StepTy {};   // lane i holds i: 0, 1, 2, ...
inline constexpr ZeroTy zero{};
inline constexpr OneTy one{};
inline constexpr StepTy step{};

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd
