# The DBC and its generator (host tool) producing the C++ codec in the build tree.
file(GLOB HLAD_DBC_MODULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/module.cmake)
foreach(module ${HLAD_DBC_MODULES})
  include(${module})
endforeach()
