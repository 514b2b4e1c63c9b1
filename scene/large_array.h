// SPDX-License-Identifier: Apache-2.0
//
// large_array.h — the allocator behind large arrays that the renderer reads at random
// (texture images) and the frame-sized ones (core/frame_memory.h builds on it): 64-byte
// aligned, and arrays of 4 MiB and more 2 MiB aligned and asked to take transparent huge
// pages (madvise(MADV_HUGEPAGE), where the kernel's THP mode is madvise or always).
// A texture's bilinear samples walk its rows: a 2048-texel RGBA8 row is 8 KiB, two 4 KiB
// pages, so a bin's footprint on a 2048x2048 image touches a hundred pages or more and
// misses the first-level TLB; in 2 MiB pages it touches a few. Images in huge pages, 1080p
// at 2 threads, 8 alternated pairs: the shared Avocado (two 2048x2048 images sampled) ran
// 0.86x its frame time, WaterBottle 0.94x, DamagedHelmet 0.97x (performance_log.md).
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <new>
#include <vector>

namespace tessera::scene {

template <class T>
struct LargeArrayAllocator {
    using value_type = T;
    static constexpr std::align_val_t kAlignment{64};
    static constexpr size_t kHugePage = size_t(2) << 20;
    static constexpr std::align_val_t kHugeAlignment{kHugePage};
    LargeArrayAllocator() = default;
    template <class U>
    LargeArrayAllocator(const LargeArrayAllocator<U>&) noexcept {}
    T* allocate(size_t n) {
        if (n > size_t(-1) / sizeof(T)) throw std::bad_alloc();
        if (huge(n)) {
            void* p = ::operator new(n * sizeof(T), kHugeAlignment);
            madvise(p, (n * sizeof(T) + kHugePage - 1) & ~(kHugePage - 1), MADV_HUGEPAGE);
            return static_cast<T*>(p);
        }
        return static_cast<T*>(::operator new(n * sizeof(T), kAlignment));
    }
    void deallocate(T* p, size_t n) noexcept {
        if (huge(n)) return ::operator delete(p, kHugeAlignment);
        ::operator delete(p, kAlignment);
    }
    // By size alone, so that deallocate, given the same n, frees with the same alignment.
    static bool huge(size_t n) { return n * sizeof(T) >= 2 * kHugePage; }
    template <class U>
    bool operator==(const LargeArrayAllocator<U>&) const noexcept { return true; }
};

/// std::vector with the allocator above.
template <class T>
using LargeArray = std::vector<T, LargeArrayAllocator<T>>;

}  // namespace tessera::scene
