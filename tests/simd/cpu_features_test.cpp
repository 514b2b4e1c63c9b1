// SPDX-License-Identifier: Apache-2.0
//
// cpu_features_test.cpp — tests simd/cpu_features.h and simd/isa.h (baseline flags): the
// ISA levels are ordered and consistent, names round-trip, and our CPUID/XGETBV detection
// agrees with an independent detector, gcc's __builtin_cpu_supports.
#include "simd/cpu_features.h"

#include <gtest/gtest.h>

#include <algorithm>

namespace tessera {
namespace {

TEST(CpuFeatures, BestIsSupportedAndInTheList) {
    const std::vector<Isa> supported = supportedIsas();
    ASSERT_FALSE(supported.empty());
    EXPECT_EQ(supported.front(), Isa::Scalar);
    EXPECT_EQ(supported.back(), bestSupportedIsa());
    EXPECT_TRUE(isSupported(bestSupportedIsa()));
    EXPECT_TRUE(std::is_sorted(supported.begin(), supported.end()));
    for (Isa isa : kAllIsas) {
        const bool listed = std::find(supported.begin(), supported.end(), isa) != supported.end();
        EXPECT_EQ(listed, isSupported(isa)) << isaName(isa);
    }
}

TEST(CpuFeatures, LevelsAreMonotone) {
    EXPECT_TRUE(isSupported(Isa::Scalar));
    if (isSupported(Isa::Avx512)) {
        EXPECT_TRUE(isSupported(Isa::Avx2));
    }
    if (isSupported(Isa::Avx2)) {
        EXPECT_TRUE(isSupported(Isa::Sse41));
    }
    EXPECT_LT(Isa::Scalar, Isa::Sse41);
    EXPECT_LT(Isa::Sse41, Isa::Avx2);
    EXPECT_LT(Isa::Avx2, Isa::Avx512);
}

TEST(CpuFeatures, NamesRoundTrip) {
    for (Isa isa : kAllIsas) EXPECT_EQ(parseIsa(isaName(isa)), isa) << isaName(isa);
    EXPECT_STREQ(isaName(Isa::Avx2), "avx2");
    EXPECT_EQ(parseIsa("sse41"), Isa::Sse41);
    EXPECT_EQ(parseIsa("avx512"), Isa::Avx512);
    EXPECT_FALSE(parseIsa(""));
    EXPECT_FALSE(parseIsa("AVX2"));
    EXPECT_FALSE(parseIsa("avx"));
    EXPECT_FALSE(parseIsa("avx2 "));
}

TEST(CpuFeatures, CompiledIsasMatchTheBuild) {
    const std::vector<Isa> compiled = compiledIsas();
    ASSERT_FALSE(compiled.empty());
    EXPECT_EQ(compiled.front(), Isa::Scalar);   // always built: reference and fallback
    EXPECT_TRUE(std::is_sorted(compiled.begin(), compiled.end()));
    auto has = [&](Isa isa) {
        return std::find(compiled.begin(), compiled.end(), isa) != compiled.end();
    };
#if TESSERA_BUILD_sse41
    EXPECT_TRUE(has(Isa::Sse41));
#else
    EXPECT_FALSE(has(Isa::Sse41));
#endif
#if TESSERA_BUILD_avx2
    EXPECT_TRUE(has(Isa::Avx2));
#else
    EXPECT_FALSE(has(Isa::Avx2));
#endif
#if TESSERA_BUILD_avx512
    EXPECT_TRUE(has(Isa::Avx512));
#else
    EXPECT_FALSE(has(Isa::Avx512));
#endif
}

#if defined(__x86_64__) || defined(__i386__)
// libgcc's detector reads CPUID itself and checks XCR0 for AVX and AVX-512 state.
TEST(CpuFeatures, AgreesWithGccDetector) {
    __builtin_cpu_init();
    const bool sse41 = __builtin_cpu_supports("sse3") && __builtin_cpu_supports("ssse3") &&
                       __builtin_cpu_supports("sse4.1");
    const bool avx2 = sse41 && __builtin_cpu_supports("sse4.2") &&
                      __builtin_cpu_supports("popcnt") && __builtin_cpu_supports("avx") &&
                      __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma") &&
                      __builtin_cpu_supports("bmi") && __builtin_cpu_supports("bmi2") &&
                      __builtin_cpu_supports("lzcnt") && __builtin_cpu_supports("f16c");
    const bool avx512 = avx2 && __builtin_cpu_supports("avx512f") &&
                        __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512bw") &&
                        __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512cd");
    EXPECT_EQ(isSupported(Isa::Sse41), sse41);
    EXPECT_EQ(isSupported(Isa::Avx2), avx2);
    EXPECT_EQ(isSupported(Isa::Avx512), avx512);
}
#endif

TEST(CpuFeatures, ModelNameIsTrimmed) {
    const std::string name = cpuModelName();
    ASSERT_FALSE(name.empty());
    EXPECT_NE(name.front(), ' ');
    EXPECT_NE(name.back(), ' ');
    EXPECT_EQ(name.find('\0'), std::string::npos);
    RecordProperty("cpu", name);
    RecordProperty("best_isa", isaName(bestSupportedIsa()));
}

}  // namespace
}  // namespace tessera
