# The ECU core: one static library, the same sources on host and target.
# Each module folder carries a module.cmake that adds its sources (and any generated data) to
# hlad_firmware, so a new module is a new folder; firmware/target/ is the MCU image (cross only).
add_library(hlad_firmware STATIC)
hlad_core_target(hlad_firmware)
target_include_directories(hlad_firmware PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/..            # #include "firmware/fixed/fixed.hpp"
  ${HLAD_GENERATED_DIR})                    # #include "hlad/params.hpp" (generated)

file(GLOB HLAD_FIRMWARE_MODULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/module.cmake)
list(SORT HLAD_FIRMWARE_MODULES)
foreach(module ${HLAD_FIRMWARE_MODULES})
  include(${module})
endforeach()
