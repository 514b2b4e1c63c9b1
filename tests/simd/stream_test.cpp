// SPDX-License-Identifier: Apache-2.0
//
// stream_test.cpp — tests simd/stream.h: streamFill writes exactly p[0..n) with the value,
// whatever the alignment of p and the length (scalar head, streamed middle, scalar tail),
// and nothing outside; checked against a plain loop for float, uint32_t and double.
#include "simd/stream.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

namespace tessera {
namespace {

template <class T>
void checkFill(T sentinel, T value) {
    for (size_t offset = 0; offset < 8; ++offset)
        for (size_t n = 0; n < 70; ++n) {
            std::vector<T> a(offset + n + 9, sentinel);
            simd::streamFill(a.data() + offset, n, value);
            simd::streamFence();
            for (size_t i = 0; i < a.size(); ++i) {
                const bool inside = i >= offset && i < offset + n;
                ASSERT_EQ(a[i], inside ? value : sentinel) << "offset " << offset << " n " << n << " at " << i;
            }
        }
}

TEST(StreamFill, WritesExactlyTheRangeAtEveryAlignmentAndLength) {
    checkFill<float>(-1.0f, 2.5f);
    checkFill<uint32_t>(7u, 0xFFFFFFFFu);
    checkFill<double>(-1.0, -__builtin_inf());
}

}  // namespace
}  // namespace tessera
