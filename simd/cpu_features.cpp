// SPDX-License-Identifier: Apache-2.0
//
// cpu_features.cpp — CPUID + XGETBV detection behind cpu_features.h. Built with baseline
// flags only (never -mavx*), since it runs before anything knows what the CPU can do.
// Each level's feature list is what its flags in simd/isa.cmake make the compiler assume.
#include "simd/cpu_features.h"

#include <cstdint>
#include <cstring>

#if defined(__x86_64__) || defined(__i386__)
#include <cpuid.h>
#define TESSERA_CPU_X86 1
#else
#define TESSERA_CPU_X86 0
#endif

namespace tessera {
namespace {

#if TESSERA_CPU_X86

struct CpuidRegs {
    uint32_t eax = 0, ebx = 0, ecx = 0, edx = 0;
};

/// CPUID leaf/subleaf; all zero where the CPU does not implement the leaf.
CpuidRegs cpuid(uint32_t leaf, uint32_t subleaf = 0) {
    CpuidRegs r;
    if (!__get_cpuid_count(leaf, subleaf, &r.eax, &r.ebx, &r.ecx, &r.edx)) return {};
    return r;
}

/// XCR0: which register state the OS saves on context switch. Only valid when OSXSAVE is set.
/// Inline asm rather than _xgetbv(), which would need -mxsave on this baseline TU.
uint64_t readXcr0() {
    uint32_t lo = 0, hi = 0;
    __asm__ volatile("xgetbv" : "=a"(lo), "=d"(hi) : "c"(0));
    return (uint64_t(hi) << 32) | lo;
}

constexpr bool hasAll(uint32_t reg, uint32_t bits) { return (reg & bits) == bits; }

// Leaf 1 ECX.
constexpr uint32_t kSse3 = 1u << 0, kSsse3 = 1u << 9, kFma = 1u << 12, kSse41 = 1u << 19,
                   kSse42 = 1u << 20, kPopcnt = 1u << 23, kXsave = 1u << 26,
                   kOsxsave = 1u << 27, kAvx = 1u << 28, kF16c = 1u << 29;
// Leaf 7 subleaf 0 EBX.
constexpr uint32_t kBmi1 = 1u << 3, kAvx2 = 1u << 5, kBmi2 = 1u << 8, kAvx512f = 1u << 16,
                   kAvx512dq = 1u << 17, kAvx512cd = 1u << 28, kAvx512bw = 1u << 30,
                   kAvx512vl = 1u << 31;
// Leaf 0x80000001 ECX.
constexpr uint32_t kLzcnt = 1u << 5;
// XCR0 state components: 1 SSE (XMM), 2 AVX (upper YMM), 5 opmask, 6 ZMM0-15 upper, 7 ZMM16-31.
constexpr uint64_t kXcr0Ymm = 0x06, kXcr0Zmm = 0xE6;

Isa detectBestIsa() {
    const CpuidRegs leaf1 = cpuid(1);
    const CpuidRegs leaf7 = cpuid(7, 0);
    const CpuidRegs ext1 = cpuid(0x80000001);

    // -msse4.1 implies SSE3 and SSSE3 (SSE and SSE2 are x86-64 baseline).
    if (!hasAll(leaf1.ecx, kSse3 | kSsse3 | kSse41)) return Isa::Scalar;

    // -mavx2 -mfma -mbmi -mbmi2 -mlzcnt -mf16c; -mavx also implies SSE4.2, POPCNT and XSAVE,
    // so g++ may emit popcnt in the avx2 variant. The OS must save YMM state.
    const bool avx2Cpu = hasAll(leaf1.ecx, kSse42 | kPopcnt | kXsave | kOsxsave | kAvx | kF16c |
                                               kFma) &&
                         hasAll(leaf7.ebx, kAvx2 | kBmi1 | kBmi2) && hasAll(ext1.ecx, kLzcnt);
    if (!avx2Cpu) return Isa::Sse41;
    const uint64_t xcr0 = readXcr0();   // safe: OSXSAVE checked above
    if ((xcr0 & kXcr0Ymm) != kXcr0Ymm) return Isa::Sse41;

    // The Skylake-X subset: F, VL, BW, DQ, CD, with opmask and all ZMM state saved.
    const bool avx512Cpu =
        hasAll(leaf7.ebx, kAvx512f | kAvx512vl | kAvx512bw | kAvx512dq | kAvx512cd);
    if (!avx512Cpu || (xcr0 & kXcr0Zmm) != kXcr0Zmm) return Isa::Avx2;
    return Isa::Avx512;
}

std::string detectModelName() {
    if (cpuid(0x80000000).eax < 0x80000004) return "unknown";
    char brand[49] = {};
    for (uint32_t i = 0; i < 3; ++i) {
        const CpuidRegs r = cpuid(0x80000002 + i);
        std::memcpy(brand + 16 * i + 0, &r.eax, 4);
        std::memcpy(brand + 16 * i + 4, &r.ebx, 4);
        std::memcpy(brand + 16 * i + 8, &r.ecx, 4);
        std::memcpy(brand + 16 * i + 12, &r.edx, 4);
    }
    std::string name(brand);
    const size_t first = name.find_first_not_of(' ');
    if (first == std::string::npos) return "unknown";
    return name.substr(first, name.find_last_not_of(' ') - first + 1);
}

#else  // not x86: only the scalar variant runs.

Isa detectBestIsa() { return Isa::Scalar; }
std::string detectModelName() { return "unknown"; }

#endif

}  // namespace

Isa bestSupportedIsa() {
    static const Isa best = detectBestIsa();   // CPUID once; thread-safe static init
    return best;
}

bool isSupported(Isa isa) { return isa <= bestSupportedIsa(); }

std::vector<Isa> supportedIsas() {
    std::vector<Isa> isas;
    for (Isa isa : kAllIsas) {
        if (isSupported(isa)) isas.push_back(isa);
    }
    return isas;
}

std::vector<Isa> compiledIsas() {
    std::vector<Isa> isas;
#if TESSERA_BUILD_scalar
    isas.push_back(Isa::Scalar);
#endif
#if TESSERA_BUILD_sse41
    isas.push_back(Isa::Sse41);
#endif
#if TESSERA_BUILD_avx2
    isas.push_back(Isa::Avx2);
#endif
#if TESSERA_BUILD_avx512
    isas.push_back(Isa::Avx512);
#endif
    return isas;
}

std::string cpuModelName() {
    static const std::string name = detectModelName();
    return name;
}

}  // namespace tessera
