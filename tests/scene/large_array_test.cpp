// SPDX-License-Identifier: Apache-2.0
//
// Tests for scene/large_array.h: small arrays 64-byte aligned, arrays of 4 MiB and more
// 2 MiB aligned and marked for transparent huge pages (read back from /proc/self/smaps
// where the kernel has THP in madvise or always mode), and the values stored as
// std::vector stores them (unlike core/frame_memory.h's unwritten frame arrays, a texture
// image's bytes are its contents: resize() zeroes).
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "scene/large_array.h"

namespace tessera::scene {
namespace {

uintptr_t address(const void* p) { return reinterpret_cast<uintptr_t>(p); }

// The kernel's THP mode ("always", "madvise" or "never"), or "" where it has none.
std::string thpMode() {
    std::ifstream in("/sys/kernel/mm/transparent_hugepage/enabled");
    std::string line;
    std::getline(in, line);
    const size_t open = line.find('['), close = line.find(']');
    return open == std::string::npos || close == std::string::npos ? "" : line.substr(open + 1, close - open - 1);
}

// THPeligible of the mapping that holds `p` in /proc/self/smaps: 1 or 0, -1 where not found.
int thpEligible(const void* p) {
    std::ifstream in("/proc/self/smaps");
    std::string line;
    bool inside = false;
    while (std::getline(in, line)) {
        uintptr_t lo = 0, hi = 0;
        char dash = 0;
        std::istringstream range(line);
        if (range >> std::hex >> lo >> dash >> hi && dash == '-') {
            inside = lo <= address(p) && address(p) < hi;
        } else if (inside && line.rfind("THPeligible:", 0) == 0) {
            return std::stoi(line.substr(12));
        }
    }
    return -1;
}

TEST(LargeArray, SmallArraysAreCacheLineAligned) {
    for (size_t n : {1, 3, 1000, 100000}) {
        LargeArray<uint8_t> bytes(n);
        EXPECT_EQ(address(bytes.data()) % 64, 0u) << n;
        EXPECT_FALSE(LargeArrayAllocator<uint8_t>::huge(n));
    }
}

TEST(LargeArray, ArraysOfFourMebibytesAreHugePageAlignedAndMarked) {
    const size_t n = 2048 * 2048 * 4;  // a 2048x2048 RGBA8 image: 16 MiB
    ASSERT_TRUE(LargeArrayAllocator<uint8_t>::huge(n));
    LargeArray<uint8_t> image(n, uint8_t(7));
    EXPECT_EQ(address(image.data()) % (size_t(2) << 20), 0u);
    const std::string mode = thpMode();
    if (mode != "madvise" && mode != "always") GTEST_SKIP() << "no transparent huge pages here: '" << mode << "'";
    EXPECT_EQ(thpEligible(image.data()), 1);
    EXPECT_EQ(thpEligible(image.data() + n - 1), 1);
}

TEST(LargeArray, StoresItsValuesAsAVectorDoes) {
    LargeArray<float> small(10), large(size_t(2) << 20);  // 40 bytes and 8 MiB
    for (float v : small) EXPECT_EQ(v, 0.0f);             // value-initialised, zeros
    EXPECT_EQ(large.front(), 0.0f);
    EXPECT_EQ(large.back(), 0.0f);
    for (size_t i = 0; i < large.size(); i += 4097) large[i] = float(i);
    const LargeArray<float> copy = large;  // and a copy, and a move, keep them
    LargeArray<float> moved = std::move(large);
    for (size_t i = 0; i < copy.size(); i += 4097) {
        ASSERT_EQ(copy[i], float(i));
        ASSERT_EQ(moved[i], float(i));
    }
}

}  // namespace
}  // namespace tessera::scene
