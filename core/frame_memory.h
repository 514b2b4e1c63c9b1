// SPDX-License-Identifier: Apache-2.0
//
// frame_memory.h — the allocator behind the frame-sized arrays (visibility buffer, frame
// targets): 64-byte aligned, so that a bin's row segment (a multiple of 16 pixels from a
// bin edge at a multiple of 64) covers whole cache lines. The background writes stream
// (simd/stream.h) and a streamed store that fills only part of a line costs a read-modify
// -write in memory; glibc's malloc puts large blocks at 16 bytes past a page.
// Arrays of 4 MiB and more are 2 MiB aligned and asked to take transparent huge pages
// (scene/large_array.h's allocator, which texture images use too): a first frame
// faults 512 times fewer pages. In one build, with and without (1080p, 2 threads, three
// runs): the first frame's raster+shade took 24-29 against 44-46 ms on the dragon, 9-17
// against 28-29 on Box, 29-37 against 46-51 on MetalRough; warm frames unchanged within
// noise (bench, 20 frames: Box 4.73-4.94 against 4.76-5.18 ms, the dragon 14.3-16.1 against
// 14.9-15.2). (An earlier try measured only a warm background fill, and saw no change.)
// resize() leaves new elements unwritten, not zeroed: every frame writes every pixel of
// every target (background bins included; tests/core/renderer_test.cpp fills them with a
// sentinel first), so a zeroing pass would only move a first frame's page faults onto the
// main thread: the dragon's first frame at 1080p spent 66 ms in raster+shade against 7.5
// warm, most of it the main thread's memset of ~57 MB of fresh pages.
#pragma once

#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

#include "scene/large_array.h"

namespace tessera {

/// resize() of a vector whose allocator derives from this leaves new elements unwritten;
/// other constructions as std::allocator's. For a trivially copyable and destructible type
/// that is an aggregate or trivially default-constructible (an implicit-lifetime type),
/// nothing is stored at all, default member initialisers included: a byte array begun in
/// the element's storage implicitly creates the element there (C++20 [intro.object]), with
/// no code. (Default-initialised, SetupTriangle's zeros were written for every survivor of
/// a front-end batch, most of which become fragments: MetalRough's front end 11.1 against
/// 9.9 ms.) Any other type is default-initialised.
struct UnwrittenConstruct {
    template <class U>
    void construct(U* p) noexcept {
        if constexpr (std::is_trivially_copyable_v<U> && std::is_trivially_destructible_v<U> &&
                      (std::is_aggregate_v<U> || std::is_trivially_default_constructible_v<U>)) {
            ::new (static_cast<void*>(p)) unsigned char[sizeof(U)];
        } else {
            ::new (static_cast<void*>(p)) U;
        }
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

template <class T>
struct FrameAllocator : scene::LargeArrayAllocator<T>, UnwrittenConstruct {
    FrameAllocator() = default;
    template <class U>
    FrameAllocator(const FrameAllocator<U>&) noexcept {}
    using UnwrittenConstruct::construct;
};

/// A frame-sized array: std::vector with the allocator above.
template <class T>
using FrameVector = std::vector<T, FrameAllocator<T>>;

/// std::allocator with UnwrittenConstruct: for arrays whose writer fills every element it
/// appends or every frame (setup records, stage 1's vertex streams), where a zeroing pass
/// would be one more write of every byte, on the resizing thread.
template <class T>
struct UnwrittenAllocator : std::allocator<T>, UnwrittenConstruct {
    UnwrittenAllocator() = default;
    template <class U>
    UnwrittenAllocator(const UnwrittenAllocator<U>&) noexcept {}
    using UnwrittenConstruct::construct;
};

template <class T>
using UnwrittenVector = std::vector<T, UnwrittenAllocator<T>>;

}  // namespace tessera
