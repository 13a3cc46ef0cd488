# bench_sim.cpp measures the simulator (host_sim), so hlad-bench links its library.
target_link_libraries(hlad-bench PRIVATE hlad_sim_experiments)
