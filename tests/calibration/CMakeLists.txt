# Calibration and report (issue 9): the parameter file's references and writer, the calibration's
# determinism and anchors, the report against metrics.csv and the checked-in summary.
hlad_add_test(test_params_file SOURCES test_params_file.cpp LIBS hlad_params_file LABELS calibration)
target_compile_definitions(test_params_file PRIVATE
                           HLAD_PARAMS_FILE="${PROJECT_SOURCE_DIR}/firmware/params/hlad.params"
                           HLAD_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
target_include_directories(test_params_file PRIVATE ${HLAD_GENERATED_DIR})
hlad_add_test(test_calibration SOURCES test_calibration.cpp LIBS hlad_sim_experiments LABELS calibration
              TIMEOUT 300)
target_compile_definitions(test_calibration PRIVATE
                           HLAD_PARAMS_FILE="${PROJECT_SOURCE_DIR}/firmware/params/hlad.params"
                           HLAD_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
# The checked-in parameters reproduce the checked-in report summary (expected_summary.md: copy
# build/results/summary.md there after a calibration, with the parameter file, in one commit).
hlad_add_test(test_report SOURCES test_report.cpp LIBS hlad_sim_experiments LABELS calibration TIMEOUT 300)
target_compile_definitions(test_report PRIVATE
                           HLAD_PARAMS_FILE="${PROJECT_SOURCE_DIR}/firmware/params/hlad.params"
                           HLAD_EXPECTED_SUMMARY="${CMAKE_CURRENT_SOURCE_DIR}/expected_summary.md"
                           HLAD_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
