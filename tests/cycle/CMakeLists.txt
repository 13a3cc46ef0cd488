hlad_add_test(test_cycle SOURCES test_cycle.cpp LIBS hlad_firmware hlad_hal_loopback hlad_hal_bxcan)
hlad_add_test(test_lateral_speed SOURCES test_lateral_speed.cpp LIBS hlad_firmware)
# hlad-ecu's command-line error paths: usage + exit 2 for wrong flags, exit 1 + the HAL's message
# for an interface that cannot be opened (no such interface, or a kernel without CAN).
add_test(NAME hlad_ecu_cli COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/ecu_cli_test.sh $<TARGET_FILE:hlad-ecu>)
set_tests_properties(hlad_ecu_cli PROPERTIES TIMEOUT 30 LABELS "unit")
# hlad-ecu on real vcan (lock-step, real time, signals, missing interface): built with the tests,
# run only through tools/vcan/run-in-vcan.sh (no add_test: without CAN it must not pass silently).
add_executable(test_ecu_vcan test_ecu_vcan.cpp)
target_include_directories(test_ecu_vcan PRIVATE ${CMOCKA_INCLUDE_DIR})
target_link_libraries(test_ecu_vcan PRIVATE ${CMOCKA_LIBRARY} hlad_reference hlad_hal_socketcan hlad_can_codec hlad_firmware)
hlad_host_target(test_ecu_vcan)
add_dependencies(test_ecu_vcan hlad-ecu)
