# The CAN HAL: the interface the core knows, and its backends (see hal/README in the main README).
add_library(hlad_hal INTERFACE)
target_include_directories(hlad_hal INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/..)

file(GLOB HLAD_HAL_MODULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/module.cmake
                                             ${CMAKE_CURRENT_SOURCE_DIR}/module.cmake)
foreach(module ${HLAD_HAL_MODULES})
  include(${module})
endforeach()
