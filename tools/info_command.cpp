// SPDX-License-Identifier: Apache-2.0
//
// info_command.cpp — `tessera info SCENE`: what was loaded, and the camera render would use.
#include <iostream>

#include "scene/scene_summary.h"
#include "tools/cli.h"
#include "tools/commands.h"

namespace tessera::tools {

int infoCommand(int argc, char** argv) {
    CommonOptions o = parseCommonOptions(argc, argv, 0);
    if (o.scenes.size() != 1) throw UsageError("info: expected exactly one SCENE");
    const scene::Scene scene = loadSceneArgument(o.scenes[0]);
    std::cout << scene::describeScene(scene);
    std::cout << "camera used by render: " << cameraToFlags(cameraFor(scene, o)) << "\n";
    return 0;
}

}  // namespace tessera::tools
