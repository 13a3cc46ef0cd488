# bench_cycle.cpp runs the ECU cycle on the loopback bus.
target_link_libraries(hlad-bench PRIVATE hlad_hal_loopback)
