# Aggressiveness estimation (docs/model.md, "Aggressiveness"): the kappa table generated from the exact Mamdani inference
# by hlad-kappagen (host tool; the cross build runs the host build's copy), its bilinear lookup,
# the per-vehicle low-pass estimator and the track bank.
# Table size chosen by measurement (`hlad-kappagen --search`): the smallest uniform grid, node
# counts multiples of 4, whose worst bilinear error on the dense 400 x 240 grid is <= 0.005.
set(HLAD_KAPPA_V_INTERVALS 88)
set(HLAD_KAPPA_R_INTERVALS 88)
hlad_tool(HLAD_KAPPAGEN hlad-kappagen)
add_custom_command(
  OUTPUT ${HLAD_GENERATED_DIR}/hlad/kappa_table.hpp
  COMMAND ${HLAD_KAPPAGEN} ${HLAD_GENERATED_DIR}/hlad/kappa_table.hpp
          --nv ${HLAD_KAPPA_V_INTERVALS} --nr ${HLAD_KAPPA_R_INTERVALS} --tol 0.005
  DEPENDS ${HLAD_KAPPAGEN_DEPENDS} ${PROJECT_SOURCE_DIR}/tools/gen/fuzzy_mamdani.hpp
          ${PROJECT_SOURCE_DIR}/tools/gen/kappa_tablegen.cpp
  COMMENT "Generating hlad/kappa_table.hpp from the exact Mamdani inference")
add_custom_target(hlad_kappa_table_header DEPENDS ${HLAD_GENERATED_DIR}/hlad/kappa_table.hpp)
add_dependencies(hlad_firmware hlad_kappa_table_header)
target_sources(hlad_firmware PRIVATE ${CMAKE_CURRENT_LIST_DIR}/aggressiveness.cpp)
