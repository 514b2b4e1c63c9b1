// SPDX-License-Identifier: Apache-2.0
//
// shade_support.h — test helper: a plane z = 0 facing +Z under one point light, seen from
// above so that it fills the view, with the lecture notes' terms at any point of it in
// double (the shading tests' analytic answer).
#pragma once

#include <algorithm>
#include <cmath>

#include <glm/glm.hpp>

#include "core/camera.h"
#include "scene/procedural.h"
#include "scene/scene.h"
#include "support/camera_support.h"

namespace tessera::test {

struct LitPlane {
    scene::Scene s;
    scene::Primitive quad = scene::makeGrid(1, 1);  // two triangles spanning [-2, 2]^2, normals +Z
    scene::Light light;
    CameraSetup cam;
    // base (0.6, 0.3, 0.2), metallic 0.25, roughness 0.5 (h = 30), emissive (0.01, 0.02, 0.03)
    const glm::dvec3 base{0.6, 0.3, 0.2}, emitted{0.01, 0.02, 0.03}, radiance{3.0, 2.7, 2.4};
    const double metallic = 0.25, exponent = 2.0 / std::pow(0.5 * 0.5, 2) - 2.0;

    LitPlane() {
        for (glm::vec3& p : quad.positions) p = p * 4.0f - glm::vec3(2.0f, 2.0f, 0.0f);
        scene::Material mat;
        mat.baseColorFactor = {0.6f, 0.3f, 0.2f, 1.0f};
        mat.metallicFactor = 0.25f;
        mat.roughnessFactor = 0.5f;
        mat.emissiveFactor = {0.01f, 0.02f, 0.03f};
        s.materials.push_back(mat);
        quad.material = 0;
        scene::addMesh(s, quad);
        light.type = scene::LightType::Point;
        light.color = {1.0f, 0.9f, 0.8f};
        light.intensity = 3.0f;
        light.positionWorld = {0.3, -0.2, 1.0};
        s.lights.push_back(light);
        cam = lookingAt({0.1, 0.2, 3.0}, {0.1, 0.2, 0.0}, 64, 48, 0.5, 50.0 * M_PI / 180.0);
    }
    /// The point of the plane seen through pixel (x, y)'s centre.
    glm::dvec3 hitAt(int x, int y) const {
        const CameraMatrices m = cameraMatrices(cam);
        const glm::dvec2 ndc = pixelCentreNdc(x, y, cam.width, cam.height);
        const glm::dvec3 dir = m.forward + m.right * (ndc.x / m.scaleX) + m.upOrtho * (ndc.y / m.scaleY);
        return cam.eye + dir * (-cam.eye.z / dir.z);
    }
    /// The diffuse term at point p of the plane, in double.
    glm::dvec3 diffuse(const glm::dvec3& p) const {
        const glm::dvec3 toL = light.positionWorld - p;
        const double d = glm::length(toL);
        return radiance / (d * d) * base * (1.0 - metallic) * std::max(0.0, toL.z / d);
    }
    /// Emitted + ambient + diffuse + specular at point p of the plane, in double.
    glm::dvec3 blinnPhong(const glm::dvec3& p) const {
        const glm::dvec3 toL = light.positionWorld - p;
        const double d = glm::length(toL);
        const glm::dvec3 l = toL / d, e = glm::normalize(cam.eye - p), b = (l + e) / 2.0;
        const glm::dvec3 rs = glm::mix(glm::dvec3(0.04), base, metallic);
        glm::dvec3 c = 0.05 * base + emitted + diffuse(p);
        if (l.z > 0) c += radiance / (d * d) * rs * std::pow(std::max(0.0, b.z / glm::length(b)), exponent);
        return c;
    }
};

}  // namespace tessera::test
