// SPDX-License-Identifier: Apache-2.0
//
// render_command.cpp — `tessera render`: a scene (or the built-in demo) through the
// rasterizer or the Embree reference, written as EXR, PNG or PPM by the output extension.
#include <chrono>
#include <iostream>
#include <optional>

#include "core/renderer.h"
#include "scene/image_io.h"
#include "tools/cli.h"
#include "tools/commands.h"
#include "tools/embree_visibility.h"

namespace tessera::tools {

int renderCommand(int argc, char** argv) {
    CommonOptions o = parseCommonOptions(argc, argv, 0);
    if (o.output.empty()) throw UsageError("render: -o OUT.{exr,png,ppm} is required");
    if (o.scenes.size() > 1) throw UsageError("render: one scene at a time");
    const std::string sceneArg = o.scenes.empty() ? "builtin:demo" : o.scenes[0];
    // One frame: what pays back only over frames is built only where forced (renderer.h),
    // the curve and so its vertex order among them.
    RenderOptions options = o.render;
    options.oneFrame = true;
    const bool raster = o.backend == "raster";
    const scene::Scene scene = loadSceneArgument(sceneArg, raster && takesSpatialOrder(options));
    for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
    const CameraSetup camera = cameraFor(scene, o);

    VisibilityBuffer vb;
    // The outputs are the targets and the ids (Z is a target), so the raster backend
    // keeps no depth keys; the ray caster fills them for shadeFrame.
    vb.keepDepthKey = o.backend != "raster";
    FrameTargets targets;
    FrameStats stats;
    std::optional<Renderer> renderer;  // the raster backend's
    if (raster) renderer.emplace(scene, options);
    const auto t0 = std::chrono::steady_clock::now();
    if (renderer) {
        renderer->render(camera, vb, targets, &stats);
    } else {
        // The reference: same geometry, rays instead of raster, the same shading.
        const FrameGeometry geometry = transformVertices(scene, camera);
        EmbreeReference reference(scene, geometry);
        reference.trace(vb);
        targets.resize(camera.width, camera.height, o.render.normalLayer, o.render.albedoLayer);
        shadeFrame(scene, geometry, vb, targets, o.render.binSize, o.render.isa, o.render.shading);
    }
    if (stats.frontEnd.refusedBeyondLimit)
        std::cerr << "warning: " << stats.frontEnd.refusedBeyondLimit
                  << " triangle(s) with an edge between two vertices beyond 2^52 pixels, crossing the view,"
                     " were not drawn (clipping cannot place such an edge exactly)\n";
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

    scene::ImageLayers layers;
    layers.width = targets.width;
    layers.height = targets.height;
    layers.rgba = targets.rgba.data();
    layers.z = targets.z.data();
    layers.instId = vb.instId.data();
    layers.primId = vb.primId.data();
    layers.normal = targets.normal.empty() ? nullptr : targets.normal.data();
    layers.albedo = targets.albedo.empty() ? nullptr : targets.albedo.data();
    layers.exrZipLevel = o.exrZipLevel;
    scene::setExrThreads(o.render.threads);  // --threads N holds for the file too
    scene::writeImage(o.output, layers);
    if (!o.quiet)
        std::cout << "rendered " << sceneArg << " (" << scene.triangleCount() << " triangles) at "
                  << camera.width << "x" << camera.height << " with " << o.backend << " in " << ms
                  << " ms -> " << o.output << "\ncamera: " << cameraToFlags(camera) << "\n";
    return 0;
}

}  // namespace tessera::tools
