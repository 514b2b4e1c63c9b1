// SPDX-License-Identifier: Apache-2.0
//
// frame_memory.h — the allocator behind the frame-sized arrays (visibility buffer, frame
// targets): 64-byte aligned, so that a bin's row segment (a multiple of 16 pixels from a
// bin edge at a multiple of 64) covers whole cache lines. The background writes stream
// (simd/stream.h) and a streamed store that fills only part of a line costs a read-modify
// -write in memory; glibc's malloc puts large blocks at 16 bytes past a page.
// (Transparent huge pages were tried, madvise(MADV_HUGEPAGE) on these arrays: no
// measurable change on a 1080p background fill, so the allocator does not ask for them.)
// resize() leaves new elements unwritten, not zeroed: every frame writes every pixel of
// every target (background bins included; tests/core/renderer_test.cpp fills them with a
// sentinel first), so a zeroing pass would only move a first frame's page faults onto the
// main thread: the dragon's first frame at 1080p spent 66 ms in raster+shade against 7.5
// warm, most of it the main thread's memset of ~57 MB of fresh pages.
#pragma once

#include <cstddef>
#include <new>
#include <utility>
#include <vector>

namespace tessera {

template <class T>
struct FrameAllocator {
    using value_type = T;
    static constexpr std::align_val_t kAlignment{64};
    FrameAllocator() = default;
    template <class U>
    FrameAllocator(const FrameAllocator<U>&) noexcept {}
    T* allocate(size_t n) {
        if (n > size_t(-1) / sizeof(T)) throw std::bad_alloc();
        return static_cast<T*>(::operator new(n * sizeof(T), kAlignment));
    }
    void deallocate(T* p, size_t) noexcept { ::operator delete(p, kAlignment); }
    template <class U>
    void construct(U* p) noexcept {
        ::new (static_cast<void*>(p)) U;  // default-initialised: for these scalars, unwritten
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
    template <class U>
    bool operator==(const FrameAllocator<U>&) const noexcept { return true; }
};

/// A frame-sized array: std::vector with the allocator above.
template <class T>
using FrameVector = std::vector<T, FrameAllocator<T>>;

}  // namespace tessera
