# The simulator: metrics, plant, scenarios and the CAN side (fast, no ECU); closed-loop runs with
# the firmware ECU cycle (every case of both sets for both models, on 2 threads, ~3 s).
hlad_add_test(test_sim_metrics SOURCES test_sim_metrics.cpp LIBS hlad_sim_loop LABELS sim)
hlad_add_test(test_sim_vehicle_bus SOURCES test_sim_vehicle_bus.cpp LIBS hlad_sim_loop LABELS sim)
hlad_add_test(test_sim_road SOURCES test_sim_road.cpp LIBS hlad_sim_loop LABELS sim)
hlad_add_test(test_sim_curve SOURCES test_sim_curve.cpp LIBS hlad_sim_loop LABELS sim)
hlad_add_test(test_sim_lanes SOURCES test_sim_lanes.cpp LIBS hlad_sim_loop LABELS sim)
hlad_add_test(test_sim_closed_loop SOURCES test_sim_closed_loop.cpp LIBS hlad_sim_experiments LABELS sim
              TIMEOUT 240)
target_compile_definitions(test_sim_closed_loop PRIVATE
                           HLAD_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
# No collision anywhere, and the paper's qualitative findings (Sec. V) as asserted facts.
hlad_add_test(test_sim_findings SOURCES test_sim_closed_loop.cpp LIBS hlad_sim_experiments LABELS sim
              TIMEOUT 240)
target_compile_definitions(test_sim_findings PRIVATE HLAD_SIM_FINDINGS=1
                           HLAD_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
# The paper's findings as asserted facts: no collision in any of the 36 runs; HLM-B
# changes lanes earlier and faster and drives faster than HLM-A in every constant-speed case; in
# case 3 the host yields to the assertive competitors more often than to the cautious one.
set_tests_properties(test_sim_findings PROPERTIES LABELS "sim;findings" TIMEOUT 300)
# The command line (exit codes, error messages naming the flag or file, the run's files).
add_test(NAME test_sim_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_cli.sh
         $<TARGET_FILE:hlad-sim> ${CMAKE_CURRENT_BINARY_DIR}/cli_tmp)
set_tests_properties(test_sim_cli PROPERTIES LABELS "sim;cli" TIMEOUT 120)
# host_sim's layering: no lower layer includes a higher one, no Eigen in host_sim.
add_test(NAME test_sim_layers COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_layers.sh ${PROJECT_SOURCE_DIR})
set_tests_properties(test_sim_layers PROPERTIES LABELS "sim" TIMEOUT 30)
# The BELCM study: its invariants, and the shipped parameters reproduce docs/belcm.md.
hlad_add_test(test_belcm_study SOURCES test_belcm_study.cpp LIBS hlad_sim_experiments LABELS sim TIMEOUT 300)
target_compile_definitions(test_belcm_study PRIVATE HLAD_BELCM_MD="${PROJECT_SOURCE_DIR}/docs/belcm.md"
                           HLAD_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp")
