// SPDX-License-Identifier: Apache-2.0
//
// frame_memory.h — the allocator behind the frame-sized arrays (visibility buffer, frame
// targets): 64-byte aligned, so that a bin's row segment (a multiple of 16 pixels from a
// bin edge at a multiple of 64) covers whole cache lines. The background writes stream
// (simd/stream.h) and a streamed store that fills only part of a line costs a read-modify
// -write in memory; glibc's malloc puts large blocks at 16 bytes past a page.
// (Transparent huge pages were tried, madvise(MADV_HUGEPAGE) on these arrays: no
// measurable change on a 1080p background fill, so the allocator does not ask for them.)
#pragma once

#include <cstddef>
#include <new>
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
    bool operator==(const FrameAllocator<U>&) const noexcept { return true; }
};

/// A frame-sized array: std::vector with the allocator above.
template <class T>
using FrameVector = std::vector<T, FrameAllocator<T>>;

}  // namespace tessera
