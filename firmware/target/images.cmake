# The ECU images (cross build only), written into the build root:
#   hlad-ecu.elf       STM32F407 (168 MHz, bxCAN CAN1, IWDG), linker script stm32f4/stm32f407.ld
#   hlad-ecu-qemu.elf  QEMU mps2-an386 (Cortex-M4F): the same cycle over the loopback HAL, fed by
#                      a plant compiled into the image, with the instruction-count markers;
#                      semihosting output and exit status.
#   hlad-bench-qemu.elf  QEMU mps2-an386: the hot kernels in fixed point and in float (bench).
# Every compiled object also gets .su (-fstack-usage) and .ci (-fcallgraph-info) files for the
# worst-case stack analysis of `make size` (tools/stack_usage.py).
set(HLAD_TARGET_DIR ${CMAKE_CURRENT_LIST_DIR})
set(HLAD_STACK_FLAGS -fstack-usage -fcallgraph-info=su)
# Flash: the images are built for size (-Os after the Release flags), except the sources that
# carry the cycle's instructions (tools/insn_profile.py), built for speed as a source option (it
# comes last): -O3 where it pays in the worst cycle (the game's predictions, the vehicle model, the
# fixed kernels, SecOC's AES and CMAC; the game with a lower inline limit:
# GCC's -O3 inlining there costs 3.3 KB and buys 700 instructions a solve; and no complete unroll
# of a loop of more than 8 turns: the 13-column loops of the job dispatch unrolled cost 2.7 KB and
# buy nothing, the 6-sample loops stay unrolled), -O2 where -O3 only adds flash (the gap rule, the
# kappa lookup). The BELCM (steering.cpp: -O2 costs 2.2 KB for about 470 instructions a step), the
# APF (0.7 KB for about 200 in the worst cycle), the equilibrium search (once per solve, inside
# its job's weight) and the generated codec (its decoders in 32-bit words, its byte loops unrolled
# by pragma: -0.8 KB against -O3) are built for size. Measured per source in firmware/target/README.md, "Build
# for size, hot sources for speed".
set(HLAD_SIZE_FLAGS -Os)
set_source_files_properties(${PROJECT_SOURCE_DIR}/firmware/decision/game.cpp DIRECTORY ${PROJECT_SOURCE_DIR}/firmware
                            PROPERTIES COMPILE_OPTIONS "-O3;-finline-limit=15;--param=max-completely-peel-times=8")
set(HLAD_SPEED_SOURCES
    vehicle/vehicle_model.cpp fixed/fixmath.cpp fixed/wide.cpp secoc/aes128.cpp secoc/cmac.cpp)
list(TRANSFORM HLAD_SPEED_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/firmware/)
set_source_files_properties(${HLAD_SPEED_SOURCES} DIRECTORY ${PROJECT_SOURCE_DIR}/firmware
                            PROPERTIES COMPILE_OPTIONS -O3)
set(HLAD_BALANCED_SOURCES decision/gap_rule.cpp aggressiveness/aggressiveness.cpp)
list(TRANSFORM HLAD_BALANCED_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/firmware/)
set_source_files_properties(${HLAD_BALANCED_SOURCES} DIRECTORY ${PROJECT_SOURCE_DIR}/firmware
                            PROPERTIES COMPILE_OPTIONS -O2)
# The test harness in the images (the plant, the float bench) keeps the speed build: its float
# code and the bench's float side stay as they were measured.
set_source_files_properties(${PROJECT_SOURCE_DIR}/tests/image/plant.cpp
                            ${PROJECT_SOURCE_DIR}/tests/image/vehicle_bus.cpp
                            ${PROJECT_SOURCE_DIR}/tests/bench/arm/float_kernels.cpp
                            PROPERTIES COMPILE_OPTIONS -O3)

# The firmware and HAL libraries are defined in other directories: add the stack-analysis and
# size flags to each of their compiled targets (no edit of their CMake files needed).
foreach(dir ${PROJECT_SOURCE_DIR}/firmware ${PROJECT_SOURCE_DIR}/hal ${PROJECT_SOURCE_DIR}/can_dbc)
  get_property(dir_targets DIRECTORY ${dir} PROPERTY BUILDSYSTEM_TARGETS)
  foreach(t ${dir_targets})
    get_target_property(t_type ${t} TYPE)
    if(t_type STREQUAL "STATIC_LIBRARY" OR t_type STREQUAL "OBJECT_LIBRARY")
      target_compile_options(${t} PRIVATE ${HLAD_STACK_FLAGS} ${HLAD_SIZE_FLAGS})
    endif()
  endforeach()
endforeach()

# hlad_image(<name> LDSCRIPT <file> SOURCES <...> LIBS <...>)
function(hlad_image name)
  cmake_parse_arguments(I "" "LDSCRIPT" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${I_SOURCES}
                 ${HLAD_TARGET_DIR}/common/startup.cpp
                 ${HLAD_TARGET_DIR}/common/markers.cpp)
  hlad_core_target(${name})
  target_compile_options(${name} PRIVATE ${HLAD_STACK_FLAGS} ${HLAD_SIZE_FLAGS})
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR} ${HLAD_GENERATED_DIR})
  target_link_libraries(${name} PRIVATE ${I_LIBS})
  # -nostartfiles (toolchain) and no syscall stubs: any heap or stdio use fails the link on
  # _sbrk / _write, which is the point. --no-warn-rwx-segments: the RAM segment is rwx by design.
  target_link_options(${name} PRIVATE
    -T${I_LDSCRIPT} -L${HLAD_TARGET_DIR}/common
    -Wl,-Map=${CMAKE_BINARY_DIR}/${name}.map -Wl,--cref -Wl,--print-memory-usage
    -Wl,--no-warn-rwx-segments)
  set_target_properties(${name} PROPERTIES SUFFIX ".elf"
                        RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}
                        LINK_DEPENDS "${I_LDSCRIPT};${HLAD_TARGET_DIR}/common/sections.ld")
endfunction()

file(GLOB HLAD_STM32F4_SOURCES CONFIGURE_DEPENDS ${HLAD_TARGET_DIR}/stm32f4/*.cpp)
hlad_image(hlad-ecu
  LDSCRIPT ${HLAD_TARGET_DIR}/stm32f4/stm32f407.ld
  SOURCES ${HLAD_STM32F4_SOURCES} ${HLAD_TARGET_DIR}/common/cycle.cpp
  LIBS hlad_firmware hlad_hal_bxcan)

# The plant and its CAN side (tests/image/) and the float bench (tests/bench/arm/) are test
# harness, not firmware: single-precision float is allowed there (the image check forbids double).
file(GLOB HLAD_QEMU_SOURCES CONFIGURE_DEPENDS ${HLAD_TARGET_DIR}/qemu/*.cpp)
hlad_image(hlad-ecu-qemu
  LDSCRIPT ${HLAD_TARGET_DIR}/qemu/mps2_an386.ld
  SOURCES ${HLAD_QEMU_SOURCES} ${HLAD_TARGET_DIR}/common/cycle.cpp
          ${PROJECT_SOURCE_DIR}/tests/image/plant.cpp ${PROJECT_SOURCE_DIR}/tests/image/vehicle_bus.cpp
  LIBS hlad_firmware hlad_hal_loopback)

# Kernel bench (fixed point vs float), same board: bench/*.cpp with the qemu vectors/semihosting.
file(GLOB HLAD_BENCH_SOURCES CONFIGURE_DEPENDS ${HLAD_TARGET_DIR}/bench/*.cpp)
hlad_image(hlad-bench-qemu
  LDSCRIPT ${HLAD_TARGET_DIR}/qemu/mps2_an386.ld
  SOURCES ${HLAD_BENCH_SOURCES} ${PROJECT_SOURCE_DIR}/tests/bench/arm/float_kernels.cpp
          ${HLAD_TARGET_DIR}/qemu/vectors.cpp ${HLAD_TARGET_DIR}/qemu/semihost.cpp
          ${HLAD_TARGET_DIR}/qemu/key_slot.cpp
  LIBS hlad_firmware)
