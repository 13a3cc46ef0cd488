# hlad-ecu (host only): the ECU cycle as a Linux process on SocketCAN, real time or lock-step.
add_executable(hlad-ecu ${CMAKE_CURRENT_LIST_DIR}/ecu_main.cpp)
target_link_libraries(hlad-ecu PRIVATE hlad_firmware hlad_hal_socketcan)
hlad_host_target(hlad-ecu)
