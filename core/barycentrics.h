// SPDX-License-Identifier: Apache-2.0
//
// barycentrics.h — the one shared function that turns (triangle, pixel centre) into
// perspective-correct barycentrics (u, v), Embree's convention:
// P = (1 - u - v) V0 + u V1 + v V2 (conventions.md "Triangles"). Raster shading and the
// Embree reference both call it with the same float clip-space vertices, so an agreeing
// pixel gets bit-identical attributes and colour. Pure function; any thread.
#pragma once

#include <glm/glm.hpp>

namespace tessera {

/// Barycentrics at the point of the triangle's plane that projects to `ndc`, from the
/// UNSNAPPED clip-space vertices (x, y, Z, w). Clip space is a linear image of object
/// space, so with P = sum b_i c_i the conditions x/w = ndc.x and y/w = ndc.y are two linear
/// equations in (u, v): solved in double by Cramer's rule. This is exact perspective
/// correction for perspective and orthographic cameras alike, and needs no clipping (a
/// vertex behind the eye has w < 0 and still contributes correctly). The result is clamped
/// to the triangle (u, v >= 0, u + v <= 1): pixel centres on an edge can sit a rounding
/// error outside, and a sliver must not extrapolate attributes without bound.
glm::dvec2 barycentricsAt(const glm::vec4& c0, const glm::vec4& c1, const glm::vec4& c2,
                          const glm::dvec2& ndc);

/// The unclamped solution, for cross-checks against a ray caster's own (u, v).
/// Returns false when the triangle is seen edge-on (singular system).
bool solveBarycentrics(const glm::vec4& c0, const glm::vec4& c1, const glm::vec4& c2,
                       const glm::dvec2& ndc, glm::dvec2& uv);

}  // namespace tessera
