// SPDX-License-Identifier: Apache-2.0
//
// camera.cpp — the contract's camera rules (conventions.md "Camera"): glTF camera nodes,
// automatic framing from the world bounds, flag overrides, and the projection matrices.
// Main thread, once per frame.
#include "core/camera.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>

namespace tessera {

double roundTo9Digits(double value) {
    if (!std::isfinite(value)) return value;
    char text[64];
    std::snprintf(text, sizeof text, "%.9g", value);
    return std::strtod(text, nullptr);
}

static glm::dvec3 round9(glm::dvec3 v) {
    return {roundTo9Digits(v.x), roundTo9Digits(v.y), roundTo9Digits(v.z)};
}

// Automatic framing: the contract's formula, eye/target/znear rounded to 9 digits.
static void frameBounds(const scene::Scene& scene, CameraSetup& cam) {
    Bounds b = sceneBounds(scene);
    glm::dvec3 lo(-1.0), hi(1.0);
    if (!b.empty) {
        lo = glm::dvec3(b.min);
        hi = glm::dvec3(b.max);
    }
    const glm::dvec3 c = (lo + hi) * 0.5;
    double r = glm::length(hi - lo) * 0.5;
    if (!(r > 0.0)) r = 1.0;  // a single point: frame a unit sphere around it
    const double half = std::min(cam.yfov / 2.0, std::atan(std::tan(cam.yfov / 2.0) * cam.aspect()));
    const double dist = 1.05 * r / std::sin(half);
    const glm::dvec3 eye = c + dist * glm::normalize(glm::dvec3(0.6, 0.5, 1.0));
    cam.eye = round9(eye);
    cam.target = round9(c);
    cam.up = {0.0, 1.0, 0.0};
    cam.znear = roundTo9Digits(std::max(dist - 1.02 * r, 1e-3 * dist));
    cam.zfar = 0.0;
    cam.projection = scene::Projection::Perspective;
    cam.source = "auto";
}

// The contract lets each flag override only its own value, so an eye moved close with
// --eye keeps the framing's znear, and a scene wholly nearer than it (or wholly beyond
// zfar) renders as background alone: legal, but rarely what was meant, so say so. The box
// is the framing's (every drawn vertex lies in it), so the test has no false alarms.
static void warnIfOutsideDepthRange(const scene::Scene& scene, const CameraSetup& cam,
                                    std::vector<std::string>& warnings) {
    const Bounds b = sceneBounds(scene);
    if (b.empty) return;
    const glm::dvec3 forward = glm::normalize(cam.target - cam.eye);
    double nearest = INFINITY, farthest = -INFINITY;
    for (int corner = 0; corner < 8; ++corner) {
        const glm::dvec3 p((corner & 1 ? b.max : b.min).x, (corner & 2 ? b.max : b.min).y,
                           (corner & 4 ? b.max : b.min).z);
        const double depth = glm::dot(p - cam.eye, forward);
        nearest = std::min(nearest, depth);
        farthest = std::max(farthest, depth);
    }
    char text[256];
    if (farthest < cam.znear) {
        std::snprintf(text, sizeof text,
                      "the whole scene lies nearer than znear %.9g (its farthest point at view depth "
                      "%.9g): nothing is drawn; give a smaller --znear",
                      cam.znear, farthest);
        warnings.push_back(text);
    } else if (!cam.infiniteFar() && nearest > cam.zfar) {
        std::snprintf(text, sizeof text,
                      "the whole scene lies beyond zfar %.9g (its nearest point at view depth %.9g): "
                      "nothing is drawn; give a larger --zfar",
                      cam.zfar, nearest);
        warnings.push_back(text);
    }
}

static void fromGltfCamera(const scene::Camera& c, size_t index, CameraSetup& cam,
                           std::vector<std::string>* warnings) {
    cam.projection = c.projection;
    cam.eye = glm::dvec3(c.world[3]);
    cam.target = cam.eye + glm::normalize(glm::dvec3(c.world * glm::dvec4(0, 0, -1, 0)));
    cam.up = glm::normalize(glm::dvec3(c.world * glm::dvec4(0, 1, 0, 0)));
    cam.yfov = c.yfov;
    cam.ymag = c.ymag;
    cam.znear = c.znear;
    cam.zfar = c.zfar;
    cam.source = "camera " + std::to_string(index) + (c.name.empty() ? "" : " (" + c.name + ")");
    if (warnings && c.aspectRatio > 0.0 && std::abs(c.aspectRatio - cam.aspect()) > 1e-6 * cam.aspect())
        warnings->push_back("camera " + std::to_string(index) + ": aspectRatio " +
                            std::to_string(c.aspectRatio) +
                            " ignored; the image's width/height is used");
}

CameraSetup resolveCamera(const scene::Scene& scene, const CameraFlags& flags, int width,
                          int height, std::vector<std::string>* warnings) {
    CameraSetup cam;
    cam.width = width;
    cam.height = height;
    if (flags.yfovDeg) cam.yfov = *flags.yfovDeg * M_PI / 180.0;  // applies before framing

    if (flags.cameraIndex) {
        const int n = *flags.cameraIndex;
        if (n < 0 || size_t(n) >= scene.cameras.size())
            throw std::invalid_argument("--camera " + std::to_string(n) + ": the scene has " +
                                        std::to_string(scene.cameras.size()) + " camera node(s)");
        fromGltfCamera(scene.cameras[size_t(n)], size_t(n), cam, warnings);
    } else if (!scene.cameras.empty()) {
        fromGltfCamera(scene.cameras[0], 0, cam, warnings);
    } else {
        frameBounds(scene, cam);
    }

    // Flags on top replace single values.
    if (flags.eye) cam.eye = *flags.eye;
    if (flags.target) cam.target = *flags.target;
    if (flags.up) cam.up = *flags.up;
    if (flags.yfovDeg) cam.yfov = *flags.yfovDeg * M_PI / 180.0;
    if (flags.znear) cam.znear = *flags.znear;
    if (flags.zfar) cam.zfar = std::isfinite(*flags.zfar) && *flags.zfar > 0.0 ? *flags.zfar : 0.0;
    if (flags.orthographic) cam.projection = scene::Projection::Orthographic;
    if (flags.ymag) cam.ymag = *flags.ymag;
    if (flags.lineWidth) cam.lineWidth = *flags.lineWidth;
    if (flags.any() && !flags.cameraIndex) cam.source = cam.source == "auto" ? "flags+auto" : "flags";

    const glm::dvec3 fwd = cam.target - cam.eye;
    if (!(glm::length(fwd) > 0.0) || !std::isfinite(glm::length(fwd)))
        throw std::invalid_argument("camera: eye and target must differ and be finite");
    if (!(glm::length(glm::cross(fwd, cam.up)) > 1e-12 * glm::length(fwd) * glm::length(cam.up)))
        throw std::invalid_argument("camera: up must not be parallel to the view direction");
    if (!(cam.znear > 0.0) || !std::isfinite(cam.znear))
        throw std::invalid_argument("camera: znear must be a positive finite number");
    if (!cam.infiniteFar() && !(cam.zfar > cam.znear))
        throw std::invalid_argument("camera: zfar must be greater than znear");
    if (cam.projection == scene::Projection::Perspective && !(cam.yfov > 0.0 && cam.yfov < M_PI))
        throw std::invalid_argument("camera: yfov must lie strictly between 0 and 180 degrees");
    if (cam.projection == scene::Projection::Orthographic && !(cam.ymag > 0.0))
        throw std::invalid_argument("camera: ymag must be positive");
    if (!(cam.lineWidth > 0.0 && cam.lineWidth <= 1024.0))
        throw std::invalid_argument("camera: the line width must be in (0, 1024] pixels");
    if (warnings) warnIfOutsideDepthRange(scene, cam, *warnings);
    return cam;
}

std::string cameraToFlags(const CameraSetup& c) {
    char text[512];
    std::snprintf(text, sizeof text,
                  "--eye %.9g,%.9g,%.9g --target %.9g,%.9g,%.9g --up %.9g,%.9g,%.9g "
                  "--yfov %.9g --znear %.9g",
                  c.eye.x, c.eye.y, c.eye.z, c.target.x, c.target.y, c.target.z, c.up.x, c.up.y,
                  c.up.z, c.yfov * 180.0 / M_PI, c.znear);
    std::string s = text;
    if (!c.infiniteFar()) {
        std::snprintf(text, sizeof text, " --zfar %.9g", c.zfar);
        s += text;
    }
    if (c.projection == scene::Projection::Orthographic) {
        std::snprintf(text, sizeof text, " --ortho --ymag %.9g", c.ymag);
        s += text;
    }
    return s;
}

CameraMatrices cameraMatrices(const CameraSetup& c) {
    CameraMatrices m;
    m.worldToView = glm::lookAtRH(c.eye, c.target, c.up);
    m.forward = glm::normalize(c.target - c.eye);
    m.right = glm::normalize(glm::cross(m.forward, c.up));
    m.upOrtho = glm::cross(m.right, m.forward);
    if (c.projection == scene::Projection::Perspective) {
        const double t = std::tan(c.yfov / 2.0);
        m.scaleX = 1.0 / (c.aspect() * t);
        m.scaleY = 1.0 / t;
    } else {
        m.scaleX = 1.0 / (c.ymag * c.aspect());
        m.scaleY = 1.0 / c.ymag;
    }
    // Rows of viewToClip (glm is column-major: m[col][row]).
    glm::dmat4 p(0.0);
    p[0][0] = m.scaleX;
    p[1][1] = m.scaleY;
    p[2][2] = -1.0;  // z_clip = Z = -z_view
    if (c.projection == scene::Projection::Perspective) {
        p[2][3] = -1.0;  // w = -z_view
    } else {
        p[3][3] = 1.0;   // w = 1
    }
    m.viewToClip = p;
    m.worldToClip = p * m.worldToView;
    return m;
}

}  // namespace tessera
