# SPDX-License-Identifier: Apache-2.0
# Benches never assert, tests never time. Two kinds live here:
# - Google Benchmark micro-benchmarks per stage: every bench/*_bench.cpp is an executable.
# - peer_compare: Tessera against Mesa's llvmpipe (EGL surfaceless) and the Embree reference,
#   frame for frame on the same scenes and camera; bench/cost_growth.py drives it.
find_package(benchmark REQUIRED)
file(GLOB TESSERA_BENCH_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_bench.cpp)
foreach(src ${TESSERA_BENCH_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE tessera_tools benchmark::benchmark)
  # Scenes from the shared folder beside the checkout (shade_bench's textured one).
  target_compile_definitions(${name} PRIVATE TESSERA_SHARED_DIR="${TESSERA_SHARED_DIR}")
endforeach()

# The llvmpipe peer loads every GL entry point through eglGetProcAddress, so EGL is the
# only GL library it links (libEGL from glvnd dispatches to Mesa's libegl-mesa0).
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
add_library(tessera_llvmpipe_peer STATIC llvmpipe_peer.cpp)
target_link_libraries(tessera_llvmpipe_peer PUBLIC tessera_tools OpenGL::EGL nlohmann_json::nlohmann_json)

add_executable(peer_compare peer_compare.cpp)
target_link_libraries(peer_compare PRIVATE tessera_llvmpipe_peer tessera_tools TBB::tbb nlohmann_json::nlohmann_json)
# The default scene list lives in the shared folder beside the checkout.
target_compile_definitions(peer_compare PRIVATE TESSERA_SHARED_DIR="${TESSERA_SHARED_DIR}")
