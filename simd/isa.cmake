# SPDX-License-Identifier: Apache-2.0
#
# simd/isa.cmake — which ISA variants Tessera compiles, their flags, and the function that
# builds a list of *_isa.cpp files once per variant (style.md section 6). Included by
# simd/CMakeLists.txt; CMake functions are global, so core/, tests/ and bench/ call them.

# Only the cache variable TESSERA_ISAS and the functions below are global (CMake functions
# are; plain variables set here would stay in simd/'s scope), so they are the whole interface.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64|i.86)$")
  set(TESSERA_ISAS "scalar;sse41;avx2;avx512" CACHE STRING
      "ISA variants to compile: scalar plus any of sse41;avx2;avx512")
else()
  set(TESSERA_ISAS "scalar" CACHE STRING "ISA variants to compile (only scalar off x86)")
endif()
foreach(isa IN LISTS TESSERA_ISAS)
  if(NOT isa MATCHES "^(scalar|sse41|avx2|avx512)$")
    message(FATAL_ERROR "TESSERA_ISAS: unknown ISA '${isa}' (known: scalar;sse41;avx2;avx512)")
  endif()
endforeach()
if(NOT "scalar" IN_LIST TESSERA_ISAS)
  message(FATAL_ERROR "TESSERA_ISAS must contain scalar, the reference and runtime fallback")
endif()

# tessera_isa_flags(<isa> <outvar>): the compile options of one variant. Each level's CPU
# check in simd/cpu_features.cpp lists exactly what these flags let the compiler assume.
function(tessera_isa_flags isa outvar)
  if(MSVC)
    set(avx2 /arch:AVX2)
    set(avx512 /arch:AVX512)
    set(sse41 "")
  else()
    set(sse41 -msse4.1)
    set(avx2 -mavx2 -mfma -mbmi -mbmi2 -mlzcnt -mf16c)
    set(avx512 ${avx2} -mavx512f -mavx512vl -mavx512bw -mavx512dq -mavx512cd)
  endif()
  if(isa STREQUAL "scalar")
    set(${outvar} "" PARENT_SCOPE)
  elseif(isa MATCHES "^(sse41|avx2|avx512)$")
    set(${outvar} ${${isa}} PARENT_SCOPE)
  else()
    message(FATAL_ERROR "tessera_isa_flags: unknown ISA '${isa}'")
  endif()
endfunction()

# tessera_add_isa_variants(<target> PREFIX <name> SOURCES <files...> [LIBRARIES <libs...>])
# For each ISA in TESSERA_ISAS, builds SOURCES as the OBJECT library <name>_<isa> with
# TESSERA_ISA_NS=<isa> and that ISA's flags, linked (for usage requirements) to tessera_simd
# and LIBRARIES, and adds its objects to <target>. E.g. in core/:
#   tessera_add_isa_variants(tessera_core PREFIX tessera_core
#                            SOURCES raster_isa.cpp shade_isa.cpp LIBRARIES tessera_scene)
# The objects go in lowest ISA first: linking them straight into an executable, ld keeps
# the first copy of a weak symbol, so an inline function that escaped the ISA namespaces (a
# std:: or gtest template) resolves to its scalar, baseline-flag copy. Inside a static
# library that order is not guaranteed: kernels keep every symbol in the ISA namespaces.
function(tessera_add_isa_variants target)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "PREFIX" "SOURCES;LIBRARIES")
  if(NOT arg_PREFIX OR NOT arg_SOURCES)
    message(FATAL_ERROR "tessera_add_isa_variants(${target}): PREFIX and SOURCES are required")
  endif()
  foreach(isa scalar sse41 avx2 avx512)   # lowest first, as enum class Isa
    if(NOT isa IN_LIST TESSERA_ISAS)
      continue()
    endif()
    set(objects ${arg_PREFIX}_${isa})
    tessera_isa_flags(${isa} flags)
    add_library(${objects} OBJECT ${arg_SOURCES})
    target_compile_definitions(${objects} PRIVATE TESSERA_ISA_NS=${isa})
    target_compile_options(${objects} PRIVATE ${flags})
    target_link_libraries(${objects} PRIVATE tessera_simd ${arg_LIBRARIES})
    target_sources(${target} PRIVATE $<TARGET_OBJECTS:${objects}>)
  endforeach()
  target_link_libraries(${target} PRIVATE tessera_simd)
endfunction()
