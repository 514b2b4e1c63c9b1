// SPDX-License-Identifier: Apache-2.0
//
// Tests for core/frame_memory.h: growing an unwritten vector stores nothing into its
// elements (the front end sizes a chunk's records array for every survivor each batch, so a
// zeroing pass there is a write of 96 bytes a triangle), while types that need construction
// still get it.
#include <cstring>
#include <string>

#include <gtest/gtest.h>

#include "core/frame_memory.h"
#include "core/setup_triangle.h"
#include "core/types.h"

namespace tessera {
namespace {

constexpr unsigned char kSentinel = 0xA5;

// Fills `count` elements' bytes with the sentinel through a vector's own storage, shrinks it
// to nothing and grows it back within its capacity: true where the grown elements still
// hold the sentinel, byte for byte (read as unsigned char, which any bytes may be).
template <class Vector>
bool regrowKeepsBytes(Vector& v, size_t count) {
    using T = typename Vector::value_type;
    v.resize(count);
    std::memset(static_cast<void*>(v.data()), kSentinel, count * sizeof(T));
    v.clear();
    v.resize(count);
    const unsigned char* bytes = reinterpret_cast<const unsigned char*>(v.data());
    for (size_t i = 0; i < count * sizeof(T); ++i)
        if (bytes[i] != kSentinel) return false;
    return true;
}

TEST(FrameMemory, GrowingStoresNothingIntoAggregatesWithDefaultMemberInitialisers) {
    // SetupTriangle's parts (EdgeEquation, RectPx, DepthPlane) all default to zeros: a
    // default-initialising resize would write them.
    static_assert(!std::is_trivially_default_constructible_v<SetupTriangle>);
    UnwrittenVector<SetupTriangle> records;
    EXPECT_TRUE(regrowKeepsBytes(records, 1000));
    UnwrittenVector<SubpixelXY> snapped;
    EXPECT_TRUE(regrowKeepsBytes(snapped, 1000));
    FrameVector<float> target;
    EXPECT_TRUE(regrowKeepsBytes(target, 1 << 21));  // 8 MiB: the huge-page allocation
}

TEST(FrameMemory, ValuesGivenToConstructAreStored) {
    UnwrittenVector<RectPx> boxes;
    boxes.resize(10);
    boxes.resize(20, RectPx{1, 2, 3, 4});  // the fill form constructs from its value
    EXPECT_EQ(boxes[15].x1, 3);
    boxes.emplace_back(RectPx{5, 6, 7, 8});
    EXPECT_EQ(boxes.back().y0, 6);
}

TEST(FrameMemory, TypesThatNeedConstructionAreConstructed) {
    UnwrittenVector<std::string> names;
    names.resize(3);  // a std::string must be constructed: empty, not garbage
    for (const std::string& n : names) EXPECT_TRUE(n.empty());
    const std::string longName = "a string long enough to leave the small buffer";
    names[1] = longName;
    names.resize(100);  // moved into a new allocation
    EXPECT_EQ(names[1], longName);
    EXPECT_TRUE(names[99].empty());
}

}  // namespace
}  // namespace tessera
