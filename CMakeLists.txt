# SPDX-License-Identifier: Apache-2.0
#
# Tessera: a multithreaded, tile-based CPU rasterizer.
# Targets: tessera_simd (header-only SIMD types + CPU detection), tessera_scene (plain scene
# model, material mapping), tessera_gltf / tessera_image (file formats), tessera_core (the
# pipeline), tessera_tools (command line + Embree reference), tests and benches.
cmake_minimum_required(VERSION 3.20)
project(tessera VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(TESSERA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(TESSERA_BUILD_BENCH "Build the benchmarks" ON)
option(TESSERA_WERROR "Treat warnings as errors" OFF)
set(TESSERA_SANITIZE "" CACHE STRING "Sanitizers for every target, e.g. address,undefined or thread")

# Every unit: no contraction of a*b+c into FMA, so that everything feeding the visibility
# buffer rounds the same way on every ISA and in the scalar reference.
add_compile_options(-ffp-contract=off -Wall -Wextra)
if(TESSERA_WERROR)
  add_compile_options(-Werror)
endif()
if(TESSERA_SANITIZE)
  add_compile_options(-fsanitize=${TESSERA_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  # Lets simd/config.h drop inlining that only serves speed (TESSERA_LAMBDA_INLINE).
  add_compile_definitions(TESSERA_SANITIZED=1)
  # CI builds the tree twice more with sanitizers on 2 cores, so their compile time counts.
  # -O1 (after the build type's -O2 on the command line, so it wins) is what the ASan
  # documentation recommends and halves the compile time of the large kernel TUs (the ASan
  # scalar shading TU: 133 s at -O2, 62 s at -O1). Reports need the line tables, not a
  # debugger's variable locations: without var-tracking (GCC) that TU took 296 s at -O2.
  add_compile_options(-O1)
  if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
    add_compile_options(-fno-var-tracking)
  endif()
  add_link_options(-fsanitize=${TESSERA_SANITIZE})
endif()

# Executables land in build/bin so that scripts can rely on build/bin/tessera.
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

find_package(glm CONFIG REQUIRED)
find_package(TBB REQUIRED)
find_package(embree 3 REQUIRED)
find_package(OpenEXR REQUIRED)
find_package(nlohmann_json REQUIRED)
find_path(TINYGLTF_INCLUDE_DIR tiny_gltf.h REQUIRED)
find_path(STB_INCLUDE_DIR stb_image.h PATH_SUFFIXES stb REQUIRED)

# Shared scenes live beside the checkout; tests and benches read them in place.
set(TESSERA_SHARED_DIR "${CMAKE_SOURCE_DIR}/../shared" CACHE PATH "The shared/ folder (scenes, spec vectors)")

add_subdirectory(simd)
add_subdirectory(scene)
add_subdirectory(core)
add_subdirectory(tools)
if(TESSERA_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(TESSERA_BUILD_BENCH)
  add_subdirectory(bench)
endif()
