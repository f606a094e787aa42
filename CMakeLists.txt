# hofa: model spec -> GiNaC derivation of the modified HOFA law -> generated C++ -> runtime.
cmake_minimum_required(VERSION 3.20)
project(hofa VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

option(HOFA_BUILD_TESTS "Build the GoogleTest suite" ON)
option(HOFA_BUILD_BENCHMARKS "Build hofa_bench (Google Benchmark)" ON)
option(HOFA_BUILD_PYTHON "Build the Python package (pybind11), where /usr/bin/python3 and pybind11 are" ON)
option(HOFA_WITH_MUJOCO "Build the MuJoCo plant (libmujoco-dev); OFF builds one that says what is missing" ON)
option(HOFA_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(HOFA_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

# One rounding per operation (no fused multiply-add where the processor has one), as hofa
# compiles the laws it runs: a trial's numbers are then the same in every build of its law.
add_compile_options(-ffp-contract=off)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GINAC REQUIRED IMPORTED_TARGET ginac)

# Warnings as errors on our own targets only (a function, not an interface library, so
# that nothing of it leaks into the exported package).
function(hofa_strict target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Werror)
endfunction()

add_subdirectory(runtime)
add_subdirectory(derive)
if(HOFA_BUILD_PYTHON)
  add_subdirectory(python)
endif()
include(cmake/hofaAddController.cmake)
include(cmake/install.cmake)

if(HOFA_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()

if(HOFA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
