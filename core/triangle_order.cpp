// SPDX-License-Identifier: Apache-2.0
//
// triangle_order.cpp — the spatial triangle order of triangle_order.h.
#include "core/triangle_order.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/scheduler.h"

namespace tessera {

namespace {

// The low 21 bits of v, spread to every third bit (bit i to bit 3i).
uint64_t spreadBits3(uint64_t v) {
    v &= 0x1fffff;
    v = (v | v << 32) & 0x1f00000000ffffull;
    v = (v | v << 16) & 0x1f0000ff0000ffull;
    v = (v | v << 8) & 0x100f00f00f00f00full;
    v = (v | v << 4) & 0x10c30c30c30c30c3ull;
    v = (v | v << 2) & 0x1249249249249249ull;
    return v;
}

// t in [0, 1] (or NaN) as a 21-bit cell index; NaN and out-of-range values clamp.
uint64_t cellOf(double t) {
    constexpr double kCells = double((1u << 21) - 1);
    if (!(t > 0.0)) return 0;
    return t >= 1.0 ? uint64_t(kCells) : uint64_t(t * kCells);
}

}  // namespace

TriangleOrder spatialOrderOf(const scene::Primitive& prim) {
    TriangleOrder order;
    const uint32_t n = prim.triangleCount();
    if (n <= kMinOrderedTriangles) return order;
    glm::dvec3 lo(INFINITY), hi(-INFINITY);
    for (const glm::vec3& p : prim.positions)
        if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) {
            lo = glm::min(lo, glm::dvec3(p));
            hi = glm::max(hi, glm::dvec3(p));
        }
    // One scale for all three axes: cells are cubes, so patches are compact in space.
    const double extent = std::max({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    const double scale = extent > 0.0 && std::isfinite(extent) ? 1.0 / extent : 0.0;
    const size_t vertexCount = prim.positions.size();
    std::vector<std::pair<uint64_t, uint32_t>> keys(n);
    parallelFor(size_t(0), (size_t(n) + 4095) / 4096, [&](size_t block) {
        const uint32_t end = uint32_t(std::min<size_t>(n, (block + 1) * 4096));
        for (uint32_t t = uint32_t(block * 4096); t < end; ++t) {
            glm::dvec3 c(0.0);
            for (int k = 0; k < 3; ++k) {
                const uint32_t v = prim.indices[size_t(t) * 3 + size_t(k)];
                // An index out of range (the loader refuses those) sorts as the low corner.
                c += v < vertexCount ? glm::dvec3(prim.positions[v]) : lo;
            }
            const glm::dvec3 u = (c / 3.0 - lo) * scale;
            keys[t] = {spreadBits3(cellOf(u.x)) | spreadBits3(cellOf(u.y)) << 1 | spreadBits3(cellOf(u.z)) << 2, t};
        }
    });
    // Pairs: ties by primId, so the order is one for any schedule. One thread (scheduler.h
    // is core's only parallelism): about 0.1 s for the dragon's 871k, once per scene.
    std::sort(keys.begin(), keys.end());
    order.primIdOf.resize(n);
    order.indices.resize(size_t(n) * 3);
    for (uint32_t i = 0; i < n; ++i) {
        const uint32_t t = keys[i].second;
        order.primIdOf[i] = t;
        for (int k = 0; k < 3; ++k) order.indices[size_t(i) * 3 + size_t(k)] = prim.indices[size_t(t) * 3 + size_t(k)];
    }
    return order;
}

double runSpread(const scene::Primitive& prim, const uint32_t* indices) {
    const uint32_t n = prim.triangleCount();
    const size_t runs = (size_t(n) + kMinOrderedTriangles - 1) / kMinOrderedTriangles;
    if (runs == 0) return 0.0;
    std::vector<double> diagonal(runs, 0.0);
    parallelFor(size_t(0), runs, [&](size_t r) {
        glm::dvec3 lo(INFINITY), hi(-INFINITY);
        const uint32_t end = std::min<uint32_t>(n, uint32_t(r + 1) * kMinOrderedTriangles);
        for (uint32_t t = uint32_t(r) * kMinOrderedTriangles; t < end; ++t)
            for (int k = 0; k < 3; ++k) {
                const uint32_t v = indices[size_t(t) * 3 + size_t(k)];
                if (v >= prim.positions.size()) continue;
                const glm::dvec3 p(prim.positions[v]);
                if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
                lo = glm::min(lo, p);
                hi = glm::max(hi, p);
            }
        if (lo.x <= hi.x) diagonal[r] = glm::length(hi - lo);
    });
    double sum = 0.0;  // in run order: one answer for any schedule
    for (const double d : diagonal) sum += d;
    return sum / double(runs);
}

TriangleOrders spatialOrders(const scene::Scene& scene, bool always) {
    TriangleOrders orders;
    orders.perPrimitive.resize(scene.primitives.size());
    // Primitives one after another, each sorted on the pool (one big mesh is the common case).
    for (size_t p = 0; p < scene.primitives.size(); ++p) {
        const scene::Primitive& prim = scene.primitives[p];
        if (prim.lineSegments) continue;  // kept in segment order: primId 2k, 2k + 1 is segment k
        TriangleOrder order = spatialOrderOf(prim);
        if (order.empty()) continue;
        if (!always) {
            const double stored = runSpread(prim, prim.indices.data()), curve = runSpread(prim, order.indices.data());
            if (!(stored >= kMinSpreadGain * curve)) continue;
        }
        orders.perPrimitive[p] = std::move(order);
    }
    return orders;
}

namespace {

// a[newOf[v]] = old a[v] for every vertex v; an empty array (no such attribute) stays so.
template <class T>
void permuteVertices(std::vector<T>& a, const std::vector<uint32_t>& newOf) {
    if (a.empty()) return;
    std::vector<T> moved(a.size());
    for (size_t v = 0; v < a.size(); ++v) moved[newOf[v]] = a[v];
    a = std::move(moved);
}

}  // namespace

void orderVerticesAlongWalks(scene::Scene& scene) {
    const TriangleOrders orders = spatialOrders(scene);
    for (size_t p = 0; p < scene.primitives.size(); ++p) {
        const TriangleOrder* order = orders.of(p);
        if (!order) continue;
        scene::Primitive& prim = scene.primitives[p];
        const size_t n = prim.positions.size();
        const auto perVertex = [&](size_t size) { return size == 0 || size == n; };
        if (n >= size_t(UINT32_MAX) || !perVertex(prim.normals.size()) || !perVertex(prim.uv0.size()) ||
            !perVertex(prim.uv1.size()) || !perVertex(prim.colors.size()) ||
            !std::all_of(prim.indices.begin(), prim.indices.end(), [&](uint32_t i) { return i < n; }))
            continue;
        constexpr uint32_t kUnseen = UINT32_MAX;
        std::vector<uint32_t> newOf(n, kUnseen);
        uint32_t next = 0;
        for (const uint32_t v : order->indices)
            if (newOf[v] == kUnseen) newOf[v] = next++;
        for (uint32_t& v : newOf)
            if (v == kUnseen) v = next++;
        permuteVertices(prim.positions, newOf);
        permuteVertices(prim.normals, newOf);
        permuteVertices(prim.uv0, newOf);
        permuteVertices(prim.uv1, newOf);
        permuteVertices(prim.colors, newOf);
        for (uint32_t& i : prim.indices) i = newOf[i];
    }
}

}  // namespace tessera
