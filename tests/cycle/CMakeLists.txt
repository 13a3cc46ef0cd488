hlad_add_test(test_cycle SOURCES test_cycle.cpp LIBS hlad_firmware hlad_hal_loopback)
# ecu::make_config at run time links only once firmware/decision defines the function its
# make_params calls on out-of-range parameters (a compile error in constant evaluation).
set(hlad_decision_rt 0)
file(GLOB hlad_decision_sources ${PROJECT_SOURCE_DIR}/firmware/decision/*.cpp)
foreach(src ${hlad_decision_sources})
  file(STRINGS ${src} hlad_hit REGEX "void[ \t]+decision_params_out_of_range[ \t]*\\([ \t]*\\)[ \t]*{")
  if(hlad_hit)
    set(hlad_decision_rt 1)
  endif()
endforeach()
target_compile_definitions(test_cycle PRIVATE HLAD_DECISION_PARAMS_LINK_AT_RUN_TIME=${hlad_decision_rt})
# hlad-ecu's command-line error paths: usage + exit 2 for wrong flags, exit 1 + the HAL's message
# for an interface that cannot be opened (no such interface, or a kernel without CAN).
add_test(NAME hlad_ecu_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/ecu_cli_test.sh $<TARGET_FILE:hlad-ecu>)
set_tests_properties(hlad_ecu_cli PROPERTIES TIMEOUT 30 LABELS "unit")
# hlad-ecu on real vcan (lock-step, real time, signals, missing interface): built with the tests,
# run only through tools/vcan/run-in-vcan.sh (no add_test: without CAN it must not pass silently).
add_executable(test_ecu_vcan test_ecu_vcan.cpp)
target_include_directories(test_ecu_vcan PRIVATE ${CMOCKA_INCLUDE_DIR})
target_link_libraries(test_ecu_vcan PRIVATE ${CMOCKA_LIBRARY} hlad_reference hlad_hal_socketcan hlad_can_codec)
hlad_host_target(test_ecu_vcan)
add_dependencies(test_ecu_vcan hlad-ecu)
