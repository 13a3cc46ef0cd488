# CAN HAL tests. test_socketcan needs a kernel with vcan: it is not a CTest test (on a host without
# CAN it must not pass silently); `make vcan-test` runs it through tools/vcan/run-in-vcan.sh.
hlad_add_test(test_loopback SOURCES test_loopback.cpp LIBS hlad_hal_loopback)
hlad_add_test(test_bxcan SOURCES test_bxcan.cpp LIBS hlad_hal_bxcan)
hlad_add_test(test_socketcan_errors SOURCES test_socketcan_errors.cpp LIBS hlad_hal_socketcan)

# Built with the tests, run only by the vcan harness (no add_test).
add_executable(test_socketcan test_socketcan.cpp)
target_include_directories(test_socketcan PRIVATE ${CMOCKA_INCLUDE_DIR})
target_link_libraries(test_socketcan PRIVATE ${CMOCKA_LIBRARY} hlad_reference hlad_hal_socketcan)
hlad_host_target(test_socketcan)
