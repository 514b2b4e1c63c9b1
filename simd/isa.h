// SPDX-License-Identifier: Apache-2.0
//
// isa.h — the instruction-set levels Tessera compiles kernels for, and their names.
// ISA-neutral: included by the dispatcher (core/kernels.cpp), tools and tests, as well as
// by every per-ISA translation unit through simd/config.h.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace tessera {

/// An x86 feature level. Ordered: a higher level includes everything below it, so
/// `isa >= Isa::Avx2` means "at least AVX2". Scalar is the portable reference and fallback.
enum class Isa : uint8_t { Scalar, Sse41, Avx2, Avx512 };

/// Every level, lowest first.
inline constexpr Isa kAllIsas[] = {Isa::Scalar, Isa::Sse41, Isa::Avx2, Isa::Avx512};

/// Alignment in bytes that satisfies the aligned `load`/`store` of every ISA (AVX-512's 64).
/// Buffers shared by ISA-neutral code and kernels should be allocated with it.
inline constexpr std::size_t kSimdAlignment = 64;

/// "scalar", "sse41", "avx2" or "avx512": the spelling of TESSERA_ISA_NS, --isa and
/// TESSERA_ISA. Defined in tessera_cpu (baseline flags) so that no per-ISA TU emits a copy.
const char* isaName(Isa isa);

/// Inverse of isaName(); exact, lower-case match. Empty for anything else.
std::optional<Isa> parseIsa(std::string_view name);

}  // namespace tessera
