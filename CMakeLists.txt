# hlad: one CMake project, two configurations.
#   host:  cmake -B build            (firmware + HAL + generators + tests + host_sim, exes in build/bin)
#   arm:   cmake -B build/arm -DCMAKE_TOOLCHAIN_FILE=cmake/arm-none-eabi.cmake -DHLAD_HOST_BIN=build/bin
#          (firmware + HAL + ECU images; code generators are the host build's, like LLVM's NATIVE tools)
cmake_minimum_required(VERSION 3.20)
project(hlad VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(HladFlags)
include(HladTools)

option(HLAD_SANITIZE "Build host code with ASan+UBSan" OFF)
option(HLAD_COVERAGE "Instrument the firmware and HAL for gcov (make coverage)" OFF)
set(HLAD_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${HLAD_GENERATED_DIR}/hlad)

if(NOT CMAKE_CROSSCOMPILING)
  set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
  if(HLAD_SANITIZE)
    # vptr checks need RTTI, which the core is built without.
    add_compile_options(-fsanitize=address,undefined -fno-sanitize=vptr -fno-sanitize-recover=all
                        -fno-omit-frame-pointer)
    add_link_options(-fsanitize=address,undefined -fno-sanitize=vptr)
  endif()
  if(HLAD_COVERAGE)
    # Only the functions of firmware/ and hal/ files get counters, wherever they are compiled (the
    # tests' and tools' own loops stay fast); atomic, since hlad-sim runs ECUs on threads and
    # plain counters race (gcov then reports negative branch counts).
    # The files as GCC names them: the repository path, then firmware/ or hal/ reached directly or
    # through an include directory such as tests/.. (not tests/hal/).
    string(REGEX REPLACE "([][+.*()^$?|\\\\{}])" "\\\\\\1" hlad_root_re "${PROJECT_SOURCE_DIR}")
    add_compile_options(--coverage -fprofile-update=atomic
                        "-fprofile-filter-files=^${hlad_root_re}/([^/]+/\\.\\./)*(firmware|hal)/")
    add_link_options(--coverage)
  endif()
  add_subdirectory(tools/gen)      # build-time generators (host only)
endif()

add_subdirectory(firmware)
add_subdirectory(hal)
add_subdirectory(can_dbc)

if(NOT CMAKE_CROSSCOMPILING)
  enable_testing()
  add_subdirectory(host_sim)
  add_subdirectory(tests)
else()
  add_subdirectory(firmware/target)
endif()
