# SPDX-License-Identifier: Apache-2.0
#
# check_no_static_init.cmake — ctest IsaKernels.NoStaticInitializers: no object of a
# per-ISA kernel library (core/*_isa.cpp, once per ISA) may contain start-up code. Such code
# runs when the program loads, before any CPU check, with the TU's ISA flags: an AVX-512
# instruction there kills every Tessera binary with SIGILL on a CPU without AVX-512 (the
# per-ISA SIMD tests once did exactly that under ASan; tests/simd/isa_test.h).
# Usage: cmake -DNM=<nm> -DOBJECTS=<a.o|b.o|...> -P check_no_static_init.cmake
string(REPLACE "|" ";" objects "${OBJECTS}")
list(LENGTH objects count)
if(count EQUAL 0)
  message(FATAL_ERROR "no objects to check")
endif()
set(bad "")
foreach(obj IN LISTS objects)
  execute_process(COMMAND ${NM} ${obj} OUTPUT_VARIABLE symbols RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${NM} ${obj} failed")
  endif()
  # GCC and Clang name a TU's dynamic initialisation _GLOBAL__sub_I_*.
  if(symbols MATCHES "_GLOBAL__sub_I_")
    list(APPEND bad ${obj})
  endif()
endforeach()
if(bad)
  message(FATAL_ERROR "start-up code (a dynamic initializer) in per-ISA kernel objects: ${bad}")
endif()
message(STATUS "${count} per-ISA kernel objects, none with start-up code")
