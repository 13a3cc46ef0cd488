# CAN HAL tests. test_socketcan needs a kernel with vcan: it is not a CTest test (on a host without
# CAN it must not pass silently); `make vcan-test` runs it through tools/vcan/run-in-vcan.sh.
hlad_add_test(test_loopback SOURCES test_loopback.cpp LIBS hlad_hal_loopback)
hlad_add_test(test_bxcan SOURCES test_bxcan.cpp LIBS hlad_hal_bxcan)
