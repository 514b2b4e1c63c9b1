// SPDX-License-Identifier: Apache-2.0
//
// vertex_stage.cpp — stage 1: per-draw matrices, lights, clip-space vertices.
// Main thread drives it; the per-draw vertex loops run on the TBB pool.
#include "core/vertex_stage.h"

#include "core/line_quad.h"

#include <algorithm>
#include <cmath>

#include "core/scheduler.h"

#include "core/clip.h"
#include "core/facing.h"

namespace tessera {

static std::vector<FrameLight> frameLights(const scene::Scene& scene, const glm::dvec3& eye,
                                           const glm::dvec3& forward) {
    std::vector<FrameLight> out;
    for (const scene::Light& l : scene.lights) {
        FrameLight f;
        f.type = l.type;
        f.radiance = l.color * l.intensity;
        f.positionRel = glm::vec3(l.positionWorld - eye);
        f.direction = glm::vec3(glm::normalize(l.directionWorld));
        f.range = l.range > 0.0f ? l.range : 0.0f;
        f.cosOuter = std::cos(l.outerConeAngle);
        f.cosInner = std::cos(l.innerConeAngle);
        out.push_back(f);
    }
    if (out.empty()) {
        // conventions.md: one white directional light travelling along the camera forward.
        FrameLight f;
        f.direction = glm::vec3(forward);
        out.push_back(f);
    }
    return out;
}

void FrameGeometry::rebindSpans(const FrameGeometry& from) {
    auto rebase = [](auto& spans, auto& rows, const auto& fromRows) {
        for (auto& s : spans) s = {rows.data() + (s.data() - fromRows.data()), s.size()};
    };
    rebase(posClip, clipRows, from.clipRows);
    rebase(facing, facingBytes, from.facingBytes);
}

EyeFromClip eyeFromClipOf(const CameraMatrices& m) {
    EyeFromClip e;
    for (int r = 0; r < 3; ++r) {
        e.a[r] = float(m.right[r] / m.scaleX);
        e.b[r] = float(m.upOrtho[r] / m.scaleY);
        e.c[r] = float(m.forward[r]);
    }
    return e;
}

FrameGeometry transformVertices(const scene::Scene& scene, const CameraSetup& camera,
                                const KernelTable* kernels) {
    FrameGeometry g;
    transformVertices(scene, camera, g, kernels);
    return g;
}

namespace {

// Work items: ranges of one draw's vertices (or triangles), fixed by the scene, so that a
// single million-vertex mesh spreads over every worker. Each item writes only its range.
struct Range {
    uint32_t draw;
    size_t begin, end;
};
constexpr size_t kVerticesPerRange = 16384;
constexpr size_t kTrianglesPerRange = 32768;

std::vector<Range> rangesOf(const scene::Scene& scene, bool triangles) {
    std::vector<Range> out;
    const size_t step = triangles ? kTrianglesPerRange : kVerticesPerRange;
    for (uint32_t d = 0; d < scene.draws.size(); ++d) {
        const scene::Primitive& prim = scene.primitives[scene.draws[d].primitive];
        const size_t n = triangles ? prim.triangleCount() : prim.positions.size();
        for (size_t b = 0; b < n; b += step) out.push_back({d, b, std::min(n, b + step)});
    }
    return out;
}

}  // namespace

void transformVertices(const scene::Scene& scene, const CameraSetup& camera, FrameGeometry& g,
                       const KernelTable* kernels, FacingTable facingTable, const std::vector<PositionBox>* boxes) {
    const KernelTable& kernel = kernels ? *kernels : selectKernels();
    g.camera = camera;
    g.matrices = cameraMatrices(camera);
    g.forward = glm::vec3(g.matrices.forward);
    g.lights = frameLights(scene, camera.eye, g.matrices.forward);
    g.draws.resize(scene.draws.size());
    uint32_t ids = scene.instanceCount;
    for (const scene::Draw& d : scene.draws) ids = std::max(ids, d.instId + 1);
    g.drawOfInstance.assign(ids, kNoId);
    for (size_t d = 0; d < scene.draws.size(); ++d) g.drawOfInstance[scene.draws[d].instId] = uint32_t(d);
    // The flat vertex streams: each draw's part, one spare element at the end.
    g.vertexBase.resize(scene.draws.size());
    size_t vertices = 0;
    for (size_t d = 0; d < scene.draws.size(); ++d) {
        const scene::Primitive& prim = scene.primitives[scene.draws[d].primitive];
        g.vertexBase[d] = uint32_t(vertices);
        vertices += prim.positions.size();
    }
    // At least one row (masked lanes read row 0), and the spare element.
    const size_t rows = std::max<size_t>(vertices, 1) + 1;
    g.clipRows.resize(rows);  // unwritten: the transform writes every vertex's row
    for (size_t i = vertices; i < rows; ++i) g.clipRows[i] = glm::vec4(0.0f);  // the spares
    g.eyeFromClip = eyeFromClipOf(g.matrices);
    g.posClip.resize(scene.draws.size());
    // The facing table likewise, a part for every draw (shade_data.h triangleBase).
    g.triangleBase.resize(scene.draws.size());
    size_t triangles = 0;
    for (size_t d = 0; d < scene.draws.size(); ++d) {
        g.triangleBase[d] = uint32_t(triangles);
        triangles += scene.primitives[scene.draws[d].primitive].triangleCount();
    }
    g.facingBytes.resize(triangles + 1);
    g.facing.resize(scene.draws.size());
    g.snapped.resize(scene.draws.size());
    g.outcode.resize(scene.draws.size());
    const ClipPlanes planes = makeClipPlanes(camera.znear, camera.infiniteFar() ? 0.0 : camera.zfar,
                                             camera.width, camera.height);

    // Per draw: matrices, the whole-draw test, and the outputs sized (main thread, cheap).
    std::vector<glm::dmat4> objectToClip(scene.draws.size());
    g.insideView.assign(scene.draws.size(), 0);
    for (size_t d = 0; d < scene.draws.size(); ++d) {
        const scene::Draw& draw = scene.draws[d];
        DrawTransforms& t = g.draws[d];
        t.objectToClip = glm::mat4(g.matrices.worldToClip * draw.world);
        glm::dmat4 rel = draw.world;
        rel[3] = glm::dvec4(glm::dvec3(draw.world[3]) - camera.eye, 1.0);
        t.objectToEyeWorld = glm::mat4(rel);
        t.normalToWorldExact = glm::transpose(glm::inverse(glm::dmat3(draw.world)));
        t.normalToWorld = glm::mat3(t.normalToWorldExact);
        t.mirrored = draw.mirrored;
        // In double, then rounded once: a float matrix on float positions 1e6 m from the
        // origin loses ~0.6 px; this keeps every clip coordinate within one rounding.
        objectToClip[d] = g.matrices.worldToClip * draw.world;
        // A line primitive's box holds its segments, not its quads: no whole-draw test.
        if (boxes && draw.primitive < boxes->size() && scene.primitives[draw.primitive].lineSegments == 0)
            g.insideView[d] =
                boxInsideView((*boxes)[draw.primitive], objectToClip[d], planes, camera.width, camera.height);
        const scene::Primitive& prim = scene.primitives[draw.primitive];
        const size_t base = g.vertexBase[d], n = prim.positions.size();
        g.posClip[d] = std::span<glm::vec4>(g.clipRows.data() + base, n);
        g.snapped[d].resize(prim.positions.size());
        g.outcode[d].resize(prim.positions.size());
        g.facing[d] = std::span<uint8_t>(g.facingBytes.data() + g.triangleBase[d],
                                         scene.materialOf(draw).doubleSided ? prim.triangleCount() : 0);
    }

    // Vertices: the transform kernel (positions, outcodes, snapping), per range.
    const std::vector<Range> vertexRanges = rangesOf(scene, false);
    std::vector<uint32_t> rangeCodes(vertexRanges.size(), 0);
    parallelFor(size_t(0), vertexRanges.size(), [&](size_t r) {
        const Range& range = vertexRanges[r];
        const size_t d = range.draw;
        const scene::Primitive& prim = scene.primitives[scene.draws[d].primitive];
        const std::span<glm::vec4> out = g.posClip[d];
        TransformJob job;
        job.positions = &prim.positions[range.begin].x;
        job.count = range.end - range.begin;
        job.objectToClip = &objectToClip[d][0][0];
        job.planes = &planes;
        job.width = camera.width;
        job.height = camera.height;
        job.clip = &out[range.begin].x;
        job.outcode = &g.outcode[d][range.begin];
        job.outcodeUnion = &rangeCodes[r];
        job.snapped = &g.snapped[d][range.begin].x;
        job.insideView = g.insideView[d] != 0;
        kernel.transformPositions(job);
    });
    // Per draw, the OR of its outcodes: 0 for a mesh wholly inside the view volume (the
    // common case), which lets the front end's classifier skip reading them.
    g.outcodeUnion.assign(scene.draws.size(), 0);
    for (size_t r = 0; r < vertexRanges.size(); ++r) g.outcodeUnion[vertexRanges[r].draw] |= rangeCodes[r];

    // Line primitives: each segment's corners, transformed above as copies of its two ends,
    // moved apart into its line quad (line_quad.h), then classified and snapped again.
    for (size_t d = 0; d < scene.draws.size(); ++d) {
        const scene::Primitive& prim = scene.primitives[scene.draws[d].primitive];
        if (prim.lineSegments == 0) continue;
        const std::span<glm::vec4> clip = g.posClip[d];
        uint32_t codes = 0;
        for (size_t k = 0; k < prim.lineSegments; ++k) {
            glm::dvec4 corners[4];
            lineQuadCorners(glm::dvec4(clip[4 * k]), glm::dvec4(clip[4 * k + 2]), camera.znear, camera.width,
                            camera.height, camera.lineWidth, scene.draws[d].mirrored, corners);
            for (size_t c = 0; c < 4; ++c) {
                const size_t v = 4 * k + c;
                clip[v] = glm::vec4(corners[c]);
                g.outcode[d][v] = outcodeAndSnap(clip[v], planes, camera.width, camera.height, g.snapped[d][v]);
                codes |= g.outcode[d][v];
            }
        }
        g.outcodeUnion[d] = codes;
    }

    if (facingTable == FacingTable::Every) fillFacing(scene, g, &kernel);
}

void fillFacing(const scene::Scene& scene, FrameGeometry& g, const KernelTable* kernels) {
    const KernelTable& kernel = kernels ? *kernels : selectKernels();
    const CameraSetup& camera = g.camera;
    // Triangles of double-sided draws: their facing, which shading reads to turn a back
    // face's normal. Culling needs no table: the front end's classifier (setup_isa.cpp)
    // decides the facing of most triangles in its vector lanes, the rest by vertexFacing,
    // and where asked it sets the table's entries of the triangles it sets up itself
    // (FacingTable::FrontEnd): on a double-sided million-triangle mesh this pass was 5% of
    // the frame (MetalRoughSpheresNoTextures, 2 threads, bench --versus).
    std::vector<Range> triangleRanges;
    for (const Range& r : rangesOf(scene, true))
        if (scene.materialOf(scene.draws[r.draw]).doubleSided) triangleRanges.push_back(r);
    parallelFor(size_t(0), triangleRanges.size(), [&](size_t r) {
        const Range& range = triangleRanges[r];
        const size_t d = range.draw;
        const scene::Draw& draw = scene.draws[d];
        const scene::Primitive& prim = scene.primitives[draw.primitive];
        const std::span<uint8_t> facing = g.facing[d];
        if (prim.positions.size() >= (size_t(1) << 29)) {  // beyond the kernel's int32 gathers
            for (size_t tri = range.begin; tri < range.end; ++tri)
                facing[tri] = uint8_t(vertexFacing(&prim.indices[tri * 3], g.posClip[d].data(), g.snapped[d].data(),
                                                   g.outcode[d].data(), camera.width, camera.height, draw.mirrored));
            return;
        }
        FacingJob job;
        job.indices = prim.indices.data();
        job.first = uint32_t(range.begin);
        job.count = uint32_t(range.end - range.begin);
        job.outcode = g.outcode[d].data();
        job.noOutcodes = g.outcodeUnion[d] == 0;
        job.snapped = g.snapped[d].data();
        job.clip = &g.posClip[d].data()->x;
        job.width = camera.width;
        job.height = camera.height;
        job.mirrored = draw.mirrored;
        job.out = facing.data();
        kernel.facingTriangles(job);
    });
}

}  // namespace tessera
