# SPDX-License-Identifier: Apache-2.0
# One GoogleTest executable per folder, mirroring the source tree: tests/core/foo_test.cpp
# tests core/foo.cpp. ctest labels name the folder.
find_package(GTest REQUIRED)
include(GoogleTest)

set(TESSERA_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

function(tessera_test_folder folder)
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${folder}/*.cpp)
  list(FILTER sources EXCLUDE REGEX "_isa\\.cpp$")   # per-ISA: tessera_add_isa_variants()
  if(NOT sources)
    return()
  endif()
  set(name tessera_${folder}_tests)
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_definitions(${name} PRIVATE
    TESSERA_SHARED_DIR="${TESSERA_SHARED_DIR}"
    TESSERA_TEST_DATA_DIR="${TESSERA_TEST_DATA_DIR}"
    TESSERA_BINARY="$<IF:$<TARGET_EXISTS:tessera>,$<TARGET_FILE:tessera>,tessera-not-built>")
  if(TARGET tessera AND folder MATCHES "^(tools|golden)$")
    add_dependencies(${name} tessera)  # tests that run the command line need it built
  endif()
  gtest_discover_tests(${name} PROPERTIES LABELS ${folder} DISCOVERY_TIMEOUT 120)
endfunction()

tessera_test_folder(simd tessera_simd)
# tests/simd/*_test_isa.cpp: once per ISA with its flags, each checked against simd/scalar.
file(GLOB simd_isa_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/simd/*_test_isa.cpp)
tessera_add_isa_variants(tessera_simd_tests PREFIX tessera_simd_tests
                         SOURCES ${simd_isa_tests} LIBRARIES GTest::gtest)
find_package(ZLIB REQUIRED)  # tests/scene: PNGs deflated at zlib's best
tessera_test_folder(scene tessera_gltf tessera_image OpenEXR::OpenEXR nlohmann_json::nlohmann_json
                    ZLIB::ZLIB)
target_include_directories(tessera_scene_tests PRIVATE ${STB_INCLUDE_DIR})
tessera_test_folder(core tessera_core tessera_gltf nlohmann_json::nlohmann_json)
tessera_test_folder(tools tessera_tools nlohmann_json::nlohmann_json)
tessera_test_folder(golden tessera_tools nlohmann_json::nlohmann_json)

# The per-ISA kernel objects carry no start-up code (tests/support/check_no_static_init.cmake).
set(isa_kernel_objects "")
foreach(isa IN LISTS TESSERA_ISAS)
  list(APPEND isa_kernel_objects "$<TARGET_OBJECTS:tessera_core_${isa}>")
endforeach()
add_test(NAME IsaKernels.NoStaticInitializers
         COMMAND ${CMAKE_COMMAND} -DNM=${CMAKE_NM} "-DOBJECTS=$<JOIN:${isa_kernel_objects},|>"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/support/check_no_static_init.cmake)
set_tests_properties(IsaKernels.NoStaticInitializers PROPERTIES LABELS core)
