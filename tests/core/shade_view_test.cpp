// SPDX-License-Identifier: Apache-2.0
//
// shade_view_test.cpp — the lecture notes' debug views and shading models (shade_view.h),
// each rendered end to end and checked against an answer computed here in double from the
// analytic geometry: the pixel-centre ramp, barycentrics of the ray's hit point
// (perspective) or of the window-space image (affine), the diffuse term by hand, and
// Gouraud's interpolated vertex colours. And the plumbing: every ISA's kernel hands every
// lane of a view to the scalar reference, bit for bit.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>

#include <gtest/gtest.h>

#include "core/renderer.h"
#include "core/shade.h"
#include "scene/procedural.h"
#include "support/camera_support.h"
#include "support/isa_support.h"
#include "support/shade_support.h"

namespace tessera {
namespace {

struct Frame {
    VisibilityBuffer vb;
    FrameTargets targets;
};

Frame renderWith(const scene::Scene& s, const CameraSetup& cam, const ShadeOptions& shading) {
    RenderOptions o;
    o.shading = shading;
    Frame f;
    Renderer(s, o).render(cam, f.vb, f.targets);
    return f;
}

// The ray through pixel (x, y)'s centre, as the LitPlane test builds it (shade_test.cpp).
glm::dvec3 rayThrough(const CameraSetup& cam, const CameraMatrices& m, int x, int y) {
    const glm::dvec2 ndc = pixelCentreNdc(x, y, cam.width, cam.height);
    return m.forward + m.right * (ndc.x / m.scaleX) + m.upOrtho * (ndc.y / m.scaleY);
}

// Barycentrics (b0, b1, b2) of point p in triangle (a, b, c), in double.
glm::dvec3 weightsOf(const glm::dvec3& p, const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& c) {
    const glm::dvec3 e1 = b - a, e2 = c - a, w = p - a;
    const double d00 = glm::dot(e1, e1), d01 = glm::dot(e1, e2), d11 = glm::dot(e2, e2);
    const double d20 = glm::dot(w, e1), d21 = glm::dot(w, e2), den = d00 * d11 - d01 * d01;
    const double b1 = (d11 * d20 - d01 * d21) / den, b2 = (d00 * d21 - d01 * d20) / den;
    return {1.0 - b1 - b2, b1, b2};
}

// One big triangle, steeply tilted in depth (from 2 to 7 units in front of the eye), so
// perspective-correct and affine weights differ by a lot across it.
struct TiltedTriangle {
    scene::Scene s;
    glm::dvec3 v[3] = {{-1.6, -1.2, 1.0}, {1.8, -1.0, -4.0}, {0.2, 1.6, -1.5}};
    CameraSetup cam;
    TiltedTriangle() {
        scene::Primitive p;
        for (const glm::dvec3& q : v) p.positions.push_back(glm::vec3(q));
        p.indices = {0, 1, 2};
        scene::Material m;
        m.doubleSided = true;  // either winding is drawn
        s.materials.push_back(m);
        p.material = 0;
        scene::addMesh(s, p);
        cam = test::lookingAt({0.0, 0.0, 3.0}, {0.0, 0.0, 0.0}, 96, 72, 0.5, 60.0 * M_PI / 180.0);
    }
};

TEST(ShadeView, PixelViewIsThePixelCentreOverTheImageSize) {
    const TiltedTriangle t;
    const Frame f = renderWith(t.s, t.cam, {ShadeView::Pixel});
    int covered = 0;
    for (int y = 0; y < t.cam.height; ++y)
        for (int x = 0; x < t.cam.width; ++x) {
            const size_t i = f.vb.index(x, y);
            const float* rgba = &f.targets.rgba[i * 4];
            if (!f.vb.covered(i)) {  // background keeps the contract's zeros
                EXPECT_EQ(rgba[0] + rgba[1] + rgba[2] + rgba[3], 0.0f);
                continue;
            }
            ++covered;
            EXPECT_NEAR(rgba[0], (x + 0.5) / t.cam.width, 1e-7) << x << "," << y;
            EXPECT_NEAR(rgba[1], (y + 0.5) / t.cam.height, 1e-7) << x << "," << y;  // row 0 at the top
            EXPECT_EQ(rgba[2], 0.0f);
            EXPECT_EQ(rgba[3], 1.0f);
        }
    EXPECT_GT(covered, 1000);
}

// Perspective: the weights of the ray's hit point on the triangle's plane. Affine: the
// weights of the pixel centre in the window-space image of the vertices. Both in double.
TEST(ShadeView, BarycentricViewIsTheHitPointsWeightsAndAffineTheWindowImages) {
    const TiltedTriangle t;
    const CameraMatrices m = cameraMatrices(t.cam);
    const Frame perspective = renderWith(t.s, t.cam, {ShadeView::Barycentric});
    const Frame affine = renderWith(t.s, t.cam, {ShadeView::Barycentric, ShadingModel::Phong, Interpolation::Affine});
    ASSERT_EQ(perspective.vb.instId, affine.vb.instId);  // the views change colour, not visibility
    const glm::dvec3 normal = glm::cross(t.v[1] - t.v[0], t.v[2] - t.v[0]);
    glm::dvec3 ndc[3];
    for (int k = 0; k < 3; ++k) {
        const glm::dvec3 d = t.v[k] - t.cam.eye;
        const double z = glm::dot(d, m.forward);
        ndc[k] = {m.scaleX * glm::dot(d, m.right) / z, m.scaleY * glm::dot(d, m.upOrtho) / z, 0.0};
    }
    double worstP = 0, worstA = 0, largestGap = 0;
    int checked = 0;
    for (int y = 0; y < t.cam.height; ++y)
        for (int x = 0; x < t.cam.width; ++x) {
            const size_t i = perspective.vb.index(x, y);
            if (!perspective.vb.covered(i)) continue;
            const glm::dvec3 dir = rayThrough(t.cam, m, x, y);
            const glm::dvec3 hit = t.cam.eye + dir * (glm::dot(t.v[0] - t.cam.eye, normal) / glm::dot(dir, normal));
            const glm::dvec3 wP = weightsOf(hit, t.v[0], t.v[1], t.v[2]);
            const glm::dvec2 c = pixelCentreNdc(x, y, t.cam.width, t.cam.height);
            const glm::dvec3 wA = weightsOf({c.x, c.y, 0.0}, ndc[0], ndc[1], ndc[2]);
            // Centres within snapping's reach of an edge may be clamped: not this test's.
            if (std::min({wP.x, wP.y, wP.z, wA.x, wA.y, wA.z}) < 2e-3) continue;
            ++checked;
            for (int k = 0; k < 3; ++k) {
                worstP = std::max(worstP, std::abs(perspective.targets.rgba[i * 4 + k] - wP[k]));
                worstA = std::max(worstA, std::abs(affine.targets.rgba[i * 4 + k] - wA[k]));
                largestGap = std::max(largestGap, std::abs(wP[k] - wA[k]));
            }
        }
    EXPECT_GT(checked, 1000);
    EXPECT_LT(worstP, 1e-4);
    EXPECT_LT(worstA, 1e-4);
    EXPECT_GT(largestGap, 0.1);  // the two really differ on this triangle
}

using test::LitPlane;  // shade_support.h

TEST(ShadeView, LambertViewIsTheDiffuseTermByHand) {
    const LitPlane plane;
    const Frame f = renderWith(plane.s, plane.cam, {ShadeView::Lambert});
    double worst = 0;
    for (int y = 0; y < plane.cam.height; ++y)
        for (int x = 0; x < plane.cam.width; ++x) {
            const size_t i = f.vb.index(x, y);
            ASSERT_TRUE(f.vb.covered(i));
            const glm::dvec3 expect = plane.diffuse(plane.hitAt(x, y));
            for (int k = 0; k < 3; ++k)
                worst = std::max(worst, std::abs(f.targets.rgba[i * 4 + k] - expect[k]) / expect[k]);
        }
    EXPECT_LT(worst, 2e-5);
}

// Gouraud: the full Blinn-Phong colour at each vertex of the pixel's triangle, interpolated
// with the hit point's weights. Under a light close to the plane the vertices, 4 units
// apart, miss the highlight, so the image must differ from Phong's by far more than rounding.
TEST(ShadeView, GouraudInterpolatesTheVertexColours) {
    const LitPlane plane;
    const Frame gouraud = renderWith(plane.s, plane.cam, {ShadeView::BlinnPhong, ShadingModel::Gouraud});
    const Frame phong = renderWith(plane.s, plane.cam, {});
    double worst = 0, largestGap = 0;
    for (int y = 0; y < plane.cam.height; ++y)
        for (int x = 0; x < plane.cam.width; ++x) {
            const size_t i = gouraud.vb.index(x, y);
            ASSERT_TRUE(gouraud.vb.covered(i));
            const uint32_t prim = gouraud.vb.primId[i];
            glm::dvec3 v[3];
            for (int k = 0; k < 3; ++k) v[k] = glm::dvec3(plane.quad.positions[plane.quad.indices[prim * 3 + k]]);
            const glm::dvec3 w = weightsOf(plane.hitAt(x, y), v[0], v[1], v[2]);
            const glm::dvec3 expect =
                w.x * plane.blinnPhong(v[0]) + w.y * plane.blinnPhong(v[1]) + w.z * plane.blinnPhong(v[2]);
            for (int k = 0; k < 3; ++k) {
                worst = std::max(worst, std::abs(gouraud.targets.rgba[i * 4 + k] - expect[k]) / expect[k]);
                largestGap = std::max(largestGap, std::abs(double(phong.targets.rgba[i * 4 + k]) - expect[k]) / expect[k]);
            }
        }
    EXPECT_LT(worst, 1e-4);
    EXPECT_GT(largestGap, 0.5);
}

// The wireframe's line quads (shade_view.h) against the definition evaluated here in double:
// window positions of the vertices from the camera, each edge's t and distance, the colour
// of the ends interpolated hyperbolically (w = view depth). On the tilted triangle (one
// triangle: its edges' quads show only their inner halves) and on a head-on quad of two
// triangles, whose shared diagonal must show its whole width, half from each side.
TEST(ShadeView, WireframeDrawsEachEdgesLineQuadWithItsEndsColoursInterpolated) {
    const TiltedTriangle tilted;
    const LitPlane plane;  // the same plane, seen head-on from above
    // A triangle obtuse at its apex (about 143 degrees), head-on.
    scene::Scene obtuse;
    {
        scene::Primitive p;
        p.positions = {{-1.5f, -0.2f, 0.0f}, {1.5f, -0.2f, 0.0f}, {0.0f, 0.3f, 0.0f}};
        p.indices = {0, 1, 2};
        scene::addMesh(obtuse, p);
    }
    const CameraSetup obtuseCam = test::lookingAt({0.0, 0.0, 3.0}, {0.0, 0.0, 0.0}, 96, 72, 0.5, 30.0 * M_PI / 180.0);
    for (const int setup : {0, 1, 2}) {
        const bool headOn = setup == 1;
        const scene::Scene& s = setup == 0 ? tilted.s : setup == 1 ? plane.s : obtuse;
        const CameraSetup& cam = setup == 0 ? tilted.cam : setup == 1 ? plane.cam : obtuseCam;
        const CameraMatrices m = cameraMatrices(cam);
        ShadeOptions options{ShadeView::Pixel};
        options.wireframe = 3.0f;
        const Frame f = renderWith(s, cam, options);
        const scene::Primitive& prim = s.primitives[0];
        int onEdges = 0, diagonalLeft = 0, diagonalRight = 0;
        double worst = 0;
        for (int y = 0; y < cam.height; ++y)
            for (int x = 0; x < cam.width; ++x) {
                const size_t i = f.vb.index(x, y);
                if (!f.vb.covered(i)) continue;
                const uint32_t p = f.vb.primId[i];
                glm::dvec2 win[3];
                double depth[3];
                for (int k = 0; k < 3; ++k) {
                    const glm::dvec3 d = glm::dvec3(prim.positions[prim.indices[p * 3 + k]]) - cam.eye;
                    depth[k] = glm::dot(d, m.forward);
                    win[k] = {(m.scaleX * glm::dot(d, m.right) / depth[k] + 1.0) * 0.5 * cam.width,
                              (1.0 - m.scaleY * glm::dot(d, m.upOrtho) / depth[k]) * 0.5 * cam.height};
                }
                const glm::dvec2 c(x + 0.5, y + 0.5);
                double nearest = 1.5, edgeT = 0;
                int edge = -1;
                bool borderline = false;
                for (int e = 0; e < 3; ++e) {
                    const glm::dvec2 a = win[e], v = win[(e + 1) % 3] - a;
                    const double t = glm::dot(c - a, v) / glm::dot(v, v);
                    const double sd = (v.x * (c.y - a.y) - v.y * (c.x - a.x)) / glm::length(v);
                    // Centres a rounding error from a quad's side or end: not this test's.
                    if (std::abs(std::abs(sd) - 1.5) < 1e-3 || std::abs(t) < 1e-5 || std::abs(t - 1) < 1e-5)
                        borderline = true;
                    if (t >= 0 && t <= 1 && std::abs(sd) < nearest) {
                        nearest = std::abs(sd);
                        edge = e;
                        edgeT = t;
                    }
                }
                if (borderline) continue;
                glm::dvec3 expect((x + 0.5) / cam.width, (y + 0.5) / cam.height, 0.0);  // the pixel view
                if (edge >= 0) {
                    ++onEdges;
                    const int a = edge, b = (edge + 1) % 3;
                    const double sA = (1 - edgeT) / depth[a], sB = edgeT / depth[b], t = sB / (sA + sB);
                    expect = glm::dvec3(0.0);
                    expect[a] += 1 - t;  // no COLOR_0: the corners' red, green, blue
                    expect[b] += t;
                    // The grid's triangles (0, 1, 3) and (0, 3, 2): edge 2 of the first and
                    // edge 0 of the second are the shared diagonal.
                    if (headOn && ((p == 0 && edge == 2) || (p == 1 && edge == 0)))
                        ++(p == 0 ? diagonalLeft : diagonalRight);
                }
                for (int k = 0; k < 3; ++k) worst = std::max(worst, std::abs(f.targets.rgba[i * 4 + k] - expect[k]));
            }
        EXPECT_LT(worst, 1e-4) << "setup " << setup;
        EXPECT_GT(onEdges, 100) << "setup " << setup;
        if (headOn) {  // both halves of the diagonal's quad, about 1.5 px each along its length
            EXPECT_GT(diagonalLeft, 40);
            EXPECT_GT(diagonalRight, 40);
            EXPECT_NEAR(double(diagonalLeft) / diagonalRight, 1.0, 0.2);
        }
    }
}

// Every view and model goes through the scalar reference on every ISA: the kernel's image
// is the reference's (shadeRect over the same buffer) bit for bit, layers included, on the
// demo scene (three lights of every kind, a double-sided floor, vertex normals).
TEST(ShadeView, EveryIsaShadesAViewThroughTheScalarReference) {
    const scene::Scene s = scene::makeDemoScene();
    const CameraSetup cam = resolveCamera(s, {}, 96, 64);
    const ShadeOptions views[] = {{ShadeView::Lambert},
                                  {ShadeView::Pixel},
                                  {ShadeView::Barycentric},
                                  {ShadeView::BlinnPhong, ShadingModel::Gouraud},
                                  {ShadeView::Lambert, ShadingModel::Gouraud, Interpolation::Affine},
                                  {ShadeView::BlinnPhong, ShadingModel::Phong, Interpolation::Affine}};
    const auto sameBits = [](const FrameVector<float>& a, const FrameVector<float>& b) {
        return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
    };
    for (const Isa isa : test::runnableIsas()) {
        for (const ShadeOptions& view : views) {
            RenderOptions o;
            o.isa = isa;
            o.shading = view;
            o.normalLayer = o.albedoLayer = true;
            Renderer r(s, o);
            VisibilityBuffer vb;
            vb.keepDepthKey = true;
            FrameTargets kernel, reference;
            r.render(cam, vb, kernel);
            reference.resize(cam.width, cam.height, true, true);
            shadeRect(s, r.geometry(), vb, {0, 0, cam.width, cam.height}, reference, view);
            EXPECT_TRUE(sameBits(kernel.rgba, reference.rgba)) << isaName(isa) << " view " << int(view.view);
            EXPECT_TRUE(sameBits(kernel.normal, reference.normal)) << isaName(isa);
            EXPECT_TRUE(sameBits(kernel.albedo, reference.albedo)) << isaName(isa);
        }
    }
    // And a view is not the default image: Lambert drops the ambient, emitted and specular.
    const Frame lambert = renderWith(s, cam, {ShadeView::Lambert}), shaded = renderWith(s, cam, {});
    EXPECT_NE(lambert.targets.rgba, shaded.targets.rgba);
}

}  // namespace
}  // namespace tessera
