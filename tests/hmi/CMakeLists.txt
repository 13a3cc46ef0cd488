# The person in the loop (host_sim/hmi): inputs (mapping files, keyboard, virtual controllers and their
# unplugging, no display needed), scripted drives and their exact replays, and the window
# (screenshots of `drive` and `watch` checked pixel by pixel) under Xvfb (xvfb-run -a).
find_program(HLAD_XVFB_RUN xvfb-run)

# hlad_add_hmi_test(<name> <source> [DISPLAY]): like hlad_add_test; DISPLAY runs it under xvfb-run
# (one at a time: RESOURCE_LOCK), or with SDL's offscreen video driver where Xvfb is missing.
function(hlad_add_hmi_test name source)
  cmake_parse_arguments(T "DISPLAY" "" "" ${ARGN})
  add_executable(${name} ${source})
  target_include_directories(${name} PRIVATE ${CMOCKA_INCLUDE_DIR})
  target_link_libraries(${name} PRIVATE ${CMOCKA_LIBRARY} hlad_reference hlad_sim_hmi)
  target_compile_definitions(${name} PRIVATE HLAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                             HLAD_TEST_TMP="${CMAKE_CURRENT_BINARY_DIR}/tmp"
                             HLAD_SIM_BIN="$<TARGET_FILE:hlad-sim>")
  add_dependencies(${name} hlad-sim)
  hlad_host_target(${name})
  set(env "CMOCKA_MESSAGE_OUTPUT=STDOUT")
  if(T_DISPLAY AND HLAD_XVFB_RUN)
    add_test(NAME ${name} COMMAND ${HLAD_XVFB_RUN} -a -s "-screen 0 1280x1024x24" $<TARGET_FILE:${name}>)
    set_tests_properties(${name} PROPERTIES RESOURCE_LOCK xvfb)
  elseif(T_DISPLAY)
    message(WARNING "xvfb-run not found (tools/deps.sh installs xvfb): ${name} uses SDL's offscreen driver")
    add_test(NAME ${name} COMMAND ${name})
    list(APPEND env "SDL_VIDEODRIVER=offscreen")
  else()
    add_test(NAME ${name} COMMAND ${name})
    list(APPEND env "SDL_VIDEODRIVER=dummy")
  endif()
  # X11, fontconfig and SDL's dynamically loaded back ends keep allocations until exit (and are
  # unloaded before LeakSanitizer looks, so they cannot be suppressed by name): no leak check in
  # the window tests under ASan; the other checks of ASan/UBSan stay on.
  if(T_DISPLAY)
    list(APPEND env "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1")
  endif()
  set_tests_properties(${name} PROPERTIES TIMEOUT 300 LABELS "unit;hmi" ENVIRONMENT "${env}")
  file(MAKE_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/tmp)
endfunction()

hlad_add_hmi_test(test_hmi_inputs test_hmi_inputs.cpp)
hlad_add_hmi_test(test_hmi_drive test_hmi_drive.cpp)
hlad_add_hmi_test(test_hmi_window test_hmi_window.cpp DISPLAY)
