// SPDX-License-Identifier: Apache-2.0
//
// tests/simd/isa_test_entry.h — the record TESSERA_ISA_TEST (isa_test.h) leaves for
// isa_test_registry.cpp: plain constant data, the same layout in every ISA's TU and in the
// baseline registry, which includes only this header.
#pragma once

#include "simd/isa.h"

namespace tessera {

struct IsaTestEntry {
    const char* suite;  // "VFloat_avx2"
    const char* name;
    const char* file;
    int line;
    Isa isa;
    void (*body)();
};

}  // namespace tessera
