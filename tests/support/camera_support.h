// SPDX-License-Identifier: Apache-2.0
//
// camera_support.h — test helper: a perspective camera looking from one point at another.
#pragma once

#include <cmath>

#include <glm/glm.hpp>

#include "core/camera.h"

namespace tessera::test {

/// A perspective camera at `eye` looking at `target`, yfov 0.8 rad unless given, +Y up (+X
/// where the view is almost vertical).
inline CameraSetup lookingAt(glm::dvec3 eye, glm::dvec3 target, int w, int h, double znear = 0.01,
                             double yfov = 0.8) {
    CameraSetup c;
    c.eye = eye;
    c.target = target;
    c.up = std::fabs(glm::normalize(target - eye).y) > 0.99 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0);
    c.yfov = yfov;
    c.znear = znear;
    c.width = w;
    c.height = h;
    return c;
}

}  // namespace tessera::test
