// SPDX-License-Identifier: Apache-2.0
//
// main.cpp — the `tessera` command: dispatches to the subcommands of commands.h and turns
// every error into one clear line on stderr and a non-zero exit code.
#include <cstring>
#include <exception>
#include <iostream>
#include <string>

#include "tools/cli.h"
#include "tools/commands.h"

namespace {

const char* kUsage =
    "usage: tessera <command> [options]\n"
    "  render   [SCENE] -o OUT.{exr,png,ppm} [--width W --height H] [camera flags]\n"
    "           [--backend raster|raycast] [--threads N] [--isa NAME] [--bin-size PX] [--aovs]\n"
    "           [--exr-zip-level 1-9]  (default 1: the fastest; 9 the smallest file)\n"
    "           [--view blinn-phong|lambert|pixel|barycentric] [--shading phong|gouraud]\n"
    "           [--interpolation perspective|affine] [--wireframe W]  (what R, G, B show: the lecture\n"
    "           notes' debug views and models; validate and bench take them too)\n"
    "  validate SCENE [camera flags] [--width W --height H] [--diff OUT.png] [--json]\n"
    "  compare  A.exr B.exr [--diff OUT.png] [--json]\n"
    "  info     SCENE\n"
    "  bench    SCENE... [--frames N] [--threads N] [--json OUT] [camera flags]\n"
    "           [--cluster-culling on|off|auto] [--no-cluster-culling] [--no-inside-view]\n"
    "           [--no-deferred-back-faces] [--no-pixel-fragments] [--generic-shading]\n"
    "           [--shade-prefetch on|off|auto] [--spatial-order on|off|auto]\n"
    "           [--no-back-face-candidates]\n"
    "           [--versus \"FLAGS\"]  (frames in turn with FLAGS' options: the B/A ratio)\n"
    "           [--versus-block K]  (A and B in turn K frames at a time, each block after\n"
    "           an untimed frame)\n"
    "           (render too: to measure what each saves; render draws one frame, so its\n"
    "           auto is off for the cluster culling and the spatial order, which pay back\n"
    "           only over frames)\n"
    "SCENE is a .gltf/.glb file or builtin:NAME (demo, cube, sphere:N, heightfield:N, fan:N, grid:N).\n"
    "camera flags: --eye x,y,z --target x,y,z --up x,y,z --yfov DEG --znear N --zfar F\n"
    "              --camera N --ortho --ymag M --line-width PX (glTF lines' quads, default 1)\n";

}  // namespace

int main(int argc, char** argv) {
    using namespace tessera::tools;
    if (argc < 2 || !std::strcmp(argv[1], "--help") || !std::strcmp(argv[1], "-h")) {
        std::cout << kUsage;
        return argc < 2 ? 2 : 0;
    }
    const std::string command = argv[1];
    try {
        if (command == "render") return renderCommand(argc - 2, argv + 2);
        if (command == "info") return infoCommand(argc - 2, argv + 2);
        if (command == "validate") return validateCommand(argc - 2, argv + 2);
        if (command == "compare") return compareCommand(argc - 2, argv + 2);
        if (command == "bench") return benchCommand(argc - 2, argv + 2);
        std::cerr << "tessera: unknown command '" << command << "'\n" << kUsage;
        return 2;
    } catch (const UsageError& e) {
        std::cerr << "tessera " << command << ": " << e.what() << "\n" << kUsage;
        return 2;
    } catch (const std::exception& e) {
        std::cerr << "tessera " << command << ": " << e.what() << "\n";
        return 2;
    }
}
