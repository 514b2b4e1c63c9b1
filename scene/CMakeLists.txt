# SPDX-License-Identifier: Apache-2.0
# tessera_scene: the plain scene model, material mapping and procedural scenes (GLM only).
# tessera_gltf:  glTF/GLB in (the only library that includes tinygltf).
# tessera_image: EXR/PNG/PPM out and EXR in (the only library that includes OpenEXR).
add_library(tessera_scene STATIC bounds.cpp material.cpp procedural.cpp extreme_scenes.cpp)
target_include_directories(tessera_scene PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tessera_scene PUBLIC glm::glm)

add_library(tessera_gltf STATIC gltf_loader.cpp gltf_validate.cpp scene_summary.cpp)
target_include_directories(tessera_gltf PRIVATE ${TINYGLTF_INCLUDE_DIR} ${STB_INCLUDE_DIR})
target_link_libraries(tessera_gltf PUBLIC tessera_scene PRIVATE nlohmann_json::nlohmann_json)

add_library(tessera_image STATIC image_io.cpp)
target_include_directories(tessera_image PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(tessera_image PUBLIC tessera_scene PRIVATE OpenEXR::OpenEXR)
