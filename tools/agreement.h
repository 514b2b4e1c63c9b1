// SPDX-License-Identifier: Apache-2.0
//
// agreement.h — the contract's "Agreement between two renderers" as one pure analysis:
// per-pixel (instId, primId) comparison, the ambiguity rules (edge distance / equal Z with
// geometry at hand, the 8-neighbour rule for two files), depth, barycentric and colour
// checks, and the report `tessera validate`, `tessera compare` and the golden tests print.
// Also runValidation(), the one raster-vs-Embree code path validate and the tests share.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <nlohmann/json.hpp>

#include "core/camera.h"
#include "core/frame_targets.h"
#include "core/renderer.h"
#include "core/vertex_stage.h"
#include "scene/image_io.h"
#include "scene/scene.h"

namespace tessera::tools {

/// What one pixel turned out to be, for diff images and tests.
enum class PixelClass : uint8_t {
    Background,             // both uncovered
    Agree,                  // same (instId, primId), colour identical (or not checked)
    AmbiguousCoverageOnly,  // one side covered, near an edge
    AmbiguousDifferent,     // different triangles, near an edge or equal Z
    UnexplainedCoverageOnly,
    UnexplainedDifferent,
    ColourMismatch,         // same ids, RGBA bits differ
};

/// One mismatch the ambiguity rules do not explain (the first few are kept).
struct MismatchSample {
    int x = 0, y = 0;
    uint32_t instA = kNoId, primA = kNoId;  // A = raster (geometry mode) / first file
    uint32_t instB = kNoId, primB = kNoId;  // B = reference / second file
    double zA = 0.0, zB = 0.0;              // as stored by each side (+inf on background)
    double zTriA = 0.0, zTriB = 0.0;        // geometry mode: Z of each triangle's plane at
                                            // the centre (NaN when not computable)
    double edgeDistancePx = 0.0;            // geometry mode: to the nearest edge of either
    std::string reason;
};

/// The numbers of one comparison. "Covered" means instId != kNoId.
struct AgreementReport {
    std::string mode;                  // "geometry" (validate) or "files" (compare)
    int width = 0, height = 0;
    uint64_t pixels = 0;               // compared pixels (width * height)
    uint64_t agree = 0;                // same (instId, primId), background included
    uint64_t agreeCovered = 0;         // same ids and covered
    uint64_t coveredEither = 0;        // covered by at least one side
    uint64_t coverageOnly = 0;         // covered by exactly one side
    uint64_t differentTriangle = 0;    // covered by both, different ids
    uint64_t ambiguousCoverageOnly = 0;
    uint64_t ambiguousDifferent = 0;
    uint64_t unexplained = 0;          // mismatches no ambiguity rule explains
    uint64_t unexplainedCoverageOnly = 0, unexplainedDifferent = 0;
    uint64_t ambiguousByDepthOnly = 0; // geometry mode: ambiguous by equal Z, not near any edge
    double maxDepthRelError = 0.0;     // |zA - zB| / |zB| on agreeing covered pixels
    double maxUvError = -1.0;          // max |uv_shared - uv_embree| per component; -1 = not measured
    double maxUvErrorPx = -1.0;        // the same two (u, v) as surface points, projected: their
                                       // window distance in pixels; -1 = not measured
    uint64_t colourMismatches = 0;     // agreeing pixels whose RGBA float bits differ
    double maxColourAbsDiff = 0.0;     // on agreeing pixels, max over R, G, B, A
    double maxColourRelDiff = 0.0;     // |a - b| / max(|a|, |b|), same pixels
    double agreementOfCovered = 1.0;   // agreeCovered / coveredEither (1 when nothing is covered)
    std::vector<MismatchSample> samples;  // the first kMaxSamples unexplained mismatches

    static constexpr size_t kMaxSamples = 20;

    uint64_t mismatches() const { return coverageOnly + differentTriangle; }
    /// Human-readable, several lines, ends with a newline.
    std::string toText() const;
    nlohmann::json toJson() const;
};

/// Edge distance below which a pixel centre counts as "on" an edge (conventions.md
/// "Agreement"): 2^-9 * sqrt(2) pixel plus 1e-6 of the coordinates' magnitude. The
/// magnitude is the largest absolute window coordinate of the centre and the edge's two
/// endpoints, since the float rounding of a window coordinate scales with it.
inline constexpr double kEdgeEpsilonPx = 0.0027621358640099515;  // 2^-9 * sqrt(2)
inline constexpr double kEdgeEpsilonRel = 1e-6;
inline constexpr double kDepthEpsilonRel = 1e-5;                  // "Z agree within 1e-5 relative"

/// Unsnapped window-space distance from the centre of pixel (x, y) to the nearest edge of
/// triangle (instId, primId) as the rasterizer sees it: its clipped polygon when it needs
/// clipping. Returns false (distance +inf) when the ids name no triangle or the triangle
/// lies wholly outside the frustum. `near` receives whether the distance is within the
/// contract's epsilon. Pure; any thread.
bool edgeDistance(const scene::Scene& scene, const FrameGeometry& geometry, uint32_t instId,
                  uint32_t primId, int x, int y, double& distancePx, bool& near);

/// View depth Z of the plane of triangle (instId, primId) at the centre of pixel (x, y):
/// sum of the unclamped shared barycentrics times the vertices' clip z. NaN when the ids
/// name no triangle or it is seen edge-on. Pure; any thread.
double triangleDepthAt(const scene::Scene& scene, const FrameGeometry& geometry, uint32_t instId,
                       uint32_t primId, int x, int y);

/// Geometry-mode inputs: A is the rasterizer's frame, B the reference's, both shaded by
/// shadeRect/shadeFrame with the same `geometry`. `uvB` (optional): the reference's own
/// (u, v) per pixel.
struct GeometryFrames {
    const scene::Scene* scene = nullptr;
    const FrameGeometry* geometry = nullptr;
    const VisibilityBuffer* vbA = nullptr;
    const FrameTargets* targetsA = nullptr;
    const VisibilityBuffer* vbB = nullptr;
    const FrameTargets* targetsB = nullptr;
    const std::vector<glm::vec2>* uvB = nullptr;
};

/// Compares two frames of the same scene and camera. Throws std::invalid_argument when
/// sizes differ. `classes` (optional) receives one PixelClass per pixel. Main thread;
/// rows in parallel on the oneTBB pool.
AgreementReport analyseFrames(const GeometryFrames& frames, std::vector<PixelClass>* classes = nullptr);

/// Compares two EXR files (conventions.md: without geometry, a mismatch is ambiguous when
/// either image has another id among the pixel's 8 neighbours). Throws
/// std::invalid_argument when sizes differ. Main thread.
AgreementReport analyseImages(const scene::ExrImage& a, const scene::ExrImage& b,
                              std::vector<PixelClass>* classes = nullptr);

/// Diff image, 3 bytes per pixel sRGB for writePngRgb8: agreeing pixels dimmed grey of
/// A's luminance, ambiguous mismatches yellow, unexplained red, colour mismatches magenta,
/// background black. `rgbaA` is A's colour (4 floats per pixel).
std::vector<uint8_t> diffImage(const std::vector<PixelClass>& classes, const float* rgbaA,
                               int width, int height);

/// One raster-vs-Embree run: the rasterizer renders, Embree traces the same FrameGeometry,
/// shadeFrame shades the reference, analyseFrames compares. `validate` and the golden
/// tests call exactly this. Main thread.
struct ValidationRun {
    FrameGeometry geometry;
    VisibilityBuffer vbRaster, vbReference;
    FrameTargets targetsRaster, targetsReference;
    std::vector<glm::vec2> uvReference;
    std::vector<PixelClass> classes;
    AgreementReport report;
    double rasterMs = 0.0, embreeBuildMs = 0.0, embreeTraceMs = 0.0, shadeMs = 0.0, analyseMs = 0.0;

    /// The contract's pass condition: no unexplained mismatch, no colour difference on an
    /// agreeing pixel.
    bool passed() const { return report.unexplained == 0 && report.colourMismatches == 0; }
};
ValidationRun runValidation(const scene::Scene& scene, const CameraSetup& camera,
                            const RenderOptions& options);

}  // namespace tessera::tools
