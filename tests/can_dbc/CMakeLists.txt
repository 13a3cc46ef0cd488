# The CAN codec generated from can_dbc/hlad.dbc, the generator on a layout-test DBC, and
# hlad-dbcgen's diagnostics on malformed DBCs (tests/can_dbc/bad/, expectations in EXPECTED).
hlad_add_test(test_can_codec SOURCES test_can_codec.cpp LIBS hlad_can_codec LABELS can)
add_dependencies(test_can_codec hlad_can_codec_header)

# A second DBC with the layouts hlad.dbc does not use, generated into its own namespace and
# compiled with the firmware flags like the real codec.
set(LAYOUTS_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
file(MAKE_DIRECTORY ${LAYOUTS_DIR}/hlad_test)
add_custom_command(
  OUTPUT ${LAYOUTS_DIR}/hlad_test/layouts_codec.hpp ${LAYOUTS_DIR}/hlad_test/layouts_codec.cpp
         ${LAYOUTS_DIR}/hlad_test/layouts_codec_ops.hpp
  COMMAND hlad-dbcgen ${CMAKE_CURRENT_SOURCE_DIR}/layouts.dbc
          --header ${LAYOUTS_DIR}/hlad_test/layouts_codec.hpp
          --source ${LAYOUTS_DIR}/hlad_test/layouts_codec.cpp
          --ops ${LAYOUTS_DIR}/hlad_test/layouts_codec_ops.hpp
          --namespace hlad::can_layouts --include hlad_test/layouts_codec.hpp
  DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/layouts.dbc hlad-dbcgen
  COMMENT "Generating the layout-test codec from layouts.dbc")
add_library(hlad_can_layouts_codec STATIC ${LAYOUTS_DIR}/hlad_test/layouts_codec.cpp)
hlad_core_target(hlad_can_layouts_codec)
target_include_directories(hlad_can_layouts_codec PUBLIC ${LAYOUTS_DIR} ${PROJECT_SOURCE_DIR})
hlad_add_test(test_can_codec_layouts SOURCES test_can_codec_layouts.cpp LIBS hlad_can_layouts_codec LABELS can)

# Every malformed DBC: non-zero exit and "<file>:<line>: <expected text>".
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/bad/EXPECTED bad_cases REGEX "^[^#]")
foreach(row ${bad_cases})
  string(REPLACE "|" ";" fields "${row}")
  list(GET fields 0 bad_file)
  list(GET fields 1 bad_line)
  list(GET fields 2 bad_text)
  get_filename_component(bad_name ${bad_file} NAME_WE)
  set(out ${CMAKE_CURRENT_BINARY_DIR}/bad_out/${bad_name})
  file(MAKE_DIRECTORY ${out})
  add_test(NAME test_dbcgen_rejects_${bad_name}
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:hlad-dbcgen>
                   -DDBC=${CMAKE_CURRENT_SOURCE_DIR}/bad/${bad_file} -DLINE=${bad_line}
                   "-DEXPECT=${bad_text}" -DOUT=${out} -P ${CMAKE_CURRENT_SOURCE_DIR}/run_bad_dbc.cmake)
  set_tests_properties(test_dbcgen_rejects_${bad_name} PROPERTIES LABELS "unit;can" TIMEOUT 30)
endforeach()
add_test(NAME test_dbcgen_rejects_a_missing_file
         COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:hlad-dbcgen>
                 -DDBC=${CMAKE_CURRENT_SOURCE_DIR}/bad/does_not_exist.dbc -DLINE=0
                 "-DEXPECT=cannot open file" -DOUT=${CMAKE_CURRENT_BINARY_DIR}/bad_out
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_bad_dbc.cmake)
set_tests_properties(test_dbcgen_rejects_a_missing_file PROPERTIES LABELS "unit;can" TIMEOUT 30)
# The real DBC passes the checker, and the bus-load report prints.
add_test(NAME test_dbcgen_reports_the_bus_load COMMAND hlad-dbcgen ${PROJECT_SOURCE_DIR}/can_dbc/hlad.dbc --report)
set_tests_properties(test_dbcgen_reports_the_bus_load PROPERTIES LABELS "unit;can"
                     PASS_REGULAR_EXPRESSION "bus load \\(worst-case stuffing\\): 172800 bit/s of 500000 = 34.56 %")
# The DBC in a standard tool: Debian's canmatrix (python3-canmatrix, in the system interpreter).
find_program(HLAD_DEBIAN_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
add_test(NAME test_dbc_loads_in_canmatrix
         COMMAND ${HLAD_DEBIAN_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/dbc_in_canmatrix.py $<TARGET_FILE:hlad-dbcgen>
                 ${PROJECT_SOURCE_DIR}/can_dbc/hlad.dbc)
set_tests_properties(test_dbc_loads_in_canmatrix PROPERTIES LABELS "unit;can" TIMEOUT 60)
