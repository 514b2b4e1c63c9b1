// SPDX-License-Identifier: Apache-2.0
//
// shading_extremes_test.cpp — stage 6 at its extremes (issue #4): Blinn-Phong exponents 1
// and 10000, grazing light and grazing view, point and spot lights at zero distance,
// intensities from 1e6 up to float's limit, zero, NaN, infinite, tiny and huge vertex
// normals, and back-facing normals on double-sided faces. A lit plane is rendered end to
// end (with the N and albedo layers) and compared with the contract's formulas evaluated
// in double from an exact ray-plane hit; every output is scanned: no NaN or infinity in
// R, G, B, A, N or albedo, Z finite where covered and +inf on background.
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include <glm/gtc/matrix_transform.hpp>
#include <gtest/gtest.h>

#include "core/renderer.h"
#include "core/shade.h"
#include "scene/material.h"
#include "scene/procedural.h"

namespace tessera {
namespace {

constexpr int kW = 320, kH = 240;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

// The quad [-1, 1]^2 on z = 0, counter-clockwise seen from +Z, normals +Z.
scene::Primitive quad(glm::vec3 normal = {0.0f, 0.0f, 1.0f}) {
    scene::Primitive p;
    p.positions = {{-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}};
    p.normals.assign(4, normal);
    p.indices = {0, 1, 2, 0, 2, 3};
    return p;
}

scene::Material material(float roughness, bool doubleSided = false) {
    scene::Material m;
    m.baseColorFactor = {0.8f, 0.6f, 0.4f, 1.0f};
    m.metallicFactor = 0.3f;
    m.roughnessFactor = roughness;
    m.doubleSided = doubleSided;
    return m;
}

scene::Scene planeScene(const scene::Material& m, std::vector<scene::Light> lights,
                        scene::Primitive p = quad()) {
    scene::Scene s;
    s.sourcePath = "builtin:shading-extremes";
    s.materials.push_back(m);
    p.material = 0;
    scene::addMesh(s, std::move(p));
    s.lights = std::move(lights);
    return s;
}

scene::Light directional(glm::dvec3 travel, float intensity = 1.0f) {
    scene::Light l;
    l.type = scene::LightType::Directional;
    l.intensity = intensity;
    l.directionWorld = glm::normalize(travel);
    return l;
}

scene::Light point(glm::dvec3 at, float intensity, scene::LightType type = scene::LightType::Point,
                   glm::dvec3 travel = {0, 0, -1}) {
    scene::Light l;
    l.type = type;
    l.intensity = intensity;
    l.positionWorld = at;
    l.directionWorld = glm::normalize(travel);
    l.innerConeAngle = 0.2f;
    l.outerConeAngle = 0.6f;
    return l;
}

CameraSetup camera(const scene::Scene& s, glm::dvec3 eye, glm::dvec3 target = {0, 0, 0}, double yfovDeg = 60.0,
                   int width = kW, int height = kH) {
    CameraFlags f;
    f.eye = eye;
    f.target = target;
    f.up = glm::dvec3(0, 1, 0);
    f.yfovDeg = yfovDeg;
    f.znear = 0.01;
    return resolveCamera(s, f, width, height);
}

struct Frame {
    VisibilityBuffer vb;
    FrameTargets t;
    FrameGeometry g;
};
Frame render(const scene::Scene& s, const CameraSetup& cam) {
    RenderOptions o;
    o.normalLayer = o.albedoLayer = true;
    Renderer r(s, o);
    Frame f;
    r.render(cam, f.vb, f.t);
    f.g = r.geometry();
    return f;
}

// The contract's "no NaN or infinity" and its Z rule, on every pixel of every channel.
uint64_t scanOutputs(const Frame& f, const std::string& label) {
    uint64_t bad = 0, covered = 0;
    for (size_t i = 0; i < f.vb.instId.size(); ++i) {
        const bool c = f.vb.covered(i);
        covered += c;
        bool ok = true;
        for (int k = 0; k < 4; ++k) ok = ok && std::isfinite(f.t.rgba[i * 4 + k]);
        ok = ok && f.t.rgba[i * 4 + 3] == (c ? 1.0f : 0.0f);
        ok = ok && (c ? std::isfinite(f.t.z[i]) && f.t.z[i] > 0.0f : f.t.z[i] == kInf);
        for (int k = 0; k < 3; ++k) ok = ok && std::isfinite(f.t.normal[i * 3 + k]) && std::isfinite(f.t.albedo[i * 3 + k]);
        if (c) {
            const glm::vec3 n(f.t.normal[i * 3], f.t.normal[i * 3 + 1], f.t.normal[i * 3 + 2]);
            ok = ok && std::fabs(glm::length(n) - 1.0f) < 1e-5f;
        }
        if (!ok && ++bad <= 5)
            ADD_FAILURE() << label << ": pixel " << i % size_t(f.vb.width) << "," << i / size_t(f.vb.width) << " rgba " << f.t.rgba[i * 4] << " "
                          << f.t.rgba[i * 4 + 1] << " " << f.t.rgba[i * 4 + 2] << " " << f.t.rgba[i * 4 + 3] << " z "
                          << f.t.z[i] << " N " << f.t.normal[i * 3] << " " << f.t.normal[i * 3 + 1] << " "
                          << f.t.normal[i * 3 + 2];
    }
    EXPECT_GT(covered, 0u) << label << ": nothing drawn, nothing checked";
    return bad;
}

// The contract's Blinn-Phong in double at world point p with unit normal n (one light).
glm::dvec3 referenceLight(const scene::Light& l, const glm::dvec3& p, const glm::dvec3& n, const glm::dvec3& eye,
                          const scene::SurfaceReflectance& r) {
    glm::dvec3 toLight;
    double scale = 1.0;
    if (l.type == scene::LightType::Directional) {
        toLight = -l.directionWorld;
    } else {
        toLight = l.positionWorld - p;
        const double d = glm::length(toLight);
        if (!(d > 0.0)) return glm::dvec3(0.0);
        scale = 1.0 / std::max(d * d, 1e-8);
        if (l.type == scene::LightType::Spot) {
            const double cosTheta = glm::dot(l.directionWorld, -toLight / d);
            const double cosOuter = std::cos(double(l.outerConeAngle)), cosInner = std::cos(double(l.innerConeAngle));
            const double t = std::clamp((cosTheta - cosOuter) / std::max(1e-3, cosInner - cosOuter), 0.0, 1.0);
            scale *= t * t;
        }
    }
    const glm::dvec3 radiance = glm::dvec3(l.color) * double(l.intensity) * scale;
    const glm::dvec3 lu = glm::normalize(toLight), eu = glm::normalize(eye - p);
    const double nl = glm::dot(n, lu);
    glm::dvec3 out = radiance * glm::dvec3(r.diffuse) * std::max(0.0, nl);
    const glm::dvec3 b = (lu + eu) / 2.0;
    if (nl > 0.0 && glm::length(b) > 0.0)
        out += radiance * glm::dvec3(r.specular) * std::pow(std::max(0.0, glm::dot(n, b) / glm::length(b)), double(r.exponent));
    return out;
}

struct Comparison {
    uint64_t compared = 0, outside = 0;
    double maxRel = 0.0, maxValue = 0.0;
};

// Every covered pixel against the double reference. The tolerance is the contract's
// vector tolerance (max(1e-5, 2.5e-7 h) relative) times 10, plus an absolute term for
// float's rounding of directions (1e-6 of the light's radiance): at grazing angles a
// cosine of 1e-7 is all rounding. `skip(p)` leaves out points (e.g. next to a light).
// `extraTolerance(p, light)` adds to the tolerance of one light's term (default none).
template <class Skip, class Extra>
Comparison compareWithReference(const scene::Scene& s, const CameraSetup& cam, const Frame& f, Skip skip,
                                bool flipNormal, Extra extraTolerance) {
    const scene::Material& m = s.materials[0];
    const scene::SurfaceReflectance r = scene::mapMetallicRoughness(
        glm::vec3(m.baseColorFactor), m.metallicFactor, m.roughnessFactor, m.emissiveFactor);
    const CameraMatrices cm = cameraMatrices(cam);
    const double rel = 10.0 * std::max(1e-5, 2.5e-7 * r.exponent);
    Comparison c;
    for (int y = 0; y < cam.height; ++y)
        for (int x = 0; x < cam.width; ++x) {
            const size_t i = f.vb.index(x, y);
            if (!f.vb.covered(i)) continue;
            const glm::dvec2 ndc = pixelCentreNdc(x, y, cam.width, cam.height);
            const glm::dvec3 dir = cm.forward + cm.right * (ndc.x / cm.scaleX) + cm.upOrtho * (ndc.y / cm.scaleY);
            const glm::dvec3 p = cam.eye + dir * (-cam.eye.z / dir.z);
            if (skip(p)) continue;
            const glm::dvec3 n(0.0, 0.0, flipNormal ? -1.0 : 1.0);
            glm::dvec3 ref = 0.05 * glm::dvec3(r.ambient) + glm::dvec3(r.emitted);
            double scaleSum = 0.0, extra = 0.0;
            for (const scene::Light& l : s.lights) {
                ref += referenceLight(l, p, n, cam.eye, r);
                extra += extraTolerance(p, l);
                // Only a light in front of the surface has a rounding-sensitive cosine.
                const bool directional = l.type == scene::LightType::Directional;
                const glm::dvec3 toLight = directional ? -l.directionWorld : l.positionWorld - p;
                if (!(glm::dot(toLight, n) > 0.0)) continue;
                const double d = directional ? 1.0 : glm::length(toLight);
                scaleSum += double(l.intensity) / std::max(d * d, 1e-8);
            }
            ++c.compared;
            for (int k = 0; k < 3; ++k) {
                const double got = f.t.rgba[i * 4 + size_t(k)];
                const double err = std::fabs(got - ref[k]);
                c.maxValue = std::max(c.maxValue, got);
                if (ref[k] != 0.0) c.maxRel = std::max(c.maxRel, err / std::fabs(ref[k]));
                if (err > rel * std::fabs(ref[k]) + 1e-6 * scaleSum + extra) {
                    if (++c.outside <= 5)
                        ADD_FAILURE() << "pixel " << x << "," << y << " channel " << k << ": got " << got
                                      << ", reference " << ref[k];
                }
            }
        }
    return c;
}

template <class Skip>
Comparison compareWithReference(const scene::Scene& s, const CameraSetup& cam, const Frame& f, Skip skip,
                                bool flipNormal = false) {
    return compareWithReference(s, cam, f, skip, flipNormal, [](const glm::dvec3&, const scene::Light&) { return 0.0; });
}

auto noSkip = [](const glm::dvec3&) { return false; };

void report(const char* label, const Comparison& c, uint64_t bad) {
    std::printf("[shading] %-44s compared %6llu px, outside tolerance %llu, max rel diff %.3g, max value %.4g, "
                "non-finite %llu\n",
                label, (unsigned long long)c.compared, (unsigned long long)c.outside, c.maxRel, c.maxValue,
                (unsigned long long)bad);
}

TEST(ShadingExtremes, ExponentOneAndTenThousand) {
    for (const float roughness : {1.0f, 0.0f}) {
        // The light travels toward -Z, as the eye looks: the half vector is the normal
        // in the middle of the image, where h = 10000 gives the full specular peak.
        const scene::Scene s = planeScene(material(roughness), {directional({0.0, 0.0, -1.0}, 2.0f)});
        ASSERT_EQ(scene::specularExponent(roughness), roughness == 0.0f ? 10000.0f : 1.0f);
        const CameraSetup cam = camera(s, {0.0, 0.0, 3.0});
        const Frame f = render(s, cam);
        const uint64_t bad = scanOutputs(f, "exponent");
        const Comparison c = compareWithReference(s, cam, f, noSkip);
        EXPECT_EQ(bad, 0u);
        EXPECT_EQ(c.outside, 0u);
        report(roughness == 0.0f ? "h = 10000" : "h = 1", c, bad);
    }
}

TEST(ShadingExtremes, GrazingLightAndGrazingView) {
    // n.l = +1e-6, exactly 0 (in double; float rounds it either way), -1e-6.
    for (const double nl : {1e-6, 0.0, -1e-6}) {
        const scene::Scene s = planeScene(material(0.3f), {directional({1.0, 0.3, -nl}, 1.0f)});
        const CameraSetup cam = camera(s, {0.3, -0.2, 3.0});
        const Frame f = render(s, cam);
        const uint64_t bad = scanOutputs(f, "grazing light");
        const Comparison c = compareWithReference(s, cam, f, noSkip);
        EXPECT_EQ(bad, 0u);
        EXPECT_EQ(c.outside, 0u);
        char label[64];
        std::snprintf(label, sizeof label, "grazing light, n.l = %g", nl);
        report(label, c, bad);
    }
    // The eye 0.1 degree above the plane: a few rows of very long pixels.
    const scene::Scene s = planeScene(material(0.2f), {directional({0.2, 0.5, -1.0}, 1.0f)});
    // A 0.5 degree field of view, so that the sliver of plane spans about 20 rows.
    const CameraSetup cam = camera(s, {0.0, -5.0, 5.0 * std::tan(0.1 * M_PI / 180.0)}, {0.0, 0.0, 0.0}, 0.5);
    const Frame f = render(s, cam);
    const uint64_t bad = scanOutputs(f, "grazing view");
    const Comparison c = compareWithReference(s, cam, f, noSkip);
    EXPECT_EQ(bad, 0u);
    EXPECT_EQ(c.outside, 0u);
    report("grazing view, 0.1 degree", c, bad);
}

// Lights at zero distance (conventions.md: "contributes nothing") and lights lying in the
// surface, intensity 1e6. A 2x2-quad grid whose middle vertex projects exactly onto the
// centre of pixel (160, 120) of a 321x241 image: there the shading point is the vertex
// itself, bit for bit, and a light placed on it is at distance exactly 0.
TEST(ShadingExtremes, LightsAtZeroDistanceFromTheSurface) {
    constexpr int W = 321, H = 241;
    scene::Primitive grid;
    for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) {
            grid.positions.push_back({float(x), float(y), 0.0f});
            grid.normals.push_back({0.0f, 0.0f, 1.0f});
        }
    for (uint32_t y = 0; y < 2; ++y)
        for (uint32_t x = 0; x < 2; ++x) {
            const uint32_t a = y * 3 + x;
            grid.indices.insert(grid.indices.end(), {a, a + 1, a + 4, a, a + 4, a + 3});
        }
    for (const scene::LightType type : {scene::LightType::Point, scene::LightType::Spot}) {
        const char* kind = type == scene::LightType::Point ? "point" : "spot";
        // (a) On the middle vertex: at its pixel the light contributes nothing, exactly.
        {
            const scene::Light base = directional({0.2, -0.3, -1.0}, 1.0f);
            const scene::Scene s = planeScene(material(0.4f), {base, point({0, 0, 0}, 1e6f, type, {0.3, 0.1, -1.0})}, grid);
            const scene::Scene baseline = planeScene(material(0.4f), {base}, grid);
            const CameraSetup cam = camera(s, {0.0, 0.0, 2.0}, {0.0, 0.0, 0.0}, 60.0, W, H);
            const Frame f = render(s, cam), g = render(baseline, cam);
            const uint64_t bad = scanOutputs(f, "light on a vertex");
            EXPECT_EQ(bad, 0u);
            const size_t i = f.vb.index(160, 120);
            ASSERT_TRUE(f.vb.covered(i));
            for (int k = 0; k < 3; ++k)
                EXPECT_EQ(f.t.rgba[i * 4 + size_t(k)], g.t.rgba[i * 4 + size_t(k)]) << kind << " channel " << k;
            std::printf("[shading] %s light 1e6 at distance 0: pixel (160, 120) = %.6g %.6g %.6g, without the light %.6g %.6g %.6g, "
                        "non-finite %llu\n", kind, f.t.rgba[i * 4], f.t.rgba[i * 4 + 1], f.t.rgba[i * 4 + 2], g.t.rgba[i * 4],
                        g.t.rgba[i * 4 + 1], g.t.rgba[i * 4 + 2], (unsigned long long)bad);
        }
        // (b) 1 cm above the surface, compared with the formula. (Closer, float's eye-relative
        // light position carries the height with a relative error of 2^-24 * 2 m / height:
        // 2.4e-4 at 1 mm, beyond the contract's tolerance.)
        {
            const glm::dvec3 at(0.25, 0.125, 1e-2);
            const scene::Scene s = planeScene(material(0.4f), {point(at, 1e6f, type, {1.0, 0.5, -0.05})}, grid);
            const CameraSetup cam = camera(s, {0.1, 0.2, 2.0}, {0.0, 0.0, 0.0}, 60.0, W, H);
            const Frame f = render(s, cam);
            const uint64_t bad = scanOutputs(f, "light 1 cm above");
            // Within 2 cm, 1 / d^2 magnifies float's rounding of the shading point.
            const Comparison c = compareWithReference(s, cam, f, [&](const glm::dvec3& p) { return glm::length(p - at) < 0.02; });
            EXPECT_EQ(bad, 0u);
            EXPECT_EQ(c.outside, 0u);
            report(type == scene::LightType::Point ? "point light 1e6, 1 cm above" : "spot light 1e6, 1 cm above", c, bad);
        }
        // (c) In the surface: n.l is 0 exactly, so whatever is lit comes from float's
        // rounding of the shading point (about 2e-7 of its eye distance, times 1 / d).
        // Bounded by that, finite everywhere.
        {
            const scene::Scene s = planeScene(material(0.4f), {point({0.25, 0.125, 0.0}, 1e6f, type, {1.0, 0.5, -0.05})}, grid);
            const CameraSetup cam = camera(s, {0.1, 0.2, 2.0}, {0.0, 0.0, 0.0}, 60.0, W, H);
            const Frame f = render(s, cam);
            const uint64_t bad = scanOutputs(f, "light in the surface");
            const scene::Material& m = s.materials[0];
            const scene::SurfaceReflectance r = scene::mapMetallicRoughness(
                glm::vec3(m.baseColorFactor), m.metallicFactor, m.roughnessFactor, m.emissiveFactor);
            const Comparison c = compareWithReference(s, cam, f, noSkip, false, [&](const glm::dvec3& p, const scene::Light& l) {
                const glm::dvec3 toLight = l.positionWorld - p;
                const double d = glm::length(toLight);
                const double radiance = double(l.intensity) / std::max(d * d, 1e-8);
                const double cosError = 4e-7 * glm::length(cam.eye - p) / std::max(d, 1e-4);
                // If rounding opens the n.l > 0 gate, the specular term appears in full.
                const glm::dvec3 b = (glm::normalize(toLight) + glm::normalize(cam.eye - p)) / 2.0;
                const double spec = std::pow(std::max(0.0, b.z / glm::length(b)), double(r.exponent));
                return radiance * (double(r.diffuse.x) * cosError + double(r.specular.x) * spec);
            });
            EXPECT_EQ(bad, 0u);
            EXPECT_EQ(c.outside, 0u);
            report(type == scene::LightType::Point ? "point light 1e6 in the surface" : "spot light 1e6 in the surface", c, bad);
        }
    }
}

TEST(ShadingExtremes, HugeIntensitiesStayFiniteAndBright) {
    // 1e6 is kept exactly (float channels); where the true value exceeds float's range
    // the channel saturates at FLT_MAX rather than turning into 0 or a NaN.
    for (const float intensity : {1e6f, 1e30f, 3e38f}) {
        const scene::Scene s = planeScene(material(0.0f), {directional({0.0, 0.0, -1.0}, intensity),
                                                           point({0.0, 0.0, 1e-3}, intensity)});
        const CameraSetup cam = camera(s, {0.0, 0.0, 3.0});
        const Frame f = render(s, cam);
        const uint64_t bad = scanOutputs(f, "huge intensity");
        EXPECT_EQ(bad, 0u);
        char label[64];
        std::snprintf(label, sizeof label, "intensity %g (h = 10000)", double(intensity));
        if (intensity == 1e6f) {
            const Comparison c = compareWithReference(s, cam, f, noSkip);
            EXPECT_EQ(c.outside, 0u);
            EXPECT_GT(c.maxValue, 1e6);
            report(label, c, bad);
            continue;
        }
        // Every term is positive here, so every channel is at least the directional
        // light's diffuse part: intensity * r_diffuse * n.l (n.l = 1).
        Comparison c;
        uint64_t dark = 0;
        for (size_t i = 0; i < f.vb.instId.size(); ++i) {
            if (!f.vb.covered(i)) continue;
            ++c.compared;
            for (int k = 0; k < 3; ++k) {
                c.maxValue = std::max(c.maxValue, double(f.t.rgba[i * 4 + size_t(k)]));
                dark += f.t.rgba[i * 4 + size_t(k)] < 0.5f * intensity * 0.7f * 0.4f;
            }
        }
        c.outside = dark;
        EXPECT_EQ(dark, 0u) << label << ": channels far below the light (NaN turned into 0?)";
        report(label, c, bad);
    }
}

// A light on the far side of the surface contributes nothing, however bright it is: its
// radiance must not poison the pixel (infinity times a zero cosine is a NaN).
TEST(ShadingExtremes, ABrightLightBehindTheSurfaceContributesNothing) {
    for (const float intensity : {1e6f, 1e34f, 3e38f}) {
        scene::Scene s = planeScene(material(0.4f), {directional({0.3, -0.2, -1.0}, 1.0f),
                                                     point({0.1, 0.05, -1e-3}, intensity)});
        const CameraSetup cam = camera(s, {0.2, 0.1, 3.0});
        const Frame f = render(s, cam);
        const uint64_t bad = scanOutputs(f, "light behind");
        EXPECT_EQ(bad, 0u);
        const Comparison c = compareWithReference(s, cam, f, noSkip);
        EXPECT_EQ(c.outside, 0u) << "intensity " << intensity;
        char label[64];
        std::snprintf(label, sizeof label, "point light %g behind the surface", double(intensity));
        report(label, c, bad);
    }
}

// Vertex normals the contract replaces by the face normal (zero, NaN, infinite), and
// finite ones float cannot square (1e-30, 1e30): those must be normalised like any other.
TEST(ShadingExtremes, DegenerateVertexNormalsFallBackToTheFaceNormal) {
    struct Case {
        const char* name;
        glm::vec3 normal;    // of vertex 0 (shared by both triangles)
        bool faceFallback;   // the contract says: face normal
    };
    const Case cases[] = {{"zero", {0, 0, 0}, true},
                          {"NaN", {kNaN, 0, 1}, true},
                          {"infinite", {0, kInf, 1}, true},
                          {"tiny 1e-30", {1e-30f, 0, 1e-30f}, false},
                          {"denormal", {0, 0, 1e-45f}, false},
                          {"huge 1e30", {1e30f, 0, 1e30f}, false}};
    for (const Case& c : cases) {
        scene::Primitive p = quad({0.0f, 0.0f, 1.0f});
        p.normals[0] = c.normal;
        const scene::Scene s = planeScene(material(0.5f), {directional({-0.3, 0.2, -1.0}, 1.0f)}, p);
        const CameraSetup cam = camera(s, {0.2, 0.1, 3.0});
        const Frame f = render(s, cam);
        const uint64_t bad = scanOutputs(f, c.name);
        EXPECT_EQ(bad, 0u) << c.name;
        // Expected normal at each pixel: the face normal (0, 0, 1), or the contract's
        // normalize(sum b_i normalize(n_i)) with vertex 0's direction normalised in double.
        const glm::dvec3 n0 = c.faceFallback ? glm::dvec3(0, 0, 1) : glm::normalize(glm::dvec3(c.normal) * 1e30);
        uint64_t wrong = 0;
        double maxErr = 0.0;
        const CameraMatrices cm = cameraMatrices(cam);
        for (int y = 0; y < kH; ++y)
            for (int x = 0; x < kW; ++x) {
                const size_t i = f.vb.index(x, y);
                if (!f.vb.covered(i)) continue;
                const glm::dvec2 ndc = pixelCentreNdc(x, y, kW, kH);
                const glm::dvec3 dir = cm.forward + cm.right * (ndc.x / cm.scaleX) + cm.upOrtho * (ndc.y / cm.scaleY);
                const glm::dvec3 q = cam.eye + dir * (-cam.eye.z / dir.z);
                // Barycentric weight of vertex 0 (-1, -1) on either triangle: both have
                // it as their first vertex and the other two on x = 1 or y = 1.
                const double b0 = std::min(1.0, std::max(0.0, 1.0 - std::max(q.x + 1.0, q.y + 1.0) / 2.0));
                const glm::dvec3 want = glm::normalize(b0 * n0 + (1.0 - b0) * glm::dvec3(0, 0, 1));
                const glm::dvec3 got(f.t.normal[i * 3], f.t.normal[i * 3 + 1], f.t.normal[i * 3 + 2]);
                const double err = glm::length(got - want);
                maxErr = std::max(maxErr, err);
                wrong += err > 1e-4;
            }
        EXPECT_EQ(wrong, 0u) << c.name << ": max normal error " << maxErr;
        std::printf("[shading] vertex normal %-12s: normal wrong at %llu px (max error %.3g), non-finite %llu\n", c.name,
                    (unsigned long long)wrong, maxErr, (unsigned long long)bad);
    }
}

// Shading turns each shown vertex's object normal to world space itself, in float, from
// power-of-two-scaled normals and matrices (shade_data.h). Against the double reference
// (n = normalToWorld * normal, normalised in double, rounded once): random directions and
// the extreme lengths (1e-30, 1e30, denormal, float's largest), under node matrices whose
// normal matrix spans 1e-3 to 1e3 between axes, rotated; zero, NaN and infinite normals
// take the face normal. Every quad's four vertices share one normal, so the interpolated
// and renormalised normal at each pixel is that vertex normal.
TEST(ShadingExtremes, WorldNormalsInShadingEqualTheDoubleReference) {
    std::mt19937_64 rng(21);
    std::uniform_real_distribution<double> unit(-1.0, 1.0), angle(0.0, 6.283), logScale(-3.0, 3.0);
    const glm::vec3 special[] = {{1e-30f, 0, 1e-30f}, {0, 1e30f, 1e30f}, {3e38f, 3e38f, 3e38f}, {1e-45f, 0, 1e-45f},
                                 {-0.0f, -0.0f, 1},   {0, 0, 0},          {kNaN, 0, 1},          {0, kInf, 1}};
    scene::Scene s;
    s.sourcePath = "builtin:world-normals";
    s.materials.push_back(material(0.5f));
    s.lights = {directional({-0.3, 0.2, -1.0}, 1.0f)};
    constexpr int kGrid = 8;  // quads a side, each its own draw
    std::vector<glm::vec3> normalOf;
    for (int q = 0; q < kGrid * kGrid; ++q) {
        glm::vec3 n = q < int(std::size(special)) ? special[q]
                                                  : glm::vec3(float(unit(rng)), float(unit(rng)), float(unit(rng)));
        if (q >= int(std::size(special)) && q % 5 == 0) n *= float(std::pow(10.0, 3.0 * logScale(rng)));  // 1e-9..1e9
        scene::Primitive p = quad(n);
        p.material = 0;
        glm::dmat4 world = glm::translate(glm::dmat4(1.0), glm::dvec3(2.2 * (q % kGrid) - 7.7, 2.2 * (q / kGrid) - 7.7, 0));
        world = glm::rotate(world, angle(rng), glm::dvec3(0, 0, 1));
        const bool unitPath = q >= int(std::size(special)) && q % 3 == 0;
        if (unitPath) {
            // Unit normals, a different one at each vertex, under a rotation and a uniform
            // scale: the kernel's kDrawUnitNormals path (no per-vertex normalisation).
            for (glm::vec3& v : p.normals)
                v = glm::vec3(glm::normalize(glm::dvec3(0.6 * unit(rng), 0.6 * unit(rng), 1.0)));
            world = glm::rotate(world, 0.3 * unit(rng), glm::dvec3(1, 0, 0));
            world = glm::scale(world, glm::dvec3(0.3 + 0.2 * (unit(rng) + 1.0)));
        } else {
            // x and y stay near 1 (the quad stays on screen), z anywhere in 1e-3..1e3:
            // only the normal matrix sees it.
            world = glm::scale(world, glm::dvec3(0.5 + 0.4 * unit(rng), 0.5 + 0.4 * unit(rng), std::pow(10.0, logScale(rng))));
        }
        scene::addMesh(s, std::move(p), world);
        normalOf.push_back(n);
    }
    const CameraSetup cam = camera(s, {0.3, -0.2, 15.0}, {0, 0, 0}, 60.0, 640, 480);
    const Frame f = render(s, cam);
    EXPECT_EQ(scanOutputs(f, "world normals"), 0u);
    // The unit-path quads against the scalar reference (shade.cpp: each vertex normal in
    // double, normalised, interpolated), the others against the double expression too.
    FrameTargets reference;
    reference.resize(f.vb.width, f.vb.height, true, false);
    shadeRect(s, f.g, f.vb, {0, 0, f.vb.width, f.vb.height}, reference);
    uint64_t checked = 0, fallback = 0, unitPixels = 0, wrong = 0;
    double maxErr = 0.0, maxErrUnit = 0.0;
    for (size_t i = 0; i < f.vb.instId.size(); ++i) {
        if (!f.vb.covered(i)) continue;
        const uint32_t d = f.g.drawOfInstance[f.vb.instId[i]];
        const glm::dmat3& m = f.g.draws[d].normalToWorldExact;
        const glm::dvec3 n = m * glm::dvec3(normalOf[d]);
        const double len = glm::length(n);
        const bool usable = std::isfinite(len) && len > 0.0;
        const bool unitPath = d >= std::size(special) && d % 3 == 0;
        // The face normal: the quad's +Z, turned by the node (z scale positive, no mirror).
        glm::dvec3 want = usable ? n / len : glm::dvec3(0, 0, 1);
        if (unitPath) want = glm::dvec3(reference.normal[i * 3], reference.normal[i * 3 + 1], reference.normal[i * 3 + 2]);
        fallback += !usable && !unitPath;
        unitPixels += unitPath;
        const glm::dvec3 got(f.t.normal[i * 3], f.t.normal[i * 3 + 1], f.t.normal[i * 3 + 2]);
        const double err = glm::length(got - want);
        // Equal vertex normals: the vertex normal itself, to float rounding; the unit path's
        // differing ones also carry the float barycentrics' error (the reference's are double).
        // The face normal is the cross product of float eye-relative positions, each within
        // ~4 roundings of its distance to the eye (vertex_stage.h EyeFromClip): its direction
        // within 4 of those over the shortest edge.
        double bound = unitPath ? 1e-5 : 2e-6;
        if (!usable && !unitPath) {
            const glm::dmat4& w = s.draws[d].world;
            const glm::dvec3 c0(w * glm::dvec4(-1, -1, 0, 1)), c1(w * glm::dvec4(1, -1, 0, 1)),
                c3(w * glm::dvec4(-1, 1, 0, 1));
            const double far = std::max({glm::length(c0 - cam.eye), glm::length(c1 - cam.eye), glm::length(c3 - cam.eye)}) +
                               glm::length(c1 - c0) + glm::length(c3 - c0);
            const double shortest = std::min(glm::length(c1 - c0), glm::length(c3 - c0));
            bound += 4.0 * (4.0 * 0x1p-24 * far) / shortest;
        }
        (unitPath ? maxErrUnit : maxErr) = std::max(unitPath ? maxErrUnit : maxErr, err);
        wrong += err > bound;
        ++checked;
    }
    EXPECT_EQ(wrong, 0u) << "max error " << maxErr << ", unit path " << maxErrUnit;
    EXPECT_GT(checked, 20000u);
    EXPECT_GT(fallback, 500u);  // every kind was compared
    EXPECT_GT(unitPixels, 5000u);
    std::printf("[shading] world normals: %llu px, %llu on the face normal, %llu unit path; max error %.3g, unit path %.3g\n",
                (unsigned long long)checked, (unsigned long long)fallback, (unsigned long long)unitPixels, maxErr,
                maxErrUnit);
}

// conventions.md: a back face of a double-sided material gets its shading normal negated,
// decided by facing, not by the normal's direction.
TEST(ShadingExtremes, DoubleSidedFacesFlipByFacingNotByNormal) {
    struct Case {
        const char* name;
        glm::dvec3 eye;
        float storedNormalZ;
        double expectedNormalZ;
    };
    const Case cases[] = {{"back face, normals +Z, seen from -Z", {0.1, 0.2, -3.0}, 1.0f, -1.0},
                          {"front face, normals -Z (inverted)", {0.1, 0.2, 3.0}, -1.0f, -1.0},
                          {"back face, normals -Z, seen from -Z", {0.1, 0.2, -3.0}, -1.0f, 1.0}};
    for (const Case& c : cases) {
        const double side = c.eye.z > 0 ? 1.0 : -1.0;
        const scene::Scene s = planeScene(material(0.3f, true), {directional({0.2, -0.1, -side}, 1.0f)},
                                          quad({0.0f, 0.0f, c.storedNormalZ}));
        const CameraSetup cam = camera(s, c.eye);
        const Frame f = render(s, cam);
        const uint64_t bad = scanOutputs(f, c.name);
        EXPECT_EQ(bad, 0u);
        uint64_t wrong = 0;
        for (size_t i = 0; i < f.vb.instId.size(); ++i)
            if (f.vb.covered(i)) wrong += std::fabs(double(f.t.normal[i * 3 + 2]) - c.expectedNormalZ) > 1e-6;
        EXPECT_EQ(wrong, 0u) << c.name;
        const Comparison cmp = compareWithReference(s, cam, f, noSkip, c.expectedNormalZ < 0.0);
        EXPECT_EQ(cmp.outside, 0u) << c.name;
        report(c.name, cmp, bad);
    }
}

}  // namespace
}  // namespace tessera
