cmake_minimum_required(VERSION 3.18)
project(forcechain LANGUAGES CXX)

option(FORCECHAIN_ENABLE_OPENMP "Parallel force loops with OpenMP" ON)
option(FORCECHAIN_ENABLE_CUDA "CUDA driver (not yet written)" OFF)
if(FORCECHAIN_ENABLE_CUDA)
  message(FATAL_ERROR "FORCECHAIN_ENABLE_CUDA: the CUDA driver does not exist yet")
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python 3.11 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

# The CPU driver (cpp/src/cpu/); a CUDA driver will be a second library beside it that
# includes the same kernels from cpp/include/forcechain/.
add_library(forcechain_cpu STATIC
  cpp/src/cpu/Disks.cc cpp/src/cpu/Walls.cc cpp/src/cpu/NeighborList.cc
  cpp/src/cpu/NeighborListSpread.cc
  cpp/src/cpu/Integrators.cc cpp/src/cpu/PairKernel.cc cpp/src/cpu/ListedSlots.cc
  cpp/src/cpu/WallSlots.cc cpp/src/cpu/Screen.cc cpp/src/cpu/Gather.cc cpp/src/cpu/PairLoops.cc
  cpp/src/cpu/System.cc
  cpp/src/cpu/State.cc cpp/src/cpu/Observables.cc cpp/src/cpu/Multiversion.cc
  cpp/src/cpu/Fire.cc)
target_include_directories(forcechain_cpu PUBLIC cpp/include cpp/src cpp/src/cpu)
set_target_properties(forcechain_cpu PROPERTIES POSITION_INDEPENDENT_CODE ON)
# -O3 without -ffast-math: bit-reproducibility and IEEE semantics are part of the contract.
# -ffp-contract=off: no FMA contraction, so results do not depend on the compiler's choice
# (the law's fused multiply-adds are explicit: fmadd in core/Vec2.h).
# -fno-math-errno: sqrt becomes one instruction; IEEE results are unchanged.
target_compile_options(forcechain_cpu PRIVATE -O3 -ffp-contract=off -fno-math-errno -fopenmp-simd -Wall -Wextra)
# The packed contact kernel computes both branches of the Coulomb cap and selects:
# -fno-trapping-math lets GCC if-convert that loop (results unchanged; FP flags unused).
# GCC's generic tuning emulates gathers with scalar loads (slow gathers on older cores);
# the kernel's 12 loads per slot were 40 % of its time so, use the instructions (same
# values loaded, so the same bits).
# -fno-thread-jumps: jump threading split the wet law (wetSlot) on the bridge force's
# s > 0 and the touching test into paths that merge boolean values, which GCC 12's
# vectoriser rejects: the wet kernel then ran scalar, at twice the time per step
# (control flow only; the same operations, so the same bits).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU")
  set(FORCECHAIN_KERNEL_OPTIONS -fno-trapping-math -mtune-ctrl=use_gather -fno-thread-jumps)
else()
  set(FORCECHAIN_KERNEL_OPTIONS -fno-trapping-math)
endif()
# the kernel families (one file each; PairLoops.cc, the scalar loops, without them)
set_source_files_properties(cpp/src/cpu/PairKernel.cc cpp/src/cpu/ListedSlots.cc
                            cpp/src/cpu/WallSlots.cc cpp/src/cpu/Screen.cc cpp/src/cpu/Gather.cc
                            PROPERTIES COMPILE_OPTIONS "${FORCECHAIN_KERNEL_OPTIONS}")
if(FORCECHAIN_ENABLE_OPENMP)
  find_package(OpenMP REQUIRED)
  target_link_libraries(forcechain_cpu PUBLIC OpenMP::OpenMP_CXX)
endif()

option(FORCECHAIN_PROFILE "Keep symbols in the module (for perf)" OFF)
if(FORCECHAIN_PROFILE)
  nanobind_add_module(_core NB_STATIC NOSTRIP bindings/module.cc)
  target_compile_options(forcechain_cpu PRIVATE -g -fno-omit-frame-pointer)
else()
  nanobind_add_module(_core NB_STATIC bindings/module.cc)
endif()
target_compile_options(_core PRIVATE -ffp-contract=off)
target_link_libraries(_core PRIVATE forcechain_cpu)
install(TARGETS _core LIBRARY DESTINATION forcechain)
