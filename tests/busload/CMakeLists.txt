# Bus load: the loopback backend under a full-rate flood (CTest); the SocketCAN backend and
# hlad-ecu under a flood on real vcan (test_busload_vcan: run only through
# tools/vcan/run-in-vcan.sh by `make vcan-test`, no add_test: without CAN it must not pass silently).
hlad_add_test(test_busload_loopback SOURCES test_busload_loopback.cpp LIBS hlad_firmware hlad_hal_loopback)
add_executable(test_busload_vcan test_busload_vcan.cpp)
target_include_directories(test_busload_vcan PRIVATE ${CMOCKA_INCLUDE_DIR})
target_link_libraries(test_busload_vcan PRIVATE ${CMOCKA_LIBRARY} hlad_reference hlad_hal_socketcan hlad_firmware)
hlad_host_target(test_busload_vcan)
add_dependencies(test_busload_vcan hlad-ecu)
