# The command line: hlad_sim_args (flag and scenario parsing, what the CLI fuzzer links) and the
# hlad-sim executable, one cmd_NAME.cpp per subcommand registered in main.cpp.
add_library(hlad_sim_args STATIC args.cpp run_args.cpp scenario_args.cpp traffic_args.cpp)
target_link_libraries(hlad_sim_args PUBLIC hlad_sim_loop)
hlad_host_target(hlad_sim_args)

file(GLOB HLAD_SIM_COMMANDS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp)
add_executable(hlad-sim main.cpp ${HLAD_SIM_COMMANDS})
target_link_libraries(hlad-sim PRIVATE hlad_sim_args hlad_sim_experiments hlad_sim_hmi)
# The traffic command's data: the build's road network and the checked-in demand (host_sim/sumo).
target_compile_definitions(hlad-sim PRIVATE HLAD_TRAFFIC_DATA="${HLAD_TRAFFIC_DATA}"
                           HLAD_TRAFFIC_DEMAND="${HLAD_TRAFFIC_DEMAND}")
hlad_host_target(hlad-sim)
