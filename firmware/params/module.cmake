# The one source of truth for every model parameter: hlad.params -> generated hlad/params.hpp
# (constexpr doubles, folded into fixed-point constants at compile time) and params.md (docs).
hlad_tool(HLAD_PARAMGEN hlad-paramgen)
set(HLAD_PARAMS_FILE ${CMAKE_CURRENT_LIST_DIR}/hlad.params CACHE INTERNAL "")
add_custom_command(
  OUTPUT ${HLAD_GENERATED_DIR}/hlad/params.hpp ${HLAD_GENERATED_DIR}/hlad/params.md
  COMMAND ${HLAD_PARAMGEN} ${HLAD_PARAMS_FILE} ${HLAD_GENERATED_DIR}/hlad/params.hpp
          --markdown ${HLAD_GENERATED_DIR}/hlad/params.md
  DEPENDS ${HLAD_PARAMS_FILE} ${HLAD_PARAMGEN_DEPENDS}
  COMMENT "Generating hlad/params.hpp from hlad.params")
add_custom_target(hlad_params_header DEPENDS ${HLAD_GENERATED_DIR}/hlad/params.hpp)
add_dependencies(hlad_firmware hlad_params_header)
