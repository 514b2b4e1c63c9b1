// SPDX-License-Identifier: Apache-2.0
//
// tests/simd/isa_test.h — support for tests compiled once per ISA (tests/simd/*_test_isa.cpp,
// built by tessera_add_isa_variants): TESSERA_ISA_TEST declares Suite_<isa>.Name, skipped
// where the CPU lacks the ISA (isa_test_registry.cpp registers it); expectSameAsScalar()
// runs an op on this TU's native vectors and on vfloat_n/vint_n/vmask_n<kLanes> over
// shared edge and random inputs, and compares the lanes bit for bit.
#pragma once

#include <gtest/gtest.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "isa_test_entry.h"
#include "simd/cpu_features.h"
#include "simd/simd.h"

/// A test of Suite_<isa>.Name that runs its body only where isSupported(kThisIsa). The
/// macro creates no test object and runs no code at start-up: it places a constant pointer
/// to a constant entry (names, ISA, body) in the linker section `tessera_isa_tests`, and
/// isa_test_registry.cpp, compiled with the baseline flags, registers every entry with
/// GoogleTest and checks the CPU before calling the body. A TEST() here would register from
/// a static initializer compiled with this TU's flags, which is code for the ISA running
/// before any check: under AddressSanitizer, GCC clears that initializer's stack redzones
/// with a 64-byte AVX-512 store, and the whole test binary died with SIGILL on a CPU
/// without AVX-512 (found on such a machine; the Release build was lucky, not safe).
/// Pointers, not the entries, go in the section: GCC may align a 40-byte object to 32 bytes,
/// which would leave gaps in the array the linker builds; a pointer is 8 bytes, aligned 8.
#define TESSERA_ISA_TEST(suite, name) TESSERA_ISA_TEST_1(suite, name, TESSERA_ISA_NS)
#define TESSERA_ISA_TEST_1(suite, name, isa) TESSERA_ISA_TEST_2(suite, name, isa)
#define TESSERA_ISA_TEST_2(suite, name, isa)                                                     \
    static void suite##_##name##_body();                                                         \
    static constexpr ::tessera::IsaTestEntry suite##_##name##_entry{                             \
        #suite "_" #isa, #name, __FILE__, __LINE__, kThisIsa, &suite##_##name##_body};           \
    [[gnu::used, gnu::section("tessera_isa_tests")]] static const ::tessera::IsaTestEntry* const \
        suite##_##name##_registered = &suite##_##name##_entry;                                   \
    static void suite##_##name##_body()

namespace tessera::TESSERA_ISA_NS {
namespace {

using RefFloat = simd::vfloat_n<kLanes>;
using RefInt = simd::vint_n<kLanes>;
using RefMask = simd::vmask_n<kLanes>;

constexpr uint32_t bitsOf(float x) { return __builtin_bit_cast(uint32_t, x); }
constexpr float floatOf(uint32_t bits) { return __builtin_bit_cast(float, bits); }
constexpr bool isNan(uint32_t bits) { return (bits & 0x7fffffffu) > 0x7f800000u; }

/// splitmix64: a fixed-seed generator, the same sequence in every ISA's TU.
struct Rng {
    uint64_t state;
    uint32_t next() {
        uint64_t z = (state += 0x9E3779B97F4A7C15ull);
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        return uint32_t((z ^ (z >> 31)) >> 16);
    }
};

// Float edge values: signed zeros, halves (rounding ties), denormals, the normal range's
// ends, infinities, NaNs with and without payload, and the int32 conversion boundaries.
constexpr uint32_t kFloatEdges[] = {
    0x00000000, 0x80000000,                          // +0, -0
    0x3f800000, 0xbf800000, 0x3f000000, 0xbf000000,  // +-1, +-0.5
    0x3fc00000, 0xbfc00000, 0x40200000, 0xc0200000,  // +-1.5, +-2.5
    0x40600000, 0x3effffff, 0xbeffffff,              // 3.5, +-0.49999997
    0x3f800001, 0x3f7fffff, 0x40e00000,              // 1 + ulp, 1 - ulp/2, 7
    0x00000001, 0x80000001, 0x007fffff, 0x80400000,  // denormals
    0x00800000, 0x80800000, 0x7f7fffff, 0xff7fffff,  // +-FLT_MIN, +-FLT_MAX
    0x7f800000, 0xff800000,                          // +-inf
    0x7fc00000, 0xffc00000, 0x7fc12345, 0x7f800001,  // qNaN, -qNaN, payload, sNaN
    0x4b000000, 0x4b000001, 0x4b800000,              // 2^23, 2^23 + 1, 2^24
    0x4effffff, 0x4f000000, 0xcf000000, 0xcf000001,  // 2^31 - 128, 2^31, -2^31, -2^31 - 256
    0x4f800000, 0x501502f9, 0xd01502f9,              // 2^32, +-1e10
    0x40490fdb, 0x3eaaaaab, 0x42c90000, 0xc2c90000,  // pi, 1/3, +-100.5
};

constexpr int32_t kIntEdges[] = {
    0, 1, -1, 2, -2, 31, 32, 33, 46341, 65535, 65536,
    INT32_MAX, INT32_MIN, INT32_MIN + 1, INT32_MAX - 1,
    0x55555555, int32_t(0xAAAAAAAA), 0x0000ffff, int32_t(0xffff0000),
    16777216, 16777217, -16777217, 1 << 30, -(1 << 30), 123456789,
};

constexpr size_t kInputs = 8192;   // a multiple of every kLanes
constexpr size_t kGatherTable = 257;

/// Shared inputs. Their first entries pair every edge value with every other one.
struct Inputs {
    alignas(64) float fa[kInputs], fb[kInputs], fc[kInputs];
    alignas(64) int32_t ia[kInputs], ib[kInputs], gatherIdx[kInputs];
    uint32_t maskA[kInputs], maskB[kInputs];   // lane bits, indexed by vector
    float floatTable[kGatherTable];
    int32_t intTable[kGatherTable];
};

inline float randomFloat(Rng& rng) {
    switch (rng.next() % 4) {
        case 0: return floatOf(rng.next());                                   // any bits
        case 1: return float(int32_t(rng.next() % 2001) - 1000) * 0.25f;      // ties, ints
        case 2: return (float(rng.next() % 2000000) - 1e6f) / 997.0f;         // ordinary
        default: return floatOf(kFloatEdges[rng.next() % std::size(kFloatEdges)]);
    }
}

inline int32_t randomInt(Rng& rng) {
    switch (rng.next() % 3) {
        case 0: return int32_t(rng.next());
        case 1: return int32_t(rng.next() % 2001) - 1000;
        default: return kIntEdges[rng.next() % std::size(kIntEdges)];
    }
}

/// Mask bits per vector: none, all, one lane, all but one, or random.
inline uint32_t randomMaskBits(Rng& rng, size_t vector) {
    const uint32_t oneLane = 1u << (rng.next() % kLanes);
    switch (vector % 6) {
        case 0: return 0;
        case 1: return ~0u;
        case 2: return oneLane;
        case 3: return ~oneLane;
        default: return rng.next();
    }
}

inline const Inputs& inputs() {
    static const Inputs* in = [] {
        auto* s = new Inputs;   // never freed: lives for the test run
        Rng rng{1234};
        constexpr size_t nf = std::size(kFloatEdges), ni = std::size(kIntEdges);
        for (size_t k = 0; k < kInputs; ++k) {
            const bool edgeF = k < nf * nf, edgeI = k < ni * ni;
            s->fa[k] = edgeF ? floatOf(kFloatEdges[k / nf]) : randomFloat(rng);
            s->fb[k] = edgeF ? floatOf(kFloatEdges[k % nf]) : randomFloat(rng);
            s->fc[k] = edgeF ? floatOf(kFloatEdges[(k * 7 + 3) % nf]) : randomFloat(rng);
            s->ia[k] = edgeI ? kIntEdges[k / ni] : randomInt(rng);
            s->ib[k] = edgeI ? kIntEdges[k % ni] : randomInt(rng);
            s->gatherIdx[k] = int32_t(rng.next() % kGatherTable);
            s->maskA[k] = randomMaskBits(rng, k);
            s->maskB[k] = randomMaskBits(rng, k / 3);
        }
        for (size_t k = 0; k < kGatherTable; ++k) {
            s->floatTable[k] = randomFloat(rng);
            s->intTable[k] = randomInt(rng);
        }
        return s;
    }();
    return *in;
}

/// The vectors an op is run on: `t.fa(i)` is fa[i .. i + kLanes) as F, and so on. Ops are
/// generic lambdas `[](auto t, size_t i) { ... }` instantiated for Native and Reference.
template <class F, class I, class M>
struct Types {
    using vfloat = F;
    using vint = I;
    using vmask = M;
    static F fa(size_t i) { return F::load(&inputs().fa[i]); }
    static F fb(size_t i) { return F::load(&inputs().fb[i]); }
    static F fc(size_t i) { return F::load(&inputs().fc[i]); }
    static I ia(size_t i) { return I::load(&inputs().ia[i]); }
    static I ib(size_t i) { return I::load(&inputs().ib[i]); }
    static I gatherIdx(size_t i) { return I::load(&inputs().gatherIdx[i]); }
    static M ma(size_t i) { return M::fromBits(inputs().maskA[i / kLanes]); }
    static M mb(size_t i) { return M::fromBits(inputs().maskB[i / kLanes]); }
};
using Native = Types<vfloatx, vintx, vmaskx>;
using Reference = Types<RefFloat, RefInt, RefMask>;

/// The lanes of a vector, mask or std::array as raw bits (floats bit-cast, masks 0/1), or a
/// scalar result (a reduction) in lane 0.
template <class V>
std::array<uint32_t, kLanes> laneBits(const V& v) {
    std::array<uint32_t, kLanes> bits{};
    if constexpr (std::is_arithmetic_v<V>) {
        bits[0] = uint32_t(v);
    } else {
        for (int l = 0; l < kLanes; ++l) {
            const auto x = v[l];
            if constexpr (std::is_same_v<std::remove_cv_t<decltype(x)>, float>)
                bits[l] = bitsOf(x);
            else
                bits[l] = uint32_t(x);
        }
    }
    return bits;
}

enum class Match {
    Bits,      // every bit, NaN payloads included (data movement, compares, integers)
    NanAsNan,  // every bit, except that any NaN matches any NaN (float arithmetic, whose
               // NaN payload depends on operand order the compiler may commute)
};

/// Runs op(Native, i) and op(Reference, i) on every input vector and expects equal lanes.
template <class Op>
void expectSameAsScalar(const char* what, Op op, Match match = Match::Bits) {
    const Inputs& in = inputs();
    int mismatches = 0;
    for (size_t i = 0; i < kInputs; i += kLanes) {
        const auto got = laneBits(op(Native{}, i));
        const auto want = laneBits(op(Reference{}, i));
        for (int l = 0; l < kLanes; ++l) {
            if (got[l] == want[l]) continue;
            if (match == Match::NanAsNan && isNan(got[l]) && isNan(want[l])) continue;
            if (++mismatches > 4) continue;   // the first few are enough to debug
            const size_t k = i + size_t(l);
            ADD_FAILURE() << what << ", lane " << l << " of vector " << i / kLanes << std::hex
                          << ": got 0x" << got[l] << ", scalar 0x" << want[l]
                          << "; inputs fa 0x" << bitsOf(in.fa[k]) << " fb 0x" << bitsOf(in.fb[k])
                          << " fc 0x" << bitsOf(in.fc[k]) << " ia 0x" << uint32_t(in.ia[k])
                          << " ib 0x" << uint32_t(in.ib[k]) << " maskA 0x"
                          << in.maskA[i / kLanes] << " maskB 0x" << in.maskB[i / kLanes];
        }
    }
    EXPECT_EQ(mismatches, 0) << what << " differs from vfloat_n/vint_n/vmask_n<" << kLanes << ">";
}

}  // namespace
}  // namespace tessera::TESSERA_ISA_NS
