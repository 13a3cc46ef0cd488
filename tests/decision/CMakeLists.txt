hlad_add_test(test_decision SOURCES test_decision.cpp LIBS hlad_firmware)
hlad_add_test(test_decision_properties SOURCES test_decision_properties.cpp LIBS hlad_firmware)
hlad_add_test(test_decision_lanes SOURCES test_decision_lanes.cpp LIBS hlad_firmware)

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
set(HLAD_DECIDE_LINE "^hv_alpha=(-1|0|1) hv_ax=-?[0-9]+\\.[0-9] nv_ax=-?[0-9]+\\.[0-9] solution=(nash|security|none) hv_cost=[0-9.]+ nv_cost=[0-9.]+ reason=[01] room=[01]\n$")
hlad_decide_cli_test(test_decide_cli_slow_leader_changes_lane 0
  ARGS --model HLM-A --host -100,-3,12 --leader -75,-3,5 --neighbour -150,1,10
  OUT "^hv_alpha=-1 hv_ax=-?[0-9.]+ nv_ax=-?[0-9.]+ solution=nash hv_cost=[0-9.]+ nv_cost=[0-9.]+ reason=1 room=1\n$")
hlad_decide_cli_test(test_decide_cli_free_road_accelerates 0
  ARGS --model HLM-B --host 0,-3,10 OUT "^hv_alpha=0 hv_ax=2\\.0 nv_ax=0\\.0 solution=nash hv_cost=[0-9.]+ nv_cost=0\\.000 reason=0 room=1\n$")
hlad_decide_cli_test(test_decide_cli_aggressive_neighbour_yields 0
  ARGS --model HLM-A --host -100,-3,12 --leader -65,-3,5 --neighbour -110,1,12 --kappa-neighbour 0.8
  OUT "^hv_alpha=0 .* reason=1 room=0\n$")
# The first example of docs/model.md, "Decision rules": the NV 40 m behind and slower does not keep
# HLM-B behind a slow leader 25 m ahead (it kept the lane and braked before the safe-gap rule).
hlad_decide_cli_test(test_decide_cli_slower_neighbour_far_behind_changes_lane 0
  ARGS --model HLM-B --host -100,-3,12 --leader -75,-3,5 --neighbour -140,1,8
  OUT "^hv_alpha=-1 .* reason=1 room=1\n$")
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
# The decision map (--sweep): its flag errors, and one small map written (CSV, no gnuplot).
hlad_decide_cli_test(test_decide_cli_sweep_needs_out 2 ARGS --sweep ERR "--out")
hlad_decide_cli_test(test_decide_cli_sweep_rejects_bad_axes 2
  ARGS --sweep leader-gap=0:60:1,speed=0:1:1 --out sweep_bad ERR "--sweep")
hlad_decide_cli_test(test_decide_cli_sweep_rejects_same_variable 2
  ARGS --sweep nv-gap=0:10:1,nv-gap=0:5:1 --out sweep_bad ERR "--sweep")
hlad_decide_cli_test(test_decide_cli_sweep_rejects_bad_scene 2
  ARGS --sweep nv-gap=0:10:1,nv-dv=0:5:1 --leader-speed fast --out sweep_bad ERR "--leader-speed")
hlad_decide_cli_test(test_decide_cli_sweep_writes_a_map 0
  ARGS --sweep leader-gap=10:20:5,leader-speed=4:6:1 --model HLM-B --no-neighbour --no-png
       --out ${CMAKE_CURRENT_BINARY_DIR}/sweep_small
  OUT "^decision map: 9 scenes \\(1 maps x 1 models\\)")

# Not a test: the per-slice instruction probe for tools/decision_callgrind.sh.
add_executable(decision_slice_probe decision_slice_probe.cpp)
target_link_libraries(decision_slice_probe PRIVATE hlad_firmware)
hlad_host_target(decision_slice_probe)

# Not a test: the game's solution and bimatrix hashes over the sweeps (a check for solver rewrites).
add_executable(game_hash_probe game_hash_probe.cpp)
target_link_libraries(game_hash_probe PRIVATE hlad_firmware)
hlad_host_target(game_hash_probe)
hlad_add_test(test_lane_of SOURCES test_lane_of.cpp LIBS hlad_firmware)
