// SPDX-License-Identifier: Apache-2.0
//
// embree_visibility.cpp — the Embree 3 ray-cast reference (embree_visibility.h): one
// triangle geometry per draw in view space, attached under its instId; primary rays
// through the pixel centres in 4x4 packets; back faces culled by an intersection filter
// that looks up the shared facing rule. Called by render/validate and the golden tests.
#include "tools/embree_visibility.h"

#include "core/line_quad.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include <embree3/rtcore.h>

#include "core/camera.h"
#include "core/facing.h"
#include "core/scheduler.h"
#include "core/shade.h"

namespace tessera::tools {

namespace {

constexpr int kPacketSide = 4;  // pixels per packet edge; 16 rays = rtcIntersect16

// The per-geometry data the intersection filter reads: one byte per triangle, 1 = the
// shared facing rule says raster draws nothing for it (culled back face or degenerate).
struct FilterData {
    std::vector<uint8_t> reject;
};

// Embree calls this for every candidate hit of a geometry that has a filter. Rejecting a
// hit (valid = 0) makes Embree continue the traversal behind it, exactly like culling.
void rejectFilter(const RTCFilterFunctionNArguments* args) {
    const FilterData* data = static_cast<const FilterData*>(args->geometryUserPtr);
    for (unsigned i = 0; i < args->N; ++i) {
        if (args->valid[i] == 0) continue;
        const unsigned prim = RTCHitN_primID(args->hit, args->N, i);
        if (prim < data->reject.size() && data->reject[prim]) args->valid[i] = 0;
    }
}

// Embree reports errors through a callback; keep the first one, throw it on the main thread.
struct ErrorSink {
    RTCError code = RTC_ERROR_NONE;
    std::string message;
};

void onEmbreeError(void* user, RTCError code, const char* text) {
    ErrorSink* sink = static_cast<ErrorSink*>(user);
    if (sink->code != RTC_ERROR_NONE) return;
    sink->code = code;
    sink->message = text ? text : "unknown error";
}

}  // namespace

struct EmbreeReference::Impl {
    const scene::Scene* scene = nullptr;
    const FrameGeometry* geometry = nullptr;
    ErrorSink errors;
    RTCDevice device = nullptr;
    RTCScene rtcScene = nullptr;
    std::vector<std::unique_ptr<FilterData>> filters;  // kept alive for the callbacks

    void check(const char* what) {
        if (errors.code != RTC_ERROR_NONE)
            throw std::runtime_error(std::string("Embree: ") + what + ": " + errors.message);
    }
    ~Impl() {
        if (rtcScene) rtcReleaseScene(rtcScene);
        if (device) rtcReleaseDevice(device);
    }
};

EmbreeReference::EmbreeReference(const scene::Scene& scene, const FrameGeometry& g)
    : impl_(std::make_unique<Impl>()) {
    const auto t0 = std::chrono::steady_clock::now();
    Impl& im = *impl_;
    im.scene = &scene;
    im.geometry = &g;
    im.device = rtcNewDevice(nullptr);
    if (!im.device)
        throw std::runtime_error("Embree: rtcNewDevice failed (error " +
                                 std::to_string(int(rtcGetDeviceError(nullptr))) + ")");
    rtcSetDeviceErrorFunction(im.device, onEmbreeError, &im.errors);
    im.rtcScene = rtcNewScene(im.device);
    // Robust: watertight along shared edges (dependencies.md: no cracks with it).
    rtcSetSceneFlags(im.rtcScene, RTC_SCENE_FLAG_ROBUST);
    rtcSetSceneBuildQuality(im.rtcScene, RTC_BUILD_QUALITY_MEDIUM);
    im.check("scene creation");

    const int W = g.camera.width, H = g.camera.height;
    for (size_t d = 0; d < scene.draws.size(); ++d) {
        const scene::Draw& draw = scene.draws[d];
        const scene::Primitive& prim = scene.primitives[draw.primitive];
        const uint32_t triangles = prim.triangleCount();
        if (triangles == 0 || prim.positions.empty()) continue;  // nothing a ray can hit

        RTCGeometry geom = rtcNewGeometry(im.device, RTC_GEOMETRY_TYPE_TRIANGLE);
        // View-space vertices from the double-precision product, rounded once: an
        // evaluation independent of raster's float clip-space transform.
        const glm::dmat4 objectToView = g.matrices.worldToView * draw.world;
        float* vertices = static_cast<float*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), prim.positions.size()));
        for (size_t i = 0; i < prim.positions.size(); ++i) {
            const glm::dvec4 v = objectToView * glm::dvec4(glm::dvec3(prim.positions[i]), 1.0);
            vertices[3 * i] = float(v.x);
            vertices[3 * i + 1] = float(v.y);
            vertices[3 * i + 2] = float(v.z);
        }
        // A line primitive's quads (scene.h), built by the shared rule (line_quad.h) from
        // this double-precision transform of their ends, not from raster's float corners.
        if (prim.lineSegments) {
            // Clip z is the view depth for both projections (camera.cpp cameraMatrices), so
            // viewToClip has no inverse, and a clip point's view point is
            // (x / scaleX, y / scaleY, -z).
            const CameraMatrices& m = g.matrices;
            for (size_t k = 0; k < prim.lineSegments; ++k) {
                const auto end = [&](size_t i) {
                    return g.matrices.viewToClip * (objectToView * glm::dvec4(glm::dvec3(prim.positions[i]), 1.0));
                };
                glm::dvec4 corners[4];
                lineQuadCorners(end(4 * k), end(4 * k + 2), g.camera.znear, W, H, g.camera.lineWidth, draw.mirrored,
                                corners);
                for (size_t c = 0; c < 4; ++c) {
                    float* v = &vertices[3 * (4 * k + c)];
                    v[0] = float(corners[c].x / m.scaleX);
                    v[1] = float(corners[c].y / m.scaleY);
                    v[2] = float(-corners[c].z);
                }
            }
        }
        // The primitive's triangle list as it is: degenerate triangles keep their primId.
        unsigned* indices = static_cast<unsigned*>(rtcSetNewGeometryBuffer(
            geom, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), triangles));
        for (size_t i = 0; i < size_t(triangles) * 3; ++i) indices[i] = prim.indices[i];

        // The shared facing rule on the shared float clip-space vertices decides culling.
        const bool doubleSided = scene.materialOf(draw).doubleSided;
        const std::span<const glm::vec4> clip = g.posClip[d];
        auto filter = std::make_unique<FilterData>();
        filter->reject.resize(triangles, 0);
        bool anyRejected = false;
        for (uint32_t t = 0; t < triangles; ++t) {
            const uint32_t* idx = &prim.indices[size_t(t) * 3];
            const Facing f = triangleFacing(clip[idx[0]], clip[idx[1]], clip[idx[2]], W, H, draw.mirrored);
            const bool reject = f == Facing::Degenerate || (f == Facing::Back && !doubleSided);
            filter->reject[t] = reject ? 1 : 0;
            anyRejected = anyRejected || reject;
        }
        if (anyRejected) {
            rtcSetGeometryUserData(geom, filter.get());
            rtcSetGeometryIntersectFilterFunction(geom, rejectFilter);
            im.filters.push_back(std::move(filter));
        }
        rtcCommitGeometry(geom);
        // geomID == instId, also where skipped primitives leave gaps (dependencies.md).
        rtcAttachGeometryByID(im.rtcScene, geom, draw.instId);
        rtcReleaseGeometry(geom);
        im.check(("geometry of instId " + std::to_string(draw.instId)).c_str());
    }
    rtcCommitScene(im.rtcScene);
    im.check("scene build");
    buildMs_ = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

EmbreeReference::~EmbreeReference() = default;

void EmbreeReference::trace(VisibilityBuffer& vb, std::vector<glm::vec2>* hitUv) const {
    const FrameGeometry& g = *impl_->geometry;
    const int W = g.camera.width, H = g.camera.height;
    const bool perspective = g.camera.projection == scene::Projection::Perspective;
    const double scaleX = g.matrices.scaleX, scaleY = g.matrices.scaleY;
    vb.resize(W, H);
    if (hitUv) hitUv->assign(size_t(W) * size_t(H), glm::vec2(0.0f));

    // conventions.md: only znear <= Z <= zfar is visible. Every ray's direction has
    // dot(direction, forward) = 1, so t is Z itself. Embree accepts tnear < t <= tfar, with
    // t = T * rcp(den) and the bounds tested on the scaled T, so a hit exactly on a plane
    // comes out a rounding or two off. Widening both bounds by kPlaneSlackUlps makes a
    // surface exactly at znear or zfar visible, as raster's inclusive clip tests on the
    // float clip-space Z make it; anything the slack admits lies within a few ulps of the
    // plane, i.e. at the clip edge, where the Agreement rule calls a difference ambiguous.
    constexpr int kPlaneSlackUlps = 4;
    float tnear = float(g.camera.znear);
    for (int k = 0; k < kPlaneSlackUlps; ++k) tnear = std::nextafter(tnear, 0.0f);
    float tfar = std::numeric_limits<float>::infinity();
    if (!g.camera.infiniteFar()) {
        tfar = float(g.camera.zfar);
        for (int k = 0; k < kPlaneSlackUlps; ++k) tfar = std::nextafter(tfar, tfar * 2.0f);
    }

    const int packetsX = (W + kPacketSide - 1) / kPacketSide;
    const int packetsY = (H + kPacketSide - 1) / kPacketSide;
    RTCScene rtcScene = impl_->rtcScene;
    parallelFor(0, size_t(packetsY), [&](size_t packetRow) {
        const int py = int(packetRow);
        RTCIntersectContext context;
        rtcInitIntersectContext(&context);
        for (int px = 0; px < packetsX; ++px) {
            alignas(64) int valid[16];
            alignas(64) RTCRayHit16 rh;
            for (int lane = 0; lane < 16; ++lane) {
                const int x = px * kPacketSide + lane % kPacketSide;
                const int y = py * kPacketSide + lane / kPacketSide;
                // Lanes past the image edge stay inactive but get a well-defined ray.
                valid[lane] = x < W && y < H ? -1 : 0;
                const glm::dvec2 ndc = pixelCentreNdc(std::min(x, W - 1), std::min(y, H - 1), W, H);
                const double vx = ndc.x / scaleX, vy = ndc.y / scaleY;
                if (perspective) {
                    // Unnormalised on purpose: view direction (vx, vy, -1), so t = Z.
                    rh.ray.org_x[lane] = 0.0f;
                    rh.ray.org_y[lane] = 0.0f;
                    rh.ray.dir_x[lane] = float(vx);
                    rh.ray.dir_y[lane] = float(vy);
                } else {
                    // conventions.md: orthographic rays start on the eye plane, parallel to
                    // the forward axis.
                    rh.ray.org_x[lane] = float(vx);
                    rh.ray.org_y[lane] = float(vy);
                    rh.ray.dir_x[lane] = 0.0f;
                    rh.ray.dir_y[lane] = 0.0f;
                }
                rh.ray.org_z[lane] = 0.0f;
                rh.ray.dir_z[lane] = -1.0f;
                rh.ray.tnear[lane] = tnear;
                rh.ray.tfar[lane] = tfar;
                rh.ray.time[lane] = 0.0f;
                rh.ray.mask[lane] = 0xFFFFFFFFu;
                rh.ray.id[lane] = unsigned(lane);
                rh.ray.flags[lane] = 0;
                rh.hit.geomID[lane] = RTC_INVALID_GEOMETRY_ID;
                rh.hit.primID[lane] = RTC_INVALID_GEOMETRY_ID;
                rh.hit.instID[0][lane] = RTC_INVALID_GEOMETRY_ID;
            }
            rtcIntersect16(valid, rtcScene, &context, &rh);
            for (int lane = 0; lane < 16; ++lane) {
                if (!valid[lane]) continue;
                const int x = px * kPacketSide + lane % kPacketSide;
                const int y = py * kPacketSide + lane / kPacketSide;
                const size_t i = vb.index(x, y);
                if (rh.hit.geomID[lane] == RTC_INVALID_GEOMETRY_ID) {
                    vb.instId[i] = kNoId;
                    vb.primId[i] = kNoId;
                    vb.depthKey[i] = kBackgroundDepthKey;
                    continue;
                }
                vb.instId[i] = rh.hit.geomID[lane];
                vb.primId[i] = rh.hit.primID[lane];
                // Z = t * dot(direction, forward) = t (see above).
                vb.depthKey[i] = keyFromDepth(rh.ray.tfar[lane], perspective);
                if (hitUv) (*hitUv)[i] = {rh.hit.u[lane], rh.hit.v[lane]};
            }
        }
    });
}

}  // namespace tessera::tools
