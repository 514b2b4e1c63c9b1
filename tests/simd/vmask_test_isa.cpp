// SPDX-License-Identifier: Apache-2.0
//
// vmask_test_isa.cpp — tests simd/<isa>/vmask*.h, compiled once per ISA: lane layout
// (bit i = lane i), logic, reductions and masks from compares, against vmask_n<kLanes>.
#include <sstream>

#include "isa_test.h"

namespace tessera::TESSERA_ISA_NS {
namespace {

constexpr uint32_t kAllLanes = kLanes == 32 ? ~0u : (1u << kLanes) - 1;

}  // namespace

TESSERA_ISA_TEST(VMask, LaneLayout) {
    for (uint32_t bits : {0u, 1u, 0x5u, 0xA5A5u, 0x8000u, 0xFFFFu, ~0u, 1u << (kLanes - 1)}) {
        const vmaskx m = vmaskx::fromBits(bits);
        EXPECT_EQ(movemask(m), bits & kAllLanes) << std::hex << bits;
        for (int l = 0; l < kLanes; ++l) EXPECT_EQ(m[l], ((bits >> l) & 1u) != 0) << l;
    }
    EXPECT_EQ(movemask(vmaskx(true)), kAllLanes);
    EXPECT_EQ(movemask(vmaskx(false)), 0u);
    // Lane i of a compare is lane i of its operands.
    EXPECT_EQ(movemask(vintx(step) < 2), 0x3u);
    EXPECT_EQ(movemask(vfloatx(step) >= float(kLanes - 1)), 1u << (kLanes - 1));
}

TESSERA_ISA_TEST(VMask, Logic) {
    expectSameAsScalar("a & b", [](auto t, size_t i) { return t.ma(i) & t.mb(i); });
    expectSameAsScalar("a | b", [](auto t, size_t i) { return t.ma(i) | t.mb(i); });
    expectSameAsScalar("a ^ b", [](auto t, size_t i) { return t.ma(i) ^ t.mb(i); });
    expectSameAsScalar("~a", [](auto t, size_t i) { return ~t.ma(i); });
    expectSameAsScalar("&= |=", [](auto t, size_t i) {
        auto m = t.ma(i);
        m &= t.mb(i);
        m |= t.ia(i) < t.ib(i);
        return m;
    });
    expectSameAsScalar("compare & compare", [](auto t, size_t i) {
        return (t.fa(i) < t.fb(i)) & (t.ia(i) != 0);
    });
}

TESSERA_ISA_TEST(VMask, Reductions) {
    expectSameAsScalar("movemask", [](auto t, size_t i) { return movemask(t.ma(i)); });
    expectSameAsScalar("popcount", [](auto t, size_t i) { return popcount(t.ma(i)); });
    expectSameAsScalar("any", [](auto t, size_t i) { return any(t.ma(i)); });
    expectSameAsScalar("all", [](auto t, size_t i) { return all(t.ma(i)); });
    expectSameAsScalar("none", [](auto t, size_t i) { return none(t.ma(i)); });
    expectSameAsScalar("any(a < b)", [](auto t, size_t i) { return any(t.ia(i) < t.ib(i)); });
    EXPECT_TRUE(all(vmaskx(true)) && any(vmaskx(true)) && !none(vmaskx(true)));
    EXPECT_TRUE(none(vmaskx(false)) && !any(vmaskx(false)) && !all(vmaskx(false)));
    EXPECT_EQ(popcount(vmaskx(true)), kLanes);
    EXPECT_EQ(popcount(vmaskx::fromBits(0x5)), 2);
    EXPECT_FALSE(all(vmaskx::fromBits(kAllLanes >> 1)));
}

TESSERA_ISA_TEST(VMask, DebugPrinting) {
    std::ostringstream got, want;
    got << vmaskx::fromBits(0x5);
    want << RefMask::fromBits(0x5);
    EXPECT_EQ(got.str(), want.str());
    EXPECT_EQ(got.str().substr(0, 6), "<1 0 1");
}

}  // namespace tessera::TESSERA_ISA_NS
