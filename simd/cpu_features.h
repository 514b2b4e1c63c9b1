// SPDX-License-Identifier: Apache-2.0
//
// cpu_features.h — what this CPU and OS can run (CPUID + XGETBV) and which ISA variants this
// build compiled. Built with baseline flags only (tessera_cpu); called by the dispatcher
// (core/kernels.cpp) once, and by tools, benches and tests. Thread-safe; results are cached.
#pragma once

#include <string>
#include <vector>

#include "simd/isa.h"

namespace tessera {

/// True when the CPU has every feature the ISA's compile flags enable and the OS saves the
/// register state they use (XCR0: YMM for Avx2; opmask and ZMM for Avx512). Scalar: always.
/// A CPU fact: it does not say whether this build compiled that variant (see compiledIsas()).
bool isSupported(Isa isa);

/// The highest level isSupported() accepts.
Isa bestSupportedIsa();

/// Every level isSupported() accepts, lowest first; always starts with Isa::Scalar.
std::vector<Isa> supportedIsas();

/// The variants this build compiles (CMake TESSERA_ISAS, seen as TESSERA_BUILD_<isa>=1),
/// lowest first. Kernels exist for exactly these; run the ones also in supportedIsas().
std::vector<Isa> compiledIsas();

/// The CPUID brand string, e.g. "Intel(R) Xeon(R) Gold 6338 CPU @ 2.00GHz", without padding;
/// "unknown" where the CPU has none. For bench and `tessera info` output.
std::string cpuModelName();

}  // namespace tessera
