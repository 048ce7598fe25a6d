cmake_minimum_required(VERSION 3.18)
project(hs-tool VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(HSTOOL_BUILD_TESTS "Build unit and CLI tests" ON)
option(HSTOOL_BUILD_BENCH "Build Google Benchmark kernels" OFF)
option(HSTOOL_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)
option(HSTOOL_FUZZ "Build the libFuzzer targets (clang; implies the sanitizers; scripts/fuzz.sh)" OFF)
# Unity build (CMake's UNITY_BUILD: the library's sources compiled a batch at a
# time): the Eigen, nlohmann-json and Simbody templates are instantiated once per batch instead of once
# per file: a clean -j2 build of the library took 222 s (394 s CPU) against 405 s (667 s CPU) here. scripts/setup.sh (so CI) turns it on; it is
# off by default because an edit then recompiles its whole batch.
option(HSTOOL_UNITY "Unity build of the library (faster clean builds; the tests stay one file per translation unit)" OFF)

include(GNUInstallDirs)

find_package(Simbody REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CGAL REQUIRED)
find_package(Threads REQUIRED)
# urdfdom: the URDF parser ROS uses (lib/src/model/urdf.cpp only). Its config has no version file.
find_package(urdfdom REQUIRED)

# Warnings for our own code only (third-party headers are included as SYSTEM).
set(HSTOOL_WARNINGS -Wall -Wextra)
if(HSTOOL_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "HSTOOL_FUZZ needs clang (CXX=clang++): libFuzzer is clang's")
  endif()
  set(HSTOOL_SANITIZE ON)
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()
if(HSTOOL_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

set(HSTOOL_DATADIR "${CMAKE_INSTALL_FULL_DATADIR}/hs-tool")

add_subdirectory(lib)
add_subdirectory(apps/hs-tool)

if(HSTOOL_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(HSTOOL_BUILD_BENCH)
  add_subdirectory(bench)
endif()

install(DIRECTORY configs/ DESTINATION ${CMAKE_INSTALL_DATADIR}/hs-tool/configs)
install(DIRECTORY man/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 FILES_MATCHING PATTERN "*.1")
