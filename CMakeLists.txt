cmake_minimum_required(VERSION 3.22)
project(Colocate VERSION 0.1.0 LANGUAGES CXX)

# Colocate: calibration and registration service for visual-haptic workbenches.
# Layout: calib/ (pure mathematics: Eigen + Ceres), storage/ (SQLite), server/ (DDS service),
# clients/ (command line, application library, simulator), tests/, deploy/.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(COLOCATE_WERROR "Treat compiler warnings as errors" ON)
option(COLOCATE_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(COLOCATE_BUILD_TESTS "Build the GoogleTest suites" ON)
option(COLOCATE_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(COLOCATE_FUZZ "Build the libFuzzer targets (tests/fuzz; clang only)" OFF)

# Project-wide warning flags, applied to Colocate's own targets only (not to generated code).
add_library(colocate_warnings INTERFACE)
target_compile_options(colocate_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
                                                   -Wnon-virtual-dtor)
if(COLOCATE_WERROR)
  target_compile_options(colocate_warnings INTERFACE -Werror)
endif()

if(COLOCATE_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Under ASan Eigen switches to its hand-made aligned allocator, while Debian's prebuilt
  # libceres.a uses plain malloc: the two instantiations of the same Eigen templates (e.g.
  # JacobiSVD<MatrixXd>) then free each other's memory wrongly. glibc and ASan both return
  # 16-byte aligned blocks on x86_64, so keep Eigen's normal allocator.
  add_compile_definitions(EIGEN_MALLOC_ALREADY_ALIGNED=1)
endif()

if(COLOCATE_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "COLOCATE_FUZZ needs clang (CXX=clang++): libFuzzer is clang's")
  endif()
  # Coverage feedback for libFuzzer in every library a fuzz target links; the targets
  # themselves link -fsanitize=fuzzer (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link)
  # Without ASan's runtime the coverage callbacks need the fuzzer runtime at link time.
  add_link_options(-fsanitize=fuzzer-no-link)
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(Threads REQUIRED)
find_package(fastcdr REQUIRED)
find_package(fastrtps REQUIRED)
# OpenSSL's libcrypto: idl/dds/peer_identity.cpp only (announced certificate subjects).
find_package(OpenSSL REQUIRED)

add_subdirectory(calib)
add_subdirectory(idl)
add_subdirectory(storage)

add_subdirectory(clients)
add_subdirectory(server)

if(COLOCATE_BUILD_TESTS)
  find_package(GTest REQUIRED)
  enable_testing()
  include(GoogleTest)
  add_subdirectory(tests)
endif()
