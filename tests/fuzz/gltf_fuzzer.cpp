// SPDX-License-Identifier: Apache-2.0
//
// gltf_fuzzer.cpp — libFuzzer target for the glTF/GLB loader (scene/gltf_loader.h), built
// by tests/fuzz/run_fuzzer.sh with clang++-14 -fsanitize=fuzzer,address,undefined against
// the loader's sources only. Each input is written to a private temporary file and
// loaded; the only acceptable outcomes are a Scene or a LoadError. Anything else (a
// crash, a sanitizer report, another exception, a leak, a timeout, memory beyond
// -rss_limit_mb / -malloc_limit_mb) is a finding. One process, one thread.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "scene/gltf_loader.h"

namespace {

// A directory of our own, so that the relative URIs an input names resolve next to it to
// nothing but the companion file below (and never to the caller's files).
const std::string& workDir() {
    static const std::string dir = [] {
        const char* base = std::getenv("TMPDIR");
        std::string pattern = std::string(base && *base ? base : "/tmp") + "/tessera-fuzz-XXXXXX";
        if (!::mkdtemp(pattern.data())) std::abort();
        // One external buffer that inputs may name: 256 bytes 0..255.
        if (FILE* f = std::fopen((pattern + "/buffer.bin").c_str(), "wb")) {
            for (int i = 0; i < 256; ++i) std::fputc(i, f);
            std::fclose(f);
        }
        return pattern;
    }();
    return dir;
}

// Reads what the loader produced, so that a scene with bad numbers cannot hide: every
// index must name a vertex, every position must be finite (the loader's promise).
void consume(const tessera::scene::Scene& scene) {
    for (const tessera::scene::Primitive& p : scene.primitives) {
        for (uint32_t i : p.indices)
            if (i >= p.positions.size()) std::abort();
        for (const auto& v : p.positions)
            if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) std::abort();
        if (!p.normals.empty() && p.normals.size() != p.positions.size()) std::abort();
    }
    for (const tessera::scene::Draw& d : scene.draws)
        if (d.primitive >= scene.primitives.size()) std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
    // The loader picks GLB by its magic, whatever the name; .gltf keeps both paths open.
    const std::string path = workDir() + "/input.gltf";
    FILE* f = std::fopen(path.c_str(), "wb");
    if (!f) std::abort();
    if (size && std::fwrite(data, 1, size, f) != size) std::abort();
    std::fclose(f);
    try {
        consume(tessera::scene::loadGltf(path));
    } catch (const tessera::scene::LoadError&) {
        // The documented way to refuse a file.
    }
    return 0;
}
