// SPDX-License-Identifier: Apache-2.0
//
// kernels.cpp — picks the kernel table (kernels.h). Built with baseline flags only: it
// never includes simd/<isa>/ headers, it only calls each table's getter.
#include "core/kernels.h"

#include <cstdlib>
#include <stdexcept>
#include <string>

#include "simd/cpu_features.h"

namespace tessera {

const KernelTable& selectKernels(std::optional<Isa> wanted) {
    if (!wanted) {
        if (const char* env = std::getenv("TESSERA_ISA"); env && *env) {
            wanted = parseIsa(env);
            if (!wanted)
                throw std::invalid_argument(std::string("TESSERA_ISA=") + env +
                                            ": expected scalar, sse41, avx2 or avx512");
        }
    }
    Isa isa = wanted ? *wanted : bestSupportedIsa();
    if (isa > bestSupportedIsa()) isa = bestSupportedIsa();
#if TESSERA_BUILD_avx512
    if (isa >= Isa::Avx512) return avx512::kernelTable();
#endif
#if TESSERA_BUILD_avx2
    if (isa >= Isa::Avx2) return avx2::kernelTable();
#endif
#if TESSERA_BUILD_sse41
    if (isa >= Isa::Sse41) return sse41::kernelTable();
#endif
    return scalar::kernelTable();
}

}  // namespace tessera
