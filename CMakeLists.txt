cmake_minimum_required(VERSION 3.25)
project(safehands VERSION 0.1 LANGUAGES CXX)

# ---- build options -------------------------------------------------------------------------
option(SAFEHANDS_NATIVE "Compile for this machine's CPU (-march=native): AVX-512 lanes where present" ON)
option(SAFEHANDS_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SAFEHANDS_BUILD_BENCH "Build the Google Benchmark suite" ON)
option(SAFEHANDS_WITH_MUJOCO "Cross-check physics against MuJoCo (libmujoco-dev) in tests and benchmarks" ON)
option(SAFEHANDS_BUILD_PYTHON "Build the Python module (pybind11) for Debian's /usr/bin/python3" ON)
option(SAFEHANDS_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer (tools/test.sh --sanitize)" OFF)
option(SAFEHANDS_FUZZ "Build the libFuzzer targets only, with clang (tools/fuzz.sh)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# the libraries also go into the Python module, a shared object
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_CXX_FLAGS_RELEASE "-O3")

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

# Determinism: every arithmetic operation individually rounded, so the scalar and SIMD paths
# agree bit for bit (with contraction, fused multiply-adds change the last bits of many results).
# -fno-math-errno lets sqrt vectorize without changing any result. GCC 12's SLP vectorizer fuses
# scalar a*b-c*d+... patterns into vfmaddsub even with contraction off (seen in the quaternion
# product), so it is disabled: the SIMD path is explicit lanes and does not need it.
add_compile_options(-Wall -Wextra -ffp-contract=off -fno-math-errno -fno-tree-slp-vectorize)
# GCC 12 reports false positives from inlined libstdc++ and Eigen AVX-512 code (GCC bugs 105329,
# 105562, 105593: -Wrestrict and -W(maybe-)uninitialized inside std::string and _mm512 intrinsics,
# whose _mm512_undefined_* arguments GCC 12 reports as used uninitialized).
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-restrict -Wno-maybe-uninitialized -Wno-uninitialized)
endif()
if(SAFEHANDS_NATIVE)
  add_compile_options(-march=native)
endif()
if(SAFEHANDS_SANITIZE)
  # every finding stops the test that made it: undefined behaviour is not reported and passed over
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SAFEHANDS_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "SAFEHANDS_FUZZ needs clang (libFuzzer): configure with -DCMAKE_CXX_COMPILER=clang++-14")
  endif()
  # the libraries are instrumented for coverage; the fuzz targets link libFuzzer's main
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  # the instrumentation keeps `omp simd` loops from vectorizing, which clang reports as a warning
  add_compile_options(-Wno-pass-failed)
  add_link_options(-fsanitize=address,undefined)
  set(SAFEHANDS_BUILD_TESTS OFF)
  set(SAFEHANDS_BUILD_BENCH OFF)
  set(SAFEHANDS_BUILD_PYTHON OFF)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)

include(CTest)
add_subdirectory(engine)
add_subdirectory(collision)
add_subdirectory(constraint)
add_subdirectory(robots)
add_subdirectory(tasks)
add_subdirectory(rl)
add_subdirectory(tools)
if(SAFEHANDS_BUILD_PYTHON AND NOT SAFEHANDS_SANITIZE)
  add_subdirectory(python)
endif()
if(SAFEHANDS_BUILD_TESTS AND BUILD_TESTING)
  add_subdirectory(tests)
endif()
if(SAFEHANDS_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
if(SAFEHANDS_BUILD_BENCH)
  add_subdirectory(bench)
endif()

# cmake --install: the command and the benchmarks in bin/, the models and configs in
# share/safehands/ (robots/paths.hpp finds them there from bin/)
include(GNUInstallDirs)
install(TARGETS safehands RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(SAFEHANDS_BUILD_BENCH)
  install(TARGETS engine_bench contact_bench env_bench learner_bench RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
install(DIRECTORY robots/models/ DESTINATION ${CMAKE_INSTALL_DATADIR}/safehands/models)
install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/safehands/configs)
