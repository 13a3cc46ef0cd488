# The closed loop: no SDL, no NLopt. The ECU runs in process on the loopback bus (embedded
# default) or as hlad-ecu over SocketCAN (HIL).
add_library(hlad_sim_loop STATIC
  ecu_link_embedded.cpp ecu_link_hil.cpp faults.cpp metrics.cpp parse.cpp plant.cpp road.cpp run_files.cpp
  scenario.cpp scripted_world.cpp simulation.cpp vehicle_bus.cpp)
target_include_directories(hlad_sim_loop PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(hlad_sim_loop PUBLIC hlad_firmware hlad_hal_loopback hlad_hal_socketcan)
hlad_host_target(hlad_sim_loop)
