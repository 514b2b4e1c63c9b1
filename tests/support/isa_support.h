// SPDX-License-Identifier: Apache-2.0
//
// isa_support.h — test helper: the kernel ISAs this binary has and this CPU runs.
#pragma once

#include <vector>

#include "simd/cpu_features.h"

namespace tessera::test {

/// compiledIsas() that isSupported() on this CPU, lowest first: what a per-ISA test runs.
inline std::vector<Isa> runnableIsas() {
    std::vector<Isa> out;
    for (const Isa isa : compiledIsas())
        if (isSupported(isa)) out.push_back(isa);
    return out;
}

}  // namespace tessera::test
