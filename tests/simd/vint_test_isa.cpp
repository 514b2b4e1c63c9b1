// SPDX-License-Identifier: Apache-2.0
//
// vint_test_isa.cpp — tests simd/<isa>/vint*.h, compiled once per ISA: every op on this TU's
// vintx against vint_n<kLanes> on edge (INT32_MIN, INT32_MAX, ...) and random inputs, bit
// for bit, plus the documented semantics spelled out.
#include <algorithm>
#include <sstream>

#include "isa_test.h"

namespace tessera::TESSERA_ISA_NS {

TESSERA_ISA_TEST(VInt, Constants) {
    const vintx zeros(zero), ones(one), steps(step), sevens(7);
    const int32_t x = -42;
    const vintx loaded = vintx::broadcast(&x);
    for (int l = 0; l < kLanes; ++l) {
        EXPECT_EQ(zeros[l], 0);
        EXPECT_EQ(ones[l], 1);
        EXPECT_EQ(steps[l], l);
        EXPECT_EQ(sevens[l], 7);
        EXPECT_EQ(loaded[l], -42);
    }
}

TESSERA_ISA_TEST(VInt, LoadsAndStores) {
    alignas(64) int32_t src[kLanes + 1], dst[kLanes + 1];
    for (int l = 0; l <= kLanes; ++l) src[l] = l * 1000 - 7;
    store(dst, vintx::load(src));
    for (int l = 0; l < kLanes; ++l) EXPECT_EQ(dst[l], src[l]);
    storeu(dst + 1, vintx::loadu(src + 1));
    for (int l = 1; l <= kLanes; ++l) EXPECT_EQ(dst[l], src[l]);

    expectSameAsScalar("store(mask, p, v)", [](auto t, size_t i) {
        std::array<int32_t, kLanes + 2> buffer;
        buffer.fill(-7);
        store(t.ma(i), buffer.data() + 1, t.ia(i));
        EXPECT_EQ(buffer.front(), -7);   // no write before or after the vector
        EXPECT_EQ(buffer.back(), -7);
        std::array<int32_t, kLanes> lanes;
        for (int l = 0; l < kLanes; ++l) lanes[l] = buffer[l + 1];
        return lanes;
    });
}

TESSERA_ISA_TEST(VInt, Gather) {
    expectSameAsScalar("gather", [](auto t, size_t i) {
        return gather(inputs().intTable, t.gatherIdx(i));
    });
    const vintx g = gather(inputs().intTable, vintx(step) + 5);
    for (int l = 0; l < kLanes; ++l) EXPECT_EQ(g[l], inputs().intTable[l + 5]);
}

TESSERA_ISA_TEST(VInt, GatherPairs) {
    // Random pair numbers into the table (every pair in range), both words of each pair.
    const Inputs& in = inputs();
    const int32_t* table = in.intTable;
    constexpr int32_t kPairs = 128;  // pairs 0-127 of the 257-entry table
    static_assert(2 * kPairs <= int32_t(kGatherTable));
    for (size_t i = 0; i + kLanes <= kInputs; i += kLanes) {
        const vintx idx = vintx::load(&in.gatherIdx[i]) & vintx(kPairs - 1);
        vintx first, second;
        gatherPairs(table, idx, first, second);
        for (int l = 0; l < kLanes; ++l) {
            const int32_t p = in.gatherIdx[i + size_t(l)] & (kPairs - 1);
            ASSERT_LT(p, kPairs);
            ASSERT_EQ(first[l], table[2 * p]) << "lane " << l;
            ASSERT_EQ(second[l], table[2 * p + 1]) << "lane " << l;
        }
    }
}

TESSERA_ISA_TEST(VInt, GatherNeighbouringPairs) {
    // gatherPairs<1>: words p and p + 1 for any p (odd ones too, the unaligned loads a
    // texture row's texels x and x + 1 take), up to the table's last word.
    const Inputs& in = inputs();
    const int32_t* table = in.intTable;
    constexpr int32_t kLast = int32_t(kGatherTable) - 2;  // the last p whose p + 1 is in the table
    for (size_t i = 0; i + kLanes <= kInputs; i += kLanes) {
        const vintx idx = min(vintx::load(&in.gatherIdx[i]) & vintx(255), vintx(kLast));
        vintx first, second;
        gatherPairs<1>(table, idx, first, second);
        for (int l = 0; l < kLanes; ++l) {
            const int32_t p = std::min(in.gatherIdx[i + size_t(l)] & 255, kLast);
            ASSERT_EQ(first[l], table[p]) << "lane " << l << ", word " << p;
            ASSERT_EQ(second[l], table[p + 1]) << "lane " << l << ", word " << p;
        }
    }
    // Every p from 0 to the last, lanes in order.
    for (int32_t p0 = 0; p0 + kLanes - 1 <= kLast; ++p0) {
        vintx first, second;
        gatherPairs<1>(table, vintx(step) + vintx(p0), first, second);
        for (int l = 0; l < kLanes; ++l) {
            ASSERT_EQ(first[l], table[p0 + l]);
            ASSERT_EQ(second[l], table[p0 + l + 1]);
        }
    }
}

TESSERA_ISA_TEST(VInt, CompressStore) {
    // The set lanes in order and their count, the same as the scalar loop's; nothing
    // written before p, and nothing past p + kLanes.
    expectSameAsScalar("compressStore", [](auto t, size_t i) {
        std::array<int32_t, kLanes + 2> buffer;
        buffer.fill(-7);
        const int n = compressStore(buffer.data() + 1, t.ia(i), t.ma(i));
        EXPECT_EQ(buffer.front(), -7);
        EXPECT_EQ(buffer.back(), -7);
        std::array<int32_t, kLanes + 1> packed;
        packed.fill(-7);
        for (int l = 0; l < n; ++l) packed[size_t(l)] = buffer[size_t(l) + 1];
        packed[kLanes] = n;
        return packed;
    });
    // Every mask of the low lanes, against the definition.
    alignas(64) int32_t values[kLanes];
    for (int l = 0; l < kLanes; ++l) values[l] = 100 + l;
    for (uint32_t bits = 0; bits < (1u << (kLanes < 8 ? kLanes : 8)); ++bits) {
        int32_t out[kLanes];
        const int n = compressStore(out, vintx::load(values), vmaskx::fromBits(bits));
        ASSERT_EQ(n, __builtin_popcount(bits)) << bits;
        int k = 0;
        for (int l = 0; l < kLanes; ++l)
            if ((bits >> l) & 1u) {
                ASSERT_EQ(out[k++], 100 + l) << "mask " << bits << " lane " << l;
            }
    }
}

TESSERA_ISA_TEST(VInt, Arithmetic) {
    expectSameAsScalar("a + b", [](auto t, size_t i) { return t.ia(i) + t.ib(i); });
    expectSameAsScalar("a - b", [](auto t, size_t i) { return t.ia(i) - t.ib(i); });
    expectSameAsScalar("a * b", [](auto t, size_t i) { return t.ia(i) * t.ib(i); });
    expectSameAsScalar("-a", [](auto t, size_t i) { return -t.ia(i); });
    expectSameAsScalar("a + 3", [](auto t, size_t i) { return t.ia(i) + 3; });
    expectSameAsScalar("a & b", [](auto t, size_t i) { return t.ia(i) & t.ib(i); });
    expectSameAsScalar("a | b", [](auto t, size_t i) { return t.ia(i) | t.ib(i); });
    expectSameAsScalar("a ^ b", [](auto t, size_t i) { return t.ia(i) ^ t.ib(i); });
    expectSameAsScalar("~a", [](auto t, size_t i) { return ~t.ia(i); });
    expectSameAsScalar("min", [](auto t, size_t i) { return min(t.ia(i), t.ib(i)); });
    expectSameAsScalar("max", [](auto t, size_t i) { return max(t.ia(i), t.ib(i)); });
    expectSameAsScalar("abs", [](auto t, size_t i) { return abs(t.ia(i)); });
    expectSameAsScalar("+= -= &= |=", [](auto t, size_t i) {
        auto x = t.ia(i);
        x += t.ib(i);
        x &= t.ia(i);
        x -= t.ib(i);
        x |= 5;
        return x;
    });
}

TESSERA_ISA_TEST(VInt, Shifts) {
    for (int n = 0; n < 32; ++n) {
        expectSameAsScalar("a << n", [n](auto t, size_t i) { return t.ia(i) << n; });
        expectSameAsScalar("a >> n", [n](auto t, size_t i) { return t.ia(i) >> n; });
        expectSameAsScalar("srl(a, n)", [n](auto t, size_t i) { return srl(t.ia(i), n); });
    }
    // The immediate forms kernels use.
    expectSameAsScalar("a << 8", [](auto t, size_t i) { return t.ia(i) << 8; });
    expectSameAsScalar("a >> 31", [](auto t, size_t i) { return t.ia(i) >> 31; });
    expectSameAsScalar("srl(a, 1)", [](auto t, size_t i) { return srl(t.ia(i), 1); });
}

TESSERA_ISA_TEST(VInt, ComparisonAndSelect) {
    expectSameAsScalar("==", [](auto t, size_t i) { return t.ia(i) == t.ib(i); });
    expectSameAsScalar("!=", [](auto t, size_t i) { return t.ia(i) != t.ib(i); });
    expectSameAsScalar("<", [](auto t, size_t i) { return t.ia(i) < t.ib(i); });
    expectSameAsScalar("<=", [](auto t, size_t i) { return t.ia(i) <= t.ib(i); });
    expectSameAsScalar(">", [](auto t, size_t i) { return t.ia(i) > t.ib(i); });
    expectSameAsScalar(">=", [](auto t, size_t i) { return t.ia(i) >= t.ib(i); });
    expectSameAsScalar(">= 0", [](auto t, size_t i) { return t.ia(i) >= 0; });
    expectSameAsScalar("movemask((a | b) >= 0)", [](auto t, size_t i) {
        using I = typename decltype(t)::vint;
        return movemask((t.ia(i) | t.ib(i)) >= I(zero));
    });
    expectSameAsScalar("select", [](auto t, size_t i) {
        return select(t.ma(i), t.ia(i), t.ib(i));
    });
}

TESSERA_ISA_TEST(VInt, DocumentedSemantics) {
    EXPECT_EQ((vintx(INT32_MAX) + 1)[0], INT32_MIN);   // wraps
    EXPECT_EQ((vintx(65536) * 65536)[0], 0);           // low 32 bits
    EXPECT_EQ((vintx(-3) * 5)[0], -15);
    EXPECT_EQ(abs(vintx(INT32_MIN))[0], INT32_MIN);
    EXPECT_EQ((-vintx(INT32_MIN))[0], INT32_MIN);
    EXPECT_EQ((vintx(-1) >> 31)[0], -1);               // arithmetic
    EXPECT_EQ(srl(vintx(-1), 28)[0], 15);              // logical
    EXPECT_EQ((vintx(-1) << 31)[0], INT32_MIN);
    EXPECT_TRUE(all(vintx(INT32_MIN) < vintx(INT32_MAX)));   // signed compare
    EXPECT_TRUE(all(vintx(-1) <= vintx(-1)) && none(vintx(-1) > vintx(-1)));
}

TESSERA_ISA_TEST(VInt, DebugPrinting) {
    std::ostringstream got, want;
    got << vintx(step);
    want << RefInt(step);
    EXPECT_EQ(got.str(), want.str());
    EXPECT_EQ(got.str().substr(0, 7), "<0, 1, ");
}

}  // namespace tessera::TESSERA_ISA_NS
