# Aggressiveness: firmware table/estimator/track bank, the exact inference vs fuzzylite,
# and the `hlad-sim kappa` command line.
find_library(FUZZYLITE_LIBRARY fuzzylite REQUIRED)   # libfuzzylite-dev (host tests only: LGPL, exceptions)
find_path(FUZZYLITE_INCLUDE_DIR fl/Headers.h REQUIRED)

hlad_add_test(test_aggressiveness SOURCES test_aggressiveness.cpp LIBS hlad_firmware)
hlad_add_test(test_fuzzy_vs_fuzzylite SOURCES test_fuzzy_vs_fuzzylite.cpp LIBS ${FUZZYLITE_LIBRARY})
target_include_directories(test_fuzzy_vs_fuzzylite PRIVATE ${FUZZYLITE_INCLUDE_DIR})

add_test(NAME test_hlad_sim_kappa_cli
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_hlad_sim_kappa.sh $<TARGET_FILE:hlad-sim>
                 ${CMAKE_CURRENT_BINARY_DIR})
set_tests_properties(test_hlad_sim_kappa_cli PROPERTIES TIMEOUT 120 LABELS "unit;cli")
