// SPDX-License-Identifier: Apache-2.0
//
// camera.h — resolves the contract's camera (flags, glTF camera node, automatic framing)
// into one CameraSetup, and turns it into the matrices and pixel rays every backend uses.
// Main thread, once per frame. See conventions.md "Camera" and "Pixels".
#pragma once

#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "scene/bounds.h"
#include "scene/scene.h"

namespace tessera {

/// Camera flags as given on the command line; each one overrides only its own value.
struct CameraFlags {
    std::optional<glm::dvec3> eye, target, up;
    std::optional<double> yfovDeg, znear, zfar;  // zfar <= 0 or inf: infinite
    std::optional<int> cameraIndex;              // --camera N
    bool orthographic = false;                   // --ortho (uses --ymag)
    std::optional<double> ymag;
    std::optional<double> lineWidth;             // --line-width PX (not a camera change)
    bool any() const {
        return eye || target || up || yfovDeg || znear || zfar || cameraIndex || orthographic || ymag;
    }
};

/// The resolved camera. Directions are world space, double precision.
struct CameraSetup {
    scene::Projection projection = scene::Projection::Perspective;
    glm::dvec3 eye{0.0}, target{0.0, 0.0, -1.0}, up{0.0, 1.0, 0.0};
    double yfov = 0.785398163397448;  // radians
    double ymag = 1.0;                // orthographic half height (xmag = ymag * W / H)
    double znear = 0.1;
    double zfar = 0.0;                // 0 = infinite
    int width = 1920, height = 1080;
    double lineWidth = 1.0;           // pixels: the width of line primitives' quads (scene.h)
    std::string source;               // "flags", "camera N (name)", "auto"

    bool infiniteFar() const { return !(zfar > 0.0) || std::isinf(zfar); }
    double aspect() const { return double(width) / double(height); }
};

/// The box automatic framing uses (scene/bounds.h).
using scene::Bounds;
using scene::sceneBounds;

/// Applies the contract: --camera N, else the first camera node, else automatic framing,
/// then the flags on top. Throws std::invalid_argument for a bad --camera index or a
/// degenerate camera (eye == target, up parallel to the view direction, znear <= 0).
/// `warnings` receives e.g. the aspect-ratio notice.
CameraSetup resolveCamera(const scene::Scene& scene, const CameraFlags& flags, int width,
                          int height, std::vector<std::string>* warnings = nullptr);

/// The camera as flags with 9 significant digits, so that another tool (or run) can be
/// given exactly the same camera.
std::string cameraToFlags(const CameraSetup& camera);

/// Rounds to 9 significant digits (the contract's framing and printing precision).
double roundTo9Digits(double value);

/// World -> view matrix and the projection this project uses. Our clip space keeps
/// glTF's x, y and w but puts the view depth Z (distance along the forward axis) in z:
/// clip = (x_proj, y_proj, Z, w) with w = Z (perspective) or 1 (orthographic). Near and far
/// clipping are then the affine planes Z >= znear and Z <= zfar, and the EXR's Z channel
/// interpolates exactly.
struct CameraMatrices {
    glm::dmat4 worldToView{1.0};
    glm::dmat4 viewToClip{1.0};
    glm::dmat4 worldToClip{1.0};
    glm::dvec3 forward{0.0, 0.0, -1.0}, right{1.0, 0.0, 0.0}, upOrtho{0.0, 1.0, 0.0};
    double scaleX = 1.0, scaleY = 1.0;  // view x,y -> ndc at w = 1 (1/(aspect tan), 1/tan or 1/mag)
};
CameraMatrices cameraMatrices(const CameraSetup& camera);

/// Normalised device coordinates of the centre of pixel (x, y): the contract's pixel
/// centre (x + 0.5, y + 0.5) with y down, in double. Shared by raster shading and rays.
inline glm::dvec2 pixelCentreNdc(int x, int y, int width, int height) {
    return {(double(x) + 0.5) / double(width) * 2.0 - 1.0,
            1.0 - (double(y) + 0.5) / double(height) * 2.0};
}

}  // namespace tessera
