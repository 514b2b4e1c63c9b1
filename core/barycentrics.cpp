// SPDX-License-Identifier: Apache-2.0
//
// barycentrics.cpp — the shared perspective-correct barycentric function (barycentrics.h).
#include "core/barycentrics.h"

#include <algorithm>
#include <cmath>

namespace tessera {

bool solveBarycentrics(const glm::vec4& c0, const glm::vec4& c1, const glm::vec4& c2,
                       const glm::dvec2& ndc, glm::dvec2& uv) {
    // a_i = x_i - ndc.x w_i and c_i = y_i - ndc.y w_i vanish, weighted by b_i, at the point.
    const double a0 = double(c0.x) - ndc.x * double(c0.w);
    const double a1 = double(c1.x) - ndc.x * double(c1.w);
    const double a2 = double(c2.x) - ndc.x * double(c2.w);
    const double d0 = double(c0.y) - ndc.y * double(c0.w);
    const double d1 = double(c1.y) - ndc.y * double(c1.w);
    const double d2 = double(c2.y) - ndc.y * double(c2.w);
    // u (a1 - a0) + v (a2 - a0) = -a0 ;  u (d1 - d0) + v (d2 - d0) = -d0
    const double m00 = a1 - a0, m01 = a2 - a0, m10 = d1 - d0, m11 = d2 - d0;
    const double det = m00 * m11 - m01 * m10;
    if (det == 0.0 || !std::isfinite(det)) return false;
    uv.x = (-a0 * m11 + d0 * m01) / det;
    uv.y = (-d0 * m00 + a0 * m10) / det;
    return std::isfinite(uv.x) && std::isfinite(uv.y);
}

glm::dvec2 barycentricsAt(const glm::vec4& c0, const glm::vec4& c1, const glm::vec4& c2,
                          const glm::dvec2& ndc) {
    glm::dvec2 uv;
    if (!solveBarycentrics(c0, c1, c2, ndc, uv)) return {1.0 / 3.0, 1.0 / 3.0};
    uv.x = std::max(uv.x, 0.0);
    uv.y = std::max(uv.y, 0.0);
    const double s = uv.x + uv.y;
    if (s > 1.0) uv /= s;
    return uv;
}

}  // namespace tessera
