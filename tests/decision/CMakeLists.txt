hlad_add_test(test_decision SOURCES test_decision.cpp LIBS hlad_firmware)

# hlad-sim decide: good and bad inputs (exit code and the message naming the flag).
function(hlad_decide_cli_test name rc)
  cmake_parse_arguments(D "" "OUT;ERR" "ARGS" ${ARGN})
  string(REPLACE ";" "|" args "${D_ARGS}")  # a ;-list would split into separate arguments
  set(defs -DSIM=$<TARGET_FILE:hlad-sim> -DEXPECT_RC=${rc} "-DARGS=${args}")
  if(D_OUT)
    list(APPEND defs "-DEXPECT_OUT=${D_OUT}")
  endif()
  if(D_ERR)
    list(APPEND defs "-DEXPECT_ERR=${D_ERR}")
  endif()
  add_test(NAME ${name} COMMAND ${CMAKE_COMMAND} ${defs} -P ${CMAKE_CURRENT_SOURCE_DIR}/decide_cli.cmake)
  set_tests_properties(${name} PROPERTIES LABELS "unit;sim" TIMEOUT 30)
endfunction()
set(HLAD_DECIDE_LINE "^hv_alpha=(-1|0|1) hv_ax=-?[0-9]+\\.[0-9] nv_ax=-?[0-9]+\\.[0-9] solution=(nash|security) hv_cost=[0-9.]+ nv_cost=[0-9.]+\n$")
hlad_decide_cli_test(test_decide_cli_slow_leader_changes_lane 0
  ARGS --model HLM-A --host -100,-3,12 --leader -75,-3,5 --neighbour -150,1,10
  OUT "^hv_alpha=-1 hv_ax=-?[0-9.]+ nv_ax=-?[0-9.]+ solution=nash hv_cost=[0-9.]+ nv_cost=[0-9.]+\n$")
hlad_decide_cli_test(test_decide_cli_free_road_accelerates 0
  ARGS --model HLM-B --host 0,-3,10 OUT "^hv_alpha=0 hv_ax=2\\.0 nv_ax=0\\.0 solution=nash hv_cost=[0-9.]+ nv_cost=0\\.000\n$")
hlad_decide_cli_test(test_decide_cli_aggressive_neighbour_yields 0
  ARGS --model HLM-A --host -100,-3,12 --leader -65,-3,5 --neighbour -110,1,12 --kappa-neighbour 0.8
  OUT "^hv_alpha=0 ")
hlad_decide_cli_test(test_decide_cli_line_format 0
  ARGS --model HLM-B --host -100,-3,12 --leader -65,-3,5 --neighbour -110,1,12 OUT "${HLAD_DECIDE_LINE}")
hlad_decide_cli_test(test_decide_cli_rejects_bad_host 2 ARGS --model HLM-A --host 1,2 ERR "--host")
hlad_decide_cli_test(test_decide_cli_rejects_missing_host 2 ARGS --model HLM-A ERR "--host")
hlad_decide_cli_test(test_decide_cli_rejects_bad_model 2 ARGS --model HLM-C --host 0,-3,10 ERR "--model")
hlad_decide_cli_test(test_decide_cli_rejects_bad_kappa 2
  ARGS --model HLM-A --host 0,-3,10 --kappa-host 1.5 ERR "--kappa-host")
hlad_decide_cli_test(test_decide_cli_rejects_text_speed 2
  ARGS --model HLM-A --host 0,-3,fast ERR "--host")
hlad_decide_cli_test(test_decide_cli_rejects_missing_value 2 ARGS --model HLM-A --host 0,-3,10 --leader ERR "--leader")

# Not a test: the per-slice instruction probe for tools/decision_callgrind.sh.
add_executable(decision_slice_probe decision_slice_probe.cpp)
target_link_libraries(decision_slice_probe PRIVATE hlad_firmware)
hlad_host_target(decision_slice_probe)
