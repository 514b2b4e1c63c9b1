// SPDX-License-Identifier: Apache-2.0
//
// isa_test_registry.cpp — registers the tests of tests/simd/*_test_isa.cpp with GoogleTest.
// Compiled once, with the baseline flags: it is the only start-up code of those tests, so
// nothing compiled for an ISA runs before the CPU check (isa_test.h says why that matters).
#include <gtest/gtest.h>

#include "isa_test_entry.h"
#include "simd/cpu_features.h"
#include "simd/isa.h"

// Bounds of the section TESSERA_ISA_TEST fills, defined by the linker (GNU ld, gold, lld).
extern "C" const tessera::IsaTestEntry* const __start_tessera_isa_tests[];
extern "C" const tessera::IsaTestEntry* const __stop_tessera_isa_tests[];

namespace tessera {
namespace {

class IsaTest : public ::testing::Test {
public:
    explicit IsaTest(const IsaTestEntry& entry) : entry_(entry) {}
    void TestBody() override {
        if (!isSupported(entry_.isa)) GTEST_SKIP() << "CPU lacks " << isaName(entry_.isa);
        entry_.body();
    }

private:
    const IsaTestEntry& entry_;
};

const int registeredIsaTests = [] {
    int n = 0;
    for (const IsaTestEntry* const* p = __start_tessera_isa_tests; p != __stop_tessera_isa_tests; ++p, ++n) {
        const IsaTestEntry& e = **p;
        ::testing::RegisterTest(e.suite, e.name, nullptr, nullptr, e.file, e.line,
                                [&e]() -> ::testing::Test* { return new IsaTest(e); });
    }
    return n;
}();

// The registry itself can fail: a section the linker dropped or misread would register
// nothing, and every per-ISA test would vanish silently. Every ISA in this binary brings
// its tests (the scalar variant's always runs), and every entry is well formed.
TEST(IsaTestRegistry, EveryCompiledIsaRegisteredTests) {
    ASSERT_GT(registeredIsaTests, 0);
    for (Isa isa : compiledIsas()) {
        int count = 0;
        for (const IsaTestEntry* const* p = __start_tessera_isa_tests; p != __stop_tessera_isa_tests; ++p) {
            ASSERT_NE(*p, nullptr);
            ASSERT_NE((*p)->body, nullptr);
            count += (*p)->isa == isa ? 1 : 0;
        }
        EXPECT_EQ(count * int(compiledIsas().size()), registeredIsaTests)
            << isaName(isa) << ": every ISA compiles the same test files, so the same number of tests";
    }
}

}  // namespace
}  // namespace tessera
