// SPDX-License-Identifier: Apache-2.0
//
// compare_command.cpp — `tessera compare A.exr B.exr`: the Agreement report for two EXR
// files written to the contract (ids, Z, colour), with the 8-neighbour ambiguity rule
// (agreement.h analyseImages). Exit 0 when no mismatch is unexplained, 1 otherwise.
#include <iostream>
#include <string>
#include <vector>

#include "scene/image_io.h"
#include "tools/agreement.h"
#include "tools/cli.h"
#include "tools/commands.h"

namespace tessera::tools {

int compareCommand(int argc, char** argv) {
    // Its own small parser: camera and render flags mean nothing here, and `--json`
    // takes no value (the report goes to stdout).
    std::vector<std::string> files;
    std::string diffPath;
    bool json = false;
    for (int i = 0; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--json") json = true;
        else if (a == "--diff") {
            if (i + 1 >= argc) throw UsageError("--diff: missing value");
            diffPath = argv[++i];
        } else if (!a.empty() && a[0] == '-') throw UsageError("unknown option '" + a + "'");
        else files.push_back(a);
    }
    if (files.size() != 2) throw UsageError("compare: expected two EXR files, A.exr B.exr");

    const scene::ExrImage a = scene::readExr(files[0]);
    const scene::ExrImage b = scene::readExr(files[1]);
    std::vector<PixelClass> classes;
    const AgreementReport r = analyseImages(a, b, &classes);
    if (!diffPath.empty()) {
        const std::vector<uint8_t> rgb = diffImage(classes, a.rgba.data(), a.width, a.height);
        scene::writePngRgb8(diffPath, a.width, a.height, rgb.data());
    }
    const bool passed = r.unexplained == 0;
    if (json) {
        nlohmann::json j = r.toJson();
        j["a"] = files[0];
        j["b"] = files[1];
        j["passed"] = passed;
        if (!diffPath.empty()) j["diff"] = diffPath;
        std::cout << j.dump(2) << "\n";
    } else {
        std::cout << "compare " << files[0] << " vs " << files[1] << "\n" << r.toText();
        if (!diffPath.empty()) std::cout << "diff image: " << diffPath << "\n";
        std::cout << (passed ? "PASSED" : "FAILED") << "\n";
    }
    return passed ? 0 : 1;
}

}  // namespace tessera::tools
