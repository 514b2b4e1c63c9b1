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

/// Where pixel (x, y), counted from a bin's first pixel, sits in the bin's tile-major raster
/// scratch (below) for a bin `tilesX` tiles wide. (The shading kernel, which reads the
/// scratch, calls this once per row and adds the part per run of a tile row itself,
/// tileRunIndex: calling this per row group measured 8% slower on Box.) x, y and tilesX are
/// never negative: in unsigned arithmetic the divisions and remainders are shifts and masks,
/// where signed ones need sign fix-ups (12 of the 45 instructions a fragment took in raster).
constexpr int tileMajorIndex(int x, int y, int tilesX) {
    const unsigned ux = unsigned(x), uy = unsigned(y), tile = unsigned(kTileSize);
    return int(((uy / tile) * unsigned(tilesX) + ux / tile) * tile * tile + (uy % tile) * tile + ux % tile);
}

/// One bin's raster job. The kernel rasterizes into `scratch` (tile-major: the bin's tiles
/// row by row, 64 pixels each, row-major inside a tile, so every SIMD row group is one
/// contiguous load; tileMajorIndex), then copies the bin out to the row-major visibility
/// buffer.
/// `fragments` (BinGrid) go after all of `triangles`, and `deferred` triangles after those,
/// only into the pixels whose stored key they may beat (raster.h).
struct RasterBinJob {
    RectPx binRect;                 // pixels of this bin, clipped to the image
    const SetupTriangle* const* triangles;  // submission order
    uint32_t triangleCount;
    const SetupTriangle* const* deferred = nullptr;  // submission order among themselves
    uint32_t deferredCount = 0;
    const FragmentSpan* fragments = nullptr;  // any order
    uint32_t fragmentSpans = 0;
    double* depthKey;               // visibility buffer, row-major, `stride` pixels a row;
                                    // null: the depth keys are not kept (ids only)
    uint32_t* instId;
    uint32_t* primId;
    int stride;
    double* scratchDepth;           // at least binTiles * 64 entries each, per thread
    uint32_t* scratchInst;
    uint32_t* scratchPrim;
    double* scratchTileFloor = nullptr;  // binTiles entries; needed where deferredCount or
                                         // candidateSpans > 0
    // The bin's back-face candidates (BinGrid), after the fragments: each set up, by this
    // ISA's records kernel, only where the keys stored under its box do not all exceed its
    // largest key (raster.h). Scratch for that: room for the longest span's count of
    // triangle positions and records and twice that of fragments.
    const CandidateSpan* candidates = nullptr;
    uint32_t candidateSpans = 0;
    uint32_t* candidateTriangles = nullptr;
    SetupTriangle* candidateRecords = nullptr;
    PixelFragment* candidateFragments = nullptr;
    uint32_t* candidatesSetUp = nullptr;  // out, where set: how many were set up
};
using RasterBinFn = void (*)(const RasterBinJob& job);

using ShadeBinFn = void (*)(const ShadeBinJob& job);

struct ClipPlanes;  // clip.h

/// Stage 1 job (transform_isa.cpp): `count` object-space positions (x y z, packed) to clip
/// space through a double matrix, rounded once to float (x y z w out); then each clip
/// vertex's outcode
/// (clip.h clipOutcode) and, where it has no kOutUnsnappable bit, its snapped window
/// position (snap.h; 0, 0 otherwise). Matrices column-major, as glm stores them. Outputs
/// sized by the caller.
struct TransformJob {
    const float* positions;
    size_t count;
    const double* objectToClip;  // 16
    const ClipPlanes* planes;
    int width, height;           // viewport, pixels
    float* clip;                 // 4 per vertex
    uint32_t* outcode;           // 1 per vertex
    int32_t* snapped;            // 2 per vertex (SubpixelXY)
    uint32_t* outcodeUnion = nullptr;  // out (optional): the OR of every vertex's outcode
    // Every vertex is known to get outcode 0 (inside_view.h boxInsideView): the kernel writes
    // 0 and only snaps, the same bits as its per-vertex tests would give.
    bool insideView = false;
};
using TransformFn = void (*)(const TransformJob& job);

/// The triangles a stages 2-3 classifier run (setup_isa.cpp) leaves to the front end, and
/// what it dropped. Every decision is what the scalar front end (front_end.cpp) would make.
struct SetupClassifyResult {
    uint32_t survivors = 0;   // entries written to SetupClassifyJob::survivor
    uint32_t refused = 0;     // an edge beyond the exactness limit that may cross the view
    uint32_t culledBack = 0;  // back faces of a single-sided material
    uint32_t noCentre = 0;    // a small box (kSmallBoxPixels) and no centre in it covered
    uint32_t candidates = 0;  // entries written to SetupClassifyJob::candidates
    // The other drops are counted nowhere: a repeated vertex, all three vertices beyond one
    // frustum plane, zero snapped area, no viewport centre in the box.
};

/// Set in a survivor entry: the kernel did not decide the triangle (a vertex to clip or not
/// snappable, or an edge span of 128 px or more); the scalar front end takes it whole.
/// Clear: unclipped and seen (a front face, or double-sided), covering a pixel centre or
/// with a box of more than kSmallBoxPixels: set it up.
inline constexpr uint32_t kSurvivorScalar = 0x80000000u;

/// Stages 2-3 job (setup_isa.cpp): triangles [first, first + count) of one draw, read from
/// its index list and stage 1's per-vertex outcodes and snapped positions. The draw has
/// fewer than 2^29 triangles and vertices (indices are gathered in int32).
struct SetupClassifyJob {
    const uint32_t* indices;     // the draw's index list in front-end order (triangle_order.h),
                                 // 3 per triangle; "triangle" below is a position in it
    uint32_t first, count;
    const uint32_t* outcode;     // per vertex (clip.h)
    bool noOutcodes = false;     // every vertex of the draw has outcode 0: `outcode` is not read
    const SubpixelXY* snapped;   // per vertex; valid where the outcode has no kOutUnsnappable
    int width, height;           // viewport, pixels
    bool mirrored;               // the node flips winding (facing.h)
    bool cullBackFaces;          // the material is single-sided
    uint32_t* survivor;          // out: triangle numbers in order, | kSurvivorScalar; room for
                                 // `count` rounded up to a multiple of 16
    SetupClassifyResult* result; // out
    // Optional: the draw's clip rows (4 floats a vertex). Where set, the kernel prefetches
    // the rows of each survivor's vertices, which the records kernel reads next (a dense
    // mesh's survivors are a sparse few, so no hardware prefetcher sees them coming).
    const float* clip = nullptr;
    // Optional: where set, the Facing (facing.h) of each survivor it decided the facing of
    // (those without kSurvivorScalar), at facing[primId], the table being in primId order.
    uint8_t* facing = nullptr;
    // The primId of each position (TriangleOrder::primIdOf); null: the position is the primId.
    const uint32_t* primIds = nullptr;
    // Optional, for a double-sided draw: where set, the back faces that may become fragments
    // (a box of at most kSmallBoxPixels, a covered centre found) and whose box lies in one
    // bin of 2^binShift pixels go to `candidates` in order (setup_triangle.h
    // BackFaceCandidate; room for `count`), not to `survivor`. Their `nearest` is the least
    // of candidateDepth[4 v] over their vertices v: the clip rows' w, or z for an
    // orthographic camera.
    BackFaceCandidate* candidates = nullptr;
    const float* candidateDepth = nullptr;
    int binShift = 0;
};
using SetupClassifyFn = void (*)(const SetupClassifyJob& job);

/// Stage 3 job (setup_isa.cpp): the records of `count` unclipped triangles of one draw that
/// the classifier kept (survivors without kSurvivorScalar), kLanes at a time, appended to
/// `out` in order: bit for bit what the scalar front end's setupSnappedTriangle,
/// depthPlaneOf and key bounds give, and like it dropping a triangle seen edge-on. The draw
/// has fewer than 2^29 vertices (clip coordinates are gathered at 4 * vertex, in int32).
struct SetupRecordsJob {
    const uint32_t* indices;     // the draw's index list in front-end order, 3 per triangle
    size_t indexCount = 0;       // its length (0: unknown; the kernel then gathers indices)
    const uint32_t* triangles;   // triangle positions in `indices`, in order
    uint32_t count;
    const uint32_t* primIds = nullptr;  // each position's primId, written into records and
                                        // fragments (null: the position is the primId)
    const SubpixelXY* snapped;   // per vertex
    const float* clip;           // per vertex x y z w (stage 1)
    int width, height;           // viewport, pixels
    bool perspective;            // depth key 1/w, else -Z
    uint32_t instId;
    SetupTriangle* out;          // room for `count` records
    // Where set, a triangle that covers one or two pixel centres is appended here as its
    // fragments (setup_triangle.h pixelFragmentsOf, bit for bit) instead of as a record:
    // room for kMaxPixelFragments * count, the count kept in *fragmentCount.
    PixelFragment* fragments = nullptr;
    uint32_t* fragmentCount = nullptr;
};
/// Returns the number of records written.
using SetupRecordsFn = uint32_t (*)(const SetupRecordsJob& job);

/// Stage 1's facing table job (facing_isa.cpp): the Facing (facing.h vertexFacing) of
/// triangles [first, first + count) of one double-sided draw, one byte each into out[t].
/// The draw has fewer than 2^29 vertices and triangles (indices are gathered in int32).
struct FacingJob {
    const uint32_t* indices;     // the draw's index list, 3 per triangle
    uint32_t first, count;
    const uint32_t* outcode;     // per vertex (clip.h)
    bool noOutcodes = false;     // every vertex of the draw has outcode 0: `outcode` is not read
    const SubpixelXY* snapped;   // per vertex; valid where the outcode has no kOutUnsnappable
    const float* clip;           // per vertex, x y z w (the fallback of unsnappable vertices)
    int width, height;           // viewport, pixels
    bool mirrored;               // the node flips winding
    uint8_t* out;                // indexed by triangle number
};
using FacingFn = void (*)(const FacingJob& job);

struct KernelTable {
    Isa isa;
    RasterBinFn rasterBin;   // raster_isa.cpp
    ShadeBinFn shadeBin;     // shade_isa.cpp
    TransformFn transformPositions;  // transform_isa.cpp
    SetupClassifyFn classifySetup;   // setup_isa.cpp
    SetupRecordsFn setupRecords;     // setup_isa.cpp
    FacingFn facingTriangles;        // facing_isa.cpp
};

// The per-ISA entry points; each ISA's table lives in its raster_isa.cpp.
namespace scalar { const KernelTable& kernelTable(); void shadeBin(const ShadeBinJob&); void transformPositions(const TransformJob&); }
namespace sse41 { const KernelTable& kernelTable(); void shadeBin(const ShadeBinJob&); void transformPositions(const TransformJob&); }
namespace avx2 { const KernelTable& kernelTable(); void shadeBin(const ShadeBinJob&); void transformPositions(const TransformJob&); }
namespace avx512 { const KernelTable& kernelTable(); void shadeBin(const ShadeBinJob&); void transformPositions(const TransformJob&); }
namespace scalar { void classifySetup(const SetupClassifyJob&); uint32_t setupRecords(const SetupRecordsJob&); }
namespace sse41 { void classifySetup(const SetupClassifyJob&); uint32_t setupRecords(const SetupRecordsJob&); }
namespace avx2 { void classifySetup(const SetupClassifyJob&); uint32_t setupRecords(const SetupRecordsJob&); }
namespace avx512 { void classifySetup(const SetupClassifyJob&); uint32_t setupRecords(const SetupRecordsJob&); }
namespace scalar { void facingTriangles(const FacingJob&); }
namespace sse41 { void facingTriangles(const FacingJob&); }
namespace avx2 { void facingTriangles(const FacingJob&); }
namespace avx512 { void facingTriangles(const FacingJob&); }

/// The table for `wanted` (else TESSERA_ISA from the environment, else the best the CPU
/// supports), never above what the CPU supports or what was compiled. Throws
/// std::invalid_argument for an unknown TESSERA_ISA value.
const KernelTable& selectKernels(std::optional<Isa> wanted = std::nullopt);

}  // namespace tessera
