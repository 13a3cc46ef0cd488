# ECU images for the Cortex-M4F (cross build only): see firmware/target/*.cmake.
file(GLOB HLAD_TARGET_MODULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(module ${HLAD_TARGET_MODULES})
  include(${module})
endforeach()
