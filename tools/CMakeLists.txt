# SPDX-License-Identifier: Apache-2.0
# tessera_tools: the command implementations and the Embree ray-cast reference, a library
# that tests and benches link too; `tessera`: the command line (build/bin/tessera).
file(GLOB TESSERA_TOOLS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(REMOVE_ITEM TESSERA_TOOLS_SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
add_library(tessera_tools STATIC ${TESSERA_TOOLS_SOURCES})
target_include_directories(tessera_tools PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tessera_tools PUBLIC tessera_core tessera_gltf tessera_image embree TBB::tbb nlohmann_json::nlohmann_json)
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/main.cpp)
  add_executable(tessera main.cpp)
  target_link_libraries(tessera PRIVATE tessera_tools)
endif()
