// SPDX-License-Identifier: Apache-2.0
//
// vdouble_test_isa.cpp — tests simd/<isa>/vdouble*.h (the depth test's double lanes),
// compiled once per ISA: every op on this TU's vdoublex against plain C++ double arithmetic
// lane by lane, bit for bit, on the shared edge and random inputs (NaNs, infinities, signed
// zeros included), and the lane order against vfloatx / vmaskx (lane i is the same pixel).
#include <cmath>
#include <cstring>

#include "isa_test.h"

namespace tessera::TESSERA_ISA_NS {
namespace {

uint64_t bitsOfDouble(double x) { return __builtin_bit_cast(uint64_t, x); }

// Doubles that floats cannot hold: a float times a non-representable factor, plus the float
// itself (edge values included), so both double-only and edge bits are exercised.
void doubleLanes(size_t v, const float* src, double* out) {
    for (int l = 0; l < kLanes; ++l) {
        const double f = double(src[v * kLanes + size_t(l)]);
        out[l] = (v % 2) ? f * (1.0 + 1e-12 * double(l + 1)) : f;
    }
}

template <typename Op, typename Ref>
void expectLanes(const char* what, Op op, Ref ref) {
    const Inputs& in = inputs();
    for (size_t v = 0; v < kInputs / size_t(kLanes); ++v) {
        alignas(64) double a[kLanes], b[kLanes], got[kLanes];
        doubleLanes(v, in.fa, a);
        doubleLanes(v, in.fb, b);
        storeu(got, op(vdoublex::loadu(a), vdoublex::loadu(b)));
        for (int l = 0; l < kLanes; ++l) {
            const double want = ref(a[l], b[l]);
            if (std::isnan(want)) {
                EXPECT_TRUE(std::isnan(got[l])) << what << " vector " << v << " lane " << l;
            } else {
                ASSERT_EQ(bitsOfDouble(got[l]), bitsOfDouble(want))
                    << what << "(" << a[l] << ", " << b[l] << ") vector " << v << " lane " << l;
            }
        }
    }
}

}  // namespace

TESSERA_ISA_TEST(VDouble, BroadcastLoadStoreAndLaneOrder) {
    const vdoublex c(-3.25);
    alignas(64) double src[kLanes + 1], dst[kLanes + 1];
    for (int l = 0; l < kLanes; ++l) EXPECT_EQ(c[l], -3.25);
    for (int l = 0; l <= kLanes; ++l) src[l] = double(l) * 1.5 - 2.0 + 1e-13;
    storeu(dst + 1, vdoublex::loadu(src + 1));
    for (int l = 1; l <= kLanes; ++l) EXPECT_EQ(bitsOfDouble(dst[l]), bitsOfDouble(src[l]));
    // toDouble keeps vintx's lane order, and is exact for every int32.
    const vdoublex steps = toDouble(vintx(step));
    const vdoublex big = toDouble(vintx(INT32_MIN) + vintx(step));
    for (int l = 0; l < kLanes; ++l) {
        EXPECT_EQ(steps[l], double(l));
        EXPECT_EQ(big[l], double(INT32_MIN) + double(l));
    }
}

TESSERA_ISA_TEST(VDouble, ArithmeticMatchesIeeeDoubleBitForBit) {
    expectLanes("+", [](vdoublex a, vdoublex b) { return a + b; }, [](double a, double b) { return a + b; });
    expectLanes("-", [](vdoublex a, vdoublex b) { return a - b; }, [](double a, double b) { return a - b; });
    expectLanes("*", [](vdoublex a, vdoublex b) { return a * b; }, [](double a, double b) { return a * b; });
    expectLanes("abs", [](vdoublex a, vdoublex) { return abs(a); }, [](double a, double) { return std::fabs(a); });
    expectLanes("/", [](vdoublex a, vdoublex b) { return a / b; }, [](double a, double b) { return a / b; });
    expectLanes("sqrt", [](vdoublex a, vdoublex) { return sqrt(a); }, [](double a, double) { return std::sqrt(a); });
    expectLanes("sqrt|a|", [](vdoublex a, vdoublex) { return sqrt(abs(a)); },
                [](double a, double) { return std::sqrt(std::fabs(a)); });
    // minpd / maxpd semantics: the second operand when either is NaN or both are zeros.
    expectLanes("min", [](vdoublex a, vdoublex b) { return min(a, b); },
                [](double a, double b) { return a < b ? a : b; });
    expectLanes("max", [](vdoublex a, vdoublex b) { return max(a, b); },
                [](double a, double b) { return a > b ? a : b; });
}

TESSERA_ISA_TEST(VDouble, CompareGivesTheFloatLanesMask) {
    const Inputs& in = inputs();
    for (size_t v = 0; v < kInputs / size_t(kLanes); ++v) {
        alignas(64) double a[kLanes], b[kLanes];
        doubleLanes(v, in.fa, a);
        doubleLanes(v, in.fb, b);
        if (v % 3 == 0) b[v % size_t(kLanes)] = a[v % size_t(kLanes)];  // equal: not greater
        const uint32_t gt = movemask(vdoublex::loadu(a) > vdoublex::loadu(b));
        const uint32_t lt = movemask(vdoublex::loadu(a) < vdoublex::loadu(b));
        for (int l = 0; l < kLanes; ++l) {
            ASSERT_EQ((gt >> l) & 1u, uint32_t(a[l] > b[l])) << a[l] << " > " << b[l] << " lane " << l;
            ASSERT_EQ((lt >> l) & 1u, uint32_t(a[l] < b[l])) << a[l] << " < " << b[l] << " lane " << l;
        }
    }
}

TESSERA_ISA_TEST(VDouble, MaskedStoreWritesExactlyTheSetLanes) {
    const Inputs& in = inputs();
    for (size_t v = 0; v < kInputs / size_t(kLanes); ++v) {
        alignas(64) double a[kLanes];
        doubleLanes(v, in.fa, a);
        double buffer[kLanes + 2];
        for (double& x : buffer) x = -7.0;
        const uint32_t bits = in.maskA[v] & uint32_t((1ull << kLanes) - 1);
        store(vmaskx::fromBits(bits), buffer + 1, vdoublex::loadu(a));
        EXPECT_EQ(buffer[0], -7.0);
        EXPECT_EQ(buffer[kLanes + 1], -7.0);
        for (int l = 0; l < kLanes; ++l) {
            const double want = (bits >> l) & 1u ? a[l] : -7.0;
            ASSERT_EQ(bitsOfDouble(buffer[l + 1]), bitsOfDouble(want)) << "vector " << v << " lane " << l;
        }
    }
}

TESSERA_ISA_TEST(VDouble, SelectPicksPerLaneBitForBit) {
    const Inputs& in = inputs();
    for (size_t v = 0; v < kInputs / size_t(kLanes); ++v) {
        alignas(64) double a[kLanes], b[kLanes], got[kLanes];
        doubleLanes(v, in.fa, a);
        doubleLanes(v, in.fb, b);
        const uint32_t bits = in.maskA[v] & uint32_t((1ull << kLanes) - 1);
        storeu(got, select(vmaskx::fromBits(bits), vdoublex::loadu(a), vdoublex::loadu(b)));
        for (int l = 0; l < kLanes; ++l) {
            const double want = (bits >> l) & 1u ? a[l] : b[l];
            ASSERT_EQ(bitsOfDouble(got[l]), bitsOfDouble(want)) << "vector " << v << " lane " << l;
        }
    }
}

}  // namespace tessera::TESSERA_ISA_NS
