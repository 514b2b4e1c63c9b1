// SPDX-License-Identifier: Apache-2.0
//
// scheduler.h — the one place core/ asks for parallelism: parallelFor over an index range
// and a scoped thread cap (--threads). Two backends, chosen at build time by
// TESSERA_PARALLEL_BACKEND: oneTBB (the default, what Embree needs anyway) and plain
// std::thread workers pulling indices from an atomic counter, for ThreadSanitizer builds
// (Debian's oneTBB is not instrumented, so TSan reports false races inside it).
// Iterations must be independent; results never depend on the schedule.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>

namespace tessera {

/// Runs fn(i) for every i in [begin, end), in parallel, and returns when all are done.
/// Called from the main thread (nested calls run inline on the calling worker).
void parallelFor(size_t begin, size_t end, const std::function<void(size_t)>& fn);

/// Caps the workers of every parallelFor while it lives (0 = all cores). Main thread.
class ThreadCap {
public:
    explicit ThreadCap(int threads);
    ~ThreadCap();
    ThreadCap(const ThreadCap&) = delete;
    ThreadCap& operator=(const ThreadCap&) = delete;

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

/// The name of the backend compiled in: "tbb" or "std".
const char* schedulerBackend();

}  // namespace tessera
