// SPDX-License-Identifier: Apache-2.0
//
// cli.h — command-line parsing shared by the `tessera` subcommands: scene argument,
// image size, camera flags (conventions.md "Camera"), threads, ISA, bin size, outputs.
// Main thread.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/camera.h"
#include "core/renderer.h"
#include "scene/image_io.h"
#include "scene/scene.h"

namespace tessera::tools {

/// A command-line mistake; main prints it with the usage line and exits 2.
struct UsageError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

/// Options every rendering subcommand understands.
struct CommonOptions {
    std::vector<std::string> scenes;     // positional arguments
    int width = 1920, height = 1080;
    CameraFlags camera;
    RenderOptions render;
    std::optional<std::string> isa;      // --isa NAME (also TESSERA_ISA)
    std::string output;                  // -o / --output
    int exrZipLevel = scene::kDefaultExrZipLevel;  // --exr-zip-level N (render): 1 fastest - 9 smallest
    std::string backend = "raster";      // --backend raster|raycast
    std::string diffPath;                // --diff OUT.png
    bool json = false;                   // --json
    std::string jsonPath;                // --json OUT (bench)
    int frames = 10;                     // --frames N (bench)
    std::string versus;                  // --versus "FLAGS" (bench): B's render options
    int versusBlock = 1;                 // --versus-block K (bench): A and B alternate K frames
                                         // at a time, each block after one untimed frame
    bool quiet = false;
};

/// Parses argv[first..argc). Throws UsageError naming the bad flag.
CommonOptions parseCommonOptions(int argc, char** argv, int first);

/// Loads a scene argument: a .gltf/.glb path, or "builtin:NAME" (procedural.h); with
/// `orderVertices`, its vertices in the order the front end's curve walks them
/// (core/triangle_order.h orderVerticesAlongWalks: the same images, for renderers that
/// draw many frames along the curve). Throws scene::LoadError / std::invalid_argument
/// with a message naming the input.
scene::Scene loadSceneArgument(const std::string& argument, bool orderVertices = false);

/// The camera for a scene and the options, with warnings printed to stderr.
CameraSetup cameraFor(const scene::Scene& scene, const CommonOptions& options);

}  // namespace tessera::tools
