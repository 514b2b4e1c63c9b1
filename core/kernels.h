// SPDX-License-Identifier: Apache-2.0
//
// kernels.h — the dispatch table of per-ISA kernels (style.md section 6): one table per
// compiled ISA (scalar, sse41, avx2, avx512), picked once per Renderer by selectKernels().
// ISA-neutral signatures; plain data in, plain data out.
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>

#include "core/setup_triangle.h"
#include "core/shade_data.h"
#include "simd/isa.h"

namespace tessera {

/// One bin's raster job. The kernel rasterizes into `scratch` (tile-major: the bin's tiles
/// row by row, 64 pixels each, row-major inside a tile, so every SIMD row group is one
/// contiguous load), then copies the bin out to the row-major visibility buffer.
struct RasterBinJob {
    RectPx binRect;                 // pixels of this bin, clipped to the image
    const SetupTriangle* const* triangles;  // submission order
    uint32_t triangleCount;
    double* depthKey;               // visibility buffer, row-major, `stride` pixels a row
    uint32_t* instId;
    uint32_t* primId;
    int stride;
    double* scratchDepth;           // at least binTiles * 64 entries each, per thread
    uint32_t* scratchInst;
    uint32_t* scratchPrim;
};
using RasterBinFn = void (*)(const RasterBinJob& job);

using ShadeBinFn = void (*)(const ShadeBinJob& job);

struct ClipPlanes;  // clip.h

/// Stage 1 job (transform_isa.cpp): `count` object-space positions (x y z, packed) to clip
/// space through a double matrix, rounded once to float (x y z w out), and to eye-relative
/// world space through a float matrix (x y z out); then each clip vertex's outcode
/// (clip.h clipOutcode) and, where it has no kOutUnsnappable bit, its snapped window
/// position (snap.h; 0, 0 otherwise). Matrices column-major, as glm stores them. Outputs
/// sized by the caller.
struct TransformJob {
    const float* positions;
    size_t count;
    const double* objectToClip;  // 16
    const float* objectToEye;    // 16
    const ClipPlanes* planes;
    int width, height;           // viewport, pixels
    float* clip;                 // 4 per vertex
    float* eye;                  // 3 per vertex
    uint32_t* outcode;           // 1 per vertex
    int32_t* snapped;            // 2 per vertex (SubpixelXY)
    // World-space unit normals of the first normalCount vertices (<= count; 0: none), as
    // vertex_stage's glm expression in double: n = normalToWorld * normal, rounded once to
    // float after n / length(n); zero where the length is 0, infinite or NaN.
    const float* normals = nullptr;        // 3 per vertex
    size_t normalCount = 0;
    const double* normalToWorld = nullptr; // 9, column-major
    float* normalWorld = nullptr;          // 3 per vertex
};
using TransformFn = void (*)(const TransformJob& job);

/// What the stage 3 classifier (setup_isa.cpp) decided for one unclipped triangle.
enum class SetupVerdict : uint8_t {
    Setup,         // may cover a pixel centre, or undecided: scalar setup decides
    DropEmpty,     // zero snapped area, or no pixel centre of the viewport in its box
    DropNoCentre,  // a small box (kSmallBoxPixels) and no centre in it covered
};

/// Stage 3 job (setup_isa.cpp): verdicts for `count` triangles of one draw whose three
/// vertices were snapped (no clipping needed), given by their vertex numbers. The vertex
/// arrays are readable up to `count` rounded up to a multiple of 16 (pad with a valid vertex
/// number); the draw has fewer than 2^30 vertices. Only `Setup` triangles can yield a record,
/// and each drop is what setupSnappedTriangle + mayCoverACentre would decide.
struct SetupClassifyJob {
    const SubpixelXY* snapped;   // the draw's snapped vertices
    const uint32_t* vertex[3];   // per candidate, its vertices in index-list order
    uint32_t count;
    int width, height;           // viewport, pixels
    uint8_t* verdict;            // out: SetupVerdict per candidate, `count` rounded up as above
};
using SetupClassifyFn = void (*)(const SetupClassifyJob& job);

struct KernelTable {
    Isa isa;
    RasterBinFn rasterBin;   // raster_isa.cpp
    ShadeBinFn shadeBin;     // shade_isa.cpp
    TransformFn transformPositions;  // transform_isa.cpp
    SetupClassifyFn classifySetup;   // setup_isa.cpp
};

// The per-ISA entry points; each ISA's table lives in its raster_isa.cpp.
namespace scalar { const KernelTable& kernelTable(); void shadeBin(const ShadeBinJob&); void transformPositions(const TransformJob&); }
namespace sse41 { const KernelTable& kernelTable(); void shadeBin(const ShadeBinJob&); void transformPositions(const TransformJob&); }
namespace avx2 { const KernelTable& kernelTable(); void shadeBin(const ShadeBinJob&); void transformPositions(const TransformJob&); }
namespace avx512 { const KernelTable& kernelTable(); void shadeBin(const ShadeBinJob&); void transformPositions(const TransformJob&); }
namespace scalar { void classifySetup(const SetupClassifyJob&); }
namespace sse41 { void classifySetup(const SetupClassifyJob&); }
namespace avx2 { void classifySetup(const SetupClassifyJob&); }
namespace avx512 { void classifySetup(const SetupClassifyJob&); }

/// The table for `wanted` (else TESSERA_ISA from the environment, else the best the CPU
/// supports), never above what the CPU supports or what was compiled. Throws
/// std::invalid_argument for an unknown TESSERA_ISA value.
const KernelTable& selectKernels(std::optional<Isa> wanted = std::nullopt);

}  // namespace tessera
