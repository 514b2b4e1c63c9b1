// SPDX-License-Identifier: Apache-2.0
//
// race_canary.cpp — the TSan job's self-check (.ci/sanitizers.sh tsan): `race` has a
// genuine data race between two std::threads, `clean` the same work without it. The job
// requires a report for the first and none for the second under tests/tsan/suppressions.txt,
// so that neither a broken TSan build nor an over-wide suppression can make it pass.
// With `tbb` as second argument the same loops run on tbb::parallel_for instead, to show
// (by hand) why the renderer needs a std::thread backend under TSan.
#include <cstdio>
#include <cstring>
#include <thread>
#include <vector>

#include <tbb/parallel_for.h>

int main(int argc, char** argv) {
    const bool race = argc > 1 && std::strcmp(argv[1], "race") == 0;
    const bool tbb = argc > 2 && std::strcmp(argv[2], "tbb") == 0;
    std::vector<int> in(1 << 16, 1), out(in.size(), 0);  // written before the threads start
    int shared = 0;
    auto body = [&](size_t i) {
        out[i] = in[i] * 2;                    // distinct elements: no race
        if (race && i % 1024 < 4) shared += 1;  // every thread: a race
    };
    if (tbb) {
        tbb::parallel_for(size_t(0), in.size(), body);
    } else {
        std::vector<std::thread> pool;
        for (size_t t = 0; t < 4; ++t)
            pool.emplace_back([&, t] {
                for (size_t i = t; i < in.size(); i += 4) body(i);
            });
        for (std::thread& th : pool) th.join();
    }
    long sum = 0;
    for (int v : out) sum += v;  // after the join: no race
    std::printf("race_canary: sum %ld, shared %d\n", sum, shared);
    return 0;
}
