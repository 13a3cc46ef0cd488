# Mixed traffic in SUMO (docs/traffic.md, "Tests"): the metrics and the object slots on hand-made
# traces (no SUMO); the metrics failing where they must in SUMO itself (a scripted hard cut-in, a
# forced overlap; hlad's ECU in the loop, ~2 s); the command line: bad input, determinism,
# in-process against TraCI, shards through GNU parallel, SUMO missing (~30 s).
hlad_add_test(test_traffic_metrics SOURCES test_traffic_metrics.cpp LIBS hlad_sim_experiments LABELS traffic)
hlad_add_test(test_traffic_sumo SOURCES test_traffic_sumo.cpp LIBS hlad_sim_experiments LABELS traffic
              TIMEOUT 120)
target_compile_definitions(test_traffic_sumo PRIVATE HLAD_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
                           HLAD_TRAFFIC_DATA="${HLAD_TRAFFIC_DATA}" HLAD_TRAFFIC_DEMAND="${HLAD_TRAFFIC_DEMAND}")
add_dependencies(test_traffic_sumo hlad_sumo_inproc hlad_traffic_net)
add_test(NAME test_traffic_cli COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_traffic_cli.sh
         $<TARGET_FILE:hlad-sim> ${CMAKE_CURRENT_BINARY_DIR}/cli_tmp ${HLAD_TRAFFIC_DATA})
set_tests_properties(test_traffic_cli PROPERTIES LABELS "traffic;cli" TIMEOUT 300)
# The curve and the three-lane motorway with hlad's ECU: no collision, on the road, lane changes
# (both ways on three lanes), and the refusals of an unknown road or a net that is not it.
add_test(NAME test_traffic_roads COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test_traffic_roads.sh
         $<TARGET_FILE:hlad-sim> ${CMAKE_CURRENT_BINARY_DIR}/roads_tmp ${HLAD_TRAFFIC_DATA}
         ${PROJECT_SOURCE_DIR}/host_sim/sumo/road)
set_tests_properties(test_traffic_roads PROPERTIES LABELS "traffic;cli" TIMEOUT 600)
