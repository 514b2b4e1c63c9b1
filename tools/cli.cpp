// SPDX-License-Identifier: Apache-2.0
//
// cli.cpp — argument parsing for the subcommands (cli.h).
#include "tools/cli.h"

#include <cmath>
#include <cstdlib>
#include <iostream>
#include <optional>
#include <sstream>

#include "core/triangle_order.h"
#include "scene/gltf_loader.h"
#include "scene/procedural.h"
#include "simd/isa.h"

namespace tessera::tools {

namespace {

double parseNumber(const std::string& flag, const std::string& text) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || std::isnan(v))
        throw UsageError(flag + ": expected a number, got '" + text + "'");
    return v;
}

int parseInt(const std::string& flag, const std::string& text, int lo, int hi) {
    const double v = parseNumber(flag, text);
    if (v != std::floor(v) || v < lo || v > hi)
        throw UsageError(flag + ": expected an integer in " + std::to_string(lo) + ".." +
                         std::to_string(hi) + ", got '" + text + "'");
    return int(v);
}

glm::dvec3 parseVec3(const std::string& flag, const std::string& text) {
    std::stringstream ss(text);
    std::string part;
    std::vector<double> v;
    while (std::getline(ss, part, ',')) v.push_back(parseNumber(flag, part));
    if (v.size() != 3 || !std::isfinite(v[0]) || !std::isfinite(v[1]) || !std::isfinite(v[2]))
        throw UsageError(flag + ": expected x,y,z with three finite numbers, got '" + text + "'");
    return {v[0], v[1], v[2]};
}

// on / off force a switch; auto (nullopt) leaves it to the renderer.
std::optional<bool> parseOnOffAuto(const std::string& flag, const std::string& text) {
    if (text != "on" && text != "off" && text != "auto")
        throw UsageError(flag + ": expected on, off or auto, got '" + text + "'");
    return text == "auto" ? std::nullopt : std::optional<bool>(text == "on");
}

// One of `names` (in the enum's order) as that enumerator.
template <typename Enum, size_t N>
Enum parseChoice(const std::string& flag, const std::string& text, const char* const (&names)[N]) {
    std::string expected;
    for (size_t k = 0; k < N; ++k) {
        if (text == names[k]) return Enum(k);
        expected += (k == 0 ? "" : k + 1 == N ? " or " : ", ") + std::string(names[k]);
    }
    throw UsageError(flag + ": expected " + expected + ", got '" + text + "'");
}

constexpr const char* kViewNames[] = {"blinn-phong", "lambert", "pixel", "barycentric"};  // ShadeView
constexpr const char* kModelNames[] = {"phong", "gouraud"};                                 // ShadingModel
constexpr const char* kInterpolationNames[] = {"perspective", "affine"};                    // Interpolation

}  // namespace

CommonOptions parseCommonOptions(int argc, char** argv, int first) {
    CommonOptions o;
    for (int i = first; i < argc; ++i) {
        const std::string a = argv[i];
        auto value = [&]() -> std::string {
            if (i + 1 >= argc) throw UsageError(a + ": missing value");
            return argv[++i];
        };
        if (a == "-o" || a == "--output") o.output = value();
        else if (a == "--exr-zip-level") o.exrZipLevel = parseInt(a, value(), 1, 9);
        else if (a == "--width") o.width = parseInt(a, value(), 1, kMaxImageSize);
        else if (a == "--height") o.height = parseInt(a, value(), 1, kMaxImageSize);
        else if (a == "--eye") o.camera.eye = parseVec3(a, value());
        else if (a == "--target") o.camera.target = parseVec3(a, value());
        else if (a == "--up") o.camera.up = parseVec3(a, value());
        else if (a == "--yfov") o.camera.yfovDeg = parseNumber(a, value());
        else if (a == "--znear") o.camera.znear = parseNumber(a, value());
        else if (a == "--zfar") o.camera.zfar = parseNumber(a, value());
        else if (a == "--ymag") o.camera.ymag = parseNumber(a, value());
        else if (a == "--ortho") o.camera.orthographic = true;
        else if (a == "--camera") o.camera.cameraIndex = parseInt(a, value(), 0, 1 << 30);
        else if (a == "--threads") o.render.threads = parseInt(a, value(), 0, 1024);
        else if (a == "--bin-size") o.render.binSize = parseInt(a, value(), kTileSize, 4096);
        else if (a == "--isa") o.isa = value();
        else if (a == "--backend") o.backend = value();
        else if (a == "--diff") o.diffPath = value();
        else if (a == "--frames") o.frames = parseInt(a, value(), 1, 100000);
        else if (a == "--versus") o.versus = value();
        else if (a == "--versus-block") o.versusBlock = parseInt(a, value(), 1, 100000);
        else if (a == "--normals") o.render.normalLayer = true;
        else if (a == "--albedo") o.render.albedoLayer = true;
        else if (a == "--aovs") o.render.normalLayer = o.render.albedoLayer = true;
        else if (a == "--quiet" || a == "-q") o.quiet = true;
        else if (a == "--generic-shading") o.render.specialise = false;
        else if (a == "--no-cluster-culling") o.render.clusterCulling = false;
        else if (a == "--cluster-culling") o.render.clusterCulling = parseOnOffAuto(a, value());
        else if (a == "--no-inside-view") o.render.insideView = false;
        else if (a == "--spatial-order") o.render.spatialOrder = parseOnOffAuto(a, value());
        else if (a == "--no-deferred-back-faces") o.render.deferBackFaces = false;
        else if (a == "--no-pixel-fragments") o.render.pixelFragments = false;
        else if (a == "--no-back-face-candidates") o.render.backFaceCandidates = false;
        else if (a == "--shade-prefetch") o.render.shadePrefetch = parseOnOffAuto(a, value());
        else if (a == "--view") o.render.shading.view = parseChoice<ShadeView>(a, value(), kViewNames);
        else if (a == "--shading") o.render.shading.model = parseChoice<ShadingModel>(a, value(), kModelNames);
        else if (a == "--interpolation")
            o.render.shading.interpolation = parseChoice<Interpolation>(a, value(), kInterpolationNames);
        else if (a == "--line-width") {
            const double w = parseNumber(a, value());
            if (!(w > 0.0 && w <= 1024.0))
                throw UsageError(a + ": expected a width in pixels in (0, 1024], got '" + argv[i] + "'");
            o.camera.lineWidth = w;
        } else if (a == "--wireframe") {
            const double w = parseNumber(a, value());
            if (!(w > 0.0 && w <= 1024.0))
                throw UsageError(a + ": expected a line width in pixels in (0, 1024], got '" + argv[i] + "'");
            o.render.shading.wireframe = float(w);
        } else if (a == "--json") {
            o.json = true;
            if (i + 1 < argc && argv[i + 1][0] != '-') o.jsonPath = argv[++i];
        } else if (!a.empty() && a[0] == '-' && a != "-")
            throw UsageError("unknown option '" + a + "'");
        else o.scenes.push_back(a);
    }
    if (o.render.binSize % kTileSize != 0)
        throw UsageError("--bin-size: must be a multiple of " + std::to_string(kTileSize));
    if (o.isa) {
        o.render.isa = parseIsa(*o.isa);
        if (!o.render.isa) throw UsageError("--isa: expected scalar, sse41, avx2 or avx512, got '" + *o.isa + "'");
    }
    if (o.backend != "raster" && o.backend != "raycast")
        throw UsageError("--backend: expected raster or raycast, got '" + o.backend + "'");
    return o;
}

scene::Scene loadSceneArgument(const std::string& argument, bool orderVertices) {
    scene::Scene scene =
        argument.rfind("builtin:", 0) == 0 ? scene::makeBuiltinScene(argument.substr(8)) : scene::loadGltf(argument);
    if (orderVertices) orderVerticesAlongWalks(scene);  // the same images, fewer cache misses
    return scene;
}

CameraSetup cameraFor(const scene::Scene& scene, const CommonOptions& options) {
    std::vector<std::string> warnings;
    CameraSetup cam = resolveCamera(scene, options.camera, options.width, options.height, &warnings);
    for (const std::string& w : warnings) std::cerr << "warning: " << w << "\n";
    return cam;
}

}  // namespace tessera::tools
