// SPDX-License-Identifier: Apache-2.0
//
// isa.cpp — names of the ISA levels. Part of tessera_cpu, built with baseline flags only.
#include "simd/isa.h"

namespace tessera {

const char* isaName(Isa isa) {
    switch (isa) {
        case Isa::Scalar: return "scalar";
        case Isa::Sse41: return "sse41";
        case Isa::Avx2: return "avx2";
        case Isa::Avx512: return "avx512";
    }
    return "unknown";
}

std::optional<Isa> parseIsa(std::string_view name) {
    for (Isa isa : kAllIsas) {
        if (name == isaName(isa)) return isa;
    }
    return std::nullopt;
}

}  // namespace tessera
