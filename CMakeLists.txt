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
option(HLAD_COVERAGE "Build host code with gcov instrumentation (make coverage)" OFF)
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
    add_compile_options(--coverage)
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
