// SPDX-License-Identifier: Apache-2.0
//
// blinn_phong.h — the lecture notes' lighting model exactly as conventions.md "Shading"
// states it: per light, specular + diffuse; once per pixel, ambient + emitted. No energy
// normalisation, no clamping. Called by shade (stage 6) for every backend; pure functions.
#pragma once

#include <cmath>

#include <glm/glm.hpp>

#include "scene/material.h"

namespace tessera {

inline constexpr float kAmbientLight = 0.05f;  // the scene ambient l_ambient (white)

/// One light's specular + diffuse at a point. `n`, `toLight`, `toEye` need not be unit
/// length (the model normalises them); `radiance` is l_diffuse = l_specular.
/// Specular only where n.l > 0 and |b| > 0, with b = (l + e) / 2 of the unit vectors.
inline glm::vec3 blinnPhongLight(const glm::vec3& n, const glm::vec3& toLight,
                                 const glm::vec3& toEye, const glm::vec3& radiance,
                                 const scene::SurfaceReflectance& r) {
    const float nLen = glm::length(n), lLen = glm::length(toLight), eLen = glm::length(toEye);
    if (!(nLen > 0.0f) || !(lLen > 0.0f)) return glm::vec3(0.0f);
    const glm::vec3 l = toLight / lLen;
    const float nDotL = glm::dot(n, l);
    const float cosIncidence = nDotL / nLen;
    glm::vec3 result = radiance * r.diffuse * std::max(0.0f, cosIncidence);
    if (nDotL > 0.0f && eLen > 0.0f) {
        const glm::vec3 b = (l + toEye / eLen) / 2.0f;
        const float bLen = glm::length(b);
        if (bLen > 0.0f) {
            const float cosHalf = std::max(0.0f, glm::dot(n, b) / (nLen * bLen));
            result += radiance * r.specular * std::pow(cosHalf, r.exponent);
        }
    }
    return result;
}

/// The diffuse term of blinnPhongLight alone (the lecture notes' "Lambertian" debug view):
/// l_diffuse r_diffuse cos(theta_i), the same operations in the same order.
inline glm::vec3 lambertLight(const glm::vec3& n, const glm::vec3& toLight, const glm::vec3& radiance,
                              const scene::SurfaceReflectance& r) {
    const float nLen = glm::length(n), lLen = glm::length(toLight);
    if (!(nLen > 0.0f) || !(lLen > 0.0f)) return glm::vec3(0.0f);
    const float cosIncidence = glm::dot(n, toLight / lLen) / nLen;
    return radiance * r.diffuse * std::max(0.0f, cosIncidence);
}

/// The once-per-pixel terms: l_ambient * r_ambient + l_emitted.
inline glm::vec3 ambientAndEmitted(const scene::SurfaceReflectance& r) {
    return kAmbientLight * r.ambient + r.emitted;
}

}  // namespace tessera
