// SPDX-License-Identifier: Apache-2.0
//
// scheduler.cpp — the two parallelFor backends of scheduler.h.
#include "core/scheduler.h"

#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

#if TESSERA_PARALLEL_STD
#else
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#endif

namespace tessera {

#if TESSERA_PARALLEL_STD

namespace {
std::atomic<int> gThreadCap{0};      // 0 = hardware concurrency
thread_local bool tInsideParallelFor = false;
}  // namespace

void parallelFor(size_t begin, size_t end, const std::function<void(size_t)>& fn) {
    if (begin >= end) return;
    const int cap = gThreadCap.load();
    const size_t hw = std::max(1u, std::thread::hardware_concurrency());
    const size_t workers = std::min(end - begin, cap > 0 ? size_t(cap) : hw);
    if (workers <= 1 || tInsideParallelFor) {
        for (size_t i = begin; i < end; ++i) fn(i);
        return;
    }
    std::atomic<size_t> next{begin};
    auto work = [&]() {
        tInsideParallelFor = true;
        for (size_t i = next.fetch_add(1); i < end; i = next.fetch_add(1)) fn(i);
        tInsideParallelFor = false;
    };
    std::vector<std::thread> threads;
    threads.reserve(workers - 1);
    for (size_t t = 1; t < workers; ++t) threads.emplace_back(work);
    work();
    for (std::thread& t : threads) t.join();
}

struct ThreadCap::Impl {
    int previous;
};
ThreadCap::ThreadCap(int threads) : impl_(std::make_unique<Impl>(Impl{gThreadCap.load()})) {
    if (threads > 0) gThreadCap.store(threads);
}
ThreadCap::~ThreadCap() { gThreadCap.store(impl_->previous); }
const char* schedulerBackend() { return "std"; }

#else

void parallelFor(size_t begin, size_t end, const std::function<void(size_t)>& fn) {
    tbb::parallel_for(begin, end, [&](size_t i) { fn(i); });
}

struct ThreadCap::Impl {
    std::unique_ptr<tbb::global_control> control;
};
ThreadCap::ThreadCap(int threads) : impl_(std::make_unique<Impl>()) {
    if (threads > 0)
        impl_->control = std::make_unique<tbb::global_control>(
            tbb::global_control::max_allowed_parallelism, size_t(threads));
}
ThreadCap::~ThreadCap() = default;
const char* schedulerBackend() { return "tbb"; }

#endif

}  // namespace tessera
