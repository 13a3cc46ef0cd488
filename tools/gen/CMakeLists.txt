# Build-time generators (host only). Each writes generated sources into ${HLAD_GENERATED_DIR}.
file(GLOB HLAD_GEN_MODULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
list(SORT HLAD_GEN_MODULES)
foreach(module ${HLAD_GEN_MODULES})
  include(${module})
endforeach()
