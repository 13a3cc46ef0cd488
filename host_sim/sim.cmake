# The simulator's closed loop: the in-process loopback bus (embedded default) and SocketCAN (HIL).
target_link_libraries(hlad_sim_lib PUBLIC hlad_hal_loopback hlad_hal_socketcan)
