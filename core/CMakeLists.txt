# SPDX-License-Identifier: Apache-2.0
# tessera_core: the pipeline (camera, stages 1-6, frame targets, renderer facade).
# The *_isa.cpp kernels are compiled once per ISA into OBJECT libraries (see simd/).
file(GLOB TESSERA_CORE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
list(FILTER TESSERA_CORE_SOURCES EXCLUDE REGEX "_isa\\.cpp$")
add_library(tessera_core STATIC ${TESSERA_CORE_SOURCES})
target_include_directories(tessera_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(tessera_core PUBLIC tessera_scene tessera_simd glm::glm TBB::tbb)

# Per-ISA kernels (simd/isa.cmake): each *_isa.cpp built once per variant in TESSERA_ISAS.
file(GLOB TESSERA_CORE_ISA_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_isa.cpp)
tessera_add_isa_variants(tessera_core PREFIX tessera_core SOURCES ${TESSERA_CORE_ISA_SOURCES})

# Scheduler backend (scheduler.h): tbb by default, std for ThreadSanitizer builds.
set(TESSERA_PARALLEL_BACKEND "tbb" CACHE STRING "Parallel backend of core/: tbb or std (ThreadSanitizer)")
if(TESSERA_PARALLEL_BACKEND STREQUAL "std")
  target_compile_definitions(tessera_core PRIVATE TESSERA_PARALLEL_STD=1)
elseif(NOT TESSERA_PARALLEL_BACKEND STREQUAL "tbb")
  message(FATAL_ERROR "TESSERA_PARALLEL_BACKEND must be tbb or std")
endif()
