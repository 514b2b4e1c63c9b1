// SPDX-License-Identifier: Apache-2.0
//
// validate_command.cpp — `tessera validate SCENE`: renders the scene with the rasterizer
// and with the Embree reference (same camera, same FrameGeometry, same shading), then
// prints the Agreement report (agreement.h) as text or JSON and optionally a diff PNG.
// Exit 0 when it passes, 1 on an unexplained mismatch or a colour difference.
#include <iostream>
#include <string>
#include <vector>

#include "scene/image_io.h"
#include "tools/agreement.h"
#include "tools/cli.h"
#include "tools/commands.h"

namespace tessera::tools {

int validateCommand(int argc, char** argv) {
    // `--json` takes no value here (output goes to stdout): strip it before the common
    // parser, which would otherwise take the next positional argument as a file name.
    bool json = false;
    std::vector<char*> args;
    for (int i = 0; i < argc; ++i) {
        if (std::string(argv[i]) == "--json") json = true;
        else args.push_back(argv[i]);
    }
    CommonOptions o = parseCommonOptions(int(args.size()), args.data(), 0);
    if (o.scenes.size() != 1) throw UsageError("validate: expected exactly one SCENE");
    if (o.backend != "raster") throw UsageError("validate: --backend does not apply (both are used)");
    const scene::Scene scene = loadSceneArgument(o.scenes[0]);
    for (const std::string& w : scene.warnings) std::cerr << "warning: " << w << "\n";
    const CameraSetup camera = cameraFor(scene, o);

    const ValidationRun run = runValidation(scene, camera, o.render);
    const AgreementReport& r = run.report;

    if (!o.diffPath.empty()) {
        const std::vector<uint8_t> rgb = diffImage(run.classes, run.targetsRaster.rgba.data(), camera.width, camera.height);
        scene::writePngRgb8(o.diffPath, camera.width, camera.height, rgb.data());
    }

    if (json) {
        nlohmann::json j = r.toJson();
        j["scene"] = o.scenes[0];
        j["triangles"] = scene.triangleCount();
        j["camera"] = cameraToFlags(camera);
        j["cameraSource"] = camera.source;
        j["rasterMs"] = run.rasterMs;
        j["embreeBuildMs"] = run.embreeBuildMs;
        j["embreeTraceMs"] = run.embreeTraceMs;
        j["passed"] = run.passed();
        if (!o.diffPath.empty()) j["diff"] = o.diffPath;
        std::cout << j.dump(2) << "\n";
    } else {
        std::cout << "validate " << o.scenes[0] << " (" << scene.triangleCount() << " triangles), raster vs Embree\n"
                  << "camera: " << cameraToFlags(camera) << "\n"
                  << r.toText()
                  << "time: raster " << run.rasterMs << " ms, Embree build " << run.embreeBuildMs
                  << " ms, trace " << run.embreeTraceMs << " ms\n";
        if (!o.diffPath.empty()) std::cout << "diff image: " << o.diffPath << "\n";
        std::cout << (run.passed() ? "PASSED" : "FAILED") << "\n";
    }
    return run.passed() ? 0 : 1;
}

}  // namespace tessera::tools
