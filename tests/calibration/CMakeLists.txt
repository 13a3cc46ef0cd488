# Calibration and report: the parameter file's references and writer, the calibration's
# determinism and anchors, the report against metrics.csv and the checked-in docs/results.md.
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
# The shipped parameters reproduce docs/results.md (`make results` refreshes it after a
# deliberate change of the parameters or the models, in the same commit).
hlad_add_test(test_report SOURCES test_report.cpp LIBS hlad_sim_experiments LABELS calibration TIMEOUT 300)
target_compile_definitions(test_report PRIVATE
                           HLAD_PARAMS_FILE="${PROJECT_SOURCE_DIR}/firmware/params/hlad.params"
                           HLAD_RESULTS_MD="${PROJECT_SOURCE_DIR}/docs/results.md"
                           HLAD_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
