// SPDX-License-Identifier: Apache-2.0
//
// shade_view.h — what stage 6 writes into R, G, B: the lecture notes' debug views and
// shading models (../shared/seed/), chosen per frame. The default, Blinn-Phong per pixel
// with perspective-correct barycentrics, is the contract's image and runs on the SIMD
// shading kernels; every other choice is a view for looking at the pipeline, shaded
// through the scalar reference (shade.cpp) for every backend, so the rasterizer and the ray
// caster still give bit-identical colour where they see the same triangle. Plain data.
#pragma once

#include <cstdint>

namespace tessera {

/// The image stage 6 writes (R, G, B; A, Z, ids and the layers are unchanged).
enum class ShadeView : uint8_t {
    BlinnPhong,   // the contract's colour: emitted + ambient + diffuse + specular
    Lambert,      // the diffuse term alone, summed over the lights ("Lambertian")
    Pixel,        // R = (i + 0.5) / width, G = (j + 0.5) / height, B = 0 at pixel (i, j),
                  // j counted down from the top row: "RGB ~ i, j"
    Barycentric,  // R, G, B = the weights of vertices 0, 1, 2 at the centre: "RGB ~ alpha
                  // beta gamma" (1 - u - v, u, v in the contract's order)
};

/// Where the lighting of the Blinn-Phong and Lambert views is evaluated.
enum class ShadingModel : uint8_t {
    Phong,    // per pixel, from the interpolated normal (the contract's)
    Gouraud,  // per vertex, from the vertex normals; the three colours interpolated
};

/// How the barycentrics that interpolate every attribute are found at a pixel centre.
enum class Interpolation : uint8_t {
    Perspective,  // hyperbolic: from the clip-space vertices (the contract's)
    Affine,       // linear in window coordinates, as if there were no perspective
                  // divide; a triangle with a vertex at or behind the eye (w <= 0) has no
                  // window image to interpolate on, and keeps the perspective weights
};

struct ShadeOptions {
    ShadeView view = ShadeView::BlinnPhong;
    ShadingModel model = ShadingModel::Phong;
    Interpolation interpolation = Interpolation::Perspective;
    /// Wireframe over the view: the edges of every visible triangle drawn as the lecture
    /// notes' line quads of this width in pixels (0 = none). A pixel centre lies on edge
    /// (a, b)'s quad where, in window space, its projection onto the edge falls between the
    /// ends (t in [0, 1]: no caps) and its distance to the edge's line is under width / 2
    /// (inside its own triangle, a convex shape, the nearest edge line's foot always lies
    /// on that edge, so the caps never decide there).
    /// Such a pixel takes the edge's colour, the two ends' colours interpolated at t
    /// (perspective-correct): each vertex's COLOR_0 where the primitive has one, else the
    /// barycentric view's corner colours (red, green, blue for vertices 0, 1, 2), so an
    /// edge shows the gradient between its ends. Each pixel tests its own triangle's edges
    /// only, so a silhouette edge shows half its width (the other half lies off the
    /// surface) and an edge between two visible triangles its whole width; a triangle with
    /// a vertex at or behind the eye has no window-space edges and draws none.
    float wireframe = 0.0f;
    /// The contract's image: the SIMD kernels' own path.
    bool isDefault() const {
        return view == ShadeView::BlinnPhong && model == ShadingModel::Phong &&
               interpolation == Interpolation::Perspective && !(wireframe > 0.0f);
    }
};

}  // namespace tessera
