// SPDX-License-Identifier: Apache-2.0
//
// procedural.cpp — built-in scenes (procedural.h). Deterministic: no global random state.
#include "scene/procedural.h"

#include <cmath>
#include <cstdint>
#include <stdexcept>

#include <glm/gtc/matrix_transform.hpp>

namespace tessera::scene {

uint32_t addMesh(Scene& scene, Primitive primitive, const glm::dmat4& world) {
    scene.primitives.push_back(std::move(primitive));
    Draw d;
    d.instId = scene.instanceCount++;
    d.primitive = uint32_t(scene.primitives.size() - 1);
    d.world = world;
    d.mirrored = glm::determinant(glm::dmat3(world)) < 0.0;
    scene.draws.push_back(d);
    return d.instId;
}

Primitive makeSphere(int rings, int segments) {
    Primitive p;
    for (int r = 0; r <= rings; ++r) {
        const double theta = M_PI * r / rings;
        for (int s = 0; s <= segments; ++s) {
            const double phi = 2.0 * M_PI * s / segments;
            const glm::vec3 n(float(std::sin(theta) * std::cos(phi)), float(std::cos(theta)),
                              float(-std::sin(theta) * std::sin(phi)));
            p.positions.push_back(n);
            p.normals.push_back(n);
            p.uv0.push_back({float(s) / segments, float(r) / rings});
        }
    }
    const uint32_t row = uint32_t(segments + 1);
    for (int r = 0; r < rings; ++r)
        for (int s = 0; s < segments; ++s) {
            const uint32_t a = uint32_t(r) * row + uint32_t(s), b = a + row;
            // Counter-clockwise seen from outside.
            p.indices.insert(p.indices.end(), {a, b, a + 1, a + 1, b, b + 1});
        }
    return p;
}

Primitive makeCube() {
    Primitive p;
    const glm::vec3 axes[6] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
    for (const glm::vec3& n : axes) {
        // Two tangents with u x v = n, so (c - u - v, c + u - v, c + u + v) is CCW outside.
        const glm::vec3 u = std::abs(n.y) > 0.5f ? glm::vec3(1, 0, 0) * n.y : glm::vec3(-n.z, 0, n.x);
        const glm::vec3 v = glm::cross(n, u);
        const glm::vec3 c = n * 0.5f;
        const uint32_t base = uint32_t(p.positions.size());
        for (const glm::vec2 q : {glm::vec2(-1, -1), glm::vec2(1, -1), glm::vec2(1, 1), glm::vec2(-1, 1)}) {
            p.positions.push_back(c + 0.5f * (q.x * u + q.y * v));
            p.normals.push_back(n);
        }
        p.indices.insert(p.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
    }
    return p;
}

Primitive makeGrid(int nx, int ny, float jitter, uint32_t seed) {
    Primitive p;
    uint32_t state = seed * 747796405u + 2891336453u;
    auto rnd = [&]() {  // PCG-style hash, in [-0.5, 0.5)
        state = state * 747796405u + 2891336453u;
        uint32_t w = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
        return float((w >> 22u) ^ w) / 4294967296.0f - 0.5f;
    };
    for (int y = 0; y <= ny; ++y)
        for (int x = 0; x <= nx; ++x) {
            float fx = float(x), fy = float(y);
            if (x > 0 && x < nx) fx += jitter * rnd();
            if (y > 0 && y < ny) fy += jitter * rnd();
            p.positions.push_back({fx / nx, fy / ny, 0.0f});
            p.normals.push_back({0, 0, 1});
        }
    const uint32_t row = uint32_t(nx + 1);
    for (int y = 0; y < ny; ++y)
        for (int x = 0; x < nx; ++x) {
            const uint32_t a = uint32_t(y) * row + uint32_t(x), b = a + row;
            p.indices.insert(p.indices.end(), {a, a + 1, b + 1, a, b + 1, b});
        }
    return p;
}

Primitive makeFan(int count) {
    Primitive p;
    p.positions.push_back({0, 0, 0});
    p.normals.push_back({0, 0, 1});
    for (int i = 0; i <= count; ++i) {
        const double a = 2.0 * M_PI * i / count;
        p.positions.push_back({float(std::cos(a)), float(std::sin(a)), 0.0f});
        p.normals.push_back({0, 0, 1});
    }
    for (int i = 0; i < count; ++i)
        p.indices.insert(p.indices.end(), {0u, uint32_t(i + 1), uint32_t(i == count - 1 ? 1 : i + 2)});
    return p;
}

Primitive makeHeightField(int nx, int ny) {
    Primitive p = makeGrid(nx, ny);
    for (glm::vec3& v : p.positions) {
        const float x = v.x * 2.0f - 1.0f, z = 1.0f - v.y * 2.0f;
        const float h = 0.15f * std::sin(5.0f * x) * std::cos(4.0f * z) + 0.05f * std::sin(17.0f * x * z);
        v = {x, h, z};
    }
    // Normals by central differences of the analytic height.
    for (size_t i = 0; i < p.positions.size(); ++i) {
        const float x = p.positions[i].x, z = p.positions[i].z;
        const float dhdx = 0.75f * std::cos(5.0f * x) * std::cos(4.0f * z) + 0.85f * z * std::cos(17.0f * x * z);
        const float dhdz = -0.6f * std::sin(5.0f * x) * std::sin(4.0f * z) + 0.85f * x * std::cos(17.0f * x * z);
        p.normals[i] = glm::normalize(glm::vec3(-dhdx, 1.0f, -dhdz));
    }
    // The grid was CCW seen from +Z; after mapping (x, y) -> (x, z = -y) it is CCW from +Y.
    return p;
}

Scene makeDemoScene() {
    Scene s;
    s.sourcePath = "builtin:demo";
    auto material = [&](glm::vec4 base, float metallic, float roughness, glm::vec3 emissive = glm::vec3(0)) {
        Material m;
        m.baseColorFactor = base;
        m.metallicFactor = metallic;
        m.roughnessFactor = roughness;
        m.emissiveFactor = emissive;
        s.materials.push_back(m);
        return int32_t(s.materials.size() - 1);
    };
    Primitive floor = makeGrid(16, 16);
    for (glm::vec3& v : floor.positions) v = {v.x * 8.0f - 4.0f, 0.0f, 4.0f - v.y * 8.0f};
    for (glm::vec3& n : floor.normals) n = {0, 1, 0};
    floor.material = material({0.45f, 0.45f, 0.42f, 1}, 0.0f, 0.9f);
    addMesh(s, floor);

    const struct { glm::vec3 at; float r; glm::vec4 base; float metal, rough; } balls[] = {
        {{-1.6f, 0.7f, 0.0f}, 0.7f, {0.9f, 0.2f, 0.15f, 1}, 0.0f, 0.35f},
        {{0.0f, 0.7f, -0.6f}, 0.7f, {0.95f, 0.8f, 0.4f, 1}, 1.0f, 0.25f},
        {{1.6f, 0.7f, 0.0f}, 0.7f, {0.2f, 0.4f, 0.9f, 1}, 0.0f, 0.6f},
    };
    for (const auto& b : balls) {
        Primitive sphere = makeSphere(48, 96);
        sphere.material = material(b.base, b.metal, b.rough);
        addMesh(s, sphere, glm::scale(glm::translate(glm::dmat4(1.0), glm::dvec3(b.at)), glm::dvec3(b.r)));
    }
    Primitive cube = makeCube();
    cube.material = material({0.3f, 0.85f, 0.35f, 1}, 0.0f, 0.5f, {0.0f, 0.08f, 0.0f});
    glm::dmat4 cw = glm::translate(glm::dmat4(1.0), glm::dvec3(0.2, 0.35, 1.3));
    cw = glm::rotate(cw, 0.6, glm::dvec3(0, 1, 0));
    addMesh(s, cube, glm::scale(cw, glm::dvec3(0.7)));

    Light sun;
    sun.type = LightType::Directional;
    sun.color = {1.0f, 0.96f, 0.9f};
    sun.intensity = 0.9f;
    sun.directionWorld = glm::normalize(glm::dvec3(-0.4, -1.0, -0.5));
    s.lights.push_back(sun);
    Light point;
    point.type = LightType::Point;
    point.color = {0.6f, 0.7f, 1.0f};
    point.intensity = 4.0f;
    point.positionWorld = {2.5, 2.0, 2.0};
    s.lights.push_back(point);
    Light spot;
    spot.type = LightType::Spot;
    spot.color = {1.0f, 0.8f, 0.5f};
    spot.intensity = 12.0f;
    spot.positionWorld = {-2.0, 3.0, 2.0};
    spot.directionWorld = glm::normalize(glm::dvec3(2.0, -3.0, -2.0));
    spot.innerConeAngle = 0.25f;
    spot.outerConeAngle = 0.45f;
    s.lights.push_back(spot);

    Camera cam;
    cam.name = "demo";
    cam.yfov = 40.0 * M_PI / 180.0;
    cam.znear = 0.1;
    const glm::dvec3 eye(0.0, 3.2, 7.5), target(0.0, 0.4, 0.0);
    cam.world = glm::inverse(glm::lookAtRH(eye, target, glm::dvec3(0, 1, 0)));
    s.cameras.push_back(cam);
    return s;
}

Scene makeAxesScene() {
    Scene s;
    s.sourcePath = "builtin:axes";
    Primitive ends;
    ends.positions = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    ends.colors = {{1, 1, 1, 1}, {1, 0, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 1}};
    Material unlit;  // lines show their base colour times COLOR_0
    unlit.baseColorFactor = {1, 1, 1, 1};
    s.materials.push_back(unlit);
    ends.material = 0;
    addMesh(s, makeLineQuads(ends, {{0, 1}, {0, 2}, {0, 3}}));
    addMesh(s, makeCube(), glm::translate(glm::dmat4(1.0), glm::dvec3(0.8, 0.25, -0.6)) * glm::scale(glm::dmat4(1.0), glm::dvec3(0.5)));
    // Its own camera: the contract's framing would see the cube alone (its box leaves the
    // line primitives out).
    Camera view;
    view.name = "axes";
    view.znear = 0.05;
    view.world = glm::inverse(glm::lookAt(glm::dvec3(2.2, 1.7, 2.9), glm::dvec3(0.45, 0.45, 0.45), glm::dvec3(0, 1, 0)));
    s.cameras.push_back(view);
    return s;
}

Scene makeBuiltinScene(const std::string& name) {
    auto count = [&](const std::string& prefix) -> long {
        if (name.rfind(prefix, 0) != 0) return -1;
        try {
            const long n = std::stol(name.substr(prefix.size()));
            if (n > 0 && n <= 100000000) return n;
        } catch (...) {
        }
        throw std::invalid_argument("builtin:" + name + ": expected a positive count after '" + prefix + "'");
    };
    Scene s;
    s.sourcePath = "builtin:" + name;
    long n;
    if (name == "demo") return makeDemoScene();
    if (name == "axes") return makeAxesScene();
    if (name == "cube") {
        addMesh(s, makeCube());
    } else if ((n = count("sphere:")) > 0) {
        const int rings = std::max(2, int(std::sqrt(double(n) / 4.0)));
        addMesh(s, makeSphere(rings, std::max(3, int(n / (2 * rings)))));
    } else if ((n = count("heightfield:")) > 0) {
        const int side = std::max(1, int(std::sqrt(double(n) / 2.0)));
        addMesh(s, makeHeightField(side, side));
    } else if ((n = count("fan:")) > 0) {
        addMesh(s, makeFan(int(n)));
    } else if ((n = count("grid:")) > 0) {
        const int side = std::max(1, int(std::sqrt(double(n) / 2.0)));
        addMesh(s, makeGrid(side, side, 0.5f));
    } else {
        throw std::invalid_argument("unknown builtin scene '" + name +
                                    "' (demo, axes, cube, sphere:N, heightfield:N, fan:N, grid:N)");
    }
    return s;
}

}  // namespace tessera::scene
