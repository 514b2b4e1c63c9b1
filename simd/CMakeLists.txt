# SPDX-License-Identifier: Apache-2.0
# tessera_simd: header-only SIMD value types (include dir = project root); links tessera_cpu.
# tessera_cpu:  CPU feature detection, ISA names and streamed fills (stream.h), baseline flags only; its PUBLIC
#               TESSERA_BUILD_<isa>=1 defines tell compiledIsas() and the dispatcher what exists.
include(${CMAKE_CURRENT_LIST_DIR}/isa.cmake)

add_library(tessera_cpu STATIC cpu_features.cpp isa.cpp stream.cpp)
# The streaming-store loops of stream.cpp, the fills of every empty bin, start on a 64-byte
# line wherever the linker puts them: a one-line change elsewhere in the binary moved the
# float loop across a line boundary and the almost empty Triangle frame ran 4.83 ms against
# 3.66 (medians of 6 runs by turns, EPYC VM, 2 threads); aligned, 3.65.
if(CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  set_source_files_properties(stream.cpp PROPERTIES COMPILE_OPTIONS "-falign-loops=64")
endif()
target_include_directories(tessera_cpu PUBLIC ${PROJECT_SOURCE_DIR})
foreach(isa IN LISTS TESSERA_ISAS)
  target_compile_definitions(tessera_cpu PUBLIC TESSERA_BUILD_${isa}=1)
endforeach()

add_library(tessera_simd INTERFACE)
target_include_directories(tessera_simd INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(tessera_simd INTERFACE tessera_cpu)
