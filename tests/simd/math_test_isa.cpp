// SPDX-License-Identifier: Apache-2.0
//
// math_test_isa.cpp — tests simd/math.h, compiled once per ISA: pow() on this TU's vfloatx
// equals pow() on vfloat_n<kLanes> bit for bit (only exactly rounded operations inside), meets
// its special cases, and stays within its stated error of the exact power (std::pow in double)
// over a dense sweep of x in [0, 1] and exponents 1 .. 10000 (the specular exponent's range).
#include <cmath>
#include <cstdio>
#include <vector>

#include "isa_test.h"
#include "simd/math.h"

namespace tessera::TESSERA_ISA_NS {
namespace {

// x in [0, 1]: a uniform grid, the floats just below 1 (where exponents of 1e4 still give
// results of order 1), powers of two down to the denormals, and every edge value in [0, 1].
std::vector<float> sweepBases() {
    std::vector<float> x;
    for (int i = 0; i <= 65536; ++i) x.push_back(float(i) / 65536.0f);
    for (uint32_t j = 1; j <= 4096; ++j) x.push_back(floatOf(0x3f800000u - j));
    for (int k = 1; k <= 149; ++k) x.push_back(std::ldexp(1.0f, -k));
    for (uint32_t bits : {0x00000001u, 0x007fffffu, 0x00400000u, 0x00800001u, 0x3effffffu, 0x3f3504f3u, 0x3f3504f4u})
        x.push_back(floatOf(bits));
    while (x.size() % kLanes) x.push_back(0.5f);
    return x;
}

// e: 1 .. 16, then geometric steps of 5 % up to 10000, and 10000 itself, plus fractions.
std::vector<float> sweepExponents() {
    std::vector<float> e;
    for (int i = 1; i <= 16; ++i) e.push_back(float(i));
    for (double v = 16.0 * 1.05; v < 10000.0; v *= 1.05) e.push_back(float(v));
    for (float v : {10000.0f, 0.5f, 1.5f, 2.25f, 7.77f, 1e-3f}) e.push_back(v);
    return e;
}

}  // namespace

TESSERA_ISA_TEST(Math, PowIsTheSameOnEveryIsa) {
    // Native against the vfloat_n reference on the shared inputs (any bits, folded to x, e >= 0).
    expectSameAsScalar("pow(|a|, |b|)", [](auto t, size_t i) { return pow(abs(t.fa(i)), abs(t.fb(i))); },
                       Match::NanAsNan);
    expectSameAsScalar("pow(|a| in [0, 1], |b| in [0, 1e4])", [](auto t, size_t i) {
        using F = decltype(t.fa(i));
        const F x = abs(t.fa(i)), e = abs(t.fb(i));
        return pow(select(x > F(1.0f), F(1.0f) / x, x), min(e, F(1e4f)));
    });
}

TESSERA_ISA_TEST(Math, PowSpecialCases) {
    auto pw = [](float x, float e) { return pow(vfloatx(x), vfloatx(e))[0]; };
    EXPECT_EQ(pw(0.0f, 0.0f), 1.0f);   // as powf
    EXPECT_EQ(pw(0.5f, 0.0f), 1.0f);
    EXPECT_EQ(bitsOf(pw(0.0f, 1.0f)), 0u);
    EXPECT_EQ(bitsOf(pw(0.0f, 1e4f)), 0u);
    EXPECT_EQ(bitsOf(pw(0.0f, 0.5f)), 0u);
    for (float e : {1e-3f, 0.5f, 1.0f, 7.0f, 1e4f, 1e30f}) EXPECT_EQ(pw(1.0f, e), 1.0f) << e;
    for (float x : {1.0f, 0.5f, 0.25f, 0.125f, 0x1p-20f}) EXPECT_EQ(pw(x, 1.0f), x) << x;
    EXPECT_EQ(pw(0.5f, 2.0f), 0.25f);
    EXPECT_EQ(pw(0.5f, 149.0f), 0x1p-149f);   // the smallest denormal, exactly
    EXPECT_EQ(bitsOf(pw(0.5f, 151.0f)), 0u);  // underflow to +0
    EXPECT_EQ(bitsOf(pw(0.99f, 1e30f)), 0u);  // huge exponents: 0, never NaN
    EXPECT_EQ(bitsOf(pw(0x1p-149f, 1e4f)), 0u);
    EXPECT_NEAR(pw(0x1p-149f, 0.5f), std::sqrt(0x1p-149), 1e-7 * std::sqrt(0x1p-149));  // denormal x
    EXPECT_EQ(pw(floatOf(0x3f800001u), 1e4f), float(std::pow(double(floatOf(0x3f800001u)), 1e4)));  // just above 1
}

TESSERA_ISA_TEST(Math, PowAgainstDoubleOverTheShadingRange) {
    const std::vector<float> xs = sweepBases(), es = sweepExponents();
    double worstRel = 0, worstRelAbove20 = 0, worstScaled = 0, worstDenormalUlps = 0;
    float worstX = 0, worstE = 0;
    size_t count = 0;
    for (float e : es)
        for (size_t i = 0; i < xs.size(); i += kLanes) {
            const vfloatx got = pow(vfloatx::loadu(&xs[i]), vfloatx(e));
            for (int l = 0; l < kLanes; ++l) {
                const double x = xs[i + size_t(l)], g = got[l], ref = std::pow(x, double(e));
                ASSERT_TRUE(std::isfinite(g) && g >= 0.0) << "pow(" << x << ", " << e << ") = " << g;
                ++count;
                if (ref >= 0x1p-126) {
                    const double rel = std::abs(g - ref) / ref;
                    // The stated bound: 2e-7 (1 + |e log2 x|), float's y = e log2 x carried into exp2.
                    const double y = std::abs(double(e) * std::log2(x));
                    worstScaled = std::max(worstScaled, rel / (1.0 + y));
                    if (ref >= 0x1p-20) worstRelAbove20 = std::max(worstRelAbove20, rel);
                    if (rel > worstRel) worstRel = rel, worstX = float(x), worstE = e;
                } else {
                    // Denormal or underflowing results: within one denormal step, plus the relative error.
                    worstDenormalUlps = std::max(worstDenormalUlps, std::abs(g - ref) / 0x1p-149);
                    ASSERT_LE(std::abs(g - ref), 0x1p-149 + 3e-5 * ref) << "pow(" << x << ", " << e << ")";
                }
            }
        }
    std::printf("[pow] %zu values: max relative error %.3g (x=%.9g e=%g), %.3g for results >= 2^-20, "
                "%.3g * (1 + |e log2 x|) overall; results below 2^-126 off by at most %.1f * 2^-149\n",
                count, worstRel, double(worstX), double(worstE), worstRelAbove20, worstScaled, worstDenormalUlps);
    EXPECT_LE(worstScaled, 2e-7);
    EXPECT_LE(worstRelAbove20, 4e-6);
    EXPECT_LE(worstRel, 3e-5);
}

}  // namespace tessera::TESSERA_ISA_NS
