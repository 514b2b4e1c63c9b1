// SPDX-License-Identifier: Apache-2.0
//
// simd.h — the one header per-ISA translation units (*_isa.cpp) include. Picks this TU's
// native types from TESSERA_ISA_NS and names them vfloatx / vintx / vmaskx (and vdoublex, the
// same lanes in double, for the depth test) with kLanes lanes:
// 4 (sse41), 8 (avx2), 16 (avx512), or vfloat_n<8> etc. (scalar, the reference). The
// portable vfloat_n<N> / vint_n<N> / vmask_n<N> are always available too, as the oracle.
#pragma once

#include "simd/config.h"
#include "simd/scalar/vdouble_n.h"
#include "simd/scalar/vfloat_n.h"
#include "simd/scalar/vint_n.h"
#include "simd/scalar/vmask_n.h"

#if TESSERA_ISA_IS_SSE41
#include "simd/sse41/vdouble4.h"
#include "simd/sse41/vfloat4.h"
#elif TESSERA_ISA_IS_AVX2
#include "simd/avx2/vdouble8.h"
#include "simd/avx2/vfloat8.h"
#elif TESSERA_ISA_IS_AVX512
#include "simd/avx512/vdouble16.h"
#include "simd/avx512/vfloat16.h"
#endif

namespace tessera::simd {
inline namespace TESSERA_ISA_NS {

#if TESSERA_ISA_IS_SSE41
using vfloatx = vfloat4;
using vintx = vint4;
using vmaskx = vmask4;
using vdoublex = vdouble4;
#elif TESSERA_ISA_IS_AVX2
using vfloatx = vfloat8;
using vintx = vint8;
using vmaskx = vmask8;
using vdoublex = vdouble8;
#elif TESSERA_ISA_IS_AVX512
using vfloatx = vfloat16;
using vintx = vint16;
using vmaskx = vmask16;
using vdoublex = vdouble16;
#else
using vfloatx = vfloat_n<8>;   // the scalar variant: 8 lanes, one tile row, like AVX2
using vintx = vint_n<8>;
using vmaskx = vmask_n<8>;
using vdoublex = vdouble_n<8>;
#endif

/// Lanes per vector in this TU (the glossary's kLanes).
inline constexpr int kLanes = vfloatx::kLanes;
static_assert(vintx::kLanes == kLanes && vmaskx::kLanes == kLanes && vdoublex::kLanes == kLanes);

/// Whether fmadd() rounds once (AVX2, AVX-512) or twice (scalar, SSE4.1). For tests only.
inline constexpr bool kFusedMultiplyAdd = TESSERA_ISA_IS_AVX2 || TESSERA_ISA_IS_AVX512;

}  // namespace TESSERA_ISA_NS
}  // namespace tessera::simd

// Kernels live in tessera::TESSERA_ISA_NS (style.md section 6) and read like scalar code:
// `vintx(zero)`, `kLanes`, and the free functions through ADL.
namespace tessera::TESSERA_ISA_NS {
using simd::kLanes;
using simd::one;
using simd::step;
using simd::vdoublex;
using simd::vfloatx;
using simd::vintx;
using simd::vmaskx;
using simd::zero;
}  // namespace tessera::TESSERA_ISA_NS
