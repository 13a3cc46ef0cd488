# Aggressiveness table generator (docs/model.md, "Aggressiveness"): the exact Mamdani inference -> hlad/kappa_table.hpp.
# Run from firmware/aggressiveness/module.cmake (via hlad_tool, so the cross build uses this host tool).
add_executable(hlad-kappagen ${CMAKE_CURRENT_LIST_DIR}/kappa_tablegen.cpp)
target_include_directories(hlad-kappagen PRIVATE ${PROJECT_SOURCE_DIR})
hlad_host_target(hlad-kappagen)
